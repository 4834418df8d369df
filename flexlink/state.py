"""The rigid motion of the beam's root frame at one instant."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import _checks

_ZERO = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class SupportState:
    """Motion of the root frame ``b`` at one instant, all in ``b`` components (SI).

    Parameters
    ----------
    velocity : 3-vector
        ``V_O``, absolute velocity of the root point O, m/s.
    omega : 3-vector
        ``ω``, absolute angular velocity of the frame, rad/s.
    acceleration : 3-vector
        ``Ā_O``, the *absolute (classical)* acceleration of O, m/s², i.e.
        ``a_O + ω × V_O`` where ``a_O`` is the time derivative of the
        components of ``V_O`` (Pinocchio: ``getFrameClassicalAcceleration(...,
        LOCAL).linear``).
    alpha : 3-vector
        ``α = dω/dt`` (components), rad/s².
    gravity : 3-vector
        Gravitational acceleration in ``b`` components, m/s² (e.g.
        ``R_bᵀ (0, 0, −9.81)``); it enters as ``Ā_O − g``.
    """

    velocity: np.ndarray = field(default=_ZERO)
    omega: np.ndarray = field(default=_ZERO)
    acceleration: np.ndarray = field(default=_ZERO)
    alpha: np.ndarray = field(default=_ZERO)
    gravity: np.ndarray = field(default=_ZERO)

    def __post_init__(self) -> None:
        for name in ("velocity", "omega", "acceleration", "alpha", "gravity"):
            v = _checks.vector3(name, getattr(self, name))
            v.setflags(write=False)
            object.__setattr__(self, name, v)

    @classmethod
    def from_local_acceleration(
        cls, velocity, omega, local_acceleration, alpha=_ZERO, gravity=_ZERO
    ) -> SupportState:
        """Build from ``a_O``, the derivative of the components of ``V_O``.

        This is the linear part of a spatial acceleration in the LOCAL frame
        (Pinocchio ``getFrameAcceleration(..., LOCAL).linear``); the absolute
        acceleration is ``a_O + ω × V_O``.
        """
        v = _checks.vector3("velocity", velocity)
        w = _checks.vector3("omega", omega)
        a = _checks.vector3("local_acceleration", local_acceleration)
        return cls(
            velocity=v, omega=w, acceleration=a + np.cross(w, v), alpha=alpha, gravity=gravity
        )

    @classmethod
    def rotation(
        cls, omega, hub_radius: float = 0.0, alpha=_ZERO, hub_axis=(1.0, 0.0, 0.0), gravity=_ZERO
    ) -> SupportState:
        """Root at a distance from a fixed rotation axis through the hub centre.

        The root point O sits at ``r = hub_radius · hub_axis`` from a point
        on the rotation axis that is at rest, so ``V_O = ω × r`` and
        ``Ā_O = α × r + ω × (ω × r)``. With ``omega = (0, 0, Ω)`` and the
        default ``hub_axis`` along the beam this is the paper's planar hub
        (Sec. 4, ``V_Oy = aΩ``, ``a_Oy = aΩ̇``).
        """
        w = _checks.vector3("omega", omega)
        al = _checks.vector3("alpha", alpha)
        radius = _checks.positive("hub_radius", hub_radius, allow_zero=True)
        e = _checks.vector3("hub_axis", hub_axis)
        if not np.linalg.norm(e) > 0.0:
            raise ValueError("hub_axis must be a non-zero 3-vector")
        r = radius * e / np.linalg.norm(e)
        return cls(
            velocity=np.cross(w, r),
            omega=w,
            acceleration=np.cross(al, r) + np.cross(w, np.cross(w, r)),
            alpha=al,
            gravity=gravity,
        )

    @property
    def effective_acceleration(self) -> np.ndarray:
        """``Ā_O − g``: the acceleration that loads the beam (equivalence principle)."""
        return self.acceleration - self.gravity
