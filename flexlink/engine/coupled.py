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
  matrix). The Jacobian is the residual's true derivative (Pinocchio's kinematic
  and RNEA derivatives for the robot's side, the motion scalars' dependence on
  ``q``, ``v``, ``v̇`` and gravity's turn for the beams'), kept from step to
  step while the iterations contract fast (simplified Newton) and rebuilt when
  they slow; the iterations stop on the Hairer–Wanner estimate of the error
  left, two residuals per step in practice (``docs/theory.md``, "Two-way
  coupling").

Joints may be free (driven by torques) or prescribed (following a joint
trajectory); a prescribed joint's torque is an output.
"""

from __future__ import annotations

import inspect
import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import blas, lapack

from .. import _checks
from .._threads import single_thread
from ..fe import banded as bd
from ..fe.model import gyro_map, load_map, stiffness_map
from ..transient.response import Response, SimulationError
from ._pin import pinocchio

_dgbmv = blas.dgbmv
_dgbtrf, _dgbtrs = lapack.dgbtrf, lapack.dgbtrs
_dgetrf, _dgetrs = lapack.dgetrf, lapack.dgetrs
_idamax = blas.idamax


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
        d = (self.d_dot if rate else self.d)[self._link(link)]
        return self._models[link].interpolate(d, name, x)

    def tip(self, link: str, name: str, rate: bool = False) -> float:
        """DOF ``name`` at link ``link``'s tip (or its rate)."""
        m = self._models[self._link(link)]
        return float((self.d_dot if rate else self.d)[link][m.dofs.tip(name)])

    def _link(self, link: str) -> str:
        if link not in self._models:
            raise ValueError(f"no flexible link {link!r}; the links are {list(self._models)}")
        return link


class _Link:
    """One flexible link's constant data for the coupled step, all precomputed.

    The components that ever enter ``K``, ``C`` or the root blocks (the mass
    always first) are stacked with the root blocks beside the bands, ``CB``, so
    that one product ``coef @ CB`` gives a band and its root block together; a
    component whose map rows or whose band are zero is left out (the tip body's,
    without a tip body), as the core kernel's fold does.
    """

    def __init__(self, robot, link, model, motion) -> None:
        pin = pinocchio()
        self.name, self.link, self.model, self.motion = link.name, link, model, motion
        self.length = float(link.length)
        n = model.n_dof
        comps = model.components
        nc, _, ld = comps.shape
        p = model.dofs.per_node
        self.n, self.ldab, self.kl, self.nl, self.p = n, ld, (ld - 1) // 3, n * ld, p
        self.small = n < ld  # the BLAS band wrapper needs n >= 3 kl + 1
        self.shape = (n, ld)
        on = 1.0 if model.motion_induced_stiffness else 0.0
        Kmap, Gmap, Lmap = stiffness_map(on), gyro_map(), load_map()
        # root rows: R = M_r a₁ + C_r ḋ₁ + K_r d₁ − F_r, w = T R
        s, v, rv, w, rw = (model.dofs.local(nm) for nm in model.dofs.names[:5])
        T = np.zeros((6, p))
        T[0, s] = T[1, v] = T[2, w] = -1.0  # force = −(R_s, R_v, R_w)
        T[4, rw] = 1.0  # moment_y = R_θw  (θ_w = w′ is minus a rotation about y)
        T[5, rv] = -1.0  # moment_z = −R_θv
        self.T = T
        TB = (T @ model.root_blocks).reshape(nc, 6 * p)  # the root blocks, T applied
        both = np.concatenate([comps.reshape(nc, -1), TB], 1)
        used = np.any(both != 0.0, axis=1) & np.any((Kmap != 0.0) | (Gmap != 0.0), axis=1)
        used[0] = True  # the mass (its map rows are zero: it enters S with weight 1)
        rows = np.flatnonzero(used)
        self.r = rows.size
        self.CB = np.ascontiguousarray(both[rows])  # (r, n ldab + 6p)
        # q16 -> [K's coefficients (r), C's (r), F's (15)] in one product
        self.MAP = np.ascontiguousarray(np.concatenate([Kmap[rows], Gmap[rows], Lmap]))
        # −F and −T F_r per load component (a residual starts from −F)
        self.LR = -np.concatenate([model.load_stack, model.root_loads @ T.T], 1)
        self.mass_T = model.mass_band.T
        self.TMr = T @ model.root_blocks[0]
        nodes = np.array(model.dofs.node_indices(1))
        contiguous = np.array_equal(nodes, np.arange(nodes[0], nodes[0] + nodes.size))
        self.node1 = slice(int(nodes[0]), int(nodes[-1]) + 1) if contiguous else nodes
        # b in the parent joint j: twist_b = X twist_j, f_j = Xᵀ w_b, R_b = R_j jRb
        self.frame_id = fid = robot.model.getFrameId(link.frame)
        fMb = pin.SE3(link.root_placement[:3, :3].copy(), link.root_placement[:3, 3].copy())
        jMb = robot.model.frames[fid].placement * fMb
        self.X = np.array(jMb.inverse().action)
        self.XT = self.X.T.copy()
        self.Rjb = np.array(jMb.rotation)
        self.identity = bool(np.array_equal(self.X, np.eye(6)))
        self.joint = int(robot.model.frames[fid].parentJoint)

    def gbmv(self, band_T, x, y):
        """``y + A x`` for a band given as its LAPACK layout ``(ldab, n)`` (``y`` is consumed)."""
        if self.small:
            return y + bd.matvec(band_T.T, x)
        n, kl = self.n, self.kl
        return _dgbmv(n, n, kl, 2 * kl, 1.0, band_T, x, beta=1.0, y=y, overwrite_y=1)


def _q_pattern():
    """The constant part of ``Q`` (31 × 18) in :meth:`_Stepper._dkin` and the flat
    indices of its kinematics-dependent entries, in the order ``_dkin`` fills them.

    Rows 0–14: ``∂(V_O, ω, Ā_O, α, g)``; rows 15–30: ``∂q16``. Columns of ``W``:
    0–2 ``dV``, 3–5 ``dω``, 6–8 ``da_O``, 9–11 ``dα``, 12–14 ``J_v``, 15–17 ``J_ω``.
    """
    Q = np.zeros((31, 18))
    for i in range(3):
        for row, col in ((0, 0), (3, 3), (6, 6), (9, 9), (16, 3), (19, 9), (28, 6)):
            Q[row + i, col + i] = 1.0
    skew = [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)]  # the nonzeros of skew(a)
    idx = []
    for row, col in ((6, 0), (6, 3), (28, 0), (28, 3), (12, 15), (28, 15)):
        idx += [(row + i) * 18 + col + j for i, j in skew]
    P = [(22, 3), (23, 4), (24, 5), (25, 3), (25, 4), (26, 3), (26, 5), (27, 4), (27, 5)]
    idx += [i * 18 + j for i, j in P]  # ω², ωᵢωⱼ from dω
    return Q, np.array(idx)


_Q0, _Q_IDX = _q_pattern()


def _root_rows(roots, d1, dd1):
    """``T K_r d₁ + T C_r ḋ₁`` from the stacked ``roots = [T K_r; T C_r]`` (12, p)."""
    both = roots @ np.stack([d1, dd1], axis=1)  # (12, 2)
    return both[:6, 0] + both[6:, 1]


def _amax(x) -> float:
    """``max |x|`` (one BLAS call)."""
    return abs(x[_idamax(x)])


class _Stepper:
    """The coupled residual, its Jacobian and the Newton iterations of one step.

    Everything per link is precomputed (:class:`_Link`); two ``pin.Data`` are
    reused: one for the kinematics (and their derivatives), one for ``rnea``
    (and its derivatives) with the links' root wrenches as external forces
    kept in one ``StdVec_Force`` updated in place. The Jacobian (the residual's
    true derivative, its beam blocks factorised and eliminated by a Schur
    complement) is built at each step's first iterate.
    """

    def __init__(self, robot, links, free_idx, pres_idx, tol, max_it) -> None:
        pin = pinocchio()
        self.pin = pin
        self.model = model = robot.model
        self.nv = model.nv
        self.dk, self.dr = model.createData(), model.createData()
        self.fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            self.fext.append(pin.Force.Zero())
        self.links = links
        self.joints = sorted({L.joint for L in links})
        self.shared = len(self.joints) < len(links)  # links sharing a parent joint
        self.fsum = {j: np.zeros(6) for j in self.joints}
        self.g_o = np.array(model.gravity.linear)
        self.free, self.pres = free_idx, pres_idx
        self.nF = free_idx.size
        self.all_free = self.nF == model.nv
        self.tol, self.max_it = tol, max_it
        self.upper = np.triu(np.ones((model.nv, model.nv), dtype=bool))
        self.FF = np.ix_(free_idx, free_idx)
        self.key = None  # the (cd, cv) of self.mix
        self.jac_key = None  # the (cd, cv) of the Jacobian held, None before the first
        self.stale = True  # rebuild the Jacobian at the next step's first iterate
        self.controlled = False  # a controller gives the torques (for the failure message)
        self.iterations = self.jacobians = 0

    # -- the residual

    def _kinematics(self, L):
        """``(kin, q16)`` of link ``L`` from the kinematics data (forward kinematics done)."""
        dk, j = self.dk, L.joint
        vj, aj = dk.v[j].vector, dk.a[j].vector
        if not L.identity:
            vj, aj = L.X @ vj, L.X @ aj
        vx, vy, vz, wx, wy, wz = vj.tolist()
        ax, ay, az, alx, aly, alz = aj.tolist()
        g = self.g_o @ dk.oMi[j].rotation  # (R_j jRb)ᵀ g
        gx, gy, gz = (g if L.identity else g @ L.Rjb).tolist()
        Ax, Ay, Az = ax + wy * vz - wz * vy, ay + wz * vx - wx * vz, az + wx * vy - wy * vx
        kin = (vx, vy, vz, wx, wy, wz, Ax, Ay, Az, alx, aly, alz, gx, gy, gz)
        q16 = np.array([1.0, wx, wy, wz, alx, aly, alz, wx * wx, wy * wy, wz * wz, wx * wy,
                        wx * wz, wy * wz, Ax - gx, Ay - gy, Az - gz])  # fmt: skip
        return kin, q16

    def residual(self, q, v, vdot, ds, dds, ddds, derivatives=False, cd=0.0, cv=0.0):
        """``(τ_need, kins, R_b, pre)`` at one iterate: the torque the robot needs for
        ``v̇`` with the links' root wrenches (its residual is ``τ_need − τ``), each link's
        kinematics (15 numbers: ``V_O, ω, Ā_O, α, g``) and beam residual
        ``M d̈ + C ḋ + K d − F``. With ``derivatives`` the kinematics and ``rnea`` data also
        get their derivatives and each link's ``pre`` holds what :meth:`jacobian` needs
        (the derivative bands come out of the residual's own product)."""
        pin, nv = self.pin, self.nv
        if derivatives:
            if self.key != (cd, cv):  # [dvel | dacc | J] from [∂v/∂q, ∂a/∂q, ∂a/∂v, J]
                m = np.array([[cd, 0.0, 0.0], [0.0, cd, 0.0], [0.0, cv, 0.0], [cv, 1.0, 1.0]])
                self.mix, self.key = np.kron(m, np.eye(nv)), (cd, cv)
            pin.computeForwardKinematicsDerivatives(self.model, self.dk, q, v, vdot)
        else:
            pin.forwardKinematics(self.model, self.dk, q, v, vdot)
        if self.shared:
            for f in self.fsum.values():
                f[:] = 0.0
        kins, R_bs, pre = [], [], []
        for L in self.links:
            kin, q16 = self._kinematics(L)
            r, n, nl, n1 = L.r, L.n, L.nl, L.node1
            cf = L.MAP @ q16
            d, dd, ddd = ds[L.name], dds[L.name], ddds[L.name]
            if derivatives:  # rows K, C, S = M + cv C + cd K, K and C along ∂q16/∂v̇
                dkin, dq16, Jb = self._dkin(L, kin, cd)
                cdir = L.MAP @ dq16  # (2r + 15, nv)
                coefs = np.empty((3 + 2 * nv, r))
                coefs[:2] = cf[: 2 * r].reshape(2, r)
                coefs[2] = cd * cf[:r] + cv * cf[r : 2 * r]
                coefs[2, 0] += 1.0
                coefs[3:] = cdir[: 2 * r].reshape(2, r, nv).transpose(0, 2, 1).reshape(2 * nv, r)
                bands = coefs @ L.CB  # and T × their root blocks
                pre.append((bands, cdir, dkin, Jb))
            else:
                bands = cf[: 2 * r].reshape(2, r) @ L.CB  # K and C, and T × their root blocks
            FF = cf[2 * r :] @ L.LR  # (−F, −T F_r)
            R_b = L.gbmv(L.mass_T, ddd, FF[:n])
            R_b = L.gbmv(bands[1, :nl].reshape(L.shape).T, dd, R_b)
            R_b = L.gbmv(bands[0, :nl].reshape(L.shape).T, d, R_b)
            roots = bands[:2, nl:].reshape(12, L.p)  # T K_r, then T C_r
            w = L.TMr @ ddd[n1] + FF[n:]
            w += _root_rows(roots, d[n1], dd[n1])
            f = w if L.identity else L.XT @ w  # on the parent joint, in its frame
            if self.shared:
                self.fsum[L.joint] += f
            else:
                self.fext[L.joint].vector = f
            kins.append(kin)
            R_bs.append(R_b)
        if self.shared:
            for j, f in self.fsum.items():
                self.fext[j].vector = f
        if derivatives:  # rnea's derivatives (for the Jacobian) give rnea's torque too
            pin.computeRNEADerivatives(self.model, self.dr, q, v, vdot, self.fext)
            tau_need = np.array(self.dr.tau)
        else:
            tau_need = np.array(pin.rnea(self.model, self.dr, q, v, vdot, self.fext))
        return tau_need, kins, R_bs, pre

    # -- the Jacobian

    def _dkin(self, L, kin, cd):
        """``∂kin/∂v̇`` (15 × nv: rows V_O, ω, Ā_O, α, g), ``∂q16/∂v̇`` (16 × nv) and ``J_b``.

        ``q = q* ⊕ cd Δv̇``, ``v = v* + cv Δv̇``: the twist and the spatial
        acceleration of b change through ``∂(v, a)/∂(q, v, v̇)`` (Pinocchio's
        kinematic derivatives), ``Ā_O = a_O + ω × V_O`` by the product rule, and
        gravity in b as b turns, ``δg = g × δθ`` with ``δθ = J_ω cd Δv̇``. Both
        are one product ``Q W`` with ``W = (dV, dω, da_O, dα, J)`` (18 × nv) and
        ``Q`` the constant pattern ``_Q0`` with the kinematics filled in.
        """
        nv = self.nv
        parts = self.pin.getJointAccelerationDerivatives(
            self.model, self.dk, L.joint, self.pin.LOCAL
        )  # ∂v/∂q, ∂a/∂q, ∂a/∂v, ∂a/∂v̇ (LOCAL; ∂v/∂v = ∂a/∂v̇ = J)
        Y = (np.concatenate(parts, axis=1) if nv > 1 else np.array(parts).T) @ self.mix
        if not L.identity:
            Y = L.X @ Y  # [dvel | dacc | J] in b
        W = Y.reshape(6, 3, nv).transpose(1, 0, 2).reshape(18, nv)
        Vx, Vy, Vz, wx, wy, wz = kin[:6]
        gx, gy, gz = cd * kin[12], cd * kin[13], cd * kin[14]
        sw = [-wz, wy, wz, -wx, -wy, wx]  # the nonzeros of skew(ω), −skew(V), skew(g)
        sV = [Vz, -Vy, -Vz, Vx, Vy, -Vx]
        sg = [-gz, gy, gz, -gx, -gy, gx]
        Q = _Q0.copy()
        Q.flat[_Q_IDX] = sw + sV + sw + sV + sg + [-x for x in sg] + [
            2 * wx, 2 * wy, 2 * wz, wy, wx, wz, wx, wz, wy]  # fmt: skip
        D = Q @ W
        return D[:15], D[15:], Y[:, 2 * nv :]

    def jacobian(self, ds, dds, pre, cd, cv) -> None:
        """Build and factorise the Jacobian at the iterate whose :meth:`residual` was
        the last evaluated, with ``derivatives`` (its ``pre``; the kinematic and RNEA
        derivatives, the root wrenches held in their joint frames, are in the data).

        ``∂R_b/∂v̇ = B`` (the beam residual through the motion coefficients),
        ``∂R_b/∂d̈ = S = M + cv C + cd K``; ``∂w/∂v̇ = W_a``, ``∂w/∂d̈ = W``;
        the robot's rows from ``computeRNEADerivatives`` with the wrenches held in
        their joint frames. Each ``S`` is factorised once and eliminated:
        ``A = ∂τ/∂v̇ − Σ J_bᵀ W_a + Σ J_bᵀ W S⁻¹ B`` on the free coordinates.
        """
        nv = self.nv
        dr = self.dr  # computeRNEADerivatives done by the residual
        if nv == 1:
            M, dv, dq = (np.asarray(x).reshape(1, 1) for x in (dr.M, dr.dtau_dv, dr.dtau_dq))
        else:
            M, dv, dq = dr.M, dr.dtau_dv, dr.dtau_dq
        A0 = np.where(self.upper, M, M.T) + cv * dv + cd * dq  # M holds its upper triangle
        F, all_free = self.free, self.all_free
        blocks, schur = [], 0.0
        for k, L in enumerate(self.links):
            r, n, nl, n1 = L.r, L.n, L.nl, L.node1
            d, dd = ds[L.name], dds[L.name]
            bands, cdir, dkin, Jb = pre[k]
            bands = bands[2:]  # S, then K and C along each ∂q16/∂v̇
            FD = cdir[2 * r :].T @ L.LR  # (nv, n + 6): −F, −T F_r along ∂q16/∂v̇
            dirs = bands[1:, :nl].reshape(2 * nv, n, L.ldab)
            B = np.empty((nv, n))
            for i in range(nv):
                B[i] = L.gbmv(dirs[nv + i].T, dd, L.gbmv(dirs[i].T, d, FD[i, :n].copy()))
            lu, piv, info = _dgbtrf(bands[0, :nl].reshape(L.shape).T, L.kl, L.kl, overwrite_ab=1)
            if info != 0:
                raise SimulationError(f"the step matrix of link {L.name!r} is singular", None)
            SiB, _ = _dgbtrs(lu, L.kl, L.kl, B.T, piv)
            W1 = bands[0, nl:].reshape(6, L.p)
            roots = (
                bands[1:, nl:].reshape(2, nv, 6, L.p) @ np.array([d[n1], dd[n1]])[:, None, :, None]
            )
            Wa = (roots[0, :, :, 0] + roots[1, :, :, 0] + FD[:, n:]).T  # (6, nv)
            A0 -= Jb.T @ Wa
            JW = Jb.T @ W1  # (nv, p): ∂τ/∂d̈ on the root node, up to sign
            schur = schur + JW @ SiB[n1]
            if all_free:
                blocks.append((JW, lu, piv, SiB, dkin))
            else:
                blocks.append((JW, lu, piv, SiB[:, F], dkin[:, F]))
        self.A = A = A0 + schur  # the robot's effective Jacobian, the beams eliminated
        if self.nF:
            AFF = A if all_free else A[self.FF]
            self.AFF_lu, self.AFF_piv, info = _dgetrf(AFF)
            if info != 0:
                raise SimulationError("the coupled Jacobian of the free joints is singular", None)
            # a few joints: the inverse itself (one small product per iteration in
            # place of a LAPACK call); it only steers the iterations, which stop on
            # the residual's own updates
            if self.nF <= SMALL_INVERSE:
                self.AFF_inv = _dgetrs(self.AFF_lu, self.AFF_piv, np.eye(self.nF))[0]
            else:
                self.AFF_inv = None
        self.A0F = None if all_free else A0[:, F]  # ∂τ_need/∂v̇_F at fixed d̈
        self.blocks = blocks
        self.jacobians += 1

    # -- one step

    def solve(self, q_n, U0, V0, cd, cv, base, vdot, ddds, tau, imposed, t_new, step):
        """Newton on ``(v̇_F, d̈)`` with ``q = q_n ⊕ (U0 + cd v̇)``, ``v = V0 + cv v̇``,
        ``(d, ḋ) = base + (cd, cv) d̈`` per link, ``base = [D0; DD0]`` (``cd = cv = 0``: the
        state is fixed).

        The iterations stop when the error left, estimated from the contraction
        ``θ`` of the last two updates as ``θ/(1 − θ) |Δ|`` (Hairer and Wanner,
        IV.8), or the update itself, is within ``tol`` of the accelerations'
        scale: the answer is the residual's root to ``tol`` whatever Jacobian
        drives the iterations. The Jacobian is kept from step to step (simplified
        Newton, as stiff integrators do, Hairer and Wanner IV.8) when every joint
        is free, and rebuilt at a step's first iterate when the last step contracted
        slower than
        ``THETA_REBUILD``, when ``(cd, cv)`` change, or when a step does not
        converge with the Jacobian held (the step is then retried with a fresh
        one before it fails); two residuals per step in practice. Returns
        ``(v̇, d̈, q, v, d, ḋ, τ, kins)``; the torques and kinematics at the
        converged state are the last evaluated ones carried through the last
        (tolerance-sized) update to first order.
        """
        self.iterations, self.nonfinite = 0, False
        start = vdot, ddds
        rebuild = self.stale or self.jac_key != (cd, cv)
        out = self._iterate(q_n, U0, V0, cd, cv, base, start, tau, imposed, rebuild)
        if out is None and not rebuild and not self.nonfinite:  # the Jacobian held was too old
            out = self._iterate(q_n, U0, V0, cd, cv, base, start, tau, imposed, True)
        if out is None:
            if step and self.nonfinite:
                raise SimulationError(f"the solution turned non-finite at t = {t_new:g} s", None)
            if step:
                raise SimulationError(
                    f"the coupled Newton iterations did not converge at t = {t_new:g} s "
                    f"(|Δv̇| = {self.last_size:.3g}); take a smaller dt"
                    + (
                        ", or check the controller's gains (a controller that drives the run "
                        "unstable stops the iterations too)"
                        if self.controlled
                        else ""
                    ),
                    None,
                )
            out = self.last_iterate
        return out

    def _iterate(self, q_n, U0, V0, cd, cv, base, start, tau, imposed, rebuild):
        """The Newton iterations of :meth:`solve` from ``start = (v̇, d̈)``; ``None``
        when they do not converge (the last iterate then in ``last_iterate``)."""
        pin, model = self.pin, self.model
        links, free, nF, tol, all_free = self.links, self.free, self.nF, self.tol, self.all_free
        vdot, ddds = start[0].copy(), dict(start[1])
        last_ratio = math.inf
        size, dvF = 0.0, None

        names = [L.name for L in links]
        slopes = np.array([[cd], [cv]])

        def state(vdot, ddds):
            q = pin.integrate(model, q_n, U0 + cd * vdot) if cd else q_n.copy()
            v = V0 + cv * vdot
            if imposed is not None:
                q, v = _impose(model, q, v, imposed[0], imposed[1], self.pres, pin)
            ds, dds = {}, {}
            for nm in names:
                ds[nm], dds[nm] = base[nm] + slopes * ddds[nm]
            return q, v, ds, dds

        converged = False
        evaluations = 0
        theta = 0.0
        while evaluations < self.max_it:
            q, v, ds, dds = state(vdot, ddds)
            derive = rebuild and evaluations == 0
            tau_need, kins, R_bs, pre = self.residual(q, v, vdot, ds, dds, ddds, derive, cd, cv)
            if derive:
                self.jacobian(ds, dds, pre, cd, cv)
                self.jac_key = (cd, cv)
            evaluations += 1
            rhs = tau - tau_need  # −R_r
            SiRs = []
            for k, L in enumerate(links):
                JW, lu, piv, _, _ = self.blocks[k]
                SiR, _ = _dgbtrs(lu, L.kl, L.kl, R_bs[k], piv)
                SiRs.append(SiR)
                rhs -= JW @ SiR[L.node1]
            scale = max(max(map(abs, vdot.tolist())), 1.0)
            if nF:
                r = rhs if all_free else rhs[free]
                inv = self.AFF_inv
                dvF = inv @ r if inv is not None else _dgetrs(self.AFF_lu, self.AFF_piv, r)[0]
                if all_free:
                    vdot += dvF
                else:
                    vdot[free] += dvF
                size = max(map(abs, dvF.tolist()))
            ratio = size / (tol * scale)
            deltas = []
            for k, L in enumerate(links):
                delta = -(SiRs[k] + self.blocks[k][3] @ dvF) if nF else -SiRs[k]
                deltas.append(delta)
                x = ddds[L.name] + delta
                ddds[L.name] = x
                a_scale = _amax(x) + scale * L.length + 9.81
                ratio = max(ratio, _amax(delta) / (tol * a_scale))
            if math.isfinite(last_ratio):
                theta = ratio / last_ratio  # (also on the last update: it marks the Jacobian)
            if ratio <= 1.0:
                converged = True
                break
            if not math.isfinite(ratio):  # the iterate is not finite: no step can follow
                self.nonfinite = True
                break
            if math.isfinite(last_ratio) and (
                (theta < 1.0 and theta / (1.0 - theta) * ratio <= 1.0)
                or (theta > 0.5 and ratio <= 1e3)  # stalled at round-off
            ):
                converged = True
                break
            last_ratio = ratio
        self.iterations += evaluations
        # keep the Jacobian while the iterations contract fast, with every joint free:
        # a prescribed joint's torque is carried through the last update by the
        # Jacobian's blocks (below), which must then be the step's own
        self.stale = not all_free or not converged or theta > THETA_REBUILD or evaluations > 2
        q, v, ds, dds = state(vdot, ddds)
        # the torques and kinematics at the converged state: the last evaluated ones
        # carried through the last update (linear in d̈; in v̇ to first order)
        if all_free:
            tau_full = tau.copy()  # a free joint's torque is the applied one
        else:
            tau_full = tau_need + (self.A0F @ dvF if nF else 0.0)
            for k, L in enumerate(links):
                tau_full -= self.blocks[k][0] @ deltas[k][L.node1]
            tau_full[free] = tau[free]
        kins = [np.array(kin) for kin in kins]
        if nF:
            for k in range(len(links)):
                kins[k] += self.blocks[k][4] @ dvF
        out = vdot, ddds, q, v, ds, dds, tau_full, kins
        if not converged:
            self.last_size, self.last_iterate = size, out
            return None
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
        if params and len(params) > 2:
            raise ValueError(
                "torques must be tau(t) or a controller tau(t, state); the callable takes "
                f"{len(params)} arguments"
            )
        return ("controller" if len(params) >= 2 else "time"), torques
    return "array", _torque_vector(
        torques, nv, "torques", ", a callable tau(t) or a controller tau(t, state)"
    )


def _torque_vector(value, nv: int, what, alternatives: str = "") -> np.ndarray:
    """``value`` as ``nv`` finite joint torques (N·m, N); errors name ``what``.

    Called once per step on a controller's output: the finiteness test is one
    sum, and ``what`` may be a callable giving the name only when one is needed.
    """
    if isinstance(value, np.ndarray) and value.shape == (nv,) and value.dtype == float:
        if math.isfinite(value.sum()):
            return value
    if callable(what):
        what = what()
    if value is None:
        raise ValueError(f"{what}: the torques are None (a callable that returns nothing?)")
    if np.asarray(value).dtype == bool:
        raise ValueError(f"{what} must be numbers, got the bools {value!r}")
    try:
        tau = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(
            f"{what} must be {nv} numbers (one per velocity of the robot's joints)"
            f"{alternatives}; got {value!r}"
        ) from None
    if tau.shape != (nv,):
        raise ValueError(
            f"{what} must be {nv} finite numbers (one per velocity of the robot's joints)"
            f"{alternatives}; got shape {tau.shape}"
        )
    if not math.isfinite(tau.sum()) and not np.isfinite(tau).all():
        raise ValueError(f"{what} must be finite; these are not finite: {tau.tolist()}")
    return tau


def _step_coefficients(h, am, af, gam, beta) -> np.ndarray:
    """``(3, 3)``: ``[U0; V0; a_c] = C @ [v_n; v̇_n; a_n]`` of one Arnold–Brüls step.

    With ``a_c = (α_f v̇_n − α_m a_n)/(1 − α_m)`` (so that ``a = ca v̇ + a_c``),
    ``q = q_n ⊕ (U0 + cd v̇)``, ``U0 = h v_n + h²((½ − β) a_n + β a_c)`` and
    ``v = V0 + cv v̇``, ``V0 = v_n + h((1 − γ) a_n + γ a_c)``; the beams use the same
    rows on ``(ḋ_n, d̈_n, a_n)`` with ``d_n`` added to the first.
    """
    e = np.array([0.0, af, -am]) / (1.0 - am)  # a_c
    return np.array([
        [h, 0.0, (0.5 - beta) * h * h] + h * h * beta * e,
        [1.0, 0.0, (1.0 - gam) * h] + h * gam * e,
        e,
    ])  # fmt: skip


def _alpha_coefficients(rho_inf: float):
    """Arnold–Brüls generalised-α: ``(α_m, α_f, γ, β)`` for spectral radius ``ρ∞``."""
    r = _checks.finite("rho_inf", rho_inf)
    if not 0.0 <= r <= 1.0:
        raise ValueError(f"rho_inf must lie in [0, 1], got {r!r}")
    am = (2.0 * r - 1.0) / (r + 1.0)
    af = r / (r + 1.0)
    g = 0.5 + af - am
    return am, af, g, 0.25 * (g + 0.5) ** 2


#: Most steps one coupled run may take (its outputs are kept in memory).
MAX_STEPS = 10**7
#: Contraction of the Newton iterations above which the next step rebuilds its
#: Jacobian (the simplified Newton of stiff integrators keeps it while the
#: iterations contract faster than this; Hairer and Wanner, IV.8).
THETA_REBUILD = 0.1
#: Free joints up to which the Newton step uses the explicit inverse of their
#: (small, dense) effective Jacobian.
SMALL_INVERSE = 8


def coupled_initial(initial, robot):
    """``(q0_v0 or None, links_initial)`` of a torque-driven run's ``initial``.

    ``initial`` is ``None``, ``"static"`` or ``"rest"`` (the links' start), a pair
    ``(q0, v0)``, or a dict with keys ``q``, ``v``, ``links``.
    """
    links_initial, robot_initial = "static", None
    if isinstance(initial, str):
        links_initial = initial
    elif isinstance(initial, dict):
        unknown = set(initial) - {"q", "v", "links"}
        if unknown:
            raise ValueError(f"initial has unknown keys {sorted(unknown)}; use q, v, links")
        if "q" in initial or "v" in initial:
            q0 = initial.get("q", pinocchio().neutral(robot.model))
            v0 = initial.get("v", np.zeros(robot.model.nv))
            for key, x in (("q", q0), ("v", v0)):
                try:
                    ok = np.all(np.isfinite(np.asarray(x, dtype=float)))
                except (TypeError, ValueError):
                    ok = False
                if not ok:
                    raise ValueError(f"initial['{key}'] must be finite numbers, got {x!r}")
            robot_initial = (q0, v0)
        links_initial = initial.get("links", "static")
    elif initial is not None:
        robot_initial = initial
    if links_initial not in ("static", "rest"):
        raise ValueError(
            f"initial must be 'static', 'rest', (q0, v0) or a dict with q, v, links; got "
            f"{initial!r}"
        )
    return robot_initial, links_initial


class CoupledIntegrator:
    """Step-wise two-way coupled run of a robot with flexible links.

    The stepping of ``simulate_robot(robot, torques=...)``, one step at a time,
    so that a controller of any form runs in the loop (as
    :class:`flexlink.Integrator` is for one beam): :meth:`step` takes the joint
    torques of the step (held over it), :attr:`state` is what a controller sees,
    :meth:`result` the run so far. A run step by step equals ``simulate_robot``
    with the same torques bit for bit.

    Parameters
    ----------
    robot : FlexibleRobot
    dt : float
        Time step, s.
    torques : array (nv,), callable ``tau(t)`` or controller ``tau(t, state)``, optional
        The torque source :meth:`step` uses when called without torques; it
        also gives the torque at t = 0 for the initial accelerations (zero
        without it).
    trajectory : JointTrajectory, optional
        The motion of the prescribed joints (every joint not in ``free``).
    free : sequence of str, optional
        The joints driven by torques (default: all, or none with a trajectory).
    initial : "static", "rest", (q0, v0) or dict with q, v, links
        As for ``simulate_robot``'s torque-driven run.
    rho_inf : float
        Spectral radius of the generalised-α (1: average acceleration).
    output_every : int
        Record every this many steps; :meth:`result` adds the current state
        when it was not recorded.
    tol, max_iterations
        Newton tolerance (relative to the accelerations' scale) and iteration cap.

    Attributes
    ----------
    t : float
        Time of the current state, s.
    q, v, a : ndarray
        The robot's configuration, velocity and acceleration at ``t``.
    d, d_dot, d_ddot : dict name -> ndarray
        Each flexible link's deformation, rate and acceleration at ``t``.
    tau : ndarray (nv,)
        The torques of the last step: applied (free joints), needed (prescribed).
    n_steps : int
    status : {"running", "failed"}
        A step that fails without changing the state (Newton iterations that do
        not converge, a controller that raises, bad torques) raises and may be
        tried again, with a smaller ``dt`` or other torques; a solution that
        turns non-finite ends the run (``"failed"``).
    """

    def __init__(
        self,
        robot,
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
    ) -> None:
        from .motion import PinocchioMotion
        from .robot import check_robot
        from .simulate import _frozen_downstream, _with_tip_body

        check_robot(robot)
        pin = self._pin = pinocchio()
        self.robot = robot
        model = self._model = robot.model
        nq, nv = model.nq, model.nv
        self.dt = _checks.positive("dt", dt)
        if isinstance(free, str):
            free = [free]
        if free is not None and not isinstance(free, list | tuple):
            raise ValueError(f"free must be a joint name or a list of joint names, got {free!r}")
        if isinstance(output_every, bool) or not (
            isinstance(output_every, int | np.integer) and output_every >= 1
        ):
            raise ValueError(f"output_every must be a positive integer, got {output_every!r}")
        self.output_every = int(output_every)
        tol = _checks.positive("tol", tol)
        if tol >= 1e-2:
            raise ValueError(
                f"tol is relative to the accelerations' scale: give tol < 0.01, got {tol!r}"
            )
        if isinstance(max_iterations, bool) or not (
            isinstance(max_iterations, int | np.integer) and max_iterations >= 2
        ):
            raise ValueError(
                "max_iterations must be an integer >= 2 (the stop estimates the contraction "
                f"of two updates), got {max_iterations!r}"
            )
        if trajectory is not None and not callable(getattr(trajectory, "evaluate", None)):
            raise ValueError(
                "trajectory must be a fl.JointTrajectory (for the prescribed joints), got "
                f"{type(trajectory).__name__}"
            )
        self._kind, self._tau_src = (
            (None, None) if torques is None else _kinds_of_torque(torques, nv)
        )
        robot_initial, links_initial = coupled_initial(initial, robot)
        # free and prescribed velocity indices
        names = list(model.names)
        if free is None:
            free_idx = list(range(nv)) if trajectory is None else []
        else:
            free_idx = []
            for jn in free:
                if not isinstance(jn, str) or jn not in names or names.index(jn) == 0:
                    raise ValueError(
                        f"free names a joint {jn!r} that the model {model.name!r} does not "
                        f"have; its joints are {names[1:]}"
                    )
                j = model.joints[names.index(jn)]
                free_idx += list(range(j.idx_v, j.idx_v + j.nv))
        free_idx = np.array(sorted(set(free_idx)), dtype=int)  # a name given twice is one
        pres_idx = np.array([k for k in range(nv) if k not in set(free_idx.tolist())], dtype=int)
        if pres_idx.size and trajectory is None:
            raise ValueError("prescribed joints need a trajectory (give trajectory=, or free=None)")
        self._trajectory, self._pres_idx = trajectory, pres_idx
        # initial robot state
        if trajectory is not None:
            q0, v0, a0_traj = (np.asarray(x, dtype=float) for x in trajectory.evaluate(0.0))
        else:
            q0, v0, a0_traj = np.asarray(pin.neutral(model)), np.zeros(nv), np.zeros(nv)
        if robot_initial is not None:
            try:
                q0, v0 = (np.asarray(x, dtype=float) for x in robot_initial)
            except (TypeError, ValueError):
                raise ValueError(
                    "initial must be a pair (q0, v0) of the robot's configuration"
                ) from None
            if q0.shape != (nq,) or v0.shape != (nv,):
                raise ValueError(
                    f"initial (q0, v0) must have shapes ({nq},), ({nv},); got {q0.shape}, "
                    f"{v0.shape}"
                )
            if not (np.all(np.isfinite(q0)) and np.all(np.isfinite(v0))):
                raise ValueError(
                    f"initial q0 and v0 must be finite, got {q0.tolist()}, {v0.tolist()}"
                )
        # the links: motions evaluated at (q, v, v̇) by state_at
        links = []
        for lk in robot.links:
            body, frozen = _frozen_downstream(robot, lk, q0)
            bm = _with_tip_body(lk, body) if frozen else lk.model
            motion = PinocchioMotion(model, lk.frame, lambda t: (q0, v0, np.zeros(nv)),
                                     root_placement=lk.root_placement)  # fmt: skip
            links.append(_Link(robot, lk, bm, motion))
        self._links = links
        self.rho_inf = rho_inf
        self._am, self._af, self._gam, self._beta = _alpha_coefficients(rho_inf)
        self._ca = (1.0 - self._af) / (1.0 - self._am)  # ∂a_{n+1}/∂(acceleration_{n+1})
        self._stepper = _Stepper(robot, links, free_idx, pres_idx, tol, max_iterations)
        self._stepper.controlled = self._kind == "controller"
        self._h_coef = None
        # initial beam states and accelerations: consistent with the robot at t = 0
        ds = {L.name: np.zeros(L.n) for L in links}
        dds = {L.name: np.zeros(L.n) for L in links}
        ddds = {L.name: np.zeros(L.n) for L in links}
        if links_initial == "static":
            from ..motion import state_from_kinematics

            for L in links:
                kin = L.motion.state_at(q0, v0, a0_traj)
                ds[L.name] = L.model.static(state_from_kinematics(kin))
        self.t, self.n_steps, self.status, self._on_grid = 0.0, 0, "running", True
        self._message = ""
        self.q, self.v, self.d, self.d_dot = q0.copy(), v0.copy(), ds, dds
        if self._kind is None:
            tau = np.zeros(nv)
        else:
            try:
                tau = self._source_torque(0.0)
            except ValueError:
                raise
            except Exception as exc:
                raise ValueError(
                    f"the torques callable raised at t = 0 s: {type(exc).__name__}: {exc}"
                ) from exc
        # the initial accelerations: one coupled solve with the state fixed (cd = cv = 0)
        with single_thread():
            vdot, ddds, q, v, ds, dds, tau_full, kins = self._stepper.solve(
                self.q, None, self.v, 0.0, 0.0,
                {nm: np.array([ds[nm], dds[nm]]) for nm in ds},
                a0_traj.copy(), ddds, tau, None, 0.0, False,
            )  # fmt: skip
        self.q, self.v, self.a, self.d, self.d_dot, self.d_ddot = q, v, vdot, ds, dds, ddds
        self.tau = tau_full
        self._a_r = vdot.copy()
        self._a_b = {k: x.copy() for k, x in ddds.items()}
        self._out = {"t": [], "q": [], "v": [], "a": [], "tau": []}
        self._out_d = {L.name: [] for L in links}
        self._out_kin = {L.name: [] for L in links}
        self._record(kins)

    # -------------------------------------------------------------- state
    @property
    def state(self) -> RobotState:
        """What a controller sees now: time, joints, each link's deformation and rate."""
        return self._state_at(self.t)

    def _state_at(self, t: float) -> RobotState:
        return RobotState(t, self.q.copy(), self.v.copy(), dict(self.d), dict(self.d_dot),
                          {lk.name: lk.model for lk in self._links})  # fmt: skip

    def _source_torque(self, t: float) -> np.ndarray:
        kind, src, nv = self._kind, self._tau_src, self._model.nv
        if kind == "array":
            tau = src
        elif kind == "time":
            tau = src(t)
        else:
            tau = src(t, self._state_at(t))
        return _torque_vector(tau, nv, lambda: f"torques at t = {t:g} s")

    def _record(self, kins, out=None, out_d=None, out_kin=None) -> None:
        """Append the current state (and the links' kinematics ``kins``) to the outputs."""
        out = self._out if out is None else out
        out_d = self._out_d if out_d is None else out_d
        out_kin = self._out_kin if out_kin is None else out_kin
        for key, val in (("t", self.t), ("q", self.q), ("v", self.v), ("a", self.a),
                         ("tau", self.tau)):  # fmt: skip
            out[key].append(val)
        for j, L in enumerate(self._links):
            nm = L.name
            out_d[nm].append([self.d[nm], self.d_dot[nm], self.d_ddot[nm]])
            out_kin[nm].append(kins[j])

    # -------------------------------------------------------------- stepping
    def step(self, torques=None, *, dt: float | None = None):
        """Advance one step under ``torques`` (nv,), held over the step.

        Without ``torques`` the source given at construction gives them (a
        controller sees the state at the step's start). ``dt`` shortens (or
        changes) this step. Raises :class:`~flexlink.SimulationError` when the
        Newton iterations fail (the state stays at the step's start, the run so
        far in :meth:`result`); a bad torque vector raises ``ValueError`` and
        leaves the integrator as it was.
        """
        with single_thread(), np.errstate(over="ignore", invalid="ignore"):
            return self._step(torques, dt, None)

    def _check_running(self) -> None:
        if self.status != "running":
            raise ValueError(
                f"the integrator {self.status} at t = {self.t:g} s ({self._message}); "
                "result() holds the run so far"
            )

    def _step(self, torques, dt, _t_new):
        """:meth:`step` inside the caller's single-thread and errstate blocks."""
        self._check_running()
        grid = (self.n_steps + 1) * self.dt
        if _t_new is not None:
            t_new = _t_new
        elif dt is not None:
            t_new = self.t + _checks.positive("dt", dt)
        else:
            t_new = grid if self._on_grid else self.t + self.dt
        # on the grid the step is dt itself (t_new − t carries round-off that would
        # change the coefficients, and with them the Jacobian held, at each step)
        on_grid = self._on_grid and t_new == grid
        h = self.dt if on_grid else t_new - self.t
        if not t_new > self.t:
            raise ValueError(
                f"dt = {dt!r} does not move the time t = {self.t!r} s (below its resolution)"
            )
        if torques is None:
            if self._kind is None:
                raise ValueError(
                    "step() needs the step's torques: give step(torques) or torques= when "
                    "building the integrator"
                )
            try:
                tau = self._source_torque(t_new)  # zero-order hold of the controller
            except ValueError:
                raise
            except Exception as exc:
                raise SimulationError(
                    f"the controller raised at t = {t_new:g} s: {type(exc).__name__}: {exc}",
                    None,
                ) from exc
        else:
            tau = _torque_vector(torques, self._model.nv, lambda: f"torques at t = {t_new:g} s")
        try:
            kins = self._advance(tau, h, t_new)
        except SimulationError as exc:
            # the state is still the step's start: the step may be tried again (smaller
            # dt, other torques), unless the solution turned non-finite
            self._message = str(exc)
            if self._stepper.nonfinite:
                self.status = "failed"
            raise
        self._on_grid, self._message = on_grid, ""
        self.n_steps += 1
        if self.n_steps % self.output_every == 0:
            self._record(kins)
        else:
            self._last_kins = kins
        return self

    def _advance(self, tau, hk, t_new):
        links, am, af, gam, beta, ca = (self._links, self._am, self._af, self._gam, self._beta,
                                        self._ca)  # fmt: skip
        # Arnold–Brüls: a = ca x + a_c for the new accelerations x, and the positions
        # and rates affine in x (U0, V0, [D0; DD0] with slopes cd, cv)
        if hk != self._h_coef:
            self._h_coef, self._coef = hk, _step_coefficients(hk, am, af, gam, beta)
            self._cd, self._cv = hk * hk * beta * ca, hk * gam * ca
        coef, cd, cv = self._coef, self._cd, self._cv
        q, v, vdot, ds, dds, ddds = self.q, self.v, self.a, self.d, self.d_dot, self.d_ddot
        U0, V0, a_c = coef @ np.array([v, vdot, self._a_r])
        base, ab_c = {}, {}  # per link [D0; DD0] (2, n) and its a_c
        for L in links:
            nm = L.name
            x = coef @ np.array([dds[nm], ddds[nm], self._a_b[nm]])
            x[0] += ds[nm]
            base[nm], ab_c[nm] = x[:2], x[2]
        guess, imposed = vdot, None
        pres_idx = self._pres_idx
        if pres_idx.size:  # prescribed joints follow the trajectory exactly
            qt, vt, at = self._trajectory.evaluate(t_new)
            guess = vdot.copy()
            guess[pres_idx] = np.asarray(at)[pres_idx]
            imposed = (np.asarray(qt, dtype=float), np.asarray(vt, dtype=float))
        vdot, ddds, q, v, ds, dds, tau_full, kins = self._stepper.solve(
            q, U0, V0, cd, cv, base, guess, ddds, tau, imposed, t_new, True
        )
        self._a_r = ca * vdot + a_c
        self._a_b = {nm: ca * ddds[nm] + ab_c[nm] for nm in ab_c}
        self.t, self.q, self.v, self.a = t_new, q, v, vdot
        self.d, self.d_dot, self.d_ddot, self.tau = ds, dds, ddds, tau_full
        return kins

    def advance(self, t: float):
        """Step with the torque source to time ``t``, the last step shortened to land on it."""
        t = _checks.finite("t", t)
        self._check_running()
        if (t - self.t) / self.dt > MAX_STEPS:
            raise ValueError(
                f"advance(t): t = {t:g} s is more than {MAX_STEPS:.0e} steps of dt = "
                f"{self.dt:g} s away"
            )
        if t < self.t - 1e-9 * self.dt:
            raise ValueError(
                f"advance(t): t = {t:g} s is before the integrator's time {self.t:g} s; "
                "it steps forward only"
            )
        with single_thread(), np.errstate(over="ignore", invalid="ignore"):
            while self.status == "running" and self.t < t - 1e-9 * self.dt:
                nxt = (self.n_steps + 1) * self.dt if self._on_grid else self.t + self.dt
                self._step(None, None, t if nxt >= t - 1e-9 * self.dt else nxt)
        return self

    # -------------------------------------------------------------- output
    def result(self, status: str | None = None, message: str = ""):
        """The run so far as a :class:`~flexlink.engine.simulate.RobotResult`."""
        from ..analysis.reactions import root_wrench
        from .simulate import RobotResult
        from .torques import rigid_model

        pin, model, robot = self._pin, self._model, self.robot
        out = self._out
        out_d, out_kin = self._out_d, self._out_kin
        if out["t"][-1] != self.t:  # the last step when output_every skipped it: on copies
            out = {k: list(x) for k, x in out.items()}
            out_d = {k: list(x) for k, x in out_d.items()}
            out_kin = {k: list(x) for k, x in out_kin.items()}
            self._record(self._last_kins, out, out_d, out_kin)
        status = status or self.status  # "running": it may be stepped on
        message = message or self._message
        T = np.array(out["t"])
        data = model.createData()
        responses = {}
        for L in self._links:
            arr = np.array(out_d[L.name])  # (m, 3, n)
            placements = np.stack([_placement(model, data, L, qk, pin) for qk in out["q"]])
            responses[L.name] = Response(
                model=L.model, t=T, d=arr[:, 0], d_dot=arr[:, 1], d_ddot=arr[:, 2],
                kinematics=np.array(out_kin[L.name]).reshape(-1, 5, 3), status=status,
                message=message,
                info={"motion": {"type": "coupled", "robot": robot.name}, "dt": self.dt,
                      "t_end": float(T[-1]), "steps": len(T) - 1, "rho_inf": self.rho_inf},
                placements=placements,
            )  # fmt: skip
        Q, V, A = np.array(out["q"]), np.array(out["v"]), np.array(out["a"])
        wrenches = {}
        for name, r in responses.items():
            wrenches[name] = root_wrench(r.model, r.kinematics, r.d, r.d_dot, r.d_ddot).vector
        rmodel = rigid_model(robot)
        rdata = rmodel.createData()
        tau_rigid = np.array([pin.rnea(rmodel, rdata, Q[k], V[k], A[k]) for k in range(len(T))])
        result = RobotResult(robot, T, Q, V, A, responses, np.array(out["tau"]), tau_rigid,
                             wrenches, notes=["two-way coupled, torque-driven run"])  # fmt: skip
        result.status, result.message = status, message
        return result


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
):
    """Torque-driven run of a robot with flexible links (see the module docstring):
    a :class:`CoupledIntegrator` stepped to ``t_end``.

    Returns a :class:`~flexlink.engine.simulate.RobotResult` whose ``torques``
    are the joint torques applied (free joints) and needed (prescribed ones).
    """
    h, t_end, n_steps = _checks.step_count(dt, t_end, MAX_STEPS, " for a coupled run")
    if torques is None:
        raise ValueError("torques is required for a coupled run")
    integ = CoupledIntegrator(robot, h, torques=torques, trajectory=trajectory, free=free,
                              initial=initial, rho_inf=rho_inf, output_every=output_every,
                              tol=tol, max_iterations=max_iterations)  # fmt: skip
    status, message, error = "completed", "", None
    try:
        with single_thread(), np.errstate(over="ignore", invalid="ignore"):
            for k in range(1, n_steps + 1):
                integ._step(None, None, t_end if k == n_steps else k * h)
    except (SimulationError, ValueError) as exc:
        status, message, error = "failed", str(exc), exc
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted by the user at t = {integ.t:g} s"
        warnings.warn(f"coupled run {message}; the result holds what was computed", stacklevel=2)
    result = integ.result(status, message)
    if error is not None:
        raise SimulationError(
            f"{message}. The result up to t = {result.t[-1]:g} s is in err.response", result
        ) from None
    return result


def _placement(model, data, L, q, pin):
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[L.frame_id].homogeneous @ L.link.root_placement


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
