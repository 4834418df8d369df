"""Input shapers from the arm's own modes: :func:`shaper`, :class:`Shaper`.

An input shaper is a train of impulses ``Σ Aᵢ δ(t − tᵢ)`` (``Σ Aᵢ = 1``) that a
reference is convolved with: a rest-to-rest joint move shaped by it leaves no
residual vibration in the modes it was designed for (Singer and Seering 1990;
Singhose et al. 1994). The residual of a mode of frequency ``ω`` and damping ``ζ``
after the impulses is ``V = e^{−ζω t_N} |Σ Aᵢ e^{ζωtᵢ} e^{iω_d tᵢ}|`` (the fraction
of the unshaped move's vibration); ``ZV`` makes it zero at the design frequency,
``ZVD`` also its derivative (robust to a frequency error), ``EI`` holds it at
``V_tol`` at the design frequency and zero at two frequencies either side (the widest
band below ``V_tol``), ``multi`` convolves one ZVD per frequency.

A shaper made from a :class:`~flexlink.engine.arm_modes.ModeMap` along a
trajectory is *configuration-dependent*: its impulse times scale with the period of
the mode at the configuration the reference is at, ``tᵢ(t) = tᵢ f₀ / f(t)``
(:meth:`Shaper.times_at`), so the shaper follows the mode along the path.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import _checks
from ..io import atomic
from .mode_shapes import mode_index

__all__ = ["Shaper", "shape_trajectory", "shaper"]

#: The kinds of :func:`shaper`.
KINDS = ("ZV", "ZVD", "EI", "multi")


@dataclass(frozen=True)
class Shaper:
    """A train of impulses ``Σ Aᵢ δ(t − tᵢ)`` designed for modes of an arm.

    Attributes
    ----------
    kind : str
        ``"ZV"``, ``"ZVD"``, ``"EI"`` or ``"multi"``.
    times : ndarray, shape (k,)
        The impulses' times at the design frequency, s (``times[0] = 0``).
    amplitudes : ndarray, shape (k,)
        Their amplitudes, summing to 1.
    frequencies : tuple of float
        The design frequencies, Hz (damped: ``ω_d/2π``).
    damping : tuple of float
        The modes' damping ratios.
    frequency_of : callable or None
        ``f(t)`` (Hz) of the first mode along a trajectory (a configuration-dependent
        shaper; None for a fixed one), with its first two derivatives
        ``frequency_of(t, 1)``, ``frequency_of(t, 2)``.
    participation_of : callable or None
        ``g(t)`` (nv,): how each joint's acceleration drives the first mode along the
        trajectory (:attr:`~flexlink.engine.arm_modes.ModeMap.participation`); with it
        :meth:`~flexlink.JointTrajectory.shaped` shapes the mode's own coordinate.
    """

    kind: str
    times: np.ndarray
    amplitudes: np.ndarray
    frequencies: tuple
    damping: tuple
    frequency_of: object = field(default=None, repr=False, compare=False)
    participation_of: object = field(default=None, repr=False, compare=False)
    #: ``(t0, t1)`` of the trajectory a configuration-dependent shaper follows (s)
    span: tuple | None = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        f = ", ".join(f"{x:.4g}" for x in self.frequencies)
        varying = ", following the mode along the path" if self.frequency_of is not None else ""
        return (f"Shaper({self.kind}, {self.times.size} impulses over {self.duration:.4g} s, "
                f"for {f} Hz{varying})")  # fmt: skip

    @property
    def duration(self) -> float:
        """The time the shaper adds to a move, s (at the design frequency)."""
        return float(self.times[-1])

    def added_time(self, t0: float | None = None, t1: float | None = None) -> float:
        """The time the shaper adds to a move over ``[t0, t1]``, s: its duration, or for a
        configuration-dependent shaper the last impulse's delay at the move's end."""
        if self.frequency_of is None or t1 is None:
            return self.duration
        return float(self.times_at(t1)[-1])

    def times_at(self, t) -> np.ndarray:
        """The impulses' times when the reference is at time ``t`` (``(k,)``, or ``(m, k)``
        for an array ``t``): the design times, scaled by ``f₀ / f(t)`` for a
        configuration-dependent shaper."""
        if self.frequency_of is None:
            return self.times if np.ndim(t) == 0 else np.tile(self.times, (np.size(t), 1))
        ratio = self.frequencies[0] / np.asarray(self.frequency_of(t), dtype=float)
        return np.multiply.outer(ratio, self.times)

    def residual(self, frequency_hz, damping: float | None = None) -> np.ndarray:
        """The residual vibration ``V`` (a fraction of the unshaped move's) of a mode of
        frequency ``frequency_hz`` (Hz, damped; a number or an array) and damping ratio
        ``damping`` (default the first design mode's)."""
        zeta = self.damping[0] if damping is None else _checks.finite("damping", damping)
        if not 0.0 <= zeta < 1.0:
            raise ValueError(f"damping is a damping ratio: give 0 <= damping < 1, got {zeta!r}")
        try:
            f = np.asarray(frequency_hz, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"frequency_hz must be numbers (Hz), got {frequency_hz!r}") from None
        if isinstance(frequency_hz, bool) or not np.all(np.isfinite(f) & (f > 0.0)):
            raise ValueError(f"frequency_hz must be finite and > 0 (Hz), got {frequency_hz!r}")
        wd = 2.0 * np.pi * f
        w = wd / np.sqrt(1.0 - zeta**2)
        t, A = self.times, self.amplitudes
        decay = np.exp(zeta * np.multiply.outer(w, t - t[-1]))
        phase = np.exp(1j * np.multiply.outer(wd, t))
        return np.abs((A * decay * phase).sum(axis=-1))

    def robustness(self, errors=None) -> tuple[np.ndarray, np.ndarray]:
        """``(errors, residual)``: the residual vibration when the mode's true frequency is
        ``(1 + error)`` times the design one (default errors from −50 % to +50 %)."""
        errors = np.linspace(-0.5, 0.5, 101) if errors is None else _numbers("errors", errors)
        if np.any(errors <= -1.0):
            raise ValueError("errors are relative frequency errors: each must be > -1")
        return errors, self.residual(self.frequencies[0] * (1.0 + errors))

    def plot(self, path=None):
        """The impulses and the robustness curve; a figure (``path`` saves it, PNG)."""
        if path is not None:  # before drawing: a bad path costs nothing
            path, fmt = _checks.plot_file("path", path)
        import matplotlib

        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.4))
        a1.stem(self.times, self.amplitudes)
        a1.set_xlabel("t (s)")
        a1.set_ylabel("impulse")
        a1.set_title(f"{self.kind}: {self.duration * 1e3:.0f} ms added")
        e, V = self.robustness()
        a2.plot(100 * e, 100 * V)
        a2.set_xlabel("frequency error (%)")
        a2.set_ylabel("residual vibration (%)")
        for ax in (a1, a2):
            ax.grid(True, alpha=0.3)
        fig.tight_layout()
        if path is not None:
            atomic.save_figure(fig, path, fmt)
            plt.close(fig)
        return fig


def _one(kind: str, f: float, zeta: float, v_tol: float):
    """``(times, amplitudes)`` of a single-mode shaper at ``f`` Hz (damped), ``ζ``."""
    Td = 1.0 / f
    K = np.exp(-zeta * np.pi / np.sqrt(1.0 - zeta**2))
    if kind == "ZV":
        return np.array([0.0, 0.5 * Td]), np.array([1.0, K]) / (1.0 + K)
    if kind == "ZVD":
        return np.array([0.0, 0.5 * Td, Td]), np.array([1.0, 2.0 * K, K * K]) / (1.0 + K) ** 2
    # EI (Singhose et al. 1994): exact undamped, its amplitudes weighted by the decay
    # over each half period with damping (an approximation, good for ζ ≲ 0.1)
    A = np.array([(1.0 + v_tol) / 4.0, (1.0 - v_tol) / 2.0 * K, (1.0 + v_tol) / 4.0 * K * K])
    return np.array([0.0, 0.5 * Td, Td]), A / A.sum()


def _convolve(a, b):
    t = np.add.outer(a[0], b[0]).ravel()
    A = np.multiply.outer(a[1], b[1]).ravel()
    order = np.argsort(t, kind="stable")
    t, A = t[order], A[order]
    keep = np.concatenate([[True], np.diff(t) > 1e-12 * max(t[-1], 1e-300)])
    idx = np.cumsum(keep) - 1
    return t[keep], np.bincount(idx, weights=A)


def shaper(kind: str = "ZVD", frequencies=None, damping=0.0, *, modes=None, mode=0,
           v_tol: float = 0.05) -> Shaper:  # fmt: skip
    """An input shaper designed for an arm's modes.

    Parameters
    ----------
    kind : {"ZV", "ZVD", "EI", "multi"}
        ``"multi"``: one ZVD per frequency, convolved.
    frequencies : float or sequence of float, optional
        The modes' (damped) frequencies, Hz; or take them from ``modes``.
    damping : float or sequence of float
        Their damping ratios (default 0).
    modes : RobotModes or ModeMap, optional
        The modes to design for: :func:`~flexlink.robot_modes`' (the frequency and
        damping of mode ``mode``) or a :func:`~flexlink.mode_map` along a trajectory
        (a configuration-dependent shaper: its frequency follows the mode map's mode
        ``mode`` along the path, ``s`` being the trajectory's time).
    mode : int, str or sequence of them
        The mode(s) of ``modes``: an index or a label (several for ``"multi"``).
    v_tol : float
        The EI shaper's residual at the design frequency (default 5 %).

    Returns
    -------
    Shaper

    Examples
    --------
    >>> modes = fl.robot_modes(robot, q, locked=["shoulder", "elbow"], n=2)
    >>> zvd = fl.shaper("ZVD", modes=modes)
    >>> shaped = trajectory.shaped(zvd)
    """
    kind = dict(zip((k.lower() for k in KINDS), KINDS, strict=True))[
        _checks.choice("kind", kind, tuple(k.lower() for k in KINDS))
    ]
    v_tol = _checks.positive("v_tol", v_tol)
    if not v_tol < 1.0:
        raise ValueError(f"v_tol is the EI shaper's residual, a fraction: give 0 < v_tol < 1, "
                         f"got {v_tol!r}")  # fmt: skip
    frequency_of = participation_of = span = None
    if modes is not None:
        if frequencies is not None:
            raise ValueError("give frequencies= or modes=, not both")
        if not (hasattr(modes, "frequency_hz") and hasattr(modes, "damping_ratio")
                and hasattr(modes, "labels")):  # fmt: skip
            raise ValueError(
                "modes must be what fl.robot_modes(...) or fl.mode_map(...) returns (for a "
                f"LinearModel give its .modes()), got {type(modes).__name__}"
            )
        picks = list(mode) if isinstance(mode, list | tuple) else [mode]
        if not picks:
            raise ValueError("mode names no mode: give an index or a label of modes")
        if hasattr(modes, "configurations"):  # a ModeMap
            if modes.span is None:
                raise ValueError(
                    "this mode map was taken over configurations, which have no time: build "
                    "it along the trajectory to shape (fl.mode_map(robot, trajectory)), or "
                    "design a fixed shaper from one configuration's modes "
                    "(modes=mode_map.modes[i])"
                )
            span = modes.span
            idx = [modes.index(m) for m in picks]
            f = [float(modes.frequency_hz[0, i]) for i in idx]
            zs = [float(modes.damping_ratio[0, i]) for i in idx]
            frequency_of = _spline(modes.s, modes.frequency_hz[:, idx[0]])
            if modes.participation is not None:
                participation_of = _spline(modes.s, modes.participation[:, idx[0]])
        else:
            idx = [mode_index(m, modes.labels) for m in picks]
            f = [float(modes.frequency_hz[i]) for i in idx]
            zs = [float(modes.damping_ratio[i]) for i in idx]
        for i, fi, zi in zip(idx, f, zs, strict=True):
            if not (fi > 0.0 and zi < 1.0):
                raise ValueError(
                    f"mode {modes.labels[i]!r} does not ring ({fi:.3g} Hz, damping ratio "
                    f"{zi:.3g}: overdamped or divergent): there is nothing to shape"
                )
    else:
        if frequencies is None:
            raise ValueError("give the frequencies (Hz) or the modes (fl.robot_modes, fl.mode_map)")
        f = [_checks.positive("frequencies", x) for x in _numbers("frequencies", frequencies)]
        if not f:
            raise ValueError("frequencies is empty: give at least one frequency (Hz)")
        zs = _numbers("damping", damping).tolist()
        if len(zs) not in (1, len(f)):
            raise ValueError(
                f"damping must be one ratio or one per frequency ({len(f)}), got {len(zs)}"
            )
        zs = zs * len(f) if len(zs) == 1 else zs
    for z in zs:
        if not 0.0 <= z < 1.0:
            raise ValueError(f"damping ratios must be in [0, 1), got {z!r}")
    if kind != "multi" and len(f) != 1:
        raise ValueError(f"a {kind} shaper takes one frequency (give kind='multi' for several)")
    if kind == "multi":
        t, A = np.zeros(1), np.ones(1)
        for fi, zi in zip(f, zs, strict=True):
            t, A = _convolve((t, A), _one("ZVD", fi, zi, v_tol))
    else:
        t, A = _one(kind, f[0], zs[0], v_tol)
    return Shaper(kind, t, A, tuple(f), tuple(zs), frequency_of, participation_of, span)


def _numbers(name: str, value) -> np.ndarray:
    """One number or a sequence of them, as a finite 1-D array (bools refused)."""
    if isinstance(value, bool | np.bool_) or (
        isinstance(value, list | tuple) and any(isinstance(x, bool | np.bool_) for x in value)
    ):
        raise ValueError(f"{name} must be numbers, got {value!r}")
    return _checks.array1d(name, np.atleast_1d(value) if np.ndim(value) == 0 else value)


def _spline(s, f):
    """``f(t, nu=0)``: a cubic spline of ``f`` over ``s``, held (with zero derivatives)
    outside."""
    from scipy.interpolate import CubicSpline

    f = np.asarray(f, dtype=float)
    if len(s) < 2:
        return lambda t, nu=0: np.broadcast_to(f[0], np.shape(t) + f.shape[1:]) * (nu == 0)
    cs = CubicSpline(s, f, bc_type="clamped", axis=0)
    lo, hi = float(s[0]), float(s[-1])

    def frequency(t, nu=0):
        t = np.asarray(t, dtype=float)
        inside = (t >= lo) & (t <= hi)
        tc = np.clip(t, lo, hi)
        out = cs(tc, nu)
        if nu == 0:
            return out
        return np.where(inside.reshape(inside.shape + (1,) * (out.ndim - inside.ndim)), out, 0.0)

    return frequency


def shape_trajectory(traj, shaper_: Shaper, dt: float | None = None):
    """``traj`` convolved with ``shaper_``: ``q_s(t) = Σ Aᵢ q(t − tᵢ(t))`` (a
    :class:`~flexlink.JointTrajectory`, Euclidean joints), with its exact ``v`` and ``a``
    sampled every ``dt`` (default 1 ms) and interpolated by Hermite quintics."""
    if not isinstance(shaper_, Shaper):
        raise ValueError(f"shaper must be a fl.shaper(...), got {type(shaper_).__name__}")
    model = traj.model
    if model.nq != model.nv:
        raise ValueError("shaping needs Euclidean joints (nq = nv): a quaternion joint has no sum")
    t0, t1 = traj.t0, traj.t1
    if shaper_.span is not None:
        a, b = shaper_.span
        tol = 1e-9 * max(abs(a), abs(b), 1.0)
        if abs(t0 - a) > tol or abs(t1 - b) > tol:
            raise ValueError(
                f"this shaper follows a mode map along a trajectory over [{a:g}, {b:g}] s; "
                f"this trajectory spans [{t0:g}, {t1:g}] s: build the mode map along this "
                "trajectory (fl.mode_map(robot, trajectory))"
            )
    T_end = t1 + shaper_.added_time(t0, t1)
    dt = 1e-3 if dt is None else _checks.positive("dt", dt)
    n = max(int(np.ceil((T_end - t0) / dt)), 2)
    ts = np.linspace(t0, T_end, n + 1)
    if shaper_.participation_of is not None:
        return _retimed(traj, shaper_, ts)
    A = shaper_.amplitudes
    Q = np.zeros((ts.size, model.nq))
    V = np.zeros((ts.size, model.nv))
    Acc = np.zeros((ts.size, model.nv))
    taus = shaper_.times_at(ts)  # (m, k)
    if shaper_.frequency_of is None:
        d1 = np.zeros_like(taus)
        d2 = np.zeros_like(taus)
    else:  # τᵢ = cᵢ f₀/f(t): τ' = −τ f'/f, τ'' = τ (2f'² − f f'')/f²
        f = shaper_.frequency_of(ts)[:, None]
        f1 = shaper_.frequency_of(ts, 1)[:, None]
        f2 = shaper_.frequency_of(ts, 2)[:, None]
        d1 = -taus * f1 / f
        d2 = taus * (2.0 * f1**2 - f * f2) / f**2
    for j, Aj in enumerate(A):
        for k, t in enumerate(ts):
            q, v, a = traj.evaluate(float(t - taus[k, j]))
            Q[k] += Aj * q
            V[k] += Aj * v * (1.0 - d1[k, j])
            Acc[k] += Aj * (a * (1.0 - d1[k, j]) ** 2 - v * d2[k, j])
    out = type(traj).from_samples(model, ts, Q, V, Acc, kind="quintic")
    out.kind = f"shaped:{shaper_.kind}"
    return out


def _retimed(traj, shaper_: Shaper, ts):
    """The trajectory's path re-timed so that the mode's own coordinate is shaped.

    Along the path ``q(σ)`` a prescribed motion drives the mode through
    ``d/dt (g(q) · q̇)`` (the links' inertial coupling, ``g`` from the mode map): with
    ``p(σ) = ∫ g(q(σ)) · q'(σ) dσ`` that is ``p̈``, whatever the configuration. So
    ``p`` is shaped, ``p_s(t) = Σ Aᵢ p(t − tᵢ(t))``, and ``σ_s(t) = p⁻¹(p_s(t))``:
    the same path, its timing changed, the joint-space shaper where ``g`` is constant.
    """
    t0, t1 = traj.t0, traj.t1
    fine = np.linspace(t0, t1, 4001)
    g = shaper_.participation_of(fine)
    rate = np.array([float(g[k] @ traj.evaluate(float(t))[1]) for k, t in enumerate(fine)])
    P = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(fine))])
    sign = 1.0 if P[-1] >= 0.0 else -1.0
    P = sign * P
    if not np.all(np.diff(P) >= -1e-12 * max(abs(P[-1]), 1e-300)) or P[-1] <= 0.0:
        raise ValueError(
            "the mode's coordinate does not move one way along this trajectory (its joints' "
            "participation changes sign): shape it with a fixed shaper (fl.shaper(kind, "
            "frequencies=...)) instead"
        )
    P = np.maximum.accumulate(P)
    taus = shaper_.times_at(ts)
    Ps = sum(Aj * np.interp(ts - taus[:, j], fine, P) for j, Aj in enumerate(shaper_.amplitudes))
    sigma = np.interp(Ps, P, fine)
    Q = np.array([traj.evaluate(float(s))[0] for s in sigma])
    out = type(traj).from_samples(traj.model, ts, Q, v=np.zeros((2, traj.nv)))
    out.kind = f"shaped:{shaper_.kind}:configuration-dependent"
    return out
