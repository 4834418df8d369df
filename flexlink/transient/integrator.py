"""Time response: the generalised-α / Newmark driver over any support motion.

Each step solves, for the displacement ``d_{n+1}``,

    S d_{n+1} = F* + M x_M − C(t*) x_C − α_f K(t*) d_n,
    S = (1−α_m)/(βh²) M + (1−α_f) γ/(βh) C(t*) + (1−α_f) K(t*)

(see :mod:`flexlink.schemes`), where ``x_M``, ``x_C`` are fixed linear
combinations of ``(d_n, ḋ_n, d̈_n)``. Everything that depends on the motion
enters through 16 scalars ``q = (1, ω, α, ωᵢωⱼ, Ā_O − g)`` at ``t*``, and
``S`` and ``F`` are *linear* in ``q``. So the driver folds the scheme's
coefficients into the model's component stacks once, and a step is:

* ``S = q @ W`` straight into LAPACK's band layout (for large models over
  the union sparsity pattern, then scattered); one ``dgbsv`` (factorise and
  solve), or only ``dgbtrs`` while the support state does not change;
* ``M x_M − Σ ωᵢ 2Gᵢ x_C`` as *one* ``dgbmv`` on the constant
  block-diagonal band ``[M; −2G_x; −2G_y; −2G_z]`` (no ``C`` is formed);
* ``F* +`` that, as one product ``[q, 1, ω_x, ω_y, ω_z] @ [W_F; Y]``;
* ``(d, ḋ, d̈)_{n+1} = U @ (d_{n+1}, d_n, ḋ_n, d̈_n)``, one small product.

About fifteen numpy/LAPACK calls per step, none of them dense in ``n``.
"""

from __future__ import annotations

import math
import operator
import sys
import time as _time
import warnings
from collections.abc import Callable

import numpy as np
from scipy.linalg import blas, lapack

from .. import _checks
from ..fe import banded as bd
from ..fe.model import (
    N_Q,
    BeamModel,
    components,
    gyro_map,
    load_map,
    motion_scalars,
    stiffness_map,
)
from ..motion.motions import Motion, as_motion, state_from_kinematics
from ..state import SupportState
from .damping import ModalDamping, RayleighDamping
from .response import Response, SimulationError
from .schemes import Newmark, Scheme

KL = bd.KL


class InstabilityWarning(UserWarning):
    """The linearized model is unstable for the current support state."""


#: Free-DOF positions of the in-plane fields (s, v, θ_v) within a node.
_IN_PLANE_LOCAL = (0, 1, 2)
#: Motion scalars that can be non-zero for a motion in the b x–y plane.
_IN_PLANE_Q = (0, 3, 6, 9, 13, 14)


class _Problem:
    """The component bands a stepper works on: the whole model, or its in-plane part.

    For a motion in the ``b`` x–y plane (``ω ∥ z``, ``Ā_O`` and ``g`` in
    the plane) the fields ``(s, v, θ_v)`` decouple exactly from ``(w, θ_w)``,
    which stay zero from rest; the in-plane part has 3 DOFs per node and
    half-bandwidth 5 instead of 5 and 9.
    """

    def __init__(self, model: BeamModel, in_plane: bool = False) -> None:
        comps = components(model)
        self.n_full = model.n_dof
        self.per_node = len(model.dofs.names)
        if not in_plane:
            self.free = None
            self.kl = bd.KL
            self.comps = comps
            self.loads = model.load_stack
            self.q_rows = tuple(range(N_Q))
            self.axes = (0, 1, 2)
            return
        per = self.per_node
        nodes = model.n_dof // per
        free = (per * np.arange(nodes)[:, None] + np.array(_IN_PLANE_LOCAL)[None, :]).ravel()
        self.free = free
        self.kl = 2 * len(_IN_PLANE_LOCAL) - 1
        self.comps = _sub_bands(comps, free, self.kl)
        self.loads = model.load_stack[:, free]
        self.q_rows = _IN_PLANE_Q
        self.axes = (2,)

    @property
    def n(self) -> int:
        return self.comps.shape[1]

    def expand(self, x: np.ndarray) -> np.ndarray:
        """Sub-problem vectors ``(..., n)`` to full free-DOF vectors."""
        if self.free is None:
            return x
        per, full = len(_IN_PLANE_LOCAL), self.per_node
        out = np.zeros(x.shape[:-1] + (self.n_full // full, full))
        out[..., :per] = x.reshape(x.shape[:-1] + (-1, per))
        return out.reshape(x.shape[:-1] + (self.n_full,))

    def restrict(self, x: np.ndarray) -> np.ndarray:
        return x if self.free is None else x[..., self.free]


def _sub_bands(bands: np.ndarray, free: np.ndarray, kl: int) -> np.ndarray:
    """Rows and columns ``free`` of stacked model bands, re-banded with half-bandwidth ``kl``."""
    k, n, _ = bands.shape
    sub = np.full(n, -1)
    sub[free] = np.arange(free.size)
    j = np.repeat(np.arange(n), 2 * bd.KL + 1)
    i = j + np.tile(np.arange(-bd.KL, bd.KL + 1), n)
    ok = (i >= 0) & (i < n)
    i, j = i[ok], j[ok]
    keep = (sub[i] >= 0) & (sub[j] >= 0)
    i, j = i[keep], j[keep]
    si, sj = sub[i], sub[j]
    if np.any(np.abs(si - sj) > kl):  # pragma: no cover - guards the DOF layout
        raise RuntimeError("sub-band wider than its half-bandwidth")
    out = np.zeros((k, free.size, 3 * kl + 1))
    out[:, sj, 2 * kl + si - sj] = bands[:, j, bd.KL + bd.KU + i - j]
    return out


def _dgbmv(kl: int, band_t: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
    """``y = A x`` for a compact band (2kl+1 rows, transposed view) — in place."""
    m = band_t.shape[1]
    if m > 2 * kl:
        blas.dgbmv(m, m, kl, kl, 1.0, band_t, x, y=y, overwrite_y=1)
    else:  # the BLAS wrapper insists on n >= kl + ku + 1
        full = np.zeros((m, 3 * kl + 1))
        full[:, kl:] = band_t.T
        y[:] = bd.to_dense(full) @ x


class _Stepper:
    """Precomputed data and buffers for one run; :meth:`step` advances by ``h``.

    Buffers: two ``(4 + k, n)`` arrays used alternately; rows ``0..3`` hold
    ``(d_{n+1}, d_n, ḋ_n, d̈_n)`` and the ``k`` rows after them the vectors
    ``z`` that multiply the constant block band (``x_M``, then one copy of
    ``x_C`` per block).
    """

    def __init__(self, problem: _Problem, on, scheme: Scheme, h, damping, load_vec, modal):
        P = problem
        n, kl = P.n, P.kl
        self.n, self.kl, self.ldab = n, kl, 3 * kl + 1
        b, g, am, af = scheme.beta, scheme.gamma, scheme.alpha_m, scheme.alpha_f
        self.h, self.af = h, af
        rows = np.array(P.q_rows)
        self.q_rows = P.q_rows
        self.all_rows = len(P.q_rows) == N_Q
        flat = P.comps.reshape(13, -1)
        self.idx = np.flatnonzero(np.any(flat != 0.0, axis=0))
        compact = flat[:, self.idx]
        cM = (1.0 - am) / (b * h * h)
        cC = (1.0 - af) * g / (b * h)
        cK = 1.0 - af
        LK = stiffness_map(on)
        LS = cK * LK + cC * gyro_map()
        LS[0, 0] += cM
        rayleigh = damping if isinstance(damping, RayleighDamping) else None
        a_R = rayleigh.mass if rayleigh else 0.0
        b_R = rayleigh.stiffness if rayleigh else 0.0
        LS[0, 0] += cC * a_R
        LS[1, 0] += cC * b_R
        W = (LS.T @ compact)[rows]  # (rows, nnz)
        # Trailing motion scalars that no stiffness term uses (Ā_Oy, Ā_Oz) are dropped.
        self.nS = int(np.flatnonzero(np.any(W != 0.0, axis=1))[-1]) + 1
        W = W[: self.nS]
        # Small bands: multiply in the full LAPACK layout (no zeroing, no scatter);
        # large ones: over the union sparsity pattern only, then scatter.
        self.full_layout = n * self.ldab <= 4000
        if self.full_layout:
            Wf = np.zeros((self.nS, n * self.ldab))
            Wf[:, self.idx] = W
            W = Wf
        self.W = np.ascontiguousarray(W)
        self.WK = np.ascontiguousarray((LK.T @ compact)[rows]) if af else None
        # Stability checks: K (α left out) from the leading scalars, in the full layout.
        Kf = LK.T @ compact
        Kf[4:7] = 0.0
        self.nK = int(np.flatnonzero(np.any(Kf != 0.0, axis=1))[-1]) + 1
        self.Kfree = np.zeros((self.nK, n * self.ldab))
        self.Kfree[:, self.idx] = Kf[: self.nK]
        self.Kbuf = np.empty((n, self.ldab))
        WF = (load_map().T @ P.loads)[rows]
        if load_vec is not None:
            WF[0] += P.restrict(load_vec)
        # z = T @ (d, ḋ, d̈)_n: x_M (Rayleigh's a M folded in), then x_C once per block.
        dt_ = np.array([1.0, h, (0.5 - b) * h * h])
        vt_ = np.array([0.0, 1.0, (1.0 - g) * h])
        xM = (1.0 - am) / (b * h * h) * dt_ - np.array([0.0, 0.0, am])
        xC = (1.0 - af) * (vt_ - g / (b * h) * dt_) + np.array([0.0, af, 0.0])
        blocks = [P.comps[0]] + [-2.0 * P.comps[2 + i] for i in P.axes]
        tail = ["1"] + [1 + i for i in P.axes]  # rhs coefficient of each block's product
        if b_R:
            blocks.append(-b_R * P.comps[1])
            tail.append("1")
        self.k = len(blocks)
        self.kn = self.k * n
        T = np.array([xM - a_R * xC] + [xC] * (self.k - 1))
        self.B = np.ascontiguousarray(np.concatenate(blocks)[:, kl:])  # (k n, 2kl+1)
        self.Bt = self.B.T
        # (d, ḋ, d̈)_{n+1} = U @ (d_{n+1}, d_n, ḋ_n, d̈_n), and the next z = T @ that.
        ib = 1.0 / (b * h * h)
        a_row = np.array([ib, -ib, -ib * h, -ib * (0.5 - b) * h * h])
        v_row = np.array([0.0, 0.0, 1.0, (1.0 - g) * h]) + g * h * a_row
        U = np.array([[1.0, 0.0, 0.0, 0.0], v_row, a_row])
        self.T = T
        self.UT = np.ascontiguousarray(np.concatenate([U, T @ U]))  # (3 + k, 4)
        # Right-hand side: [q_rows..., block coefficients..., −α_f] @ [W_F; Y; K d_n].
        nr = len(P.q_rows)
        # qa = [q at q_rows..., q of each block's coefficient (q[0] = 1)] in one itemgetter.
        picks = list(P.q_rows) + [0 if c == "1" else c for c in tail]
        self.pick = operator.itemgetter(*picks)
        self.R = np.zeros((nr + self.k + (1 if af else 0), n))
        self.R[:nr] = WF
        self.Y = self.R[nr : nr + self.k].reshape(-1)
        self.nr = nr
        self.S = np.zeros((n, self.ldab))
        self.Sflat = self.S.reshape(-1)
        self.St = self.S.T
        if af:
            ld = self.ldab
            self.idxc = (self.idx // ld) * (2 * kl + 1) + self.idx % ld - kl
            self.Kc = np.zeros((n, 2 * kl + 1))
            self.Kcflat = self.Kc.reshape(-1)
            self.Kct = self.Kc.T
        self.buf = [np.zeros((4 + self.k, n)), np.zeros((4 + self.k, n))]
        # Per buffer: z (flat), rhs / d_{n+1}, (d_{n+1}, d_n, ḋ_n, d̈_n), the other
        # buffer's rows 1: (where the step writes), d_n, x_C.
        self._views = [
            (Z[4:].reshape(-1), Z[0], Z[:4], other[1:], Z[1], Z[5])
            for Z, other in ((self.buf[0], self.buf[1]), (self.buf[1], self.buf[0]))
        ]
        self._which = 0
        self._current = [self.buf[0][1:4], self.buf[1][1:4]]
        self.lu = None
        self.piv = None
        self.q_prev = None
        self.modal = None
        if modal is not None:  # never with the in-plane reduction (simulate refuses it)
            Um, D = modal
            self.modal = (Um, D, cC * D)

    def set_state(self, d, v, a) -> None:
        Z = self.buf[self._which]
        Z[1], Z[2], Z[3] = d, v, a
        np.dot(self.T, Z[1:4], out=Z[4:])

    @property
    def current(self) -> np.ndarray:
        """``(3, n)`` view of ``(d, ḋ, d̈)`` at the last completed step."""
        return self._current[self._which]

    @property
    def tip_value(self) -> float:
        """Last entry of the current ``d`` (a non-finite value spreads to every DOF)."""
        return self.buf[self._which][1, -1]

    def step(self, q: list[float], extra_load) -> int:
        """Advance one step with the motion scalars ``q`` at ``t*``; returns LAPACK info."""
        z, rhs, Zin, Zout, d_n, x_C = self._views[self._which]
        kl = self.kl
        if self.af:
            qa = np.array(self.pick(q) + (-self.af,))
        else:
            qa = np.array(self.pick(q))
        blas.dgbmv(self.kn, self.kn, kl, kl, 1.0, self.Bt, z, y=self.Y, overwrite_y=1)
        if self.af:
            self.Kcflat[:] = 0.0
            self.Kcflat[self.idxc] = qa[: self.nr] @ self.WK
            _dgbmv(kl, self.Kct, d_n, self.R[-1])
        np.dot(qa, self.R, out=rhs)
        if extra_load is not None:
            rhs += extra_load
        if self.modal is not None:
            Um, D, _ = self.modal
            rhs -= Um @ (D * (x_C @ Um))
        if q != self.q_prev:
            if self.full_layout:
                np.dot(qa[: self.nS], self.W, out=self.Sflat)
            else:
                self.Sflat[:] = 0.0
                self.Sflat[self.idx] = qa[: self.nS] @ self.W
            lu, piv, _, info = lapack.dgbsv(kl, kl, self.St, rhs, overwrite_ab=1, overwrite_b=1)
            if info != 0:
                return info
            self.lu, self.piv, self.q_prev = lu, piv, q
            if self.modal is not None:
                self._woodbury_refresh()
        else:
            lapack.dgbtrs(self.lu, kl, kl, rhs, self.piv, overwrite_b=1)
        if self.modal is not None:
            self._woodbury_apply(rhs)
        np.dot(self.UT, Zin, out=Zout)
        self._which ^= 1
        return 0

    def _woodbury_refresh(self) -> None:
        Um, _, E = self.modal
        Zm, info = lapack.dgbtrs(self.lu, self.kl, self.kl, Um, self.piv)
        cap = np.eye(E.size) + (Um.T @ Zm) * E[None, :]
        self._Zm = Zm * E[None, :]
        self._cap = np.linalg.inv(cap)

    def _woodbury_apply(self, x: np.ndarray) -> None:
        Um = self.modal[0]
        x -= self._Zm @ (self._cap @ (Um.T @ x))

    def frozen_stiffness_is_positive(self, q: list[float]) -> bool:
        """Whether the symmetric ``K`` (α left out) at ``q`` is positive definite."""
        np.dot(np.array(q[: self.nK]), self.Kfree, out=self.Kbuf.reshape(-1))
        return bd.symmetric_part_is_positive_definite(self.Kbuf)


def _initial_acceleration(model: BeamModel, state: SupportState, d, v, damping, load, modal):
    sys_ = model.system(state)
    rhs = sys_.F - sys_.K @ d - sys_.C @ v
    if load is not None:
        rhs = rhs + load
    if isinstance(damping, RayleighDamping):
        rhs -= damping.mass * (sys_.M @ v) + damping.stiffness * bd.matvec(
            model.stiffness_stack[0], v
        )
    elif modal is not None:
        U, D = modal
        rhs -= U @ (D * (U.T @ v))
    lu, piv, info = bd.factor(model.mass_band)
    return bd.solve(lu, piv, rhs)


class _Progress:
    """A one-line progress bar on stderr, shown only for a terminal and long runs."""

    def __init__(self, enabled, t_end: float) -> None:
        self.auto = enabled is None
        self.enabled = bool(enabled) if enabled is not None else sys.stderr.isatty()
        self.t_end = t_end
        self.start = _time.perf_counter()
        self.last = self.start
        self.shown = False

    def update(self, t: float) -> None:
        now = _time.perf_counter()
        if not self.enabled or now - self.last < 0.25:
            return
        self.last = now
        elapsed = now - self.start
        frac = min(t / self.t_end, 1.0) if self.t_end > 0 else 1.0
        if self.auto and not self.shown and (frac <= 0 or elapsed / frac < 3.0):
            return  # a short run: stay quiet
        self.shown = True
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else float("inf")
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\rflexlink [{bar:<30}] {100 * frac:5.1f}%  t={t:.4g} s  eta {eta:.1f} s")
        sys.stderr.flush()

    def close(self, t: float | None = None) -> None:
        """End the line; an explicitly requested bar always shows its final state."""
        if self.enabled and not self.auto and t is not None:
            self.last = -math.inf
            self.shown = True
            self.update(t)
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def simulate(
    model: BeamModel,
    motion,
    t_end: float,
    dt: float,
    *,
    scheme: Scheme | None = None,
    initial="rest",
    damping: RayleighDamping | ModalDamping | None = None,
    load=None,
    output_every: int = 1,
    check_stability: bool = True,
    in_plane: bool | None = None,
    progress: bool | None = None,
) -> Response:
    """Integrate ``M d̈ + C(t) ḋ + K(t) d = F(t)`` under a prescribed support motion.

    Parameters
    ----------
    model : BeamModel
    motion : Motion, object with ``state(t)``, or callable ``t -> SupportState``
        The rigid motion of the root frame (see :mod:`flexlink.motion`).
    t_end : float
        End time, s (the run starts at 0).
    dt : float
        Time step, s. The last step is shortened to end exactly at ``t_end``.
    scheme : Scheme, optional
        ``Newmark()`` (average acceleration, default), ``Newmark(beta, gamma)``,
        ``HHT(alpha)`` or ``GeneralizedAlpha(rho_inf)``.
    initial : "rest", "static", or (d0, v0)
        Initial deformation and rate: zero; the static equilibrium
        ``K(0)⁻¹ F(0)`` of the initial support state; or given arrays of
        shape ``(n_dof,)``. The initial acceleration follows from the equation
        of motion.
    damping : RayleighDamping or ModalDamping, optional
        Structural damping added to the gyroscopic ``C(t)``.
    load : array (n_dof,) or callable ``t -> array``, optional
        Applied nodal loads ``F_p`` (:meth:`BeamModel.tip_load`,
        :meth:`BeamModel.distributed_load`).
    output_every : int
        Store every k-th step (and the last).
    check_stability : bool
        Check the frozen-state linearized model along the run and warn
        (:class:`InstabilityWarning`) once when it is unstable.
    in_plane : bool, optional
        Integrate only the in-plane fields ``(s, v, θ_v)`` (exact when the
        motion stays in the ``b`` x–y plane and nothing loads ``w``; 3 DOFs
        per node and a narrower band). Default: decided from
        :meth:`Motion.in_plane`, the loads and the initial state.
    progress : bool, optional
        Progress bar on stderr; default: only on a terminal and for runs
        that take more than a few seconds.

    Returns
    -------
    Response
        With ``status`` ``"completed"``, or ``"interrupted"`` after Ctrl-C
        (everything computed so far is kept).

    Raises
    ------
    SimulationError
        When the solution turns non-finite or a step matrix is singular;
        ``err.response`` holds every step computed up to then.
    """
    if not isinstance(model, BeamModel):
        raise ValueError(f"model must be a flexlink.BeamModel, got {type(model).__name__}")
    mot: Motion = as_motion(motion)
    t_end = _checks.positive("t_end", t_end)
    h = _checks.positive("dt", dt)
    if h > t_end:
        raise ValueError(f"dt ({h:g} s) must not exceed t_end ({t_end:g} s)")
    scheme = Newmark() if scheme is None else scheme
    if not isinstance(scheme, Scheme):
        raise ValueError(
            "scheme must be a flexlink Scheme: Newmark(), HHT(alpha) or GeneralizedAlpha(rho_inf)"
        )
    if damping is not None and not isinstance(damping, RayleighDamping | ModalDamping):
        raise ValueError("damping must be a flexlink.RayleighDamping or flexlink.ModalDamping")
    if isinstance(output_every, bool) or not isinstance(output_every, int | np.integer):
        raise ValueError(f"output_every must be a positive integer, got {output_every!r}")
    if output_every < 1:
        raise ValueError(f"output_every must be >= 1, got {output_every}")
    n = model.n_dof
    load_fn: Callable | None = None
    load_vec = None
    if callable(load):
        load_fn = load
    elif load is not None:
        load_vec = _checks.dof_vector("load", load, n)

    def load_at(t: float):
        if load_fn is None:
            return None
        return _checks.dof_vector(f"load({t:g})", load_fn(t), n)

    n_steps = max(1, math.ceil(t_end / h - 1e-9))
    kin0 = mot.kinematics(0.0)
    state0 = state_from_kinematics(kin0)
    F0load = load_vec if load_fn is None else load_at(0.0)
    if isinstance(initial, str):
        mode = _checks.choice("initial", initial, ("rest", "static"))
        v0 = np.zeros(n)
        d0 = np.zeros(n) if mode == "rest" else model.static(state0, load=F0load)
    else:
        try:
            d0, v0 = initial
        except (TypeError, ValueError):
            raise ValueError(
                f"initial must be 'rest', 'static' or a pair (d0, v0) of arrays of shape ({n},)"
            ) from None
        d0 = _checks.dof_vector("initial d0", d0, n)
        v0 = _checks.dof_vector("initial v0", v0, n)
    modal = damping.factors(model) if isinstance(damping, ModalDamping) else None
    a0 = _initial_acceleration(model, state0, d0, v0, damping, F0load, modal)

    if in_plane is None:
        in_plane = (
            mot.in_plane()
            and modal is None
            and load_fn is None
            and all(_in_plane_vector(model, x) for x in (d0, v0, load_vec) if x is not None)
        )
    elif in_plane:
        if not mot.in_plane():
            raise ValueError(
                "in_plane=True needs a motion in the b x-y plane (omega along z, root "
                "acceleration and gravity in the plane); leave in_plane=None to decide"
            )
        if modal is not None or load_fn is not None:
            raise ValueError(
                "in_plane=True cannot take modal damping or a load callable (their "
                "out-of-plane parts are not known in advance); leave in_plane=None"
            )
        for name, x in (("initial d0", d0), ("initial v0", v0), ("load", load_vec)):
            if x is not None and not _in_plane_vector(model, x):
                raise ValueError(
                    f"in_plane=True would drop the out-of-plane (w, theta_w) entries of "
                    f"{name}; leave in_plane=None to integrate them"
                )
    cache = model.__dict__.setdefault("_simulate_problems", {})
    problem = cache.get(bool(in_plane))
    if problem is None:
        problem = cache[bool(in_plane)] = _Problem(model, in_plane=bool(in_plane))
    on = 1.0 if model.motion_induced_stiffness else 0.0

    def make_stepper(hk: float) -> _Stepper:
        return _Stepper(problem, on, scheme, hk, damping, load_vec, modal)

    stepper = make_stepper(h)
    stepper.set_state(problem.restrict(d0), problem.restrict(v0), problem.restrict(a0))
    # The last step is shortened to land on t_end; it gets a stepper of its own.
    h_last = t_end - (n_steps - 1) * h
    last = make_stepper(h_last) if abs(h_last - h) > 1e-12 * h else None

    n_out = 1 + n_steps // output_every + (1 if n_steps % output_every else 0)
    times = np.empty(n_out)
    traj = np.empty((n_out, 3, problem.n))  # (d, ḋ, d̈) per output, sub-problem DOFs
    kins = list(kin0[0] + kin0[1] + kin0[2] + kin0[3] + kin0[4])
    times[0] = 0.0
    traj[0] = stepper.current
    j = 1
    af = scheme.alpha_f
    h_step = h
    status, message = "completed", ""
    warned: list[str] = []
    steady_from = math.inf
    progress_bar = _Progress(progress, t_end)
    t = 0.0
    k_done = 0
    error = None
    kin, q = kin0, motion_scalars(kin0)
    floors = _check_floors(model) if check_stability else (0.0, 0.0)
    s_lo = s_hi = a_lo = a_hi = math.nan  # forces a check on the first step
    t_stable = 0.0  # time of the last check that found the model stable
    kinematics = mot.kinematics
    is_steady = mot.is_steady
    check = check_stability
    overflow = np.errstate(over="ignore", invalid="ignore")  # reported as non-finite below
    overflow.__enter__()
    try:
        for k in range(1, n_steps + 1):
            if k == n_steps:
                if last is not None:  # the shortened final step
                    last.set_state(*stepper.current)
                    stepper, h = last, h_last
                t_new = t_end
            else:
                t_new = k * h
            t_star = t_new - af * h
            if t_star < steady_from:
                kin = kinematics(t_star)
                q = motion_scalars(kin)
                if is_steady(t_star):
                    steady_from = t_star
                if in_plane and (q[1] or q[2] or q[4] or q[5] or q[15]):
                    error = (
                        f"the motion left the b x-y plane at t = {t_star:g} s although it "
                        "declared in_plane(); run with in_plane=False"
                    )
                    break
            if stepper.step(q, problem.restrict(load_at(t_star)) if load_fn else None):
                error = (
                    f"the step matrix is singular at t = {t_new:g} s; the support state "
                    "makes the model lose stiffness (a divergence speed)"
                )
                break
            if not math.isfinite(stepper.tip_value):
                error = f"the solution turned non-finite at t = {t_new:g} s (step {k})"
                break
            t = t_new
            k_done = k
            if check and not (s_lo <= q[7] + q[8] + q[9] <= s_hi and a_lo <= q[13] <= a_hi):
                s_lo, s_hi, a_lo, a_hi = _check_window(q, *floors)
                msg = _stability_message(model, stepper, q, kin, t_star)
                if msg:
                    msg = _onset(model, stepper, kinematics, t_stable, t_star, msg)
                    warned.append(msg)
                    check = False
                    warnings.warn(msg, InstabilityWarning, stacklevel=2)
                else:
                    t_stable = t_star
            if k % output_every == 0 or k == n_steps:
                times[j] = t_new
                traj[j] = stepper.current
                kn = kin if af == 0.0 else kinematics(t_new)
                kins += kn[0] + kn[1] + kn[2] + kn[3] + kn[4]
                j += 1
            if (k & 1023) == 0:
                progress_bar.update(t_new)
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted by the user at t = {t:g} s"
        warnings.warn(
            f"simulation {message}; the response holds the {j} outputs computed so far",
            stacklevel=2,
        )
    finally:
        overflow.__exit__(None, None, None)
        progress_bar.close(t)
    if error is not None:
        status, message = "failed", error
    # A non-finite value reaches every DOF through the banded solve, so the tip
    # check above catches it; the final scan is the guarantee.
    good = np.isfinite(traj[:j]).all(axis=(1, 2))
    if not good.all():
        j = int(np.argmin(good))
        status = "failed"
        message = message or f"the solution turned non-finite after t = {times[j - 1]:g} s"
        error = error or message
    resp = Response(
        model=model,
        t=times[:j].copy(),
        d=problem.expand(traj[:j, 0]),
        d_dot=problem.expand(traj[:j, 1]),
        d_ddot=problem.expand(traj[:j, 2]),
        kinematics=np.array(kins[: 15 * j], dtype=float).reshape(j, 5, 3),
        status=status,
        message=message,
        warnings=tuple(warned),
        info={
            "motion": mot.params(),
            "scheme": {
                "beta": scheme.beta,
                "gamma": scheme.gamma,
                "alpha_m": scheme.alpha_m,
                "alpha_f": scheme.alpha_f,
            },
            "dt": h_step,
            "t_end": t_end,
            "steps": k_done,
            "output_every": output_every,
            "damping": _damping_params(damping),
            "applied_load": load is not None,
            "in_plane": bool(in_plane),
        },
    )
    if error is not None:
        raise SimulationError(
            f"{error}. {resp.t.size} outputs up to t = {resp.t[-1]:g} s were kept in "
            "err.response" + (f"; earlier warning: {warned[0]}" if warned else ""),
            resp,
        )
    return resp


def _in_plane_vector(model: BeamModel, x: np.ndarray) -> bool:
    per = len(model.dofs.names)
    out_of_plane = x.reshape(-1, per)[:, 3:]
    return not np.any(out_of_plane)


def _check_window(q: list[float], w2_floor: float, a_floor: float):
    """Bounds on ``ω²`` and ``Ā_Ox`` within which the last stability check still holds.

    The frozen-state check is repeated when ``ω²`` or ``Ā_Ox`` moves by more
    than 10 % (``ω`` by 5 %); the onset is then located by bisection in time
    (:func:`_onset`). Changes below ``w2_floor`` (1 % of the lowest bending
    frequency squared) and ``a_floor`` cannot destabilise the beam.
    """
    s = q[7] + q[8] + q[9]
    ds = 0.1 * max(s, w2_floor)
    da = 0.1 * max(abs(q[13]), a_floor)
    return (s - ds, s + ds, q[13] - da, q[13] + da)


def _onset(model, stepper, kinematics, t_ok: float, t_bad: float, msg: str) -> str:
    """Bisect ``[t_ok, t_bad]`` for the first unstable time (to 1/128 of the interval)."""
    for _ in range(7):
        t_mid = 0.5 * (t_ok + t_bad)
        kin = kinematics(t_mid)
        m = _stability_message(model, stepper, motion_scalars(kin), kin, t_mid)
        if m:
            t_bad, msg = t_mid, m
        else:
            t_ok = t_mid
    return msg


def _check_floors(model: BeamModel) -> tuple[float, float]:
    """Scales below which speed and acceleration changes need no stability re-check."""
    from ..analysis.modal import modes

    try:
        w1 = float(modes(model, SupportState(), n=1).omega[0])
    except Exception:  # pragma: no cover - fall back to checking on every 1 % change
        return (0.0, 0.0)
    return (0.01 * w1 * w1, 0.01 * w1 * w1 * model.beam.length)


def _damping_params(damping) -> dict:
    if isinstance(damping, RayleighDamping):
        return {"type": "rayleigh", "mass": damping.mass, "stiffness": damping.stiffness}
    if isinstance(damping, ModalDamping):
        return {"type": "modal", "ratios": list(damping.ratios)}
    return {"type": "none"}


def _stability_message(model, stepper: _Stepper, q, kin, t: float) -> str:
    """A warning text when the frozen-state model at ``q`` has a growing mode, else ''."""
    if stepper.frozen_stiffness_is_positive(q):
        return ""  # K > 0 with a gyroscopic C: stable (Thomson–Tait)
    from ..analysis.modal import modes

    v, w, a, _, g = kin
    state = state_from_kinematics((v, w, a, (0.0, 0.0, 0.0), g))  # frozen: α left out
    try:
        m = modes(model, state, n=min(6, model.n_dof))
    except Exception:  # pragma: no cover - the check must never stop a run
        return ""
    if not np.any(m.unstable):
        return ""
    speed = float(np.linalg.norm(kin[1]))
    rate = float(np.max(m.growth))
    kind = (
        "stretch"
        if model.motion_induced_stiffness
        else "conventional (no motion-induced stiffness)"
    )
    return (
        f"the linearized {kind} model is unstable at t = {t:.6g} s, speed |ω| = {speed:.6g} "
        f"rad/s (a mode grows at {rate:.3g} 1/s): past a divergence or flutter speed the "
        "linear equations do not describe the beam; treat the response from here on as "
        "unphysical"
    )
