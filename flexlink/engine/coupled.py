"""Two-way coupling: the robot moves under joint torques, and its flexible links react on it.

Unknowns: the robot's configuration ``q`` (Pinocchio's, quaternion joints
included) and velocity ``v``, and every flexible link's deformation ``d``.

* **Beam rows**: each link's equations ``M d̈ + C(ω) ḋ + K(q) d = F(q)`` with
  its support kinematics from the robot: ``V_O``, ``ω`` from the root frame's
  twist ``J_b(q) v`` and ``Ā_O``, ``α`` from ``J_b v̇ + J̇_b v`` (Pinocchio's
  forward kinematics at ``(q, v, v̇)``); they enter linearly.
* **Robot rows**: Pinocchio's dynamics of the rigid bodies with each link's
  root wrench (what the beam exerts on its support: its rigid inertia, the
  inertia of its deformation, elastic and motion-induced forces) as an
  external force, ``M_r(q) v̇ + h(q, v) − J_bᵀ w_b = τ``. The robot model
  carries no inertia for the flexible links (their rigid stand-ins in the URDF
  have none): the beam's own rigid inertia is on the beam side only.
* **Integration**: generalised-α for the whole system in the form of Arnold
  and Brüls (2007), equations at ``t_{n+1}``, the configuration updated on the
  Lie group (``q_{n+1} = integrate(q_n, h v_n + h²((½ − β) a_n + β a_{n+1}))``),
  ``ρ∞ = 1`` giving the average-acceleration (Newmark) rule. Newton iterations
  on the accelerations ``(v̇, d̈)``: each beam block stays banded, bordered by
  the robot's free coordinates, and is eliminated by a Schur complement (a few
  banded solves and one small dense solve per iteration; never one dense
  matrix).

Joints may be free (driven by torques) or prescribed (following a joint
trajectory); a prescribed joint's torque is an output.
"""

from __future__ import annotations

import inspect
import math
import warnings
from dataclasses import dataclass

import numpy as np

from .. import _checks
from .._threads import single_thread
from ..fe import banded as bd
from ..fe.model import gyro_map, load_map, motion_scalars, stiffness_map
from ..transient.response import Response, SimulationError
from ._pin import pinocchio


@dataclass
class RobotState:
    """What a controller sees at time ``t``: the joints and each flexible link's deformation.

    Attributes
    ----------
    t : float
    q, v : ndarray
    d, d_dot : dict name -> ndarray (n_dof,)
        Each link's deformation and its rate (what strain gauges and
        accelerometers along it would measure, through :meth:`field`).
    """

    t: float
    q: np.ndarray
    v: np.ndarray
    d: dict
    d_dot: dict
    _models: dict

    def field(self, link: str, name: str, x, rate: bool = False) -> np.ndarray:
        """Field ``name`` of link ``link`` at span positions ``x`` (see ``BeamModel.interpolate``):
        ``"v"``, ``"w"`` (deflections), ``"curv_v"`` (curvature: a strain gauge reads
        ``−y κ``), ...; ``rate=True`` for its time derivative."""
        d = (self.d_dot if rate else self.d)[link]
        return self._models[link].interpolate(d, name, x)

    def tip(self, link: str, name: str, rate: bool = False) -> float:
        """DOF ``name`` at link ``link``'s tip (or its rate)."""
        m = self._models[link]
        return float((self.d_dot if rate else self.d)[link][m.dofs.tip(name)])


class _Link:
    """One flexible link's data for the coupled step: bands, maps, root rows, the motion."""

    def __init__(self, robot, link, model, motion) -> None:
        pin = pinocchio()
        self.name, self.link, self.model, self.motion = link.name, link, model, motion
        n = model.n_dof
        self.n = n
        on = 1.0 if model.motion_induced_stiffness else 0.0
        self.Kmap, self.Gmap, self.Lmap = stiffness_map(on), gyro_map(), load_map()
        comps = model.components
        self.comps = comps.reshape(comps.shape[0], -1)
        self.ldab = comps.shape[-1]
        self.loads = model.load_stack
        # ∂(C ḋ + K d − F)/∂q_k for every motion scalar: bands and load columns
        self.Kq = np.tensordot(self.Kmap.T, comps, axes=(1, 0))  # (16, n, ldab) on d
        self.Cq = np.tensordot(self.Gmap.T, comps, axes=(1, 0))  # (16, n, ldab) on ḋ
        self.Fq = self.Lmap.T @ self.loads  # (16, n)
        # root rows: R = M_r a₁ + C_r ḋ₁ + K_r d₁ − F_r, w = T R
        p = model.dofs.per_node
        self.node1 = np.array(model.dofs.node_indices(1))
        self.BK = model.root_blocks.reshape(model.root_blocks.shape[0], p * p)
        self.p = p
        self.root_loads = model.root_loads
        self.BKq = (self.Kmap.T @ self.BK).reshape(16, p, p)
        self.BCq = (self.Gmap.T @ self.BK).reshape(16, p, p)
        self.RLq = self.Lmap.T @ self.root_loads  # (16, p)
        s, v, rv, w, rw = (model.dofs.local(nm) for nm in model.dofs.names[:5])
        T = np.zeros((6, p))
        T[0, s] = T[1, v] = T[2, w] = -1.0  # force = −(R_s, R_v, R_w)
        T[4, rw] = 1.0  # moment_y = R_θw  (θ_w = w′ is minus a rotation about y)
        T[5, rv] = -1.0  # moment_z = −R_θv
        self.T = T
        # the frame Jacobian of b: J_b = Ad(bMf) J_f (LOCAL)
        self.frame_id = robot.model.getFrameId(link.frame)
        fMb = pin.SE3(link.root_placement[:3, :3].copy(), link.root_placement[:3, 3].copy())
        self.Ad_bf = fMb.inverse().action
        self.jMb = robot.model.frames[self.frame_id].placement * fMb
        self.joint = int(robot.model.frames[self.frame_id].parentJoint)

    def bands(self, q16):
        qv = np.asarray(q16)
        K = (self.Kmap @ qv) @ self.comps
        C = (self.Gmap @ qv) @ self.comps
        F = (self.Lmap @ qv) @ self.loads
        shape = (self.n, self.ldab)
        return K.reshape(shape), C.reshape(shape), F

    def wrench(self, q16, d, dd, ddd):
        qv = np.asarray(q16)
        p = self.p
        Kr = ((self.Kmap @ qv) @ self.BK).reshape(p, p)
        Cr = ((self.Gmap @ qv) @ self.BK).reshape(p, p)
        Mr = self.BK[0].reshape(p, p)
        n1 = self.node1
        R = Mr @ ddd[n1] + Cr @ dd[n1] + Kr @ d[n1] - (self.Lmap @ qv) @ self.root_loads
        return self.T @ R, Mr, Cr, Kr

    def dwrench_dq(self, d, dd):
        """``∂w/∂q`` (6 × 16) for the motion scalars ``q`` at ``(d, ḋ)``."""
        n1 = self.node1
        dR = (np.einsum("kij,j->ki", self.BKq, d[n1]) + np.einsum("kij,j->ki", self.BCq, dd[n1])
              - self.RLq)  # fmt: skip
        return self.T @ dR.T

    def dresidual_dvdot(self, d, dd, dq):
        """``∂(beam residual)/∂v̇`` (n × nv) = ``∂R_b/∂q · ∂q/∂v̇`` at ``(d, ḋ)``."""
        nv = dq.shape[1]
        shape = self.Kq.shape
        Kc = (dq.T @ self.Kq.reshape(16, -1)).reshape((nv,) + shape[1:])
        Cc = (dq.T @ self.Cq.reshape(16, -1)).reshape((nv,) + shape[1:])
        return (_batched_matvec(Kc, d) + _batched_matvec(Cc, dd) - dq.T @ self.Fq).T


def _batched_matvec(bands: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A_k x`` for stacked bands ``(m, n, 3 kl + 1)``, shape ``(m, n)``."""
    m, n, ld = bands.shape
    kl = (ld - 1) // 3
    out = np.zeros((m, n))
    for off in range(-kl, kl + 1):  # off = i − j: A[i, j] = band[j, 2 kl + off]
        lo, hi = max(0, off), min(n, n + off)
        out[:, lo:hi] += bands[:, lo - off : hi - off, 2 * kl + off] * x[lo - off : hi - off]
    return out


def _dq_dvdot(kin, Jb: np.ndarray, cv: float) -> np.ndarray:
    """``∂q/∂v̇`` (16 × nv): the motion scalars' change with the robot's accelerations.

    ``α = J_ω v̇ + …`` and ``Ā_O = J_v v̇ + … + ω × V_O`` directly; ``ω`` and ``V_O``
    through ``v_{n+1}`` (``∂v/∂v̇ = cv``), and the products ``ωᵢωⱼ`` and ``ω × V_O``
    from those (``J̇ v``'s change is left out: it is of the order of ``cv`` times
    the velocity's own small share).
    """
    V, w = np.asarray(kin[0]), np.asarray(kin[1])
    Jv, Jw = Jb[:3], Jb[3:]
    dw, dV = cv * Jw, cv * Jv
    out = np.zeros((16, Jb.shape[1]))
    out[1:4] = dw
    out[4:7] = Jw
    out[7], out[8], out[9] = 2 * w[0] * dw[0], 2 * w[1] * dw[1], 2 * w[2] * dw[2]
    out[10] = w[0] * dw[1] + w[1] * dw[0]
    out[11] = w[0] * dw[2] + w[2] * dw[0]
    out[12] = w[1] * dw[2] + w[2] * dw[1]
    out[13:16] = Jv + np.cross(dw.T, V).T + np.cross(w, dV.T).T
    return out


def _kinds_of_torque(torques, nv: int):
    """``(kind, f)``: "array", "time" (f(t)) or "controller" (f(t, state))."""
    if torques is None:
        return "array", np.zeros(nv)
    if callable(torques):
        try:
            params = [
                p
                for p in inspect.signature(torques).parameters.values()
                if p.default is inspect.Parameter.empty
                and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)
            ]
        except (TypeError, ValueError):  # pragma: no cover - builtins
            params = [None]
        return ("controller" if len(params) >= 2 else "time"), torques
    tau = np.asarray(torques, dtype=float)
    if tau.shape != (nv,) or not np.all(np.isfinite(tau)):
        raise ValueError(
            f"torques must be {nv} finite numbers (one per velocity of the robot's joints), "
            f"a callable tau(t) or a controller tau(t, state); got shape {tau.shape}"
        )
    return "array", tau


def _alpha_coefficients(rho_inf: float):
    """Arnold–Brüls generalised-α: ``(α_m, α_f, γ, β)`` for spectral radius ``ρ∞``."""
    r = _checks.finite("rho_inf", rho_inf)
    if not 0.0 <= r <= 1.0:
        raise ValueError(f"rho_inf must lie in [0, 1], got {r!r}")
    am = (2.0 * r - 1.0) / (r + 1.0)
    af = r / (r + 1.0)
    g = 0.5 + af - am
    return am, af, g, 0.25 * (g + 0.5) ** 2


def simulate_coupled(
    robot,
    t_end: float,
    dt: float,
    *,
    torques=None,
    trajectory=None,
    free=None,
    initial=None,
    rho_inf: float = 1.0,
    output_every: int = 1,
    tol: float = 1e-9,
    max_iterations: int = 12,
    links_initial="static",
):
    """Torque-driven run of a robot with flexible links (see the module docstring).

    Returns a :class:`~flexlink.engine.simulate.RobotResult` whose ``torques``
    are the joint torques applied (free joints) and needed (prescribed ones).
    """
    from .motion import PinocchioMotion
    from .simulate import RobotResult

    pin = pinocchio()
    model = robot.model
    nq, nv = model.nq, model.nv
    h = _checks.positive("dt", dt)
    t_end = _checks.positive("t_end", t_end)
    if h > t_end:
        raise ValueError(f"dt ({h:g} s) must not exceed t_end ({t_end:g} s)")
    n_steps = max(1, math.ceil(t_end / h - 1e-9))
    if not (isinstance(output_every, int | np.integer) and output_every >= 1):
        raise ValueError(f"output_every must be a positive integer, got {output_every!r}")
    kind, tau_src = _kinds_of_torque(torques, nv)
    # free and prescribed velocity indices
    names = list(model.names)
    if free is None:
        free_idx = list(range(nv)) if trajectory is None else []
    else:
        free_idx = []
        for jn in free:
            if jn not in names or names.index(jn) == 0:
                raise ValueError(
                    f"free names a joint {jn!r} that the model {model.name!r} does not have; "
                    f"its joints are {names[1:]}"
                )
            j = model.joints[names.index(jn)]
            free_idx += list(range(j.idx_v, j.idx_v + j.nv))
    free_idx = np.array(sorted(free_idx), dtype=int)
    pres_idx = np.array([k for k in range(nv) if k not in set(free_idx.tolist())], dtype=int)
    if pres_idx.size and trajectory is None:
        raise ValueError("prescribed joints need a trajectory (give trajectory=, or free=None)")
    # initial robot state
    if trajectory is not None:
        q0, v0, a0_traj = (np.asarray(x, dtype=float) for x in trajectory.evaluate(0.0))
    else:
        q0, v0, a0_traj = np.asarray(pin.neutral(model)), np.zeros(nv), np.zeros(nv)
    if initial is not None:
        try:
            q0, v0 = (np.asarray(x, dtype=float) for x in initial)
        except (TypeError, ValueError):
            raise ValueError(
                "initial must be a pair (q0, v0) of the robot's configuration"
            ) from None
        if q0.shape != (nq,) or v0.shape != (nv,):
            raise ValueError(
                f"initial (q0, v0) must have shapes ({nq},), ({nv},); got {q0.shape}, {v0.shape}"
            )
    # the links: motions evaluated at (q, v, v̇) by state_at
    from .simulate import _frozen_downstream, _with_tip_body

    links = []
    for lk in robot.links:
        body, frozen = _frozen_downstream(robot, lk, q0)
        bm = _with_tip_body(lk, body) if frozen else lk.model
        motion = PinocchioMotion(model, lk.frame, lambda t: (q0, v0, np.zeros(nv)),
                                 root_placement=lk.root_placement)  # fmt: skip
        links.append(_Link(robot, lk, bm, motion))
    am, af, gam, beta = _alpha_coefficients(rho_inf)
    ca = (1.0 - af) / (1.0 - am)  # ∂a_{n+1}/∂(acceleration_{n+1})
    data = model.createData()

    def torque_at(t, q, v, ds, dds):
        if kind == "array":
            tau = tau_src
        elif kind == "time":
            tau = tau_src(t)
        else:
            state = RobotState(t, q.copy(), v.copy(), dict(ds), dict(dds),
                               {lk.name: lk.model for lk in links})  # fmt: skip
            tau = tau_src(t, state)
        tau = np.asarray(tau, dtype=float)
        if tau.shape != (nv,):
            raise ValueError(
                f"torques at t = {t:g} s must be {nv} numbers (one per joint velocity), got "
                f"shape {tau.shape}"
            )
        if not np.all(np.isfinite(tau)):
            raise ValueError(f"torques at t = {t:g} s are not finite: {tau.tolist()}")
        return tau

    def robot_terms(q, v, vdot, ds, dds, ddds):
        kins, ws, fext = [], [], [pin.Force.Zero() for _ in range(model.njoints)]
        for L in links:
            kin = L.motion.state_at(q, v, vdot)
            q16 = motion_scalars(kin)
            w = L.wrench(q16, ds[L.name], dds[L.name], ddds[L.name])[0]
            kins.append((kin, q16))
            ws.append(w)
            fext[L.joint] = fext[L.joint] + L.jMb.act(pin.Force(w[:3], w[3:]))
        return kins, ws, fext

    # initial beam states and accelerations: consistent with the robot at t = 0
    ds = {L.name: np.zeros(L.n) for L in links}
    dds = {L.name: np.zeros(L.n) for L in links}
    ddds = {L.name: np.zeros(L.n) for L in links}
    if links_initial == "static":
        for L in links:
            kin = L.motion.state_at(q0, v0, a0_traj)
            from ..motion import state_from_kinematics

            ds[L.name] = L.model.static(state_from_kinematics(kin))
    elif links_initial != "rest":
        raise ValueError(f"links_initial must be 'static' or 'rest', got {links_initial!r}")
    q, v = q0.copy(), v0.copy()
    t = 0.0
    tau = torque_at(0.0, q, v, ds, dds)
    vdot = a0_traj.copy()
    # solve for the initial accelerations (one coupled solve with h → 0)
    vdot, ddds, tau_full, kins = _solve_step(
        robot, links, data, q, v, vdot, ds, dds, ddds, tau, free_idx, pres_idx,
        0.0, 0.0, 1.0, tol, max_iterations, pin, robot_terms, trajectory, 0.0,
    )  # fmt: skip
    a_r = vdot.copy()
    a_b = {k: x.copy() for k, x in ddds.items()}
    out_t, out_q, out_v, out_a, out_tau = [0.0], [q.copy()], [v.copy()], [vdot.copy()], [tau_full]
    out_d = {L.name: [[ds[L.name].copy(), dds[L.name].copy(), ddds[L.name].copy()]] for L in links}
    out_kin = {L.name: [kins[k][0]] for k, L in enumerate(links)}
    status, message, error = "completed", "", None
    try:
        with single_thread(), np.errstate(over="ignore", invalid="ignore"):
            for k in range(1, n_steps + 1):
                t_new = t_end if k == n_steps else k * h
                hk = t_new - t
                try:
                    tau = torque_at(t_new, q, v, ds, dds)  # zero-order hold of the controller
                except ValueError:
                    raise
                except Exception as exc:
                    raise SimulationError(
                        f"the controller raised at t = {t_new:g} s: {type(exc).__name__}: {exc}",
                        None,
                    ) from exc
                state = _advance(
                    robot, links, data, q, v, vdot, a_r, ds, dds, ddds, a_b, tau,
                    free_idx, pres_idx, hk, am, af, gam, beta, ca, tol, max_iterations,
                    pin, robot_terms, trajectory, t_new,
                )  # fmt: skip
                q, v, vdot, a_r, ds, dds, ddds, a_b, tau_full, kins = state
                t = t_new
                if not (
                    np.all(np.isfinite(q)) and all(np.all(np.isfinite(x)) for x in ds.values())
                ):
                    raise SimulationError(f"the solution turned non-finite at t = {t:g} s", None)
                if k % output_every == 0 or k == n_steps:
                    out_t.append(t)
                    out_q.append(q.copy())
                    out_v.append(v.copy())
                    out_a.append(vdot.copy())
                    out_tau.append(tau_full)
                    for j, L in enumerate(links):
                        out_d[L.name].append([ds[L.name].copy(), dds[L.name].copy(),
                                              ddds[L.name].copy()])  # fmt: skip
                        out_kin[L.name].append(kins[j][0])
    except (SimulationError, ValueError) as exc:
        status, message, error = "failed", str(exc), exc
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted by the user at t = {t:g} s"
        warnings.warn(f"coupled run {message}; the result holds what was computed", stacklevel=2)
    T = np.array(out_t)
    responses = {}
    for L in links:
        arr = np.array(out_d[L.name])  # (m, 3, n)
        placements = np.stack([_placement(model, data, L, qk, pin) for qk in out_q])
        responses[L.name] = Response(
            model=L.model, t=T, d=arr[:, 0], d_dot=arr[:, 1], d_ddot=arr[:, 2],
            kinematics=np.array(out_kin[L.name], dtype=float), status=status, message=message,
            info={"motion": {"type": "coupled", "robot": robot.name}, "dt": h, "t_end": t_end,
                  "steps": len(out_t) - 1, "rho_inf": rho_inf},
            placements=placements,
        )  # fmt: skip
    Q, V, A = np.array(out_q), np.array(out_v), np.array(out_a)
    wrenches = {}
    from ..analysis.reactions import root_wrench

    for name, r in responses.items():
        wrenches[name] = root_wrench(r.model, r.kinematics, r.d, r.d_dot, r.d_ddot).vector
    from .torques import rigid_model

    rmodel = rigid_model(robot)
    rdata = rmodel.createData()
    tau_rigid = np.array([pin.rnea(rmodel, rdata, Q[k], V[k], A[k]) for k in range(len(T))])
    result = RobotResult(robot, T, Q, V, A, responses, np.array(out_tau), tau_rigid, wrenches,
                         notes=["two-way coupled, torque-driven run"])  # fmt: skip
    result.status, result.message = status, message
    if error is not None:
        raise SimulationError(
            f"{message}. The result up to t = {T[-1]:g} s is in err.response", result
        ) from None
    return result


def _jMb(robot, link, pin):
    fid = robot.model.getFrameId(link.frame)
    fMb = pin.SE3(link.root_placement[:3, :3].copy(), link.root_placement[:3, 3].copy())
    return robot.model.frames[fid].placement * fMb


def _placement(model, data, L, q, pin):
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[L.frame_id].homogeneous @ L.link.root_placement


def _advance(robot, links, data, q_n, v_n, vdot_n, a_n, ds_n, dds_n, ddds_n, ab_n, tau,
             free_idx, pres_idx, h, am, af, gam, beta, ca, tol, max_it, pin, robot_terms,
             trajectory, t_new):  # fmt: skip
    """One Arnold–Brüls step; returns the new state."""
    model = robot.model

    def update(vdot, ddds):
        a = ((1 - af) * vdot + af * vdot_n - am * a_n) / (1 - am)
        q = pin.integrate(model, q_n, h * v_n + h * h * ((0.5 - beta) * a_n + beta * a))
        v = v_n + h * ((1 - gam) * a_n + gam * a)
        ab, ds, dds = {}, {}, {}
        for L in links:
            name = L.name
            x = ((1 - af) * ddds[name] + af * ddds_n[name] - am * ab_n[name]) / (1 - am)
            ab[name] = x
            ds[name] = ds_n[name] + h * dds_n[name] + h * h * ((0.5 - beta) * ab_n[name] + beta * x)
            dds[name] = dds_n[name] + h * ((1 - gam) * ab_n[name] + gam * x)
        return a, q, v, ab, ds, dds

    vdot = vdot_n.copy()
    if pres_idx.size:
        vdot[pres_idx] = trajectory.evaluate(t_new)[2][pres_idx]
    ddds = {k: x.copy() for k, x in ddds_n.items()}
    state = update(vdot, ddds)
    a, q, v, ab, ds, dds = state
    if pres_idx.size:  # prescribed joints follow the trajectory exactly
        qt, vt, at = trajectory.evaluate(t_new)
        q, v = _impose(model, q, v, qt, vt, pres_idx, pin)
    vdot, ddds, tau_full, kins = _solve_step(
        robot, links, data, q, v, vdot, ds, dds, ddds, tau, free_idx, pres_idx,
        h * h * beta * ca, h * gam * ca, 1.0, tol, max_it, pin, robot_terms, trajectory, t_new,
        update=update, q_n=q_n,
    )  # fmt: skip
    a, q, v, ab, ds, dds = update(vdot, ddds)
    if pres_idx.size:
        qt, vt, at = trajectory.evaluate(t_new)
        q, v = _impose(model, q, v, qt, vt, pres_idx, pin)
    return q, v, vdot, a, ds, dds, ddds, ab, tau_full, kins


def _impose(model, q, v, qt, vt, pres_idx, pin):
    """Prescribed joints take the trajectory's q and v (all joints prescribed: exactly)."""
    if pres_idx.size == model.nv:
        return qt.copy(), vt.copy()
    v = v.copy()
    v[pres_idx] = vt[pres_idx]
    dq = pin.difference(model, q, qt)
    mask = np.zeros(model.nv)
    mask[pres_idx] = 1.0
    return pin.integrate(model, q, dq * mask), v


def _solve_step(robot, links, data, q, v, vdot, ds, dds, ddds, tau, free_idx, pres_idx,
                cd, cv, cacc, tol, max_it, pin, robot_terms, trajectory, t_new, update=None,
                q_n=None):  # fmt: skip
    """Newton on the free accelerations ``v̇_F`` and every link's ``d̈`` (Schur complement).

    ``cd = ∂d/∂d̈``, ``cv = ∂ḋ/∂d̈`` (and the same for the robot's ``q``, ``v``);
    with ``update`` the positions and rates follow the accelerations each
    iteration (a time step); without it (``t = 0``) they are fixed.
    """
    model = robot.model
    nF = free_idx.size
    last_ratio = np.inf
    for it in range(max_it):
        if update is not None:
            _, q, v, _, ds, dds = update(vdot, ddds)
            if pres_idx.size:
                qt, vt, _ = trajectory.evaluate(t_new)
                q, v = _impose(model, q, v, qt, vt, pres_idx, pin)
        kins, ws, fext = robot_terms(q, v, vdot, ds, dds, ddds)
        tau_need = np.asarray(pin.rnea(model, data, q, v, vdot, fext))  # torque for this v̇
        R_r = tau_need - tau  # robot residual (free rows must vanish)
        # beam residuals and their blocks
        if it == 0:
            # ∂τ/∂(q, v, v̇) of the rigid bodies (the wrench held fixed), at this iterate
            pin.computeRNEADerivatives(model, data, q, v, vdot, fext)
            M_r = np.asarray(data.M).reshape(model.nv, model.nv).copy()
            M_r = np.triu(M_r) + np.triu(M_r, 1).T
            nv = model.nv
            M_r += cv * np.asarray(data.dtau_dv).reshape(nv, nv)
            M_r += cd * np.asarray(data.dtau_dq).reshape(nv, nv)
            pin.computeJointJacobians(model, data, q)
            pin.updateFramePlacements(model, data)
            blocks = []
            for k, L in enumerate(links):
                Jf = np.asarray(pin.getFrameJacobian(model, data, L.frame_id, pin.LOCAL))
                Jf = Jf.reshape(6, model.nv)
                Jb = L.Ad_bf @ Jf  # (6, nv): b twist = Jb v
                q16 = kins[k][1]
                K, C, _ = L.bands(q16)
                S = L.model.mass_band + cv * C + cd * K
                lu, piv, info = bd.factor(S)
                if info != 0:
                    raise SimulationError(
                        f"the step matrix of link {L.name!r} is singular at t = {t_new:g} s",
                        None,
                    )
                _, Mr, Cr, Kr = L.wrench(q16, ds[L.name], dds[L.name], ddds[L.name])
                W = np.zeros((6, L.n))
                W[:, L.node1] = L.T @ (Mr + cv * Cr + cd * Kr)  # ∂w/∂d̈
                dq = _dq_dvdot(kins[k][0], Jb, cv)  # (16, nv)
                Wacc = L.dwrench_dq(ds[L.name], dds[L.name]) @ dq  # ∂w/∂v̇ (6, nv)
                B = L.dresidual_dvdot(ds[L.name], dds[L.name], dq)  # ∂R_b/∂v̇ (n, nv)
                SiB = bd.solve(lu, piv, B).reshape(L.n, -1)
                blocks.append((Jb, lu, piv, W, Wacc, B, SiB))
            # Schur complement on the free coordinates
            A = M_r.copy()
            for Jb, _lu, _piv, W, Wacc, _B, SiB in blocks:
                A -= Jb.T @ Wacc
                A += Jb.T @ (W @ SiB)
            AFF = A[np.ix_(free_idx, free_idx)] if nF else None
        # residuals of the beams
        rhs_r = -R_r.copy()
        dd_sol = []
        for k, L in enumerate(links):
            Jb, lu, piv, W, Wacc, B, SiB = blocks[k]
            q16 = kins[k][1]
            K, C, F = L.bands(q16)
            name = L.name
            R_b = (bd.matvec(L.model.mass_band, ddds[name]) + bd.matvec(C, dds[name])
                   + bd.matvec(K, ds[name]) - F)  # fmt: skip
            SiR = bd.solve(lu, piv, R_b)
            dd_sol.append(SiR)
            rhs_r -= Jb.T @ (W @ SiR)
        dv = np.zeros(model.nv)
        if nF:
            dv[free_idx] = np.linalg.solve(AFF, rhs_r[free_idx])
        size = np.abs(dv).max() if nF else 0.0
        # acceleration scales: the joints', and the links' (their own, or the rigid
        # acceleration of their tips, or gravity, whichever is larger)
        scale = max(np.abs(vdot).max(), 1.0)
        ratio = size / (tol * scale)
        for k, L in enumerate(links):
            SiB = blocks[k][6]
            delta = -dd_sol[k] - SiB @ dv
            ddds[L.name] = ddds[L.name] + delta
            a_scale = np.abs(ddds[L.name]).max() + scale * L.link.length + 9.81
            ratio = max(ratio, np.abs(delta).max() / (tol * a_scale))
        vdot = vdot + dv
        # converged; or stalled at round-off (no longer contracting, within 1e3 tol)
        if ratio <= 1.0 or (it > 0 and ratio > 0.5 * last_ratio and ratio <= 1e3):
            break
        last_ratio = ratio
    else:
        if update is not None:
            raise SimulationError(
                f"the coupled Newton iterations did not converge at t = {t_new:g} s "
                f"(|Δv̇| = {size:.3g}); take a smaller dt",
                None,
            )
    # final torques: free joints as applied, prescribed ones as needed
    if update is not None:
        _, q, v, _, ds, dds = update(vdot, ddds)
    kins, ws, fext = robot_terms(q, v, vdot, ds, dds, ddds)
    tau_full = np.asarray(pin.rnea(model, data, q, v, vdot, fext))
    return vdot, ddds, tau_full, kins
