"""One flexible link's residual in one compiled pass: the beam rows and the wrench on its
support, the arithmetic of :meth:`CoupledKernel.residual` without derivatives.

A coupled step evaluates each link's residual two or three times, and each evaluation
is a few hundred numpy operations on arrays of tens of numbers (the band products of
the components, the wrench's bilinear forms, ``T₃ + T₄``'s nested integrals, the
quartic bending's gradient), where the call overhead, not the arithmetic, sets the
time. :func:`link_residual` does the same arithmetic in one function compiled by
numba (the ``engine`` extra), on the same precomputed data
(:class:`~.link_block.LinkBlock`, :class:`~flexlink.analysis.foreshortening.ForeshorteningInertia`,
:class:`~flexlink.fe.curvature.QuarticBending`): the numpy path stays the reference
(and what the Jacobian's derivatives use), and ``tests/engine/test_compiled.py``
holds the two to each other.

Functions are compiled once per machine (numba's cache, beside this file or in the
user's cache folder) on the first coupled run.
"""

from __future__ import annotations

import numpy as np

try:
    import numba
except ImportError as exc:  # pragma: no cover - the engine extra installs it
    raise ImportError(
        "flexlink's coupled runs need numba: install the engine extra, pip install "
        f'"flexlink[engine]" (numba==0.68.1) ({exc})'
    ) from exc

__all__ = [
    "LinkData", "axial_apply", "axial_apply_t", "axial_apply_t_cols", "band_solve",
    "eliminate", "interface_step", "link_residual", "moments_wrench", "root_kinematics",
    "tip_coordinates", "tip_evaluate", "update",
]  # fmt: skip


def _njit(fn):
    # reassociation and contraction let the sums vectorise. Neither "no NaN", "no inf" nor
    # "no signed zeros" is assumed: with the last LLVM would fold (x + y) − x to y, which
    # turns an inf or a NaN into a finite number; without it a non-finite state propagates
    return numba.njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})(fn)


#: The index arrays' type: 32-bit halves their share of the constants a residual reads
#: (a link's are some 190 kB with 64-bit indices, read 2–3 times a step from the caches;
#: 1.03–1.06× on the planar arm's two-way run, in one process against 64-bit ones).
_INT = np.int32


class LinkData:
    """The constant arrays of one link that :func:`link_residual` reads, gathered once.

    Parameters
    ----------
    L : LinkBlock
        The link's block (its ``fore`` and ``quartic`` may be None: no ``T₃ + T₄``).
    """

    def __init__(self, L) -> None:
        f64 = np.float64
        self.n, self.kl = L.n, L.kl
        # the used components' bands, nonzeros by (row, component): most entries are zero
        # (an axial DOF couples with axial DOFs only)
        self.r_ptr, self.r_col, self.r_val = _sparse_rows(L.rows)
        self.nu = L.rows.shape[1]
        self.coef_map = np.ascontiguousarray(L.coef_map, dtype=f64)  # (2nu, 16)
        self.load_rows = np.ascontiguousarray(L.load_rows, dtype=f64)  # (16, n)
        a_R, b_R = L.damping if L.damping is not None else (0.0, 0.0)
        self.rayleigh = np.array([a_R, b_R], dtype=f64)
        self.elastic = int(L.elastic)
        self.has_hinge = L.hinge_rows is not None
        self.hinge_rows = L.hinge_rows if self.has_hinge else np.zeros((L.n, 2 * L.kl + 1))
        self.lin = np.ascontiguousarray(L.lin, dtype=f64)  # (12, n)
        self.q_ptr, self.q_i, self.q_m, self.q_val = _sparse_forms(L.quad_bands, L.n, L.kl)
        self.inert = L.inert_vec  # m, S0 (3), J0 (6)
        F, Qb = L.fore, L.quartic
        self.full = F is not None
        if F is None:  # placeholders of the right rank, never read
            z3, z2, zi = np.zeros((1, 1, 1)), np.zeros((1, 1)), np.zeros((1, 1), dtype=_INT)
            self.S, self.gidx, self.m_el, self.Nc = z3, zi, z2, np.zeros((3, 1))
            self.m_tip, self.nq, self.Q = 0.0, 1, 1
            self.S_cols = self.S_rows = np.zeros((1, 1), dtype=_INT)
            self.p_row, self.p_w = np.zeros(1, dtype=_INT), np.zeros((1, 1))
            self.qs = (z3, z3, z3, z3, z2, z2, z2)
            self.idx = zi
        else:
            self.S = np.ascontiguousarray(F.S, dtype=f64)  # (n_el, K, e)
            self.gidx = np.ascontiguousarray(F.gidx, dtype=_INT)  # n: a clamped DOF
            self.m_el = np.ascontiguousarray(F.m_el, dtype=f64)
            self.Nc = np.ascontiguousarray(F.Nc if F.has_tip else np.zeros((3, F.S.shape[2])))
            self.m_tip = float(F.m_tip) if F.has_tip else 0.0
            self.nq, self.Q = int(F.nq), int(F.Q)
            self.S_cols, self.S_rows = _pattern(self.S)
            # each slope point enters one partial integral (a nested point its Gauss
            # point's, a Gauss point the element's): the row of Wn it sits in, and its weight
            Wn = np.asarray(F.Wn, dtype=f64)  # (n_el, nq + 1, Q)
            nz = Wn != 0.0
            if not (np.all(nz.sum(axis=1) == 1) and np.all(nz == nz[0])):  # pragma: no cover
                raise AssertionError("a slope point outside exactly one partial integral")
            self.p_row = np.ascontiguousarray(np.argmax(nz[0], axis=0).astype(_INT))
            self.p_w = np.ascontiguousarray(np.take_along_axis(
                Wn, self.p_row[None, None, :], axis=1)[:, 0, :])  # fmt: skip
            self.qs = tuple(
                np.ascontiguousarray(a, dtype=f64)
                for a in (Qb.slope_v, Qb.slope_w, Qb.curv_v, Qb.curv_w, Qb.root_v, Qb.root_w, Qb.W)
            )
            self.idx = np.ascontiguousarray(Qb.idx, dtype=_INT)  # −1: a clamped DOF
        self.has_tip = F is not None and F.has_tip
        # the constants in link_residual's order
        self.args = (
            self.r_ptr, self.r_col, self.r_val, self.nu, self.coef_map, self.load_rows,
            self.rayleigh, self.elastic, self.hinge_rows, self.has_hinge, self.lin, self.q_ptr,
            self.q_i, self.q_m, self.q_val, self.inert, self.full, self.S, self.S_cols,
            self.S_rows, self.p_row, self.p_w, self.gidx, self.m_el, self.Nc, self.m_tip,
            self.has_tip, self.nq, self.Q, *self.qs, self.idx,
        )  # fmt: skip
        # work arrays, reused
        self.out_r = np.zeros(L.n)
        self.out_w = np.zeros(6)

    def residual(self, kin, d, dd, ddd, rows: bool = True):
        """``(R_b (n,), w (6,))`` at one iterate: :func:`link_residual` on this link
        (``rows`` False: the wrench only, ``R_b`` None)."""
        link_residual(kin, d, dd, ddd, *self.args, rows, self.out_r, self.out_w)
        return (self.out_r.copy() if rows else None), self.out_w.copy()


def _sparse_rows(rows: np.ndarray):
    """``(ptr, col, val)``: the nonzeros of row-oriented bands ``rows (n, nu, 2kl + 1)``
    (``rows[i, c, k] = A_c[i, i + k − kl]``), ordered by row ``i`` then component ``c``;
    ``ptr (n nu + 1)`` starts each ``(i, c)``, ``col`` holds the column ``i + k − kl``."""
    n, nu, width = rows.shape
    kl = (width - 1) // 2
    i, c, k = np.nonzero(rows)  # in C order: by i, then c, then k
    inside = (i + k - kl >= 0) & (i + k - kl < n)  # the corners pair with padding
    i, c, k = i[inside], c[inside], k[inside]
    ptr = np.zeros(n * nu + 1, dtype=_INT)
    np.add.at(ptr, 1 + i * nu + c, 1)
    return np.cumsum(ptr).astype(_INT), (i + k - kl).astype(_INT), rows[i, c, k].astype(np.float64)


def _sparse_forms(quad_bands: np.ndarray, n: int, kl: int):
    """``(ptr, i, m, val)``: the nonzeros of the wrench's 12 quadratic parts, compact bands
    ``(12, n (2kl + 1))`` with entry ``(i, j)`` at row ``i``, column ``m = i + j − kl``;
    ``ptr (13)`` starts each part."""
    width = 2 * kl + 1
    part, flat = np.nonzero(quad_bands)
    i, j = np.divmod(flat, width)
    m = i + j - kl
    inside = (m >= 0) & (m < n)  # a band's corners pair with the padding's zeros
    part, flat, i, m = part[inside], flat[inside], i[inside], m[inside]
    ptr = np.zeros(13, dtype=_INT)
    np.add.at(ptr, 1 + part, 1)
    val = quad_bands[part, flat].astype(np.float64)
    return np.cumsum(ptr).astype(_INT), i.astype(_INT), m.astype(_INT), val


def _pattern(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the stacked shapes ``S (n_el, K, e)`` can be nonzero, in any element:
    ``cols (K, 1 + c)`` (row ``r``: its count, then the DOFs ``a`` with ``S[:, r, a] ≠ 0``)
    and ``rows (e, 1 + c')`` (the same by DOF): most of each row is zero (a shape
    function of ``s`` reads the two axial DOFs of ten)."""
    nz = np.any(S != 0.0, axis=0)  # (K, e)

    def packed(mask):
        width = 1 + int(mask.sum(axis=1).max(initial=0))
        out = np.zeros((mask.shape[0], width), dtype=_INT)
        for r, row in enumerate(mask):
            idx = np.flatnonzero(row)
            out[r, 0] = idx.size
            out[r, 1 : 1 + idx.size] = idx
        return out

    return packed(nz), packed(nz.T)


@_njit
def _q16(kin, out):
    """The 16 motion scalars ``[1, ω, α, ω², ωᵢωⱼ, Ā − g]`` of 15 kinematics numbers."""
    wx, wy, wz = kin[3], kin[4], kin[5]
    out[0] = 1.0
    out[1], out[2], out[3] = wx, wy, wz
    out[4], out[5], out[6] = kin[9], kin[10], kin[11]
    out[7], out[8], out[9] = wx * wx, wy * wy, wz * wz
    out[10], out[11], out[12] = wx * wy, wx * wz, wy * wz
    out[13], out[14], out[15] = kin[6] - kin[12], kin[7] - kin[13], kin[8] - kin[14]


@_njit
def _t2_rows(q16, d, dd, ddd, r_ptr, r_col, r_val, nu, coef_map, load_rows, rayleigh, elastic,
             hinge_rows, has_hinge, out):  # fmt: skip
    """``M d̈ + K(q16) d + C(q16) ḋ − F(q16)`` (+ a hinge's dampers) into ``out``:
    ``Σ_c A_c x_c`` with ``x_c = k_c d + c_c ḋ`` (and ``+ d̈`` for the mass, ``c = 0``)."""
    n = d.shape[0]
    coef = np.empty(coef_map.shape[0])  # coef_map @ q16 (a loop: no BLAS call)
    for r in range(coef_map.shape[0]):
        acc = 0.0
        for k in range(16):
            acc += coef_map[r, k] * q16[k]
        coef[r] = acc
    coef[nu] += rayleigh[0]
    coef[nu + elastic] += rayleigh[1]
    xc = np.empty((nu, n))
    for c in range(nu):
        kc, cc = coef[c], coef[nu + c]
        if c == 0:
            for m in range(n):
                xc[c, m] = kc * d[m] + cc * dd[m] + ddd[m]
        else:
            for m in range(n):
                xc[c, m] = kc * d[m] + cc * dd[m]
    for i in range(n):
        acc = 0.0
        for k in range(16):
            acc -= q16[k] * load_rows[k, i]
        for c in range(nu):
            for t in range(r_ptr[i * nu + c], r_ptr[i * nu + c + 1]):
                acc += r_val[t] * xc[c, r_col[t]]
        out[i] = acc
    if has_hinge:
        width = hinge_rows.shape[1]
        kl = (width - 1) // 2
        for i in range(n):
            acc = 0.0
            for j in range(max(0, kl - i), min(width, n + kl - i)):
                acc += hinge_rows[i, j] * dd[i + j - kl]
            out[i] += acc


@_njit
def _t2_wrench(kin, d, dd, ddd, lin, q_ptr, q_i, q_m, q_val, inert, out):
    """The ``T₂`` wrench ``[f, n]`` on the support (:func:`~.link_block.wrench_of`)."""
    n = d.shape[0]
    # the bilinear forms (d, d), (ḋ, d), (d̈, d), (ḋ, ḋ) of the 12 quadratic parts
    qf = np.zeros((12, 4))
    for k in range(12):
        s0 = s1 = s2 = s3 = 0.0
        for t in range(q_ptr[k], q_ptr[k + 1]):
            i, m, w = q_i[t], q_m[t], q_val[t]
            wd, wdd = w * d[i], w * dd[i]
            s0 += wd * d[m]
            s1 += wd * dd[m]
            s2 += wd * ddd[m]
            s3 += wdd * dd[m]
        qf[k, 0], qf[k, 1], qf[k, 2], qf[k, 3] = s0, s1, s2, s3
    lin3 = np.zeros((12, 3))  # the linear parts with d, ḋ, d̈
    for k in range(12):
        s0 = s1 = s2 = 0.0
        for i in range(n):
            c = lin[k, i]
            s0 += c * d[i]
            s1 += c * dd[i]
            s2 += c * ddd[i]
        lin3[k, 0], lin3[k, 1], lin3[k, 2] = s0, s1, s2
    moments_wrench(kin, lin3, qf, inert, out)


@_njit
def moments_wrench(kin, lin3, qf, inert, out):
    """The wrench ``[f, n]`` on the support by momentum balance, into ``out (6,)``.

    ``lin3 (12, 3)``: the linear parts of ``S``, ``J`` (xx, yy, zz, xy, xz, yz) and
    ``h`` with ``d``, ``ḋ``, ``d̈``; ``qf (12, 4)``: their bilinear forms ``(d, d)``,
    ``(ḋ, d)``, ``(d̈, d)``, ``(ḋ, ḋ)``; ``inert``: ``m``, ``S₀`` (3), ``J₀`` (6);
    ``kin``: the root's 15 kinematics numbers. The one formula both paths use
    (:func:`~.link_block.wrench_of`).
    """
    m = inert[0]
    Sx = inert[1] + lin3[0, 0] + 0.5 * qf[0, 0]
    Sy = inert[2] + lin3[1, 0] + 0.5 * qf[1, 0]
    Sz = inert[3] + lin3[2, 0] + 0.5 * qf[2, 0]
    sx, sy, sz = lin3[0, 1] + qf[0, 1], lin3[1, 1] + qf[1, 1], lin3[2, 1] + qf[2, 1]
    ssx = lin3[0, 2] + qf[0, 2] + qf[0, 3]
    ssy = lin3[1, 2] + qf[1, 2] + qf[1, 3]
    ssz = lin3[2, 2] + qf[2, 2] + qf[2, 3]
    Je = np.empty(6)
    Jd = np.empty(6)
    for k in range(6):
        Je[k] = inert[4 + k] + lin3[3 + k, 0] + 0.5 * qf[3 + k, 0]
        Jd[k] = lin3[3 + k, 1] + qf[3 + k, 1]
    hx, hy, hz = lin3[9, 1] + qf[9, 1], lin3[10, 1] + qf[10, 1], lin3[11, 1] + qf[11, 1]
    hdx = lin3[9, 2] + qf[9, 2] + qf[9, 3]
    hdy = lin3[10, 2] + qf[10, 2] + qf[10, 3]
    hdz = lin3[11, 2] + qf[11, 2] + qf[11, 3]
    Jxx, Jyy, Jzz, Jxy, Jxz, Jyz = Je[0], Je[1], Je[2], Je[3], Je[4], Je[5]
    wx, wy, wz = kin[3], kin[4], kin[5]
    Ax, Ay, Az = kin[6] - kin[12], kin[7] - kin[13], kin[8] - kin[14]
    ax_, ay_, az_ = kin[9], kin[10], kin[11]
    cx, cy, cz = wy * Sz - wz * Sy, wz * Sx - wx * Sz, wx * Sy - wy * Sx
    out[0] = -m * Ax - (ay_ * Sz - az_ * Sy) - (wy * cz - wz * cy) - 2.0 * (wy * sz - wz * sy) - ssx
    out[1] = -m * Ay - (az_ * Sx - ax_ * Sz) - (wz * cx - wx * cz) - 2.0 * (wz * sx - wx * sz) - ssy
    out[2] = -m * Az - (ax_ * Sy - ay_ * Sx) - (wx * cy - wy * cx) - 2.0 * (wx * sy - wy * sx) - ssz
    Jwx = Jxx * wx + Jxy * wy + Jxz * wz
    Jwy = Jxy * wx + Jyy * wy + Jyz * wz
    Jwz = Jxz * wx + Jyz * wy + Jzz * wz
    Jax = Jxx * ax_ + Jxy * ay_ + Jxz * az_
    Jay = Jxy * ax_ + Jyy * ay_ + Jyz * az_
    Jaz = Jxz * ax_ + Jyz * ay_ + Jzz * az_
    Jdx = Jd[0] * wx + Jd[3] * wy + Jd[4] * wz
    Jdy = Jd[3] * wx + Jd[1] * wy + Jd[5] * wz
    Jdz = Jd[4] * wx + Jd[5] * wy + Jd[2] * wz
    out[3] = -(Sy * Az - Sz * Ay) - Jax - (wy * Jwz - wz * Jwy) - Jdx - hdx - (wy * hz - wz * hy)
    out[4] = -(Sz * Ax - Sx * Az) - Jay - (wz * Jwx - wx * Jwz) - Jdy - hdy - (wz * hx - wx * hz)
    out[5] = -(Sx * Ay - Sy * Ax) - Jaz - (wx * Jwy - wy * Jwx) - Jdz - hdz - (wx * hy - wy * hx)


@_njit
def _foreshortening(kin, d, dd, ddd, S, S_cols, S_rows, p_row, p_w, gidx, m_el, Nc, m_tip,
                    has_tip, nq, Q, rows, rows_out, w_out):  # fmt: skip
    """``T₃ + T₄``'s beam rows (added to ``rows_out``) and moment (added to ``w_out[3:]``):
    :meth:`~flexlink.analysis.foreshortening.ForeshorteningInertia.evaluate`."""
    n = d.shape[0]
    n_el, nK, ne = S.shape
    # the element DOFs of [d, ḋ, d̈] and their fields Y = S Xe
    Y = np.zeros((n_el, nK, 3))
    Xe = np.zeros((n_el, ne, 3))
    for e in range(n_el):
        for a in range(ne):
            g = gidx[e, a]
            if g < n:
                Xe[e, a, 0], Xe[e, a, 1], Xe[e, a, 2] = d[g], dd[g], ddd[g]
        for r in range(nK):
            y0 = y1 = y2 = 0.0
            for t in range(1, 1 + S_cols[r, 0]):
                a = S_cols[r, t]
                s = S[e, r, a]
                y0 += s * Xe[e, a, 0]
                y1 += s * Xe[e, a, 1]
                y2 += s * Xe[e, a, 2]
            Y[e, r, 0], Y[e, r, 1], Y[e, r, 2] = y0, y1, y2
    base = 3 * nq
    # the integrands of r₂ and its rates at the slope points, then the nested integrals
    R = np.zeros((n_el, nq + 1, 3))
    for e in range(n_el):
        for p in range(Q):
            z0 = z1 = z2 = 0.0
            for f in range(2):
                r = base + f * Q + p
                s0, s1, s2 = Y[e, r, 0], Y[e, r, 1], Y[e, r, 2]
                z0 += s0 * s0
                z1 += s0 * s1
                z2 += s0 * s2 + s1 * s1
            r, w = p_row[p], p_w[e, p]
            R[e, r, 0] -= 0.5 * w * z0
            R[e, r, 1] -= w * z1
            R[e, r, 2] -= w * z2
    before = np.zeros(3)  # Σ over the elements before
    r2 = np.zeros((n_el, 3, nq))
    for e in range(n_el):
        for q in range(nq):
            for j in range(3):
                r2[e, j, q] = R[e, q, j] + before[j]
        for j in range(3):
            before[j] += R[e, nq, j]
    wx, wy, wz = kin[3], kin[4], kin[5]
    ax, ay, az = kin[9], kin[10], kin[11]
    Om = np.empty((3, 3))
    Om[0, 0], Om[0, 1], Om[0, 2] = 0.0, -wz, wy
    Om[1, 0], Om[1, 1], Om[1, 2] = wz, 0.0, -wx
    Om[2, 0], Om[2, 1], Om[2, 2] = -wy, wx, 0.0
    Om1 = np.empty((3, 3))  # skew(α) + Ω Ω (loops: no BLAS call)
    Om1[0, 0], Om1[0, 1], Om1[0, 2] = 0.0, -az, ay
    Om1[1, 0], Om1[1, 1], Om1[1, 2] = az, 0.0, -ax
    Om1[2, 0], Om1[2, 1], Om1[2, 2] = -ay, ax, 0.0
    for i in range(3):
        for j in range(3):
            Om1[i, j] += Om[i, 0] * Om[0, j] + Om[i, 1] * Om[1, j] + Om[i, 2] * Om[2, j]
    ma2 = np.zeros((n_el, 3, nq))
    c = np.zeros((n_el, nq))  # m (a₁ + a₂)ₓ: the axial inertia's tension
    Mu = np.zeros((3, 3))
    qv = np.zeros(3)
    for e in range(n_el):
        for q in range(nq):
            m = m_el[e, q]
            # s, v, w at the point, their rates and accelerations
            u0, u1, u2 = Y[e, q, 0], Y[e, nq + q, 0], Y[e, 2 * nq + q, 0]
            v0, v1, v2 = Y[e, q, 1], Y[e, nq + q, 1], Y[e, 2 * nq + q, 1]
            # a₁ = Ω₁ u₁ + 2 Ω u̇₁ + ü₁
            a10 = Om1[0, 0] * u0 + Om1[0, 1] * u1 + Om1[0, 2] * u2 + 2.0 * (
                Om[0, 1] * v1 + Om[0, 2] * v2) + Y[e, q, 2]  # fmt: skip
            a11 = Om1[1, 0] * u0 + Om1[1, 1] * u1 + Om1[1, 2] * u2 + 2.0 * (
                Om[1, 0] * v0 + Om[1, 2] * v2) + Y[e, nq + q, 2]  # fmt: skip
            a12 = Om1[2, 0] * u0 + Om1[2, 1] * u1 + Om1[2, 2] * u2 + 2.0 * (
                Om[2, 0] * v0 + Om[2, 1] * v1) + Y[e, 2 * nq + q, 2]  # fmt: skip
            x0, x1, x2 = r2[e, 0, q], r2[e, 1, q], r2[e, 2, q]
            # a₂ = Ω₁ r₂ + 2 Ω ṙ₂ + r̈₂, r₂ = r₂ₓ e_x (Ω's diagonal is zero)
            a20 = Om1[0, 0] * x0 + x2
            a21 = Om1[1, 0] * x0 + 2.0 * Om[1, 0] * x1
            a22 = Om1[2, 0] * x0 + 2.0 * Om[2, 0] * x1
            b0, b1, b2 = m * a20, m * a21, m * a22
            ma2[e, 0, q], ma2[e, 1, q], ma2[e, 2, q] = b0, b1, b2
            rr = m * x0
            qv[0] += rr * (a10 + a20)
            qv[1] += rr * (a11 + a21)
            qv[2] += rr * (a12 + a22)
            c[e, q] = m * (a10 + a20)
            Mu[0, 0] += u0 * b0
            Mu[0, 1] += u0 * b1
            Mu[0, 2] += u0 * b2
            Mu[1, 0] += u1 * b0
            Mu[1, 1] += u1 * b1
            Mu[1, 2] += u1 * b2
            Mu[2, 0] += u2 * b0
            Mu[2, 1] += u2 * b1
            Mu[2, 2] += u2 * b2
    f3_tip = np.zeros(3)
    c_tip = 0.0
    if has_tip:
        ut = np.zeros((3, 3))  # s, v, w of the tip body's centre and their rates: Nc Xe
        for i in range(3):
            for j in range(3):
                for a in range(ne):
                    ut[i, j] += Nc[i, a] * Xe[n_el - 1, a, j]
        rt0, rt1, rt2 = before[0], before[1], before[2]
        a1t = np.zeros(3)
        a2t = np.zeros(3)
        for i in range(3):
            a1t[i] = (Om1[i, 0] * ut[0, 0] + Om1[i, 1] * ut[1, 0] + Om1[i, 2] * ut[2, 0]
                      + 2.0 * (Om[i, 0] * ut[0, 1] + Om[i, 1] * ut[1, 1] + Om[i, 2] * ut[2, 1])
                      + ut[i, 2])  # fmt: skip
            a2t[i] = Om1[i, 0] * rt0 + 2.0 * Om[i, 0] * rt1 + (rt2 if i == 0 else 0.0)
            f3_tip[i] = m_tip * a2t[i]
        c_tip = m_tip * (a1t[0] + a2t[0])
        for i in range(3):
            for j in range(3):
                Mu[i, j] += ut[i, 0] * f3_tip[j]
            qv[i] += m_tip * rt0 * (a1t[i] + a2t[i])
    w_out[3] += Mu[2, 1] - Mu[1, 2]
    w_out[4] += Mu[0, 2] - Mu[2, 0] + qv[2]
    w_out[5] += Mu[1, 0] - Mu[0, 1] - qv[1]
    if not rows:
        return
    # the rows: Σ_g [Φ_gᵀ m a₂ + c_g ∂r₂ₓ,g/∂d] (each slope point's weight t)
    tail = c_tip
    vec = np.zeros((n_el, ne))
    coef = np.zeros(nK)
    wgt = np.zeros(nq + 1)
    for e in range(n_el - 1, -1, -1):
        per = 0.0
        for q in range(nq):
            per += c[e, q]
            wgt[q] = c[e, q]
        wgt[nq] = tail
        tail += per
        for i in range(3):
            for q in range(nq):
                coef[i * nq + q] = ma2[e, i, q]
        for p in range(Q):
            t = p_w[e, p] * wgt[p_row[p]]
            for f in range(2):
                coef[base + f * Q + p] = -t * Y[e, base + f * Q + p, 0]
        for a in range(ne):
            s = 0.0
            for t in range(1, 1 + S_rows[a, 0]):
                r = S_rows[a, t]
                s += S[e, r, a] * coef[r]
            vec[e, a] = s
    if has_tip:
        for a in range(ne):
            vec[n_el - 1, a] += Nc[0, a] * f3_tip[0] + Nc[1, a] * f3_tip[1] + Nc[2, a] * f3_tip[2]
    for e in range(n_el):
        for a in range(ne):
            g = gidx[e, a]
            if g < n:
                rows_out[g] += vec[e, a]


@_njit
def _quartic_gradient(d, slope_v, slope_w, curv_v, curv_w, root_v, root_w, W, idx, out):
    """``∂U₄/∂d`` added to ``out`` (:meth:`~flexlink.fe.curvature.QuarticBending.gradient`)."""
    n_el, nq, ne = slope_v.shape
    de = np.zeros(ne)
    for e in range(n_el):
        for a in range(ne):
            g = idx[e, a]
            de[a] = d[g] if g >= 0 else 0.0
        for q in range(nq):
            pv = pw = cv = cw = 0.0
            for a in range(ne):
                pv += slope_v[e, q, a] * de[a]
                pw += slope_w[e, q, a] * de[a]
                cv += curv_v[e, q, a] * de[a]
                cw += curv_w[e, q, a] * de[a]
            rv, rw = root_v[e, q], root_w[e, q]
            wa = W[e, q] * (rv * pv * cv + rw * pw * cw)
            if wa == 0.0:
                continue
            for a in range(ne):
                g = idx[e, a]
                if g >= 0:
                    gq = rv * (cv * slope_v[e, q, a] + pv * curv_v[e, q, a]) + rw * (
                        cw * slope_w[e, q, a] + pw * curv_w[e, q, a]
                    )
                    out[g] += wa * gq


@_njit
def link_residual(kin, d, dd, ddd, r_ptr, r_col, r_val, nu, coef_map, load_rows, rayleigh,
                  elastic, hinge_rows, has_hinge, lin, q_ptr, q_i, q_m, q_val, inert, full, S,
                  S_cols, S_rows, p_row, p_w, gidx, m_el, Nc, m_tip, has_tip, nq, Q, slope_v,
                  slope_w, curv_v, curv_w, root_v, root_w, W, idx, rows, out_rows,
                  out_wrench):  # fmt: skip
    """One link's beam rows and its wrench on the support at one iterate.

    ``out_rows (n,)`` receives ``M d̈ + C ḋ + K d − F`` with the motion's
    coefficients, a hinge's dampers, and (``full``) ``T₃ + T₄``'s rows and the
    quartic bending's gradient; ``out_wrench (6,)`` the ``T₂`` wrench ``[f, n]`` in
    ``b`` and (``full``) ``T₃ + T₄``'s moment. ``kin`` holds the root's 15
    kinematics numbers ``(V_O, ω, Ā_O, α, g)``. The tip's load ``Gᵀ τ_e`` and modal
    damping are the caller's.
    """
    q16 = np.empty(16)
    _q16(kin, q16)
    _t2_wrench(kin, d, dd, ddd, lin, q_ptr, q_i, q_m, q_val, inert, out_wrench)
    if not rows:  # the wrench only (the torques at a state, not a Newton iterate)
        if full:
            _foreshortening(kin, d, dd, ddd, S, S_cols, S_rows, p_row, p_w, gidx, m_el, Nc,
                            m_tip, has_tip, nq, Q, False, out_rows, out_wrench)  # fmt: skip
        return
    _t2_rows(q16, d, dd, ddd, r_ptr, r_col, r_val, nu, coef_map, load_rows, rayleigh, elastic,
             hinge_rows, has_hinge, out_rows)  # fmt: skip
    if full:
        _foreshortening(kin, d, dd, ddd, S, S_cols, S_rows, p_row, p_w, gidx, m_el, Nc, m_tip,
                        has_tip, nq, Q, True, out_rows, out_wrench)  # fmt: skip
        _quartic_gradient(d, slope_v, slope_w, curv_v, curv_w, root_v, root_w, W, idx, out_rows)


@_njit
def root_kinematics(vj, aj, R_oj, g_o, X, R_jb, identity, out):
    """The 15 kinematics numbers ``(V_O, ω, Ā_O, α, g)`` of a link's root in ``b`` into
    ``out``, from its joint's twist ``vj`` and spatial acceleration ``aj`` (local), the
    joint's rotation ``R_oj`` and gravity ``g_o`` in the world; ``X`` (6, 6) and ``R_jb``
    map the joint frame to ``b`` (``identity``: b is the joint frame)."""
    if identity:
        for i in range(6):
            out[i] = vj[i]
            out[6 + i] = aj[i]
    else:
        for i in range(6):
            sv = sa = 0.0
            for j in range(6):
                sv += X[i, j] * vj[j]
                sa += X[i, j] * aj[j]
            out[i] = sv
            out[6 + i] = sa
    vx, vy, vz, wx, wy, wz = out[0], out[1], out[2], out[3], out[4], out[5]
    out[6] += wy * vz - wz * vy
    out[7] += wz * vx - wx * vz
    out[8] += wx * vy - wy * vx
    for i in range(3):  # g in the joint frame, then in b
        out[12 + i] = g_o[0] * R_oj[0, i] + g_o[1] * R_oj[1, i] + g_o[2] * R_oj[2, i]
    if not identity:
        g0, g1, g2 = out[12], out[13], out[14]
        for i in range(3):
            out[12 + i] = g0 * R_jb[0, i] + g1 * R_jb[1, i] + g2 * R_jb[2, i]


@_njit
def axial_apply_t(R, g, gidx, s_nodes, out):
    """``out = Tᵀ R`` of an :class:`~flexlink.analysis.foreshortening.AxialTransform`
    (``g (n_el, e)``, ``gidx`` with ``n`` at a clamped DOF, ``s_nodes``), ``R (n,)``."""
    n = R.shape[0]
    n_el, ne = g.shape
    for i in range(n):
        out[i] = R[i]
    tail = 0.0
    for e in range(n_el - 1, -1, -1):
        tail += R[s_nodes[e]]
        for a in range(ne):
            j = gidx[e, a]
            if j < n:
                out[j] += g[e, a] * tail


@_njit
def axial_apply_t_cols(R, g, gidx, s_nodes, out):
    """``out = Tᵀ R`` column by column, ``R`` and ``out`` ``(n, k)``."""
    n, k = R.shape
    col = np.empty(n)
    res = np.empty(n)
    for j in range(k):
        for i in range(n):
            col[i] = R[i, j]
        axial_apply_t(col, g, gidx, s_nodes, res)
        for i in range(n):
            out[i, j] = res[i]


@_njit
def axial_apply(Y, g, gidx, s_nodes, out):
    """``out = T Y`` (``Y (n,)``, not ``out`` itself): the transform back to the model's
    coordinates."""
    n = Y.shape[0]
    n_el, ne = g.shape
    for i in range(n):
        out[i] = Y[i]
    cum = 0.0
    for e in range(n_el):
        s = 0.0
        for a in range(ne):
            j = gidx[e, a]
            if j < n:
                s += g[e, a] * Y[j]
        cum += s
        out[s_nodes[e]] += cum


@_njit
def band_solve(lu, piv, kl, b):
    """Solve ``S x = b`` in place with ``S``'s LU from LAPACK's ``dgbtrf`` (``ku = kl``,
    ``lu (3kl + 1, n)``, 0-based pivots): ``dgbtrs`` without its call overhead."""
    n = b.shape[0]
    kd = 2 * kl  # the diagonal's row: U holds kl + ku superdiagonals
    for j in range(n - 1):
        lm = min(kl, n - j - 1)
        p = piv[j]
        if p != j:
            b[p], b[j] = b[j], b[p]
        bj = b[j]
        for i in range(1, lm + 1):
            b[j + i] -= lu[kd + i, j] * bj
    for j in range(n - 1, -1, -1):
        b[j] /= lu[kd, j]
        t = b[j]
        for i in range(max(0, j - kd), j):
            b[i] -= t * lu[kd + i - j, j]


@_njit
def eliminate(y, lu, piv, kl, Wd, om):
    """``y ← S⁻¹ y`` and ``om = −Wd y`` (6,): one link's share of a Newton iteration."""
    band_solve(lu, piv, kl, y)
    n = y.shape[0]
    for r in range(6):
        s = 0.0
        for i in range(n):
            s += Wd[r, i] * y[i]
        om[r] = -s


@_njit
def update(y, SZ, du, has_T, g, gidx, s_nodes, ddd, work, delta):
    """``Δd̈ = T(−(y + SZ Δu))`` added to ``ddd`` in place; returns ``(max|Δd̈|, max|d̈|)``."""
    n, N = SZ.shape
    for i in range(n):
        s = y[i]
        for j in range(N):
            s += SZ[i, j] * du[j]
        work[i] = -s
    if has_T:
        axial_apply(work, g, gidx, s_nodes, delta)
    else:
        for i in range(n):
            delta[i] = work[i]
    big = 0.0
    top = 0.0
    for i in range(n):
        x = ddd[i] + delta[i]
        ddd[i] = x
        a = abs(delta[i])
        if a > big or a != a:
            big = a
        b = abs(x)
        if b > top or b != b:
            top = b
    return big, top


@_njit
def _band_matvec(H, x, out):
    """``out = A x`` for a band stored ``(n, 3kl + 1)`` with ``A[i, j] = H[j, 2kl + i − j]``."""
    n = x.shape[0]
    kl = (H.shape[1] - 1) // 3
    for i in range(n):
        s = 0.0
        for j in range(max(0, i - kl), min(n, i + kl + 1)):
            s += H[j, 2 * kl + i - j] * x[j]
        out[i] = s


@_njit
def _tip_coordinates(rows, H, tangent, d, Hd, e):
    """``e = E(d)`` into ``e (6,)`` and ``H d`` into ``Hd``; returns the slopes ``(θ_z, θ_y)``
    to first order, ``rows[3] d`` and ``rows[4] d``. The tip's axial coordinate loses the
    foreshortening ``½ dᵀH d``, the twist gains ``½ θ_y θ_z``, and an Euler–Bernoulli
    section's angles are the tangent's to third order: the tangent
    ``(1 − ½(a² + b²), a, b)``, ``a = v'``, ``b = w'``, turns by ``θ_z ≈ a + a³/6 + ab²/2``
    and ``θ_y ≈ −(b + b³/6)``."""
    n = d.shape[0]
    _band_matvec(H, d, Hd)
    dHd = 0.0
    for k in range(6):
        s = 0.0
        for i in range(n):
            s += rows[k, i] * d[i]  # a loop: no BLAS call
        e[k] = s
    for i in range(n):
        dHd += d[i] * Hd[i]
    tz, ty = e[3], e[4]
    e[0] -= 0.5 * dHd
    e[5] += 0.5 * ty * tz
    if tangent:
        a, b = tz, -ty
        e[3] += a**3 / 6.0 + 0.5 * a * b * b
        e[4] -= b**3 / 6.0
    return tz, ty


@_njit
def tip_coordinates(rows, H, tangent, D, E):
    """:meth:`~.augmented.TipMap.coordinates`: ``E[m] = E(D[m])`` for a history ``D (m, n)``."""
    Hd = np.empty(D.shape[1])
    for m in range(D.shape[0]):
        _tip_coordinates(rows, H, tangent, D[m], Hd, E[m])


@_njit
def tip_evaluate(rows, H, tangent, d, d_dot, d_ddot, e, e_dot, e_ddot, G):
    """:meth:`~.augmented.TipMap.evaluate` into ``e, ė, ë (6,)`` and ``G (6, n)``: ``e`` by
    :func:`_tip_coordinates`, its rates and ``G = ∂e/∂d`` by the chain rule."""
    n = d.shape[0]
    Hd = np.empty(n)
    Hv = np.empty(n)
    tz, ty = _tip_coordinates(rows, H, tangent, d, Hd, e)
    _band_matvec(H, d_dot, Hv)
    tzv = 0.0
    tyv = 0.0
    vHv = 0.0
    for i in range(n):
        tzv += rows[3, i] * d_dot[i]
        tyv += rows[4, i] * d_dot[i]
        vHv += d_dot[i] * Hv[i]
    for k in range(6):
        for i in range(n):
            G[k, i] = rows[k, i]
    for i in range(n):
        G[0, i] -= Hd[i]
        G[5, i] += 0.5 * (ty * rows[3, i] + tz * rows[4, i])
    for k in range(6):
        s1 = 0.0
        s2 = 0.0
        for i in range(n):
            s1 += G[k, i] * d_dot[i]
            s2 += G[k, i] * d_ddot[i]
        e_dot[k] = s1
        e_ddot[k] = s2
    e_ddot[0] -= vHv
    e_ddot[5] += tyv * tzv
    if tangent:  # the angles' rates from _tip_coordinates' third-order terms
        a, b = tz, -ty
        av, bv = tzv, -tyv
        aa = 0.0
        bb = 0.0
        for i in range(n):
            aa += rows[3, i] * d_ddot[i]
            bb -= rows[4, i] * d_ddot[i]
        za, zb = 0.5 * (a * a + b * b), a * b
        for i in range(n):
            G[3, i] += za * rows[3, i] - zb * rows[4, i]
            G[4, i] += 0.5 * b * b * rows[4, i]
        e_dot[3] += za * av + zb * bv
        e_dot[4] -= 0.5 * b * b * bv
        e_ddot[3] += za * aa + zb * bb + a * av * av + 2.0 * b * av * bv + a * bv * bv
        e_ddot[4] -= 0.5 * b * b * bb + b * bv * bv


@_njit
def interface_step(tau, tau_need, free, Ju, om, A_inv, rhs, du, vdot):
    """The interface's Newton update: ``rhs[:n_F] = (τ − τ_need)_F − J_u ω`` (the carriers'
    rows of ``rhs`` are the caller's), ``Δu = A⁻¹ rhs`` into ``du``, and ``v̇_F += Δu_F``.

    Returns ``(max(max|v̇|, 1), max|Δu_F|)`` with ``v̇`` before the update (a NaN
    propagates).
    """
    nF = free.shape[0]
    N = rhs.shape[0]
    for i in range(nF):
        s = tau[free[i]] - tau_need[free[i]]
        for j in range(om.shape[0]):
            s -= Ju[i, j] * om[j]
        rhs[i] = s
    for i in range(N):
        s = 0.0
        for j in range(N):
            s += A_inv[i, j] * rhs[j]
        du[i] = s
    scale = 1.0
    for i in range(vdot.shape[0]):
        a = abs(vdot[i])
        if a > scale or a != a:
            scale = a
    size = 0.0
    for i in range(nF):
        a = abs(du[i])
        if a > size or a != a:
            size = a
        vdot[free[i]] += du[i]
    return scale, size
