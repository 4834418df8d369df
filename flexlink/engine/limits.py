"""Joint limits in two-way runs: the URDF's effort, velocity and position limits as events.

Pure functions over a Pinocchio model; :class:`~flexlink.engine.coupled.CoupledIntegrator`
records the events and acts on them (``limits="warn" | "raise" | "clip" | "ignore"``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .topology import joint_holding

#: What to do when a joint passes its URDF limit.
LIMITS = ("warn", "raise", "clip", "ignore")


@dataclass(frozen=True)
class LimitEvent:
    """A joint passed one of its limits (the URDF's ``<limit>``).

    Attributes
    ----------
    time : float
        When, s (the first step past it).
    joint : str
    kind : str
        ``"effort"`` (the applied torque; clipped with ``limits="clip"``),
        ``"velocity"`` or ``"position"``.
    value, limit : float
        The value and the limit it passed (N·m or N, rad/s or m/s, rad or m).
    """

    time: float
    joint: str
    kind: str
    value: float
    limit: float

    @property
    def message(self) -> str:
        unit = {"effort": "N·m", "velocity": "rad/s", "position": "rad"}[self.kind]
        return (
            f"joint {self.joint!r} passed its {self.kind} limit at t = {self.time:g} s: "
            f"{self.value:.4g} {unit} against {self.limit:.4g}"
        )


@dataclass(frozen=True)
class JointLimits:
    """A model's limit vectors, read once (Pinocchio copies them at each access)."""

    effort: np.ndarray
    velocity: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def of(cls, model) -> JointLimits:
        return cls(*(np.array(x, dtype=float) for x in (
            model.effortLimit, model.velocityLimit, model.lowerPositionLimit,
            model.upperPositionLimit)))  # fmt: skip


def joint_of(model, index: int, kind: str = "v") -> str:
    """The name of the joint whose velocity (``kind="v"``) or configuration (``"q"``)
    indices hold ``index``."""
    j = joint_holding(model, index, kind)
    return model.names[j] if j else "?"


def effort_events(model, tau, free_idx, t: float, lims: JointLimits):
    """``(events, over)``: the free joints whose applied torque passes its effort limit."""
    lim = lims.effort
    if lim.size != tau.size or not _beyond(tau.tolist(), lim.tolist()):
        return [], np.zeros(0, dtype=int)
    over = free_idx[np.flatnonzero((np.abs(tau) > lim)[free_idx])]
    events = [LimitEvent(t, joint_of(model, i), "effort", float(tau[i]), float(lim[i]))
              for i in over]  # fmt: skip
    return events, over


def clip_efforts(tau, over, lims: JointLimits) -> np.ndarray:
    """``tau`` with the joints ``over`` clipped to their effort limits."""
    lim = lims.effort
    tau = tau.copy()
    tau[over] = np.clip(tau[over], -lim[over], lim[over])
    return tau


def motion_events(model, q, v, t: float, lims: JointLimits) -> list:
    """The joints whose velocity or position passes its limit now."""
    events = []
    vlim = lims.velocity
    inside = not _beyond(v.tolist(), vlim.tolist()) and (
        lims.lower.size != q.size or _within(q.tolist(), lims.lower.tolist(), lims.upper.tolist())
    )
    if inside:  # the common case, in plain floats (a step's few joints)
        return events
    for i in np.flatnonzero(np.abs(v) > vlim):
        events.append(LimitEvent(t, joint_of(model, i), "velocity", float(v[i]), float(vlim[i])))
    lo, hi = lims.lower, lims.upper
    if lo.size == q.size:
        for i in np.flatnonzero((q < lo) | (q > hi)):
            lim = lo[i] if q[i] < lo[i] else hi[i]
            name = joint_of(model, i, "q")
            events.append(LimitEvent(t, name, "position", float(q[i]), float(lim)))
    return events


def _beyond(x: list, lim: list) -> bool:
    """Whether some ``|x_i| > lim_i`` (or is NaN against a finite limit: not within)."""
    return any(not abs(a) <= b for a, b in zip(x, lim, strict=True) if b == b)


def _within(q: list, lo: list, hi: list) -> bool:
    """Whether every ``lo_i <= q_i <= hi_i``."""
    return all(a <= x <= b for x, a, b in zip(q, lo, hi, strict=True))
