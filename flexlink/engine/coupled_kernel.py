"""The arithmetic of one coupled step: the link blocks, the residual, the Jacobian and the
Newton iterations with the beams eliminated (no time, no status).

The unknowns of a step are the free joints' accelerations ``v̇_F`` and every
link's ``d̈``. One residual evaluation:

1. the tips of the carrying links, ``e = E(d)``, ``ė``, ``ë``
   (:class:`~.augmented.TipMap`), complete the augmented configuration;
2. Pinocchio's forward kinematics of the augmented model give each link's
   root twist and acceleration (in ``b``: ``V_O``, ``ω``, ``Ā_O``, ``α``, ``g``);
3. each beam's rows ``M d̈ + C ḋ + K d − F`` (the model's components, one batched
   band product of ``[d, ḋ]`` through every component used) and its wrench on
   the support by momentum balance of the same kinetic energy
   (:class:`~flexlink.analysis.momentum.BeamInertia`, from the same products);
4. ``rnea`` of the augmented model with the wrenches as external forces gives
   the robot's torques and the tips' generalised forces ``τ_e``, which load the
   carrying beams as ``G(d)ᵀ τ_e``.

The Jacobian couples each banded beam block to an interface ``u`` of a few
unknowns (the free joints' accelerations and the carrying tips' ``ë``) and to
its own wrench (6 numbers): each beam is eliminated by a Schur complement,
the links downstream first, leaving one small dense system in ``u`` (a few
banded solves and one small dense solve per iteration; never one dense matrix).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import lapack

from ..fe import banded as bd
from ..transient.response import SimulationError
from ._pin import pinocchio
from .link_block import LinkBlock, wrench_derivatives, wrench_of
from .topology import joint_depth, joint_holding

__all__ = ["CoupledKernel", "LinkBlock", "impose", "step_coefficients", "wrench_of"]

_dgbtrf, _dgbtrs = lapack.dgbtrf, lapack.dgbtrs
_dgetrf, _dgetrs = lapack.dgetrf, lapack.dgetrs


def _q_pattern():
    """The constant part of ``Q`` (31 × 18) in :meth:`CoupledKernel._dkin` and the flat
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


class CoupledKernel:
    """The coupled residual, its Jacobian and the Newton iterations of one step.

    Everything per link is precomputed (:class:`LinkBlock`); two ``pin.Data`` of
    the augmented model are reused: one for the kinematics (and their
    derivatives), one for ``rnea`` (and its derivatives) with the links'
    wrenches as external forces kept in one ``StdVec_Force`` updated in place.
    The Jacobian is built at a step's first iterate and held over the following steps
    while the iterations contract fast; after a slow two-way step its
    configuration-dependent parts are refreshed (:meth:`refresh`) on the held beam blocks.
    """

    def __init__(self, aug, links, free_idx, pres_idx, tol, max_it) -> None:
        pin = pinocchio()
        from . import compiled  # numba, the engine extra: imported with the first kernel

        self.pin, self.aug = pin, aug
        self.model = model = aug.model
        self.nv_aug = model.nv
        self.robot_v, self.robot_q = aug.robot_v, aug.robot_q
        self.nv = aug.robot_v.size
        # without tip joints the augmented model's coordinates are the robot's, in order
        self.plain = bool(
            model.nq == aug.robot_q.size and model.nv == aug.robot_v.size
            and np.array_equal(aug.robot_q, np.arange(model.nq))
            and np.array_equal(aug.robot_v, np.arange(model.nv))
        )  # fmt: skip
        self.dk, self.dr = model.createData(), model.createData()
        self.dm = model.createData()  # the mass matrix of a refresh (crba)
        self.fext = pin.StdVec_Force()
        for _ in range(model.njoints):
            self.fext.append(pin.Force.Zero())
        self.links = links
        # each link's residual in one compiled pass (numba: engine/compiled.py)
        self.fn = compiled
        self.compiled = [compiled.LinkData(L) for L in links]
        # the links downstream first (for the elimination), and who carries whom
        depth = {L.name: joint_depth(model, L.joint) for L in links}
        self.order = sorted(range(len(links)), key=lambda k: -depth[links[k].name])
        self.joints = sorted({L.joint for L in links})
        self.shared = len(self.joints) < len(links)
        self.fsum = {j: np.zeros(6) for j in self.joints}
        self.g_o = np.array(model.gravity.linear)
        self.free, self.pres = free_idx, pres_idx  # robot velocity indices
        self.nF = free_idx.size
        self.all_free = self.nF == self.nv
        self.carriers = [k for k, L in enumerate(links) if L.tip is not None]
        # the interface u: the free joints' accelerations, then each carrier's tip ë
        self.u_aug = np.concatenate(
            [aug.robot_v[free_idx]] + [links[k].tip_v for k in self.carriers]
        ).astype(int)
        self.N = self.u_aug.size
        self.tol, self.max_it = tol, max_it
        self.upper = np.triu(np.ones((model.nv, model.nv), dtype=bool))
        self.key = None
        self.jac_key = None
        self.stale = True
        self.controlled = False
        self.iterations = self.jacobians = self.refreshes = 0
        self.aged = False  # the held Jacobian is to be refreshed at the next step (refresh)
        self._wait = self._backoff = 0  # steps before a refresh may come again (_age)
        self.nonfinite = False
        self.wrenches = {}  # each link's own wrench on its support at the last residual
        self.light = []  # free joints with little inertia of their own (see jacobian)

    # ------------------------------------------------------------------ state
    def assemble(self, q, v, a, tips):
        """The augmented ``(q, v, a)`` of the robot's and the tips' ``(e, ė, ë)``."""
        if self.plain:  # no tip joints: the augmented model is the robot's
            return q, v, a
        qa = np.zeros(self.model.nq)
        va, aa = np.zeros(self.nv_aug), np.zeros(self.nv_aug)
        qa[self.robot_q], va[self.robot_v], aa[self.robot_v] = q, v, a
        for k, (e, ed, edd, _) in tips.items():
            sl = self.links[k].tip_v  # the tip joints have nq = nv = 1
            qa[sl], va[sl], aa[sl] = e, ed, edd
        return qa, va, aa

    def _kinematics(self, L):
        """The 15 kinematics numbers ``(V_O, ω, Ā_O, α, g)`` of link ``L``'s root in ``b``."""
        dk, j = self.dk, L.joint
        out = np.empty(15)
        self.fn.root_kinematics(dk.v[j].vector, dk.a[j].vector, dk.oMi[j].rotation, self.g_o,
                                L.X, L.R_jb, L.identity, out)  # fmt: skip
        return out

    # ------------------------------------------------------------------ residual
    def kinematics(self, q, v, vdot, ds, dds, ddds) -> list:
        """Each link's 15 kinematics numbers at a state (forward kinematics only)."""
        tips = {}
        for k in self.carriers:
            L = self.links[k]
            tips[k] = L.tip.evaluate(ds[L.name], dds[L.name], ddds[L.name])
        qa, va, aa = self.assemble(q, v, vdot, tips)
        self.pin.forwardKinematics(self.model, self.dk, qa, va, aa)
        return [self._kinematics(L) for L in self.links]

    def residual(self, q, v, vdot, ds, dds, ddds, derivatives=False, cd=0.0, cv=0.0,
                 need_rows=True, kinematic=False):  # fmt: skip
        """The residuals at one iterate.

        Returns ``(τ_need, τ_aug, kins, R_b, pre)``: the robot's needed torques
        (its residual is ``τ_need − τ``), the augmented model's generalised forces,
        each link's kinematics (15 numbers) and beam residual (the tip's load
        ``G ᵀ τ_e`` included; None without ``need_rows``: the torques and the wrenches
        only), and with ``derivatives`` what :meth:`jacobian` needs. ``kinematic``
        (without ``derivatives``) also evaluates the kinematic derivatives and the mass
        matrix there, what :meth:`refresh` reads.
        """
        pin = self.pin
        links = self.links
        tips = {}
        for k in self.carriers:
            L = links[k]
            tips[k] = L.tip.evaluate(ds[L.name], dds[L.name], ddds[L.name])
        qa, va, aa = self.assemble(q, v, vdot, tips)
        if derivatives:
            self._mix(cd, cv)
            pin.computeForwardKinematicsDerivatives(self.model, self.dk, qa, va, aa)
        elif kinematic:
            self._mix(cd, cv)
            pin.computeForwardKinematicsDerivatives(self.model, self.dk, qa, va, aa)
            pin.crba(self.model, self.dm, qa)
        else:
            pin.forwardKinematics(self.model, self.dk, qa, va, aa)
        if self.shared:
            for f in self.fsum.values():
                f[:] = 0.0
        kins, R_bs, pre = [], [], []
        for L, fast in zip(links, self.compiled, strict=True):
            kin = self._kinematics(L)
            if not derivatives:
                R_b, wrench = fast.residual(kin, ds[L.name], dds[L.name], ddds[L.name], need_rows)
                if L.modal is not None and need_rows:
                    Um, Dm = L.modal
                    R_b += Um @ (Dm * (dds[L.name] @ Um))
                self._load_support(L, wrench)
                kins.append(kin)
                R_bs.append(R_b)
                continue
            wx, wy, wz = kin[3], kin[4], kin[5]
            A = kin[6:9] - kin[12:15]
            q16 = np.array([1.0, wx, wy, wz, kin[9], kin[10], kin[11], wx * wx, wy * wy,
                            wz * wz, wx * wy, wx * wz, wy * wz, A[0], A[1], A[2]])  # fmt: skip
            d, dd, ddd = ds[L.name], dds[L.name], ddds[L.name]
            if not need_rows:
                wrench, _ = wrench_of(L, kin, d, dd, ddd)
                if L.fore is not None:
                    wrench[3:6] += L.fore.evaluate(kin[3:6], kin[9:12], d, dd, ddd)[1]
                self._load_support(L, wrench)
                kins.append(kin)
                R_bs.append(None)
                continue
            coef = L.coef_map @ q16  # K's then C's coefficients of the used components
            nu = L.kmap.shape[0]
            if L.damping is not None:
                a_R, b_R = L.damping
                coef[nu] += a_R  # C += a M + b K_e
                coef[nu + L.elastic] += b_R
            bands = coef.reshape(2, nu) @ L.flat  # K and C, banded (2, n ldab)
            R_b = bd.gbmv(L.mass_t, ddd, L.kl, L.ku, y=-(q16 @ L.load_rows), beta=1.0)
            R_b = bd.gbmv(bands[0].reshape(L.n, L.ldab).T, d, L.kl, L.ku, y=R_b, beta=1.0)
            R_b = bd.gbmv(bands[1].reshape(L.n, L.ldab).T, dd, L.kl, L.ku, y=R_b, beta=1.0)
            if L.hinge_ct is not None:  # a hinged root's dampers
                R_b = bd.gbmv(L.hinge_ct, dd, L.kl, L.ku, y=R_b, beta=1.0)
            if L.modal is not None:
                Um, Dm = L.modal
                R_b += Um @ (Dm * (dd @ Um))
            wrench, parts = wrench_of(L, kin, d, dd, ddd)
            fparts = None
            if L.fore is not None:
                rows, moment, fparts = L.fore.evaluate(kin[3:6], kin[9:12], d, dd, ddd)
                R_b = R_b + rows + L.quartic.gradient(d)
                wrench[3:6] += moment
            self._load_support(L, wrench)
            kins.append(kin)
            R_bs.append(R_b)
            if derivatives:
                Y = L.products(d, dd)  # (n, n_used, 2): A_c d, A_c ḋ per used component
                pre.append((Y, q16, coef[:nu], coef[nu:], parts, fparts))
        if self.shared:
            for j, f in self.fsum.items():
                self.fext[j].vector = f
        if derivatives:
            pin.computeRNEADerivatives(self.model, self.dr, qa, va, aa, self.fext)
            tau_aug = np.array(self.dr.tau)
        else:
            tau_aug = np.array(pin.rnea(self.model, self.dr, qa, va, aa, self.fext))
        for k in self.carriers if need_rows else ():  # the downstream load the tip supplies: Gᵀτ_e
            R_bs[k] = R_bs[k] + tips[k][3].T @ tau_aug[links[k].tip_v]
        tau_need = tau_aug[self.robot_v]
        if derivatives:
            self._tips = tips
        return tau_need, tau_aug, kins, R_bs, pre

    def _mix(self, cd, cv) -> None:
        """``[dvel | dacc | J]`` from Pinocchio's ``[∂v/∂q, ∂a/∂q, ∂a/∂v, J]`` at ``(cd, cv)``."""
        if self.key != (cd, cv):
            mm = np.array([[cd, 0.0, 0.0], [0.0, cd, 0.0], [0.0, cv, 0.0], [cv, 1.0, 1.0]])
            self.mix, self.key = np.kron(mm, np.eye(self.nv_aug)), (cd, cv)

    def _load_support(self, L, wrench: np.ndarray) -> None:
        """Keep link ``L``'s wrench on its support (in ``b``) and put it on the
        augmented model's joint as an external force (summed where links share one)."""
        self.wrenches[L.name] = wrench
        f = wrench if L.identity else L.XT @ wrench
        if self.shared:
            self.fsum[L.joint] += f
        else:
            self.fext[L.joint].vector = f

    def root_wrench(self, name: str) -> np.ndarray:
        """``[f, n]`` at link ``name``'s root in ``b`` at the last residual: the beam's own
        wrench and, for a link whose tip carries part of the robot, the load that part
        puts on the tip, moved to the root (a force/torque sensor between support and beam)."""
        k = next(i for i, L in enumerate(self.links) if L.name == name)
        L, w = self.links[k], self.wrenches[name].copy()
        if L.tip is not None:
            dk = self.dk
            tip_joint = joint_holding(self.model, int(L.tip_v[0]))
            oMb = dk.oMi[L.joint] * self.aug.jMb[name]
            bMi = oMb.inverse() * dk.oMi[tip_joint]
            f_tip = self.dr.f[tip_joint]  # what the tip exerts on what it carries
            w -= bMi.act(f_tip).vector
        return w

    # ------------------------------------------------------------------ Jacobian
    def _dkin(self, L, kin, cd):
        """``∂kin/∂a_aug`` (15 × nv_aug), ``∂q16/∂a_aug`` (16 × nv_aug) and ``J_b`` (6 × nv_aug).

        ``q = q* ⊕ cd Δa``, ``v = v* + cv Δa``: the twist and the spatial
        acceleration of b change through ``∂(v, a)/∂(q, v, a)`` (Pinocchio's
        kinematic derivatives), ``Ā_O = a_O + ω × V_O`` by the product rule, and
        gravity in b as b turns, ``δg = g × δθ`` with ``δθ = J_ω cd Δa``.
        """
        nv = self.nv_aug
        parts = self.pin.getJointAccelerationDerivatives(
            self.model, self.dk, L.joint, self.pin.LOCAL
        )
        Y = (np.concatenate(parts, axis=1) if nv > 1 else np.array(parts).T) @ self.mix
        if not L.identity:
            Y = L.X @ Y
        W = Y.reshape(6, 3, nv).transpose(1, 0, 2).reshape(18, nv)
        Vx, Vy, Vz, wx, wy, wz = kin[:6]
        gx, gy, gz = cd * kin[12], cd * kin[13], cd * kin[14]
        sw = [-wz, wy, wz, -wx, -wy, wx]
        sV = [Vz, -Vy, -Vz, Vx, Vy, -Vx]
        sg = [-gz, gy, gz, -gx, -gy, gx]
        Q = _Q0.copy()
        Q.flat[_Q_IDX] = sw + sV + sw + sV + sg + [-x for x in sg] + [
            2 * wx, 2 * wy, 2 * wz, wy, wx, wz, wx, wz, wy]  # fmt: skip
        D = Q @ W
        return D[:15], D[15:], Y[:, 2 * nv :]

    def jacobian(self, ds, dds, ddds, kins, pre, cd, cv, eliminate=True) -> None:
        """Build and factorise the Jacobian at the iterate whose :meth:`residual` was
        the last evaluated, with ``derivatives``.

        Per link ``k``: the step matrix ``S_k = M + cv C + cd K`` (with the tip's
        geometric term from ``∂Gᵀ/∂d τ_e``), banded; ``Z_k = ∂R_b/∂u`` through its
        root's kinematics and, for a carrier, through ``τ_e``; ``W_k = ∂w/∂d̈``
        (6 × n, with the ``cd``, ``cv`` parts of its first-order terms). The links
        downstream are eliminated first; what is left is the dense system in ``u``:
        the free robot rows and the carriers' ``ë = G d̈`` rows.

        ``light`` lists the free joints whose effective inertia (this matrix's diagonal)
        lies more than :data:`LIGHT_RATIO` times below their own (the robot rows'): a
        joint whose only body is a beam, whose inertia over a step is its near-root
        share.

        ``eliminate`` False stops once the blocks are built (``raw``, ``dkins``): what
        :meth:`full_jacobian` reads, without the factorisations a step needs.
        """
        # until this Jacobian is whole, the held parts are not: a step after a failure here
        # (a singular step matrix or interface) rebuilds, it does not refresh on them
        self.stale = True
        links, dr = self.links, self.dr
        dv, dq = self._square(dr.dtau_dv), self._square(dr.dtau_dq)
        self._A0_rates = cv * dv + cd * dq  # what refresh() keeps of A0 (M is its own)
        A0 = self._mass(dr) + self._A0_rates  # rnea's M holds the armature
        blocks = [None] * len(links)
        self._dR, self._Za, self._Wk = [], [], []
        Wds = []
        for k, L in enumerate(links):
            kin = kins[k]
            Y, q16, kc, cc, parts, fparts = pre[k]
            # ∂R_b/∂q16 (n × 16): Z_k is it along the augmented accelerations (_couple)
            dR = Y[:, :, 0] @ L.kmap + Y[:, :, 1] @ L.gmap - L.load_rows.T
            # the step matrix, banded
            coef = cd * kc + cv * cc  # cc holds the Rayleigh damping
            coef[0] += 1.0
            S = (coef @ L.flat).reshape(L.n, L.ldab)
            if L.hinge_c is not None:
                S = S + cv * L.hinge_c
            if L.tip is not None:
                e, ed, edd, G = self._tips[k]
                tau_e = self._tau_aug[L.tip_v]
                S = S - cd * tau_e[0] * L.model.foreshortening_band  # ∂(Gᵀτ)/∂d, foreshortening
                r3, r4 = L.tip.rows[3], L.tip.rows[4]
                sym = 0.5 * tau_e[5] * (np.outer(r3, r4) + np.outer(r4, r3))
                if L.tip.tangent:  # the tangent's angles to third order (TipMap)
                    a, b = r3 @ ds[L.name], -(r4 @ ds[L.name])
                    r33, r44, r34 = np.outer(r3, r3), np.outer(r4, r4), np.outer(r3, r4)
                    sym += tau_e[3] * (a * (r33 + r44) - b * (r34 + r34.T)) - tau_e[4] * b * r44
                S = S + cd * _band_of(sym, L.n, L.kl)
            Wk, Wd = wrench_derivatives(L, kin, parts, Y, cd, cv)
            Za = None
            if fparts is not None:  # T₃ + T₄'s mass terms with α: exact
                Za, J34 = L.fore.coupling(fparts)
                Wk[3:6, 9:12] -= J34
                Wd[3:6] -= Za.T
            self._dR.append(dR)
            self._Za.append(Za)
            self._Wk.append(Wk)
            Wds.append(Wd)
            blocks[k] = [S, None, None]
        Z, dtau_du, Ju, dkins = self._couple(kins, A0, cd)
        for k in range(len(links)):
            blocks[k][1] = Z[k]
        # the blocks in the model's coordinates (full_jacobian)
        self.raw = {
            "Z": [z.copy() for z in Z], "Wd": [w.copy() for w in Wds],
            "Ju": Ju, "dtau_du": dtau_du.copy(), "S_T2": [blk[0].copy() for blk in blocks],
        }  # fmt: skip
        # links with T₃ + T₄ solve in their Cartesian axial coordinates (AxialTransform):
        # there the mass of the second-order field and the axial stiffness are banded
        self.T, self.Gn = {}, {}
        for k, L in enumerate(links):
            if L.fore is not None:
                T = L.fore.transform(ds[L.name])
                self.T[k] = T
                # the elastic stiffness enters with cd and, through stiffness-proportional
                # damping, with cv b: its axial coupling with the foreshortening both ways
                c_el = cd + (cv * L.damping[1] if L.damping is not None else 0.0)
                blocks[k][0] = blocks[k][0] + L.fore.step_terms(ds[L.name], c_el)
                blocks[k][0] += cd * (L.quartic.hessian(ds[L.name])
                                      + L.fore.tension_band(pre[k][5]))  # fmt: skip
                blocks[k][1] = self._apply_t(T, blocks[k][1])
                Wds[k] = self._apply_t(T, Wds[k].T).T
            if L.tip is not None:
                G = self._tips[k][3]
                self.Gn[k] = self._apply_t(self.T[k], G.T).T if k in self.T else G
        self.raw["B"] = [blk[0].copy() for blk in blocks]
        self.dkins = dkins
        if not eliminate:
            return
        self.Ju, self.Wd = Ju, Wds
        self.lus = {}
        self._eliminate([blk[0] for blk in blocks], [blk[1] for blk in blocks], dtau_du)
        self.jacobians += 1

    def _square(self, X) -> np.ndarray:
        """A Pinocchio matrix of the augmented model (a float when it has one velocity) as
        ``(nv_aug, nv_aug)``."""
        return np.asarray(X).reshape(self.nv_aug, self.nv_aug)

    def _mass(self, data) -> np.ndarray:
        """The whole mass matrix from ``data.M``, whose upper triangle Pinocchio fills."""
        M = self._square(data.M)
        return np.where(self.upper, M, M.T)

    def _couple(self, kins, A0, cd):
        """The Jacobian's parts that follow the robot's configuration: each link's
        ``Z_k = ∂R_b/∂u`` (in the model's coordinates), ``∂τ_aug/∂u``, ``J_u = −J_bᵀ`` and
        ``∂kin/∂u``, from the kinematic derivatives of the last residual and the beams'
        own parts held since the last :meth:`jacobian` (``_dR``, ``_Za``, ``_Wk``)."""
        links, u = self.links, self.u_aug
        Z, Ju, dkins = [], [], []
        for k, L in enumerate(links):
            dkin, dq16, Jb = self._dkin(L, kins[k], cd)
            z = self._dR[k] @ dq16[:, u]  # (n, N)
            if self._Za[k] is not None:
                z = z + self._Za[k] @ dkin[9:12][:, u]
            Z.append(z)
            Ju.append(-Jb.T)  # ∂τ_aug/∂w = −J_jᵀ Xᵀ = −J_bᵀ (nva, 6)
            dkins.append(dkin)
        # the wrenches' dependence on u (through the kinematics) enters every row above them:
        # τ ⊃ −J_jᵀ Xᵀ w (rnea's external forces), with ∂w/∂u = Wk dkin
        dtau_du = A0[:, u].copy()
        for k in range(len(links)):
            dtau_du += Ju[k] @ (self._Wk[k] @ dkins[k][:, u])
        for k in self.carriers:  # a carrier's rows: the load downstream, Gᵀ τ_e, along u
            G = self._tips[k][3]
            Z[k] = Z[k] + G.T @ dtau_du[links[k].tip_v]
        return Z, dtau_du, Ju, dkins

    def refresh(self, kins, cd) -> None:
        """Bring the held Jacobian's configuration-dependent parts to the last residual
        (evaluated with ``kinematic=True``): the robot's mass matrix, the roots'
        Jacobians and kinematic derivatives, and with them ``Z``, ``∂τ/∂u`` and the
        dense system in ``u``; the beams' step matrices (and their factors), ``W_d`` and
        the tips' ``G`` stay as the last :meth:`jacobian` built them.

        A held Jacobian ages mostly with the configuration: the robot's inertia and the
        beams' rigid inertia seen through the joints turn with it, while the beams' own
        blocks change with their slow deformation and the roots' rates. Costs 1.5–3
        residuals (its numpy arithmetic, in a loop of its own and inside a run) against
        the 25–30 of a rebuild.

        Parameters
        ----------
        kins : list of ndarray, shape (15,)
            Each link's root kinematics ``(V_O, ω, Ā_O, α, g)`` at that residual, in ``b``
            (m/s, rad/s, m/s², rad/s², m/s²).
        cd : float
            The step's ``c_d`` (s²), the one the held Jacobian was built with.
        """
        A0 = self._mass(self.dm) + self._A0_rates
        Z, dtau_du, Ju, dkins = self._couple(kins, A0, cd)
        for k in self.T:
            Z[k] = self._apply_t(self.T[k], Z[k])
        self.Ju, self.dkins = Ju, dkins
        self._eliminate(None, Z, dtau_du)
        self.refreshes += 1

    def _eliminate(self, S_blocks, Z, dtau_du) -> None:
        """Eliminate the beams, the links downstream first, and factorise the dense system
        left in ``u`` (``lus``, ``SZ``, ``Om``, ``U``, ``A``, ``A_inv``); ``S_blocks`` None
        keeps the step matrices' factors (:meth:`refresh`). Then lay out what the
        iterations read."""
        links, Ju, Wds = self.links, self.Ju, self.Wd
        Zeff = [z.copy() for z in Z]
        self.SZ, self.Om, self.U = {}, {}, {}
        for k in self.order:
            L = links[k]
            if S_blocks is not None:
                lu, piv, info = _dgbtrf(S_blocks[k].T, L.kl, L.kl, overwrite_ab=1)
                if info != 0:
                    raise SimulationError(f"the step matrix of link {L.name!r} is singular", None)
            else:
                lu, piv = self.lus[k]
            SZ, _ = _dgbtrs(lu, L.kl, L.kl, Zeff[k], piv) if self.N else (np.zeros((L.n, 0)), 0)
            Om = -Wds[k] @ SZ  # (6, N): ω_k = Wd Δd̈ in terms of Δu
            self.lus[k], self.SZ[k], self.Om[k] = (lu, piv), SZ, Om
            # who feels this link's wrench: the carriers above it (through τ_e)
            for c in self.carriers:
                if c == k:
                    continue
                Jc = Ju[k][links[c].tip_v]  # (6, 6): ∂τ_e,c/∂w_k
                if not np.any(Jc):
                    continue
                Uck = self.Gn[c].T @ Jc  # (n_c, 6)
                self.U[(c, k)] = Uck
                Zeff[c] += Uck @ Om
        # the dense system in u
        nF, N = self.nF, self.N
        A = np.zeros((N, N))
        if nF:
            rows = self.robot_v[self.free]
            A[:nF] = dtau_du[rows]
            for k in range(len(links)):
                A[:nF] += Ju[k][rows] @ self.Om[k]
        at = nF
        for k in self.carriers:
            A[at : at + 6] = self.Gn[k] @ self.SZ[k]
            A[at : at + 6, at : at + 6] += np.eye(6)
            at += 6
        self.A = A
        if self.nF and S_blocks is not None:  # how far the joints' effective inertia lies
            # below their own (at a rebuild: the note is the run's, once)
            rows = self.robot_v[self.free]
            own = np.abs(dtau_du[rows, np.arange(self.nF)])
            ratio = own / np.maximum(np.abs(np.diag(A)[: self.nF]), 1e-300)
            self.light = [(int(self.free[i]), float(A[i, i]), float(own[i]))
                          for i in np.flatnonzero(ratio > LIGHT_RATIO)]  # fmt: skip
        if N:
            lu, piv, info = _dgetrf(A)
            if info != 0:
                raise SimulationError(
                    "the coupled Jacobian of the free joints is singular: "
                    + _singular_joints(self, A),
                    None,
                )
            self.A_inv = _dgetrs(lu, piv, np.eye(N))[0]
        else:
            self.A_inv = np.zeros((0, 0))
        self._iteration_arrays(beams=S_blocks is not None)

    def _age(self, evaluations: int, refreshed: bool) -> None:
        """Whether the next step refreshes the held Jacobian (:meth:`refresh`): after a step
        that needed more than :data:`EVALUATIONS_REFRESH` residuals, unless refreshing has
        not helped lately. A refreshed step that still needed them doubles the number of
        steps to wait before the next refresh (up to 63); one that did not halves it.
        Without free joints (a one-way run) the held Jacobian's interface is the tips'
        alone, and a refresh does not pay: it stays as built."""
        slow = evaluations > EVALUATIONS_REFRESH and self.nF > 0
        if refreshed:
            self._backoff = min(2 * self._backoff + 1, 63) if slow else self._backoff // 2
            self._wait = self._backoff
        elif self._wait:
            self._wait -= 1
        self.aged = slow and not self._wait

    def _apply_t(self, T, R: np.ndarray) -> np.ndarray:
        """``Tᵀ R`` of an :class:`AxialTransform` ``T`` for a block ``R (n, k)`` (compiled)."""
        R = np.ascontiguousarray(R, dtype=float)
        out = np.empty_like(R)
        if R.shape[1]:
            self.fn.axial_apply_t_cols(R, T.g, T.gidx, T.s_nodes, out)
        return out

    def _iteration_arrays(self, beams: bool = True) -> None:
        """What each Newton iteration reads, laid out once per Jacobian for the compiled
        per-link functions: each link's transform (``g`` or an empty stand-in) and its
        ``W_d`` contiguous (``beams``: they change at a rebuild only), the robot rows'
        ``J_u`` of every link side by side, the kinematics' change along ``u``, ``S⁻¹Z``."""
        rows = self.robot_v[self.free]
        n_links = len(self.links)
        if beams:
            self.it_T, self.it_Wd = [], []
            for k in range(n_links):
                T = self.T.get(k)
                if T is None:
                    self.it_T.append((False, _NO_G, _NO_GIDX, _NO_S))
                else:
                    self.it_T.append((True, T.g, T.gidx, T.s_nodes))
                self.it_Wd.append(np.ascontiguousarray(self.Wd[k]))
        # the robot rows' J_u of every link side by side, (n_F, 6 n_links): one product
        self.it_Ju = (
            np.ascontiguousarray(np.hstack([self.Ju[k][rows] for k in range(n_links)]))
            if self.nF else np.zeros((0, 6 * n_links))
        )  # fmt: skip
        self.it_dkin = [np.ascontiguousarray(self.dkins[k][:, self.u_aug]) for k in range(n_links)]
        self.it_SZ = [np.ascontiguousarray(self.SZ[k]) for k in range(n_links)]
        self.A_inv = np.ascontiguousarray(self.A_inv)

    def full_jacobian(self) -> np.ndarray:
        """The Jacobian of the last :meth:`jacobian`, whole and in the model's coordinates:
        rows ``[free robot rows, each link's rows]``, columns ``[v̇_F, each link's d̈]``,
        dense ``(n_F + Σn, n_F + Σn)``.

        With the step's ``(c_d, c_v)`` it is ``M + c_v C + c_d K`` of the coupled equations
        (the tips' accelerations ``ë = G d̈`` substituted): ``(0, 0)`` gives the mass
        matrix, and differences of ``(c_d, c_v)`` the stiffness and damping
        (:func:`flexlink.engine.linear.linearize`). Each link with ``T₃ + T₄`` has its
        block back from its Cartesian axial coordinates, ``T⁻ᵀ B T⁻¹`` (``T⁻¹ = 2 − T``).
        """
        links, raw, nF = self.links, self.raw, self.nF
        sizes = [nF] + [L.n for L in links]
        at = np.concatenate([[0], np.cumsum(sizes)])
        J = np.zeros((at[-1], at[-1]))
        rows = self.robot_v[self.free]
        cols = {}  # each carrier's tip columns in u
        c0 = nF
        for k in self.carriers:
            cols[k] = slice(c0, c0 + 6)
            c0 += 6
        G = {k: self._tips[k][3] for k in self.carriers}
        J[:nF, :nF] = raw["dtau_du"][rows][:, :nF]
        for k, L in enumerate(links):
            sk = slice(at[k + 1], at[k + 2])
            Wd, Z = raw["Wd"][k], raw["Z"][k]
            J[:nF, sk] = raw["Ju"][k][rows] @ Wd
            J[sk, :nF] = Z[:, :nF]
            if k in self.T:  # back from the Cartesian axial coordinates
                T = self.T[k]
                B = bd.to_dense(raw["B"][k])
                Ti = 2.0 * np.eye(L.n) - T.apply(np.eye(L.n))  # T⁻¹ = 1 − E
                J[sk, sk] = Ti.T @ B @ Ti
            else:
                J[sk, sk] = bd.to_dense(raw["B"][k])
            for c in self.carriers:  # the tips' accelerations ë_c = G_c d̈_c
                sc = slice(at[c + 1], at[c + 2])
                if k == 0:  # the robot rows once
                    J[:nF, sc] += raw["dtau_du"][rows][:, cols[c]] @ G[c]
                J[sk, sc] += Z[:, cols[c]] @ G[c]
                if c != k:  # the carrier's rows see this link's wrench through τ_e
                    Jc = raw["Ju"][k][links[c].tip_v]
                    if np.any(Jc):
                        J[sc, sk] += G[c].T @ Jc @ Wd
        return J

    def jacobian_at(self, q, v, vdot, ds, dds, ddds, cd, cv):
        """:meth:`full_jacobian` at a given state and step coefficients ``(c_d, c_v)``.

        The residual with its derivatives, the Jacobian built there (the held one is
        marked stale, so a step after this rebuilds its own). Returns ``(J, kins, pre,
        tau_aug)``: the whole Jacobian, each link's kinematics, what :meth:`residual`
        prepared for the derivatives and the augmented generalised forces; ``raw`` and
        ``dkins`` hold the blocks (what :func:`flexlink.engine.linear.linearize` reads).
        """
        _, tau_aug, kins, _, pre = self.residual(q, v, vdot, ds, dds, ddds, True, cd, cv)
        self._tau_aug = tau_aug
        self.jacobian(ds, dds, ddds, kins, pre, cd, cv, eliminate=False)
        self.stale = True
        return self.full_jacobian(), kins, pre, tau_aug

    # ------------------------------------------------------------------ one step
    def solve(self, q_n, U0, V0, cd, cv, base, vdot, ddds, tau, imposed, t_new, step):
        """Newton on ``(v̇_F, d̈)`` with ``q = q_n ⊕ (U0 + cd v̇)``, ``v = V0 + cv v̇``,
        ``(d, ḋ) = base + (cd, cv) d̈`` per link (``cd = cv = 0``: the state is fixed).

        The iterations stop when the error left, estimated from the contraction ``θ``
        of the last two updates as ``θ/(1 − θ) |Δ|`` (Hairer and Wanner, IV.8), or the
        update itself, is within ``tol`` of the accelerations' scale. The Jacobian is
        kept from step to step (simplified Newton) and rebuilt when the last step
        contracted slower than ``THETA_REBUILD``, needed more than ``EVALUATIONS_REBUILD``
        residuals,
        ``(cd, cv)`` changed, or a step did not converge with it held (retried fresh).
        Returns ``(v̇, d̈, q, v, d, ḋ, τ, kins, wrenches)``.
        """
        self.iterations, self.nonfinite = 0, False
        start = vdot, ddds
        rebuild = self.stale or self.jac_key != (cd, cv)
        out = self._iterate(q_n, U0, V0, cd, cv, base, start, tau, imposed, rebuild)
        if out is None and not rebuild and not self.nonfinite:
            out = self._iterate(q_n, U0, V0, cd, cv, base, start, tau, imposed, True)
        if out is None and not self.nonfinite and np.any(vdot):
            # a predictor far from the step's answer (a sudden torque on a light joint: its
            # instantaneous acceleration, of the first mesh element's inertia, is no guide
            # to the step's mean one) can lead the iterations astray: start from rest
            rest = np.zeros_like(vdot)
            if imposed is not None:
                rest[self.pres] = vdot[self.pres]
            start = rest, {nm: np.zeros_like(x) for nm, x in ddds.items()}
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
        pin, model = self.pin, self.aug.robot.model
        links, free, nF, tol, N = self.links, self.free, self.nF, self.tol, self.N
        fn = self.fn
        vdot = start[0].copy()
        ddds = {nm: np.array(x, dtype=float) for nm, x in start[1].items()}  # updated in place
        names = [L.name for L in links]
        slopes = np.array([[cd], [cv]])

        def state(vdot, ddds):
            q = pin.integrate(model, q_n, U0 + cd * vdot) if cd else q_n.copy()
            v = V0 + cv * vdot
            if imposed is not None:
                q, v = impose(model, q, v, imposed[0], imposed[1], self.pres, pin)
            ds, dds = {}, {}
            for nm in names:
                ds[nm], dds[nm] = base[nm] + slopes * ddds[nm]
            return q, v, ds, dds

        converged, evaluations, theta, refreshed = False, 0, 0.0, False
        last_ratio, size = math.inf, 0.0
        du = np.zeros(N)
        ys = [np.empty(L.n) for L in links]
        om = np.zeros((len(links), 6))  # each link's −W_d y, one row per link
        om0 = list(om)
        om_flat = om.reshape(-1)
        free64 = free.astype(np.int64)
        work = [(np.empty(L.n), np.empty(L.n)) for L in links]
        rhs = np.zeros(N)
        while evaluations < self.max_it:
            q, v, ds, dds = state(vdot, ddds)
            derive = rebuild and evaluations == 0
            renew = not rebuild and evaluations == 0 and self.aged
            tau_need, tau_aug, kins, R_bs, pre = self.residual(
                q, v, vdot, ds, dds, ddds, derive, cd, cv, kinematic=renew
            )
            if derive:
                self._tau_aug = tau_aug
                self.jacobian(ds, dds, ddds, kins, pre, cd, cv)
                self.jac_key = (cd, cv)
            elif renew:
                self.refresh(kins, cd)
                refreshed = True
            evaluations += 1
            # eliminate the beams, downstream first (in their Cartesian axial coordinates)
            for k, (has_T, g, gidx, s_nodes) in enumerate(self.it_T):
                if has_T:
                    fn.axial_apply_t(R_bs[k], g, gidx, s_nodes, ys[k])
                else:
                    ys[k][:] = R_bs[k]
            for k in self.order:
                lu, piv = self.lus[k]
                fn.eliminate(ys[k], lu, piv, links[k].kl, self.it_Wd[k], om0[k])
                for (c, kk), Uck in self.U.items():
                    if kk == k:
                        ys[c] += Uck @ om0[k]  # c is eliminated after k
            at = nF
            for k in self.carriers:
                rhs[at : at + 6] = -(self.Gn[k] @ ys[k])  # ë = G d̈: the held G
                at += 6
            scale, size = fn.interface_step(tau, tau_need, free64, self.it_Ju, om_flat,
                                            self.A_inv, rhs, du, vdot)  # fmt: skip
            ratio = size / (tol * scale)
            for k, L in enumerate(links):
                has_T, g, gidx, s_nodes = self.it_T[k]
                big, top = fn.update(ys[k], self.it_SZ[k], du, has_T, g, gidx, s_nodes,
                                     ddds[L.name], *work[k])  # fmt: skip
                r = big / (tol * (top + scale * L.length + 9.81))
                if not r <= ratio:  # a NaN wins (max() would keep the finite one)
                    ratio = r
            if math.isfinite(last_ratio):
                theta = ratio / last_ratio
            if DEBUG:
                print("  it", evaluations, "ratio", ratio, "theta", theta, "rebuild", derive)
            if ratio <= 1.0:
                converged = True
                break
            if not math.isfinite(ratio):
                self.nonfinite = True
                break
            if math.isfinite(last_ratio) and (
                (theta < 1.0 and theta / (1.0 - theta) * ratio <= 1.0)
                or (theta > 0.5 and ratio <= 1e3)
            ):
                converged = True
                break
            last_ratio = ratio
        self.iterations += evaluations
        self.stale = not converged or theta > THETA_REBUILD or evaluations > EVALUATIONS_REBUILD
        self._age(evaluations, refreshed)
        q, v, ds, dds = state(vdot, ddds)
        tau_full = tau.copy()
        if not converged:
            # the kinematics (and the torques of prescribed joints) at the last iterate
            # (the torques and the wrenches only: the beam rows are not needed there)
            tau_need, _, kins, _, _ = self.residual(q, v, vdot, ds, dds, ddds, need_rows=False)
            self.iterations += 1
        else:
            # converged: the last residual's prescribed torques and the kinematics moved by
            # the last update (both within the tolerance of the answer's; the outputs'
            # torques are evaluated again at the nodes, RobotResult)
            kins = [kin + self.it_dkin[k] @ du for k, kin in enumerate(kins)]
        tau_full[self.pres] = tau_need[self.pres]
        out = vdot, ddds, q, v, ds, dds, tau_full, kins
        if not converged:
            self.last_size, self.last_iterate = size, out
            return None
        return out


def _band_of(dense: np.ndarray, n: int, kl: int) -> np.ndarray:
    """A dense ``(n, n)`` matrix (nonzero within the band) as a stored band ``(n, 3kl + 1)``."""
    out = np.zeros((n, 3 * kl + 1))
    for off in range(-kl, kl + 1):  # off = i − j
        j = np.arange(max(0, -off), min(n, n - off))
        out[j, 2 * kl + off] = dense[j + off, j]
    return out


def _singular_joints(kernel, A) -> str:
    """Which free joints make the coupled Jacobian singular (no inertia on them)."""
    model = kernel.aug.robot.model
    free = kernel.free
    names = []
    for i in range(kernel.nF):
        if np.allclose(A[i], 0.0, atol=1e-12 * max(1.0, np.abs(A).max())):
            names.append(model.names[joint_holding(model, int(free[i]))])
    if names:
        return (
            f"the joints {names} carry no inertia (give their bodies mass, or an armature "
            "in the robot file)"
        )
    return "a combination of the free joints carries no inertia"


def step_coefficients(h, am, af, gam, beta) -> np.ndarray:
    """``(3, 3)``: ``[U0; V0; a_c] = C @ [v_n; v̇_n; a_n]`` of one Arnold–Brüls step.

    With ``a_c = (α_f v̇_n − α_m a_n)/(1 − α_m)`` (so that ``a = ca v̇ + a_c``),
    ``q = q_n ⊕ (U0 + cd v̇)``, ``U0 = h v_n + h²((½ − β) a_n + β a_c)`` and
    ``v = V0 + cv v̇``, ``V0 = v_n + h((1 − γ) a_n + γ a_c)``; the beams use the same
    rows on ``(ḋ_n, d̈_n, a_n)`` with ``d_n`` added to the first.
    """
    e = np.array([0.0, af, -am]) / (1.0 - am)
    return np.array([
        [h, 0.0, (0.5 - beta) * h * h] + h * h * beta * e,
        [1.0, 0.0, (1.0 - gam) * h] + h * gam * e,
        e,
    ])  # fmt: skip


DEBUG = False

#: A link without ``T₃ + T₄`` has no axial transform: stand-ins of the compiled functions' types.
_NO_G, _NO_GIDX, _NO_S = np.zeros((1, 1)), np.zeros((1, 1), dtype=np.int64), np.zeros(1, np.int64)

#: A free joint's own inertia this many times its effective one (the beams' Schur
#: complement over a step) makes it a light joint (:attr:`CoupledKernel.light`).
LIGHT_RATIO = 1e3

#: Residual evaluations in a step above which the next step refreshes the held Jacobian's
#: configuration-dependent parts (:meth:`CoupledKernel.refresh`).
EVALUATIONS_REFRESH = 2

#: Contraction of the Newton iterations above which the next step rebuilds its Jacobian.
THETA_REBUILD = 0.3

#: Residual evaluations in a step above which the next step rebuilds its Jacobian. A
#: rebuild costs 25–30 compiled residuals (measured in one process, BLAS on one thread as
#: in a run: the derivatives of the kinematics, rnea and every beam term, in numpy): a
#: held Jacobian that has aged by a few steps and needs a third or fourth residual is
#: still the cheaper one (the planar arm: 2.9 residuals and 0.005 rebuilds per step
#: against 2.1 and 0.07 when three residuals rebuilt; the Panda 20 % less time).
EVALUATIONS_REBUILD = 4


def impose(model, q, v, qt, vt, pres_idx, pin):
    """Prescribed joints take the trajectory's q and v (all joints prescribed: exactly)."""
    if pres_idx.size == model.nv:
        return qt.copy(), vt.copy()
    v = v.copy()
    v[pres_idx] = vt[pres_idx]
    dq = pin.difference(model, q, qt)
    mask = np.zeros(model.nv)
    mask[pres_idx] = 1.0
    return pin.integrate(model, q, dq * mask), v
