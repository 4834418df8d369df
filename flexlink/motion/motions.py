"""Prescribed rigid motions of the beam's root frame.

A *motion* is anything with a method ``state(t) -> SupportState``. The
classes here also answer :meth:`Motion.kinematics`, the same five vectors
as plain tuples of floats, which is what :func:`flexlink.simulate` calls
once per time step (building a validated :class:`SupportState` costs more
than the step's arithmetic).

All vectors are in the root frame ``b`` (beam along ``b``-x). Gravity is
given in the world frame with the orientation of ``b`` at ``t = 0``
(``orientation``, the rotation matrix ``oMb``); the motion rotates it into
``b`` as the frame turns. A hub radius enters only through ``V_O`` and
``Ā_O`` (the root point on a circle about the rotation axis).

This module knows nothing of Pinocchio.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from .. import _checks
from ..state import SupportState

Vec = tuple[float, float, float]
#: ``(velocity, omega, acceleration, alpha, gravity)``, each a 3-tuple (SI, ``b`` components).
Kinematics = tuple[Vec, Vec, Vec, Vec, Vec]

_ZERO: Vec = (0.0, 0.0, 0.0)


def _vec(x) -> Vec:
    """A 3-vector as a tuple of Python floats (what :meth:`Motion.kinematics` returns)."""
    return (float(x[0]), float(x[1]), float(x[2]))


def _cross(a: Vec, b: Vec) -> Vec:
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def state_from_kinematics(kin: Kinematics) -> SupportState:
    """The :class:`SupportState` of a kinematics tuple ``(V_O, ω, Ā_O, α, g)``."""
    v, w, a, al, g = kin
    return SupportState(velocity=v, omega=w, acceleration=a, alpha=al, gravity=g)


def _orientation(name: str, value) -> np.ndarray:
    R = np.eye(3) if value is None else np.asarray(value, dtype=float)
    if R.shape != (3, 3) or not np.all(np.isfinite(R)):
        raise ValueError(f"{name} must be a 3x3 rotation matrix (oMb), got {value!r}")
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0.0:
        raise ValueError(f"{name} must be a proper rotation matrix (R^T R = I, det R = +1)")
    return R


def _unit(name: str, value) -> Vec:
    v = _checks.vector3(name, value)
    norm = float(np.linalg.norm(v))
    if not norm > 0.0:
        raise ValueError(f"{name} must be a non-zero 3-vector, got {v.tolist()}")
    return _vec(v / norm)


class Motion(ABC):
    """Base class of the prescribed support motions.

    Subclasses implement :meth:`kinematics`; :meth:`state` wraps it in a
    :class:`SupportState`. :meth:`params` describes the motion for
    :meth:`Response.save`.
    """

    @abstractmethod
    def kinematics(self, t: float) -> Kinematics:
        """``(V_O, ω, Ā_O, α, g)`` at time ``t`` (s) as tuples of floats, ``b`` components."""

    def state(self, t: float) -> SupportState:
        """The :class:`SupportState` at time ``t`` (s)."""
        return state_from_kinematics(self.kinematics(_checks.finite("t", t)))

    def params(self) -> dict:
        """Name and parameters of the motion (stored beside saved results)."""
        return {"type": type(self).__name__}

    def is_steady(self, t: float) -> bool:
        """True when the support state is constant from ``t`` on (lets a solver reuse its LU)."""
        return False

    def in_plane(self) -> bool:
        """True when, at every time, ``ω ∥ z`` and ``Ā_O``, ``g`` lie in the ``b`` x–y plane.

        Then the in-plane fields ``(s, v, θ_v)`` decouple from ``(w, θ_w)``.
        """
        return False


class Fixed(Motion):
    """A support at rest, optionally under gravity.

    Parameters
    ----------
    gravity : 3-vector
        Gravitational acceleration in the world frame, m/s² (e.g. ``(0, 0, -9.81)``).
    orientation : (3, 3) array, optional
        Rotation ``oMb`` of the root frame in the world (default identity).
    """

    def __init__(self, gravity=_ZERO, orientation=None) -> None:
        self.gravity_world = _checks.vector3("gravity", gravity)
        self.orientation = _orientation("orientation", orientation)
        self._g = _vec(self.orientation.T @ self.gravity_world)

    def kinematics(self, t: float) -> Kinematics:
        return (_ZERO, _ZERO, _ZERO, _ZERO, self._g)

    def params(self) -> dict:
        return {
            "type": "Fixed",
            "gravity": self.gravity_world.tolist(),
            "orientation": self.orientation.tolist(),
        }

    def is_steady(self, t: float) -> bool:
        return True

    def in_plane(self) -> bool:
        return self._g[2] == 0.0


class AxisRotation(Motion):
    """Rotation about an axis fixed in space and in ``b``, with speed profile ``Ω(t)``.

    The rotation axis passes through the hub centre; the root point O sits
    at ``r = hub_radius · hub_axis`` from it, so ``V_O = ω × r`` and
    ``Ā_O = α × r + ω × (ω × r)``. Subclasses give the profile through
    :meth:`speed`.

    Parameters
    ----------
    axis : 3-vector
        Direction of ``ω`` in ``b`` (normalised here).
    hub_radius : float
        Distance from the rotation axis to the root, m.
    hub_axis : 3-vector
        Direction from the hub centre to the root in ``b`` (default along the beam, ``x``).
    gravity : 3-vector
        World gravity, m/s².
    orientation : (3, 3) array, optional
        ``oMb`` at ``t = 0``.
    """

    def __init__(
        self, axis, *, hub_radius=0.0, hub_axis=(1.0, 0.0, 0.0), gravity=_ZERO, orientation=None
    ) -> None:
        self.axis = _unit("axis", axis)
        self.hub_radius = _checks.positive("hub_radius", hub_radius, allow_zero=True)
        self.hub_axis = _unit("hub_axis", hub_axis)
        self.gravity_world = _checks.vector3("gravity", gravity)
        self.orientation = _orientation("orientation", orientation)
        self._r: Vec = tuple(self.hub_radius * c for c in self.hub_axis)
        g0 = self.orientation.T @ self.gravity_world  # gravity in b at t = 0
        e = np.array(self.axis)
        self._g_par = _vec(e * (e @ g0))
        self._g_perp = _vec(g0 - e * (e @ g0))
        self._e_x_g = _vec(np.cross(e, g0))
        self._has_gravity = bool(np.any(self.gravity_world != 0.0))

    @abstractmethod
    def speed(self, t: float) -> tuple[float, float, float]:
        """``(Ω, dΩ/dt, θ)`` at ``t``: speed (rad/s), its rate (rad/s²), angle turned (rad)."""

    def kinematics(self, t: float) -> Kinematics:
        W, Wdot, theta = self.speed(t)
        ex, ey, ez = self.axis
        w = (W * ex, W * ey, W * ez)
        al = (Wdot * ex, Wdot * ey, Wdot * ez)
        if self.hub_radius:
            r = self._r
            v = _cross(w, r)
            a1 = _cross(al, r)
            a2 = _cross(w, v)
            acc = (a1[0] + a2[0], a1[1] + a2[1], a1[2] + a2[2])
        else:
            v = acc = _ZERO
        if self._has_gravity:
            # g_b(t) = Rot(e, θ)ᵀ g_b(0) (Rodrigues with −θ).
            c, s = math.cos(theta), math.sin(theta)
            gp, gq, gx = self._g_par, self._g_perp, self._e_x_g
            g = (
                gp[0] + c * gq[0] - s * gx[0],
                gp[1] + c * gq[1] - s * gx[1],
                gp[2] + c * gq[2] - s * gx[2],
            )
        else:
            g = _ZERO
        return (v, w, acc, al, g)

    def params(self) -> dict:
        return {
            "type": type(self).__name__,
            "axis": list(self.axis),
            "hub_radius": self.hub_radius,
            "hub_axis": list(self.hub_axis),
            "gravity": self.gravity_world.tolist(),
            "orientation": self.orientation.tolist(),
        }

    def in_plane(self) -> bool:
        e = self.axis
        return e[0] == 0.0 and e[1] == 0.0 and self._r[2] == 0.0 and self._g_par[2] == 0.0


class ConstantRotation(AxisRotation):
    """Steady rotation ``ω = Ω · axis`` (see :class:`AxisRotation` for the other parameters).

    Parameters
    ----------
    axis : 3-vector
    omega : float
        Speed ``Ω``, rad/s.
    """

    def __init__(self, axis, omega: float, **kwargs) -> None:
        super().__init__(axis, **kwargs)
        self.omega = _checks.finite("omega", omega)

    def speed(self, t: float) -> tuple[float, float, float]:
        return (self.omega, 0.0, self.omega * t)

    def params(self) -> dict:
        return {**super().params(), "omega": self.omega}

    def is_steady(self, t: float) -> bool:
        return not self._has_gravity


def _ramp(u: float) -> tuple[float, float, float]:
    """Smooth ramp ``f(u) = u − sin(2πu)/2π`` on [0, 1]: value, slope, integral."""
    k = 2.0 * math.pi
    return (
        u - math.sin(k * u) / k,
        1.0 - math.cos(k * u),
        0.5 * u * u + (math.cos(k * u) - 1.0) / (k * k),
    )


class SpinUp(AxisRotation):
    """The Kane–Ryan–Banerjee / Yoo spin-up ``Ω(t) = (Ωs/Ts)(t − (Ts/2π) sin(2πt/Ts))``.

    ``Ω = Ωs`` after ``Ts``; ``dΩ/dt`` is continuous and zero at both ends.

    Parameters
    ----------
    axis : 3-vector
    omega_final : float
        ``Ωs``, rad/s.
    ramp_time : float
        ``Ts``, s.
    """

    def __init__(self, axis, omega_final: float, ramp_time: float, **kwargs) -> None:
        super().__init__(axis, **kwargs)
        self.omega_final = _checks.finite("omega_final", omega_final)
        self.ramp_time = _checks.positive("ramp_time", ramp_time)

    def speed(self, t: float) -> tuple[float, float, float]:
        Ws, Ts = self.omega_final, self.ramp_time
        if t >= Ts:
            return (Ws, 0.0, Ws * (0.5 * Ts + (t - Ts)))
        if t <= 0.0:
            return (0.0, 0.0, 0.0)
        f, df, F = _ramp(t / Ts)
        return (Ws * f, Ws * df / Ts, Ws * Ts * F)

    def params(self) -> dict:
        return {**super().params(), "omega_final": self.omega_final, "ramp_time": self.ramp_time}

    def is_steady(self, t: float) -> bool:
        return t >= self.ramp_time and not self._has_gravity


class SpinUpDown(AxisRotation):
    """Spin up with the :class:`SpinUp` ramp, hold, spin down with the mirrored ramp.

    ``Ω`` rises from 0 to ``omega_max`` over ``[0, ramp_time]``, holds until
    ``hold_until``, falls back to 0 over ``[hold_until, hold_until +
    ramp_time]`` and stays 0. :meth:`paper` builds the profile of the paper's
    planar example (Sec. 4.2).

    Parameters
    ----------
    axis : 3-vector
    omega_max : float
        Held speed, rad/s.
    ramp_time : float
        Duration of each ramp, s.
    hold_until : float
        End of the hold, s (``>= ramp_time``).
    """

    def __init__(
        self, axis, omega_max: float, ramp_time: float, hold_until: float, **kwargs
    ) -> None:
        super().__init__(axis, **kwargs)
        self.omega_max = _checks.finite("omega_max", omega_max)
        self.ramp_time = _checks.positive("ramp_time", ramp_time)
        self.hold_until = _checks.finite("hold_until", hold_until)
        if self.hold_until < self.ramp_time:
            raise ValueError(
                f"hold_until ({self.hold_until:g} s) must be >= ramp_time ({self.ramp_time:g} s)"
            )

    @classmethod
    def paper(cls, time_scale: float, *, axis=(0.0, 0.0, 1.0), **kwargs) -> SpinUpDown:
        """The paper's planar profile (Sec. 4.2) in time units of ``T = time_scale`` (s).

        ``γ(τ) = τ − (5/π) sin(πτ/5)`` for ``τ ≤ 10``, ``γ = 10`` up to
        ``τ = 40``, ``γ = 50 − τ + (5/π) sin(πτ/5)`` up to ``τ = 50``, with
        ``τ = t/T`` and ``Ω = γ/T``.
        """
        T = _checks.positive("time_scale", time_scale)
        return cls(axis, omega_max=10.0 / T, ramp_time=10.0 * T, hold_until=40.0 * T, **kwargs)

    def speed(self, t: float) -> tuple[float, float, float]:
        Wm, Tr, Th = self.omega_max, self.ramp_time, self.hold_until
        if t <= 0.0:
            return (0.0, 0.0, 0.0)
        if t < Tr:
            f, df, F = _ramp(t / Tr)
            return (Wm * f, Wm * df / Tr, Wm * Tr * F)
        theta_up = 0.5 * Wm * Tr
        if t <= Th:
            return (Wm, 0.0, theta_up + Wm * (t - Tr))
        theta_hold = theta_up + Wm * (Th - Tr)
        u = min((t - Th) / Tr, 1.0)
        f, df, F = _ramp(u)
        theta = theta_hold + Wm * Tr * (u - F)
        if t >= Th + Tr:
            return (0.0, 0.0, theta)
        return (Wm * (1.0 - f), -Wm * df / Tr, theta)

    def params(self) -> dict:
        return {
            **super().params(),
            "omega_max": self.omega_max,
            "ramp_time": self.ramp_time,
            "hold_until": self.hold_until,
        }

    def is_steady(self, t: float) -> bool:
        return t >= self.hold_until + self.ramp_time and not self._has_gravity


class Tabulated(Motion):
    """A motion from sampled data, interpolated by cubic splines.

    ``ω(t)`` is a cubic spline through the samples and ``α`` is its
    derivative, so the two are consistent. The translation is given either
    by the root velocity in ``b`` components (``a_O`` is the spline's
    derivative and ``Ā_O = a_O + ω × V_O``), or by the root position in
    the world (``Ā_O = Rᵀ p̈``, ``V_O = Rᵀ ṗ``), which needs the frame's
    orientation: given as samples of ``oMb`` or integrated from ``ω``.

    Parameters
    ----------
    time : array, shape (m,)
        Strictly increasing sample times, s (``m >= 4``).
    omega : array, shape (m, 3)
        ``ω`` in ``b`` components, rad/s.
    velocity : array, shape (m, 3), optional
        ``V_O`` in ``b`` components, m/s.
    position : array, shape (m, 3), optional
        Root position in the world, m (exclusive with ``velocity``).
    orientation : array, shape (m, 3, 3), optional
        ``oMb`` at the samples; default: integrated from ``ω`` starting at
        ``initial_orientation``.
    gravity : 3-vector
        World gravity, m/s².
    initial_orientation : (3, 3) array, optional
        ``oMb`` at the first sample when ``orientation`` is not given.

    Outside ``[time[0], time[-1]]`` the motion holds its end values with
    zero rates.
    """

    def __init__(
        self,
        time,
        omega,
        *,
        velocity=None,
        position=None,
        orientation=None,
        gravity=_ZERO,
        initial_orientation=None,
    ) -> None:
        from scipy.interpolate import CubicSpline
        from scipy.spatial.transform import Rotation, Slerp

        t = _checks.array1d("time", time)
        if t.size < 4:
            raise ValueError(f"time must hold at least 4 samples for cubic splines, got {t.size}")
        if np.any(np.diff(t) <= 0.0):
            raise ValueError("time must be strictly increasing")
        self.time = t
        self.omega_samples = self._samples("omega", omega, t.size)
        if velocity is not None and position is not None:
            raise ValueError("give either velocity or position, not both")
        self.gravity_world = _checks.vector3("gravity", gravity)
        self._omega = CubicSpline(t, self.omega_samples)
        self._alpha = self._omega.derivative()
        if orientation is not None:
            R = np.asarray(orientation, dtype=float)
            if R.shape != (t.size, 3, 3) or not np.all(np.isfinite(R)):
                raise ValueError(
                    f"orientation must have shape ({t.size}, 3, 3) (oMb per sample), "
                    f"got {np.shape(orientation)}"
                )
        else:
            R0 = _orientation("initial_orientation", initial_orientation)
            R = self._integrate_orientation(R0)
        self.orientation_samples = R
        self._slerp = Slerp(t, Rotation.from_matrix(R))
        self.velocity_samples = None
        self.position_samples = None
        self._vel = self._pos = None
        if velocity is not None:
            self.velocity_samples = self._samples("velocity", velocity, t.size)
            self._vel = CubicSpline(t, self.velocity_samples)
            self._acc = self._vel.derivative()
        elif position is not None:
            self.position_samples = self._samples("position", position, t.size)
            self._pos = CubicSpline(t, self.position_samples)
            self._pdot = self._pos.derivative()
            self._pddot = self._pos.derivative(2)
        self._needs_R = self._pos is not None or bool(np.any(self.gravity_world != 0.0))

    @staticmethod
    def _samples(name: str, value, m: int) -> np.ndarray:
        a = np.asarray(value, dtype=float)
        if a.shape != (m, 3) or not np.all(np.isfinite(a)):
            raise ValueError(f"{name} must be a finite array of shape ({m}, 3), got {a.shape}")
        return a

    def _integrate_orientation(self, R0: np.ndarray) -> np.ndarray:
        """``Ṙ = R [ω]×`` by exponential steps at the spline's 2-point Gauss nodes per interval."""
        from scipy.spatial.transform import Rotation

        t = self.time
        out = np.empty((t.size, 3, 3))
        out[0] = R0
        g = 0.5 / math.sqrt(3.0)
        for k in range(t.size - 1):
            h = t[k + 1] - t[k]
            w1 = self._omega(t[k] + (0.5 - g) * h)
            w2 = self._omega(t[k] + (0.5 + g) * h)
            # Fourth-order Magnus step for Ṙ = R[ω]× (body-frame ω), commutator term included.
            phi = 0.5 * h * (w1 + w2) + (math.sqrt(3.0) / 12.0) * h * h * np.cross(w1, w2)
            out[k + 1] = out[k] @ Rotation.from_rotvec(phi).as_matrix()
        return out

    def kinematics(self, t: float) -> Kinematics:
        t0, t1 = self.time[0], self.time[-1]
        tc = min(max(t, t0), t1)
        inside = t0 <= t <= t1
        w = self._omega(tc)
        al = self._alpha(tc) if inside else np.zeros(3)
        R = self._slerp(tc).as_matrix() if self._needs_R else None
        if self._vel is not None:
            v = self._vel(tc)
            a = (self._acc(tc) if inside else np.zeros(3)) + np.cross(w, v)
        elif self._pos is not None:
            v = R.T @ self._pdot(tc)
            a = R.T @ self._pddot(tc) if inside else np.cross(w, v)
        else:
            v = a = np.zeros(3)
        g = R.T @ self.gravity_world if R is not None else np.zeros(3)
        return (_vec(v), _vec(w), _vec(a), _vec(al), _vec(g))

    def in_plane(self) -> bool:
        w = self.omega_samples
        flat = not np.any(w[:, :2]) and not np.any(self.gravity_world)
        if self.velocity_samples is not None:
            return flat and not np.any(self.velocity_samples[:, 2])
        return flat and self.position_samples is None

    def params(self) -> dict:
        return {
            "type": "Tabulated",
            "samples": int(self.time.size),
            "t0": float(self.time[0]),
            "t1": float(self.time[-1]),
            "gravity": self.gravity_world.tolist(),
        }


class FunctionMotion(Motion):
    """A motion from a plain callable ``f(t) -> SupportState``."""

    def __init__(self, function: Callable[[float], SupportState]) -> None:
        if not callable(function):
            raise ValueError(f"function must be callable as f(t) -> SupportState, got {function!r}")
        self.function = function

    def kinematics(self, t: float) -> Kinematics:
        s = self.function(t)
        if not isinstance(s, SupportState):
            raise ValueError(
                f"the motion callable must return a flexlink.SupportState, got "
                f"{type(s).__name__} at t = {t:g} s"
            )
        vectors = (s.velocity, s.omega, s.acceleration, s.alpha, s.gravity)
        return tuple(_vec(x) for x in vectors)

    def params(self) -> dict:
        return {"type": "FunctionMotion", "function": getattr(self.function, "__name__", "?")}


class _StateMotion(Motion):
    """Adapter for any object with ``state(t) -> SupportState``."""

    def __init__(self, obj) -> None:
        self.obj = obj
        self._f = FunctionMotion(obj.state)

    def kinematics(self, t: float) -> Kinematics:
        return self._f.kinematics(t)

    def params(self) -> dict:
        p = getattr(self.obj, "params", None)
        return p() if callable(p) else {"type": type(self.obj).__name__}


def as_motion(motion) -> Motion:
    """Accept a :class:`Motion`, any object with ``state(t)``, a callable, or a SupportState."""
    if isinstance(motion, Motion):
        return motion
    if isinstance(motion, SupportState):
        s = motion
        return FunctionMotion(lambda t: s)
    if callable(getattr(motion, "state", None)):
        return _StateMotion(motion)
    if callable(motion):
        return FunctionMotion(motion)
    raise ValueError(
        "motion must be a flexlink motion (Fixed, ConstantRotation, SpinUp, ...), an object "
        f"with state(t) -> SupportState, or a callable t -> SupportState; got {motion!r}"
    )
