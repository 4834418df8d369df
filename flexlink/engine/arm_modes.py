"""The modes of a robot with flexible links at a configuration and along a path.

:func:`robot_modes` linearises the two-way coupled robot about its equilibrium at a
configuration (:func:`~flexlink.engine.linear.linearize`) and solves its modes with
the joints free, locked, or held by joint PD gains; :func:`mode_map` does so over a
set of configurations or along a trajectory and tracks each mode by its
mass-weighted MAC from one configuration to the next (as the Campbell diagram does
over speeds): the arm's Campbell diagram, :class:`ModeMap`.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment

from .. import _checks
from .._threads import single_thread
from ..io import atomic
from .linear import Linearizer
from .linear_model import gain_matrix
from .mode_shapes import RobotModes, mac, mode_index, modes_of

__all__ = ["ModeMap", "mode_map", "robot_modes"]


def _free_of(robot, free, locked):
    """The free joints from ``free`` or ``locked`` (one of them, or neither: all free)."""
    if free is not None and locked is not None:
        raise ValueError("give free= (the joints driven by torques) or locked=, not both")
    if locked is None:
        return free
    if isinstance(locked, str | np.str_) or (isinstance(locked, np.ndarray) and locked.ndim == 0):
        locked = [str(locked)]
    if not isinstance(locked, list | tuple | set | frozenset | np.ndarray) or not all(
        isinstance(j, str | np.str_) for j in locked
    ):
        raise ValueError(f"locked must be a joint name or a list of names, got {locked!r}")
    locked = [str(j) for j in locked]
    names = list(robot.model.names)[1:]
    unknown = [j for j in locked if j not in names]
    if unknown:
        raise ValueError(f"locked names joints {unknown} the robot does not have; its joints are "
                         f"{names}")  # fmt: skip
    return [j for j in names if j not in set(locked)]


def _gains(gains):
    if gains is None:
        return None
    try:
        Kp, Kd = gains
    except (TypeError, ValueError):
        raise ValueError(
            "gains must be a pair (Kp, Kd) of joint PD gains (N·m/rad, N·m·s/rad)"
        ) from None
    return Kp, Kd


class _Solver:
    """One :class:`Linearizer` reused over configurations: the modes at each."""

    def __init__(self, robot, free, locked, gains, damping) -> None:
        self.lin = Linearizer(robot, free=_free_of(robot, free, locked), damping=damping)
        self.gains = _gains(gains)
        if self.gains is not None:  # as (nF, nF) matrices, checked before any configuration
            nF = self.lin.n_free
            Kp, Kd = self.gains
            self.gains = (gain_matrix("Kp", Kp, nF), gain_matrix("Kd", Kd, nF))

    def modes(self, q, n) -> RobotModes:
        lin = self.lin
        point = lin.operating_point(q, holding=False)
        with single_thread():
            der = lin.derivatives(point, outputs=False)
            M, K, C = der.M, der.K.copy(), der.C.copy()
            if self.gains is not None:  # τ = −Kp δq − Kd δq̇ on the free joints' rows
                nF = lin.n_free
                K[:nF, :nF] += self.gains[0]
                C[:nF, :nF] += self.gains[1]
            links = tuple((L.name, lin.link_slice(j), L.model) for j, L in enumerate(lin.blocks))
            return modes_of(M, C, K, np.eye(lin.n), M, n, lin.names, lin.n_free, links,
                            tuple(lin.names[: lin.n_free]), point, lin.robot)  # fmt: skip


def robot_modes(robot, q=None, *, free=None, locked=None, gains=None, n: int | None = None,
                damping=None) -> RobotModes:  # fmt: skip
    """The modes of a robot with flexible links about its equilibrium at ``q``.

    Parameters
    ----------
    robot : FlexibleRobot
    q : array (nq,), optional
        The configuration (default: the neutral one).
    free, locked : str or sequence of str, optional
        The joints left free (driven by torques; default all) or, instead, the joints
        locked at ``q``.
    gains : (Kp, Kd), optional
        Joint PD gains on the free joints (numbers, one per free joint, or matrices;
        N·m/rad, N·m·s/rad): the modes of the arm under that feedback.
    n : int, optional
        The lowest ``n`` modes (default all).
    damping : RayleighDamping, ModalDamping or dict, optional
        Structural damping of the links.

    Returns
    -------
    RobotModes
        Frequencies (``frequency_hz``), damping ratios, shapes over the joints and the
        links' DOFs, labels in robot words (``"forearm bend 1 (y)"``, ``"link4 torsion
        1"``, ``"shoulder joint 1"``), ``plot()``, ``to_csv()`` and ``animation(k)``
        for the viewer. Rigid-body motions (a free joint nothing holds) are in
        ``rigid``, not among the modes.

    Examples
    --------
    >>> modes = fl.robot_modes(fl.robots.load("planar_two_link"), [0.3, 0.5], n=4)
    >>> modes.labels, modes.frequency_hz
    """
    if n is not None:
        n = _checks.integer("n", n, minimum=1)
    solver = _Solver(robot, free, locked, gains, damping)
    q = _neutral(robot) if q is None else q
    return solver.modes(q, n)


def _neutral(robot):
    from ._pin import pinocchio

    return pinocchio().neutral(robot.model)


@dataclass(frozen=True)
class ModeMap:
    """The modes of an arm over configurations, tracked by MAC: its Campbell diagram.

    Attributes
    ----------
    s : ndarray, shape (m,)
        The parameter of each configuration: the trajectory's time (s) or the index.
    configurations : ndarray, shape (m, nq)
    frequency_hz, damping_ratio : ndarray, shape (m, n)
        Each tracked mode's frequency (Hz) and damping ratio at each configuration.
    labels : tuple of str
        Each tracked mode's label at the first configuration.
    mac : ndarray, shape (m, n)
        Each mode's MAC with its match at the previous configuration (1 at the first).
    modes : tuple of RobotModes
        The modes at each configuration, in tracked order.
    participation : ndarray, shape (m, n, nv), or None
        Along a trajectory with every joint locked (the modes a prescribed motion
        excites; None otherwise): how each
        joint's acceleration drives each mode, ``g = φᵀ M_dq`` (``φ`` mass-normalised,
        its sign kept along the map; ``M_dq`` the links' inertial coupling with the
        joints), kg^½·m (for a revolute joint). What a configuration-dependent shaper
        (:func:`~flexlink.shaper`) shapes.
    """

    s: np.ndarray
    configurations: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    labels: tuple
    mac: np.ndarray
    modes: tuple = field(repr=False)
    participation: np.ndarray | None = field(default=None, repr=False)
    #: ``(t0, t1)`` of the trajectory the map was taken along (s), None over configurations
    span: tuple | None = field(default=None, repr=False)

    def __repr__(self) -> str:
        lo, hi = self.frequency_hz.min(axis=0), self.frequency_hz.max(axis=0)
        rows = ", ".join(f"{lab} {a:.3g}–{b:.3g} Hz" for lab, a, b in zip(self.labels, lo, hi,
                                                                         strict=True))  # fmt: skip
        return f"ModeMap({self.s.size} configurations: {rows})"

    def index(self, mode) -> int:
        """The column of the tracked mode ``mode`` (an index or a label)."""
        return mode_index(mode, self.labels)

    def frequency(self, mode=0, s=None) -> np.ndarray:
        """Mode ``mode``'s (index or label) frequency, Hz, at ``s`` (interpolated; default
        at every configuration)."""
        k = self.index(mode)
        f = self.frequency_hz[:, k]
        return f if s is None else np.interp(s, self.s, f)

    def to_csv(self, path) -> Path:
        """Write ``s``, the configuration and each mode's frequency and damping ratio."""
        path = _checks.output_file("path", path, suffix=".csv")
        nq = self.configurations.shape[1]
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["s"] + [f"q{i}" for i in range(nq)]
                       + [f"{lab} [Hz]" for lab in self.labels]
                       + [f"{lab} damping ratio" for lab in self.labels])  # fmt: skip
            for i in range(self.s.size):
                w.writerow([repr(float(self.s[i]))]
                           + [repr(float(x)) for x in self.configurations[i]]
                           + [repr(float(x)) for x in self.frequency_hz[i]]
                           + [repr(float(x)) for x in self.damping_ratio[i]])  # fmt: skip
        return path

    def plot(self, path=None, *, ax=None, xlabel: str | None = None):
        """Each tracked mode's frequency over ``s``; a figure (``path`` saves it, PNG)."""
        if path is not None:  # before drawing: a bad path costs nothing
            path, fmt = _checks.plot_file("path", path)
        import matplotlib

        if path is not None and ax is None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        fig = None
        if ax is None:
            fig, ax = plt.subplots(figsize=(7, 4))
        for k, lab in enumerate(self.labels):
            ax.plot(self.s, self.frequency_hz[:, k], ".-", label=lab)
        ax.set_xlabel(xlabel or "configuration")
        ax.set_ylabel("frequency (Hz)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
        if path is not None:  # a given ax: its figure is saved
            target = fig if fig is not None else ax.figure
            target.tight_layout()
            atomic.save_figure(target, path, fmt)
            if fig is not None:
                plt.close(fig)
        return fig if fig is not None else ax.figure


def mode_map(robot, configurations, *, n: int = 4, samples: int = 41, free=None, locked=None,
             gains=None, damping=None) -> ModeMap:  # fmt: skip
    """The arm's modes over configurations or along a trajectory, tracked by MAC.

    Parameters
    ----------
    robot : FlexibleRobot
    configurations : array (m, nq) or JointTrajectory
        The configurations, or a trajectory sampled at ``samples`` times over its
        duration (``s`` is then the time).
    n : int
        The modes tracked (the ``n`` lowest at the first configuration).
    samples : int
        Samples of a trajectory.
    free, locked, gains, damping
        As for :func:`robot_modes`.

    Returns
    -------
    ModeMap

    Notes
    -----
    At each configuration the ``n + 2`` lowest modes are solved and each tracked mode
    goes to the one of them with which the assignment of largest total MAC pairs it
    (``scipy.optimize.linear_sum_assignment``), the MAC weighted by the new
    configuration's mass matrix.
    """
    n = _checks.integer("n", n, minimum=1)
    if not hasattr(robot, "links") or not hasattr(robot, "model"):
        raise ValueError(f"robot must be a fl.FlexibleRobot, got {type(robot).__name__}")
    if callable(getattr(configurations, "evaluate", None)):
        samples = _checks.integer("samples", samples, minimum=2)
        s = np.linspace(float(configurations.t0), float(configurations.t1), samples)
        Q = np.array([np.asarray(configurations.evaluate(t)[0], dtype=float) for t in s])
    else:
        what = (f"configurations must be an array (m, {robot.model.nq}) of finite joint "
                "positions or a fl.JointTrajectory")  # fmt: skip
        try:
            Q = np.atleast_2d(np.asarray(configurations, dtype=float))
        except (TypeError, ValueError):
            raise ValueError(f"{what}, got {type(configurations).__name__}") from None
        if Q.size == 0:
            raise ValueError(f"{what}, got none")
        if Q.ndim != 2 or Q.shape[1] != robot.model.nq or not np.all(np.isfinite(Q)):
            raise ValueError(
                f"configurations must be an array (m, {robot.model.nq}) of finite joint "
                "positions or a fl.JointTrajectory"
            )
        s = np.arange(len(Q), dtype=float)
    solver = _Solver(robot, free, locked, gains, damping)
    along = callable(getattr(configurations, "evaluate", None))
    coupling = Linearizer(robot, damping=damping) if along and solver.lin.n_free == 0 else None
    tracked, freq, zeta, macs, parts = [], [], [], [], []
    prev = phis = None
    for q in Q:
        m = solver.modes(q, n + 2)
        if prev is None:
            order = np.arange(min(n, len(m)))
            score = np.ones(order.size)
        else:
            M = mac(m.shapes, prev.shapes[: order.size], m.mass)  # (new, old)
            rows, cols = linear_sum_assignment(-M)
            order = np.empty(cols.size, dtype=int)
            order[cols] = rows
            score = M[order, np.arange(order.size)]
        cur = _subset(m, order)
        if coupling is not None:
            phis = _participation(coupling, cur, phis)
            parts.append(phis[1])
        tracked.append(cur)
        freq.append(cur.frequency_hz)
        zeta.append(cur.damping_ratio)
        macs.append(score)
        prev = cur
    span = (float(s[0]), float(s[-1])) if along else None
    return ModeMap(s, Q, np.array(freq), np.array(zeta), tracked[0].labels, np.array(macs),
                   tuple(tracked), np.array(parts) if parts else None, span)  # fmt: skip


def _participation(lin: Linearizer, modes: RobotModes, previous):
    """``(φ, g)``: the modes' real shapes over the links, mass-normalised (signs following
    ``previous``), and their joints' participation ``g = φᵀ M_dq`` (n, nv), with the
    joints free at the modes' own equilibrium (the same static deflection)."""
    M = lin.mass(modes.point)
    nF = lin.n_free
    Mll, Mlq = M[nF:, nF:], M[nF:, :nF]
    phi = modes.shapes.real.copy()
    for i, x in enumerate(phi):
        x /= np.sqrt(max(float(x @ Mll @ x), 1e-300))
        if previous is not None and float(x @ Mll @ previous[0][i]) < 0.0:
            x *= -1.0
    return phi, phi @ Mlq


def _subset(m: RobotModes, order) -> RobotModes:
    """``m`` with its modes ``order`` (in that order)."""
    import dataclasses

    order = np.asarray(order, dtype=int)
    return dataclasses.replace(m, eigenvalues=m.eigenvalues[order], shapes=m.shapes[order],
                               labels=tuple(m.labels[i] for i in order),
                               shares=m.shares[order])  # fmt: skip
