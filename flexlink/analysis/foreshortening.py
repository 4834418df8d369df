"""The inertia of the foreshortening: the kinetic energy of the axis's second-order
displacement field beyond ``T₂``.

The axis point at ``x`` sits in ``b`` at ``r = r₀ + u₁ + r₂`` with ``r₀ = (x, 0, 0)``,
``u₁ = (s, v, w)`` (linear in ``d``) and the foreshortening
``r₂ = −½ ∫₀ˣ (v'² + w'²) e_x`` (quadratic). Its velocity is
``p = p₀ + p₁ + p₂``: ``p₀ = V + ω × r₀``, ``p₁ = ω × u₁ + u̇₁``, ``p₂ = ω × r₂ + ṙ₂``,
and the beam's kinetic energy ``½ ∫ρA |p|²`` splits by degree in the deformation
into ``T₂`` (:class:`~flexlink.analysis.momentum.BeamInertia`, the paper's model)
and

    T₃ + T₄ = ∫ρA p₁·p₂ + ½ ∫ρA |p₂|².

``T₂`` alone is not positive: its inertia ``I(d)`` loses the foreshortening's
share ``2 ∫ρA r₀·r₂`` to second order while the coupling of ``ω`` with the
deflection rates, shortened by the same lever, only would at third order. With a
light hub carrying a long beam, bent by a tenth of its length, the robot's
effective inertia turns negative. ``T₂ + T₃ + T₄ = ½ ∫ρA |p|²`` is a sum of
squares, so the coupled equations of two-way runs use all of it
(``docs/theory.md`` §13, "One Lagrangian").

Its Lagrange equations add to the beam rows, with the axis point's acceleration
``a = a₀ + a₁ + a₂`` split the same way (``a₂ = α × r₂ + ω × (ω × r₂) + 2 ω × ṙ₂ + r̈₂``),

    Φᵀ ∫ρA a₂ + ∫ρA (∂r₂ₓ/∂d) (a₁ + a₂)ₓ,

the inertia of the foreshortening and the tension of the elastic motion's axial
inertia (a geometric stiffness); the wrench on the support gains the moment
``−∫ρA [u₁ × a₂ + r₂ × (a₁ + a₂)]`` (its force is exact already: ``S`` is
quadratic). Every integral is the model's Gauss rule; ``r₂`` at a Gauss point
is a nested rule on ``[0, x]``, exact for the polynomial slopes, so the terms are
the exact derivatives of one discrete energy.

The tip body's centre rides the tip section (``N_c``) and the tip's foreshortening.
"""

from __future__ import annotations

import numpy as np

from ..fe import banded as bd
from ..fe.assembly import (
    element_shapes,
    gauss_points,
    integrate,
    quadrature,
    tip_operators,
    unit_tension,
    weighted_gram,
)
from ..fe.model import BeamModel


class ForeshorteningInertia:
    """``T₃ + T₄`` of a beam model, its Lagrange equations and its moment on the support.

    Everything is evaluated element by element: one gather of the element DOFs of
    ``[d, ḋ, d̈]``, one batched product with the stacked shape functions of every
    point (the mass points' ``s, v, w`` and the slopes at the Gauss points and at
    the nested points), the nested integrals as cumulative sums, and one batched
    product and scatter back to the DOFs.

    Attributes
    ----------
    n_points : int
        Mass points: the Gauss points and, with a tip body, its centre (last).
    weights : ndarray, shape (n_points,)
        Their masses (kg): ``ρA`` times the Gauss weights, the tip body's mass.
    """

    def __init__(self, model: BeamModel) -> None:
        beam = model.beam
        n = model.n_dof
        self.n = n
        x, W, sh = quadrature(beam)
        n_el, nq = x.shape
        idx = model.dofs.element_free_indices()
        rhoA = beam.properties.at("rhoA", x)
        self.n_el, self.nq = n_el, nq
        self.n_gauss = n_el * nq
        self.m_el = W * rhoA  # (n_el, nq)
        weights = self.m_el.reshape(-1)
        # slopes at the element Gauss points (their own rule) and at the nested points:
        # Gauss point q of element e integrates [x_e, x_e + ξ_q h] on the points ξ_q ξ_k
        xi, wq = gauss_points()
        sub = element_shapes(beam, np.outer(xi, xi).reshape(-1))  # (n_el, nq·nq, e)
        h = np.diff(beam.nodes)
        self.W_el = W  # (n_el, nq)
        self.W_sub = h[:, None, None] * xi[None, :, None] * wq[None, None, :]  # (n_el, nq, nq)
        # the stacked shapes (n_el, K, e): s, v, w at the Gauss points, then v' and w' at
        # the Gauss points and the nested points
        self.S = np.ascontiguousarray(
            np.concatenate([sh.s, sh.v, sh.w, sh.dv, sub.dv, sh.dw, sub.dw], axis=1)
        )
        self.St = np.ascontiguousarray(self.S.transpose(0, 2, 1))
        self.Q = nq + nq * nq  # slope points per element and field (Gauss, nested)
        # Wn (n_el, nq + 1, Q): rows q < nq integrate from the element's start to Gauss
        # point q on the nested points, row nq over the element on its Gauss points
        Wn = np.zeros((nq + 1, self.Q))
        for q in range(nq):
            Wn[q, nq + q * nq : nq + (q + 1) * nq] = xi[q] * wq
        Wn[nq, :nq] = wq
        self.Wn = np.ascontiguousarray(h[:, None, None] * Wn[None])
        self.WnT = np.ascontiguousarray(self.Wn.transpose(0, 2, 1))
        self.gidx = np.where(idx >= 0, idx, n)  # clamped DOFs read a zero row
        self.idx = idx
        self.keep = idx >= 0
        self.flat = idx[self.keep]
        body = beam.tip_body
        self.has_tip = body is not None
        if body is not None:
            Nt, Rt = tip_operators(beam)
            c = np.asarray(body.offset, dtype=float)
            skew = np.array([[0.0, -c[2], c[1]], [c[2], 0.0, -c[0]], [-c[1], c[0], 0.0]])
            self.Nc = Nt - skew @ Rt  # (3, e) on the last element's DOFs
            self.m_tip = float(body.mass)
            weights = np.append(weights, body.mass)
        self.n_points = weights.size
        self.weights = weights
        self.X = np.zeros((n + 1, 3))  # [d, ḋ, d̈] with a zero row for the clamped DOFs
        # the Cartesian axial coordinates (AxialTransform) and their step matrix's terms
        self.H_el = unit_tension(beam)  # (n_el, e, e): ∂²(Δh_e)/∂d², Δh_e = ½∫_e (v'² + w'²)
        self.k_el = integrate(beam).K_e
        per = model.dofs.per_node
        self.s_local = per + model.dofs.local("s")  # s at an element's second node
        self.s_nodes = np.asarray(model.dofs.index("s"))  # s of the free nodes 1..n_el
        self.assembler = bd.Assembler(idx, n, model.dofs.half_bandwidth)
        self.N_s = sh.s  # (n_el, nq, e)
        self.xi = xi
        self.sub_dv = sub.dv.reshape(n_el, nq, nq, -1)
        self.sub_dw = sub.dw.reshape(n_el, nq, nq, -1)

    # ------------------------------------------------------------------ pieces
    def _core(self, cols):
        """The fields of the columns ``cols`` (``d, ḋ[, d̈]``) in element layout.

        Returns ``(u, r2, p, u_tip, r2_tip)``: ``u (n_el, 3, nq, k)`` (``s, v, w`` at the
        Gauss points), ``r2 (n_el, 3, nq)`` (rows ``r₂ₓ, ṙ₂ₓ, r̈₂ₓ``; zeros beyond ``k``),
        the slopes of ``d`` ``p (n_el, 2, Q)`` (``v'``, ``w'`` at the Gauss and the nested
        points), and the tip body's ``u (3, k)`` and ``r₂ (3,)`` (None without one).
        """
        k = len(cols)
        X = self.X
        for j, c in enumerate(cols):
            X[: self.n, j] = c
        Xe = X[self.gidx, :k]  # (n_el, e, k)
        Y = np.matmul(self.S, Xe)  # (n_el, K, k)
        n_el, nq = self.n_el, self.nq
        u = Y[:, : 3 * nq].reshape(n_el, 3, nq, k)
        sl = Y[:, 3 * nq :].reshape(n_el, 2, self.Q, k)
        p = sl[..., 0]
        Z = np.zeros((n_el, self.Q, 3))
        # [p·p, p·ṗ, p·p̈] then −½ p², −p ṗ, −(p p̈ + ṗ²): the integrands of r₂ and its rates
        Z[..., :k] = np.einsum("efq,efqk->eqk", p, sl)
        Z[..., 0] *= -0.5
        Z[..., 1] *= -1.0
        if k == 3:
            Z[..., 2] = -(Z[..., 2] + np.einsum("efq,efq->eq", sl[..., 1], sl[..., 1]))
        R = np.matmul(self.Wn, Z)  # (n_el, nq + 1, 3): partial integrals, element totals
        before = np.cumsum(R[:, nq], axis=0)
        R[1:, :nq] += before[:-1, None]
        r2 = R[:, :nq].transpose(0, 2, 1)  # (n_el, 3, nq)
        if self.has_tip:
            return u, r2, p, self.Nc @ Xe[-1], before[-1]
        return u, r2, p, None, None

    def _assemble(self, f3, c, f3_tip, c_tip, p, keep_t: bool = False):
        """``Σ_g [Φ_gᵀ f3_g + c_g ∂r₂ₓ,g/∂d]`` on the DOFs, ``(n,)``: ``f3 (n_el, 3, nq)`` on
        the ``s, v, w`` shapes, ``c (n_el, nq)`` on the foreshortening through the slopes
        ``p`` (of :meth:`_core`), and the tip body's ``f3_tip (3,)`` and ``c_tip``."""
        n_el, nq = self.n_el, self.nq
        per_el = c.sum(axis=1)
        tail = np.cumsum(per_el[::-1])[::-1] - per_el + c_tip  # Σ over the elements after
        w = np.empty((n_el, nq + 1, 1))
        w[:, :nq, 0], w[:, nq, 0] = c, tail
        t = np.matmul(self.WnT, w)[:, :, 0]  # (n_el, Q): each slope point's weight
        coef = np.empty((n_el, self.S.shape[1], 1))
        coef[:, : 3 * nq, 0] = f3.reshape(n_el, 3 * nq)
        coef[:, 3 * nq :, 0] = (-t[:, None, :] * p).reshape(n_el, -1)
        vec = np.matmul(self.St, coef)[:, :, 0]  # (n_el, e)
        if f3_tip is not None:
            vec[-1] += self.Nc.T @ f3_tip
        out = np.bincount(self.flat, weights=vec[self.keep], minlength=self.n)
        return (out, t) if keep_t else out

    def fields(self, d, d_dot):
        """``(u₁, u̇₁)`` (each ``(3, n_points)``) and ``(r₂ₓ, ṙ₂ₓ)`` at the mass points."""
        u, r2, _, ut, rt = self._core((d, d_dot))
        G = self.n_gauss
        U = u.transpose(1, 0, 2, 3).reshape(3, G, 2)
        R = r2.transpose(1, 0, 2).reshape(3, G)
        if ut is not None:
            U = np.concatenate([U, ut[:, None, :]], axis=1)
            R = np.concatenate([R, rt[:, None]], axis=1)
        return U[..., 0], U[..., 1], R[0], R[1]

    # ------------------------------------------------------------------ energy
    def energy(self, omega, d, d_dot) -> float:
        """``T₃ + T₄`` (J) at the root's angular velocity ``ω`` (rad/s, in ``b``)."""
        w = np.asarray(omega, dtype=float)
        u, ud, r2, r2d = self.fields(d, d_dot)
        p1 = _cross(w, u) + ud
        p2 = np.stack([r2d, w[2] * r2, -w[1] * r2])  # ω × r₂ + ṙ₂, r₂ along e_x
        m = self.weights
        return float(m @ (p1 * p2).sum(axis=0) + 0.5 * m @ (p2 * p2).sum(axis=0))

    def angular_momentum(self, omega, d, d_dot) -> np.ndarray:
        """``∂(T₃ + T₄)/∂ω``, kg·m²/s, shape (3,): the angular momentum beyond ``T₂``'s."""
        w = np.asarray(omega, dtype=float)
        u, ud, r2, r2d = self.fields(d, d_dot)
        p1 = _cross(w, u) + ud
        p2 = np.stack([r2d, w[2] * r2, -w[1] * r2])
        r2v = np.stack([r2, np.zeros_like(r2), np.zeros_like(r2)])
        return (_cross_pts(u, p2) + _cross_pts(r2v, p1 + p2)) @ self.weights

    # ------------------------------------------------------------------ equations
    def evaluate(self, omega, alpha, d, d_dot, d_ddot):
        """The beam rows' and the support moment's shares of ``T₃ + T₄``.

        Parameters
        ----------
        omega, alpha : array_like, shape (3,)
            The root's angular velocity (rad/s) and acceleration (rad/s²) in ``b``.
        d, d_dot, d_ddot : ndarray, shape (n_dof,)

        Returns
        -------
        rows : ndarray, shape (n_dof,)
            Added to ``M d̈ + C ḋ + K d − F``.
        moment : ndarray, shape (3,)
            Added to the moment the beam exerts on its support at O, in ``b`` (N·m).
        parts : tuple
            What :meth:`coupling` needs.
        """
        wx, wy, wz = (float(c) for c in omega)
        ax, ay, az = (float(c) for c in alpha)
        u, r2, p, ut, rt = self._core((d, d_dot, d_ddot))
        # a₁ = α × u₁ + ω × (ω × u₁) + 2 ω × u̇₁ + ü₁ = Ω₁ u₁ + 2 Ω u̇₁ + ü₁
        Om = np.array(((0.0, -wz, wy), (wz, 0.0, -wx), (-wy, wx, 0.0)))
        Om1 = np.array(((0.0, -az, ay), (az, 0.0, -ax), (-ay, ax, 0.0))) + Om @ Om
        A = np.concatenate((Om1, 2.0 * Om, np.eye(3)), axis=1)  # (3, 9)
        ue = u.transpose(0, 3, 1, 2).reshape(self.n_el, 9, self.nq)  # [u, u̇, ü] stacked
        a1 = np.matmul(A, ue)  # (n_el, 3, nq)
        # a₂ = Ω₁ r₂ + 2 Ω ṙ₂ + r̈₂ with r₂ = r₂ₓ e_x
        C2 = np.empty((3, 3))
        C2[:, 0], C2[:, 1], C2[:, 2] = Om1[:, 0], 2.0 * Om[:, 0], (1.0, 0.0, 0.0)
        a2 = np.matmul(C2, r2)  # (n_el, 3, nq)
        m = self.m_el[:, None, :]
        ma2 = m * a2
        s12 = a1 + a2
        tip = None
        if ut is not None:
            mt = self.m_tip
            a1t = A @ ut.T.reshape(9)
            a2t = C2 @ rt
            tip = (mt * a2t, mt * (a1t[0] + a2t[0]), ut[:, 0], rt[0], a1t + a2t)
        # Φᵀ m a₂ and Σ m (a₁ + a₂)ₓ ∂r₂ₓ/∂d (minus the axial inertia's tension times the
        # slopes)
        rows, t = self._assemble(
            ma2, self.m_el * s12[:, 0], None if tip is None else tip[0],
            0.0 if tip is None else tip[1], p, keep_t=True,
        )  # fmt: skip
        # the moment: −Σ m [u₁ × a₂ + r₂ × (a₁ + a₂)], r₂ × a = r₂ₓ (0, −a_z, a_y)
        u0 = u[..., 0]
        Mu = np.einsum("eiq,ejq->ij", u0, ma2)
        q = np.einsum("eq,eiq->i", self.m_el * r2[:, 0], s12)
        if tip is not None:
            Mu += np.outer(tip[2], tip[0])
            q += self.m_tip * tip[3] * tip[4]
        moment = np.array((
            Mu[2, 1] - Mu[1, 2], Mu[0, 2] - Mu[2, 0] + q[2], Mu[1, 0] - Mu[0, 1] - q[1]
        ))  # fmt: skip
        return rows, moment, (r2[:, 0], u0, p, ut, rt, t)

    def coupling(self, parts) -> tuple[np.ndarray, np.ndarray]:
        """``(Z (n, 3), J₃₄ (3, 3))``: the mass matrix's terms of ``T₃ + T₄`` with the root's
        angular acceleration.

        ``Zᵢ = ∫ρA (∂r/∂d)ᵀ (eᵢ × r)`` beyond ``T₂``'s is the beam rows' ``∂/∂αᵢ``
        (and, transposed with a minus sign, the moment's ``∂/∂d̈``); ``J₃₄`` the
        inertia about O of degrees 3 and 4
        (``∫ρA [(2 u₁·r₂ + |r₂|²) 1 − u₁r₂ᵀ − r₂u₁ᵀ − r₂r₂ᵀ]``), the moment's ``−∂/∂α``.
        """
        r2, u, p, ut, rt, _ = parts
        mr = self.m_el * r2  # (n_el, nq)
        zero = np.zeros_like(u)
        tip = ut is not None
        mt = self.m_tip if tip else 0.0
        Z = np.zeros((self.n, 3))
        # Φᵀ m (eᵢ × r₂) (e_y × e_x = −e_z, e_z × e_x = e_y) and (∂r₂ₓ/∂d)ᵀ m (eᵢ × u₁)ₓ
        # ((e_y × u)ₓ = u_z, (e_z × u)ₓ = −u_y)
        f = zero.copy()
        f[:, 2] = -mr
        Z[:, 1] = self._assemble(f, self.m_el * u[:, 2], np.array((0.0, 0.0, -mt * rt[0])) if tip
                                 else None, mt * ut[2, 0] if tip else 0.0, p)  # fmt: skip
        f = zero.copy()
        f[:, 1] = mr
        Z[:, 2] = self._assemble(f, -self.m_el * u[:, 1], np.array((0.0, mt * rt[0], 0.0)) if tip
                                 else None, -mt * ut[1, 0] if tip else 0.0, p)  # fmt: skip
        mu = np.einsum("eq,eiq->i", mr, u)  # ∫ρA r₂ₓ u₁
        rr = float(np.sum(mr * r2))
        if tip:
            mu = mu + mt * rt[0] * ut[:, 0]
            rr += mt * rt[0] ** 2
        J = (2.0 * mu[0] + rr) * np.eye(3)
        J[0, :] -= mu
        J[:, 0] -= mu
        J[0, 0] -= rr
        return Z, J

    def tension_band(self, parts) -> np.ndarray:
        """``∂rows/∂d`` at a fixed tension of the axial inertia, banded ``(n, ldab)``: the
        geometric stiffness ``−Σ_p t_p D_pᵀ D_p`` of the slope points' weights ``t``."""
        t = parts[5]  # (n_el, Q)
        n_el, nq = self.n_el, self.nq
        D = self.S[:, 3 * nq :].reshape(n_el, 2, self.Q, -1)  # the slope rows, v' and w'
        E = -weighted_gram(t[:, None, :], D, D)
        return self.assembler.matrix(E)

    # ------------------------------------------------------------------ Newton
    def element_vectors(self, d) -> np.ndarray:
        """``g_e = H_e d`` on each element's DOFs, ``(n_el, e)``: ``∂Δh_e/∂d``."""
        de = np.where(self.keep, np.asarray(d)[np.maximum(self.idx, 0)], 0.0)
        return np.einsum("eij,ej->ei", self.H_el, de)

    def transform(self, d) -> AxialTransform:
        """The map to the Cartesian axial coordinates at ``d`` (:class:`AxialTransform`)."""
        return AxialTransform(self.element_vectors(d), self.gidx, self.s_nodes, self.n)

    def step_terms(self, d, cd: float) -> np.ndarray:
        """The step matrix's terms in the Cartesian axial coordinates beyond ``T₂``'s
        ``M + c_v C + c_d K``, banded ``(n, ldab)``: the axial stiffness's coupling with
        the foreshortening (``τₑᵀ kₑ τₑ − kₑ``, ``τₑ = 1 + e_s gₑᵀ``) and the mass of
        the axial motion the nodal coordinates do not carry (within each element).
        """
        g = self.element_vectors(d)  # (n_el, e)
        ku = self.k_el[:, :, self.s_local]  # (n_el, e): k_e e_s
        kss = ku[:, self.s_local]
        dK = (
            np.einsum("ei,ej->eij", ku, g)
            + np.einsum("ei,ej->eij", g, ku)
            + kss[:, None, None] * np.einsum("ei,ej->eij", g, g)
        )
        # δc_g = p_g − ξ_q g_e: the nested integral from the element's start minus its
        # linear interpolation between the nodes, on the element's DOFs
        de = np.where(self.keep, np.asarray(d)[np.maximum(self.idx, 0)], 0.0)
        sv = np.einsum("eqki,ei->eqk", self.sub_dv, de)
        sw = np.einsum("eqki,ei->eqk", self.sub_dw, de)
        p = np.einsum("eqk,eqk,eqki->eqi", self.W_sub, sv, self.sub_dv) + np.einsum(
            "eqk,eqk,eqki->eqi", self.W_sub, sw, self.sub_dw
        )
        dc = p - self.xi[None, :, None] * g[:, None, :]  # (n_el, nq, e)
        m, Ns = self.m_el, self.N_s
        mNs = weighted_gram(m, Ns, dc)
        dM = weighted_gram(m, dc, dc) - mNs - mNs.transpose(0, 2, 1)
        return self.assembler.matrix(dM + cd * dK)


class AxialTransform:
    """``δs = δũ + C_n δb``: the nodal stretch in terms of the Cartesian axial
    displacement ``ũᵢ = sᵢ − h(xᵢ)`` and the other DOFs, linearised at one ``d``.

    Row ``i`` of ``C_n`` is ``∂h(xᵢ)/∂d = Σ_{e < i} gₑ``. In these coordinates the
    mass of the second-order field and the axial stiffness are banded again (the
    foreshortening's nonlocal couplings are what the nodal stretch carries), so the
    Newton iterations of two-way runs solve there: ``J⁻¹ = T B⁻¹ Tᵀ`` (the step's
    products with ``T`` and ``Tᵀ`` are compiled, ``flexlink.engine.compiled``, on these
    arrays: ``g`` float64, ``gidx`` and ``s_nodes`` int64, contiguous).
    """

    def __init__(self, g, gidx, s_nodes, n) -> None:
        self.g = np.ascontiguousarray(g, dtype=float)  # (n_el, e): ∂Δh_e/∂d on element DOFs
        self.gidx = np.ascontiguousarray(gidx, dtype=np.int64)  # n: a clamped DOF
        self.s_nodes = np.ascontiguousarray(s_nodes, dtype=np.int64)  # s of nodes 1..n_el
        self.n = n
        self.pad = np.zeros(n + 1)

    def _sigma(self, Y: np.ndarray) -> np.ndarray:
        """``gₑ · Y`` per element: ``(n_el,)`` or ``(n_el, k)``."""
        if Y.ndim == 1:
            pad = self.pad
            pad[: self.n] = Y
            return np.einsum("ei,ei->e", self.g, pad[self.gidx])
        Yp = np.vstack([Y, np.zeros((1, Y.shape[1]))])
        return np.einsum("ei,eik->ek", self.g, Yp[self.gidx])

    def apply(self, Y: np.ndarray) -> np.ndarray:
        """``T Y`` (new coordinates to the model's), ``Y`` of shape (n,) or (n, k)."""
        out = np.array(Y, dtype=float, copy=True)
        out[self.s_nodes] += np.cumsum(self._sigma(out), axis=0)
        return out


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` for one vector ``a (3,)`` and points ``b (3, n)``."""
    return np.stack([
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ])  # fmt: skip


def _cross_pts(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a × b`` point by point, ``(3, n)``."""
    return np.stack([
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ])  # fmt: skip
