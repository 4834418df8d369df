"""Time-integration schemes: tables of coefficients, nothing else.

Every scheme here is a member of the generalised-α family (Chung & Hulbert
1993): with ``x_{n+1−α} = (1−α) x_{n+1} + α x_n`` the step enforces

    M d̈_{n+1−α_m} + C(t*) ḋ_{n+1−α_f} + K(t*) d_{n+1−α_f} = F(t*),   t* = t_{n+1−α_f},

with Newmark's update ``d_{n+1} = d_n + h ḋ_n + h²((½−β) d̈_n + β d̈_{n+1})``,
``ḋ_{n+1} = ḋ_n + h((1−γ) d̈_n + γ d̈_{n+1})``. ``α_m = α_f = 0`` is plain
Newmark; ``α_m = 0`` is HHT-α.
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import _checks


@dataclass(frozen=True)
class Scheme:
    """Coefficients ``(β, γ, α_m, α_f)`` of a generalised-α step."""

    beta: float
    gamma: float
    alpha_m: float = 0.0
    alpha_f: float = 0.0

    def __post_init__(self) -> None:
        b = _checks.finite("beta", self.beta)
        g = _checks.finite("gamma", self.gamma)
        am = _checks.finite("alpha_m", self.alpha_m)
        af = _checks.finite("alpha_f", self.alpha_f)
        if b <= 0.0:
            raise ValueError(
                f"beta must be > 0 (the step is implicit in the displacement), got {b!r}; "
                "use beta=1/4, gamma=1/2 for the average-acceleration scheme"
            )
        if g < 0.0:
            raise ValueError(f"gamma must be >= 0, got {g!r}")
        if not (am < 1.0 and 0.0 <= af < 1.0):
            raise ValueError(
                f"alpha_m must be < 1 and alpha_f in [0, 1), got alpha_m={am!r}, alpha_f={af!r}"
            )

    @property
    def unconditionally_stable(self) -> bool:
        """True for the linear, undamped stability condition of the family."""
        return (
            self.alpha_m <= self.alpha_f <= 0.5
            and self.gamma >= 0.5 - self.alpha_m + self.alpha_f
            and self.beta >= 0.25 + 0.5 * (self.alpha_f - self.alpha_m)
        )

    @property
    def second_order(self) -> bool:
        """True when ``γ = ½ − α_m + α_f`` (second-order accurate)."""
        return abs(self.gamma - (0.5 - self.alpha_m + self.alpha_f)) < 1e-12


def Newmark(beta: float = 0.25, gamma: float = 0.5) -> Scheme:
    """Newmark's scheme; the default ``β = ¼, γ = ½`` is the average-acceleration rule.

    It is unconditionally stable, second order, and adds no numerical
    damping (it conserves ``½ḋᵀMḋ + ½dᵀKd`` of a linear gyroscopic system).
    """
    return Scheme(beta=beta, gamma=gamma)


def HHT(alpha: float = -0.05) -> Scheme:
    """Hilber–Hughes–Taylor α-method, ``α ∈ [−⅓, 0]`` (``α = 0`` is average acceleration).

    Second order; damps the high frequencies more the more negative ``α``.
    """
    a = _checks.finite("alpha", alpha)
    if not -1.0 / 3.0 <= a <= 0.0:
        raise ValueError(f"alpha must lie in [-1/3, 0] for HHT, got {a!r}")
    return Scheme(beta=0.25 * (1.0 - a) ** 2, gamma=0.5 - a, alpha_m=0.0, alpha_f=-a)


def GeneralizedAlpha(rho_inf: float = 0.8) -> Scheme:
    """Chung–Hulbert generalised-α with spectral radius ``ρ∞ ∈ [0, 1]`` at infinite frequency.

    Second order and unconditionally stable; ``ρ∞ = 1`` adds no damping,
    ``ρ∞ = 0`` annihilates the highest frequencies in one step.
    """
    r = _checks.finite("rho_inf", rho_inf)
    if not 0.0 <= r <= 1.0:
        raise ValueError(f"rho_inf must lie in [0, 1], got {r!r}")
    am = (2.0 * r - 1.0) / (r + 1.0)
    af = r / (r + 1.0)
    return Scheme(beta=0.25 * (1.0 - am + af) ** 2, gamma=0.5 - am + af, alpha_m=am, alpha_f=af)
