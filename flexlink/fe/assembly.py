"""Generic quadrature: shape functions to every component matrix of the spec.

One function serves every theory. It evaluates the theory's shape functions
at Gauss points of all elements at once and integrates the component
matrices of ``spec/equations.md`` as ``np.einsum`` over element stacks:

- ``P[a, b] = ∫ρA N_a N_bᵀ`` for ``a, b ∈ {s, v, w}`` (the translational
  mass ``M_t = Σ P[a, a]`` and the skew gyroscopic ``G_x, G_y, G_z`` are
  combinations of them);
- ``M_rot = ∫ρI_z N_ψv N_ψvᵀ + ∫ρI_y N_ψw N_ψwᵀ`` (Timoshenko rotary inertia);
- ``K_e``: elastic stiffness (Eqs. 68, 79, 104);
- ``K_N1 = ∫n₁ (N_v'N_v'ᵀ + N_w'N_w'ᵀ)`` and ``K_N2`` (motion-induced
  stiffness, Eq. 69), ``n₁ = ∫ₓᴸρA + m_tip``, ``n₂ = ∫ₓᴸρAη + m_tip L``;
- ``f0[a] = ∫ρA N_a`` and ``f1[a] = ∫ρA x N_a`` (rigid-acceleration loads);
- ``body``: the rigid tip body's own components (:func:`tip_body_terms`).

The tip body's mass enters every translational integral as a point mass at
its centre of mass, whose displacement ``u_c = N_c q`` follows the tip
section (``N_c = N_tip − [c×] R_tip``, :func:`tip_operators`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..beam import Beam
from .elements import Shapes, theory_of

#: Gauss–Legendre points per element; 5 points integrate degree 9 exactly,
#: above the degree 7 of the highest integrand (cubic n₂ times two slopes of
#: a cubic) for linearly varying properties.
N_GAUSS = 5

FIELDS = ("s", "v", "w")


@dataclass(frozen=True)
class ElementMatrices:
    """Element stacks of every component: ``(n_elements, e, e)`` or ``(n_elements, e)``.

    ``body`` holds the tip body's contributions by component name (those of
    ``STIFFNESS_COMPONENTS`` and ``LOAD_COMPONENTS`` in the model layer that
    it adds to or creates); empty without a body.
    """

    P: dict[tuple[str, str], np.ndarray]
    M_rot: np.ndarray
    K_e: np.ndarray
    K_N1: np.ndarray
    K_N2: np.ndarray
    f0: dict[str, np.ndarray]
    f1: dict[str, np.ndarray]
    body: dict[str, np.ndarray]


def gauss_points(n: int = N_GAUSS) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre points and weights on [0, 1]."""
    t, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (t + 1.0), 0.5 * w


def shear_parameters(beam: Beam) -> tuple[np.ndarray, np.ndarray]:
    """Per-element ``φ_v = 12 EI_z/(GA_y h²)`` and ``φ_w = 12 EI_y/(GA_z h²)`` (zeros for EB).

    Evaluated with the element's mid-point properties: the interdependent
    interpolation is exact for a uniform element and the quadrature carries
    any variation of the properties within it.
    """
    h = np.diff(beam.nodes)
    if not theory_of(beam).needs_shear:
        return np.zeros_like(h), np.zeros_like(h)
    p = beam.properties
    mid = 0.5 * (beam.nodes[:-1] + beam.nodes[1:])
    if p.twist is None:
        EI_z, EI_y, GA_y, GA_z = (p.at(n, mid) for n in ("EI_z", "EI_y", "GA_y", "GA_z"))
    else:  # the b-axis (diagonal) values of the twisted tensors
        D, S = p.tensor("EI", mid), p.tensor("GA", mid)
        EI_y, EI_z, GA_y, GA_z = D[:, 0, 0], D[:, 1, 1], S[:, 0, 0], S[:, 1, 1]
    if p.sc_y is not None or p.sc_z is not None:
        # A shear centre off the reference axis adds the twist's share to the
        # reference line's shear flexibility (GJ φ' = e_z V_v − e_y V_w, §5.1):
        # 1/GA_eff = 1/GA + e²/GJ keeps the element exact for a uniform static beam.
        GJ = p.at("GJ", mid)
        GA_y = 1.0 / (1.0 / GA_y + p.at("sc_z", mid) ** 2 / GJ)
        GA_z = 1.0 / (1.0 / GA_z + p.at("sc_y", mid) ** 2 / GJ)
    phi_v = 12.0 * EI_z / (GA_y * h**2)
    phi_w = 12.0 * EI_y / (GA_z * h**2)
    return phi_v, phi_w


def element_shapes(beam: Beam, xi) -> Shapes:
    """Shape functions of every element at local ``xi``; arrays ``(n_el, len(xi), e)``."""
    h = np.diff(beam.nodes)[:, None]
    phi_v, phi_w = shear_parameters(beam)
    xi = np.atleast_1d(np.asarray(xi, dtype=float))[None, :]
    return theory_of(beam).shapes(xi, h, phi_v[:, None], phi_w[:, None])


def quadrature(beam: Beam) -> tuple[np.ndarray, np.ndarray, Shapes]:
    """Gauss points of every element: positions ``x`` and weights ``W`` (m), shape
    ``(n_el, n_q)``, and the shape functions there."""
    xi, wq = gauss_points()
    x0, h = beam.nodes[:-1], np.diff(beam.nodes)
    x = x0[:, None] + h[:, None] * xi[None, :]
    W = h[:, None] * wq[None, :]
    return x, W, element_shapes(beam, xi)


def weighted_gram(w: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``Σ_q w[e, q] a[e, q, i] b[e, q, j]`` per element, ``(n_el, e, e)``, as one batched
    matrix product (``w (n_el, nq)``, ``a``, ``b`` ``(n_el, nq, e)``; more leading point
    axes in ``a`` and ``b`` are summed as well when ``w`` broadcasts over them)."""
    n_el = a.shape[0]
    wa = (w[..., None] * a).reshape(n_el, -1, a.shape[-1])
    return np.matmul(wa.transpose(0, 2, 1), b.reshape(n_el, -1, b.shape[-1]))


def unit_tension(beam: Beam) -> np.ndarray:
    """``∫ (N_v'N_v'ᵀ + N_w'N_w'ᵀ)`` per element, ``(n_elements, e, e)``: the geometric
    stiffness of a unit tension, and the Hessian of the foreshortening ``½∫(v'² + w'²)``."""
    _, W, sh = quadrature(beam)
    return weighted_gram(W, sh.dv, sh.dv) + weighted_gram(W, sh.dw, sh.dw)


#: The model conventions :func:`integrate` knows: flexlink's own physics, or
#: BModes' (the terms BModes' element and tip mass leave out dropped; docs/theory.md §15).
CONVENTIONS = ("flexlink", "bmodes")


def integrate(beam: Beam, conventions: str = "flexlink") -> ElementMatrices:
    """Integrate every component matrix of ``beam`` by Gauss quadrature.

    ``conventions="bmodes"`` (checked by the caller) leaves out what BModes'
    element and tip mass leave out, for comparing modes with it: the axial
    motion ``−e_y v' − e_z w'`` of an offset mass centre as the section turns
    (BModes' mass matrix has no axial–bending coupling), and every term of
    the tip body but its rigid-body mass matrix ``m N_cᵀN_c + R_tᵀ J R_t`` in
    ``M`` (no centrifugal pull on the span, no rotating-frame terms, no loads).
    """
    bmodes = conventions == "bmodes"
    x, W, sh = quadrature(beam)
    p = beam.properties

    def mat(coef, a, b=None):
        b = a if b is None else b
        return weighted_gram(W * coef, a, b)

    def vec(coef, a):
        return np.einsum("eq,eqi->ei", W * coef, a)

    rhoA = p.at("rhoA", x)
    N = {"s": sh.s, "v": sh.v, "w": sh.w}
    # The section's rotation operator θ = (φ, −ψ_w, ψ_v) (slopes for Euler–Bernoulli).
    rot_v = sh.dv if sh.rot_v is None else sh.rot_v
    rot_w = sh.dw if sh.rot_w is None else sh.rot_w
    phi = np.zeros_like(sh.s) if sh.phi is None else sh.phi
    R = np.stack([phi, -rot_w, rot_v], axis=-2)  # (n_el, n_q, 3, e)
    cm = p.cm_y is not None or p.cm_z is not None
    if cm:  # translations of the mass centre: N_c = N − [e×] θ (docs/theory.md §5.1)
        e = np.stack([np.zeros_like(x), p.at("cm_y", x), p.at("cm_z", x)], axis=-1)
        lever = _skew_field(e)
        if bmodes:  # BModes: the offset mass centre does not move axially as the section turns
            lever[..., 0, :] = 0.0
        Nc = np.stack([sh.s, sh.v, sh.w], axis=-2) - lever @ R
        N = dict(zip(FIELDS, np.moveaxis(Nc, -2, 0), strict=True))
    P = {}
    for i, a in enumerate(FIELDS):
        for b in FIELDS[i:]:
            P[a, b] = mat(rhoA, N[a], N[b])
            if a != b:
                P[b, a] = P[a, b].transpose(0, 2, 1)

    # axial strain at the tension centre, ε = s' − t_y κ_v − t_z κ_w
    ds = sh.ds
    if p.tc_y is not None:
        ds = ds - p.at("tc_y", x)[..., None] * sh.curv_v
    if p.tc_z is not None:
        ds = ds - p.at("tc_z", x)[..., None] * sh.curv_w
    if p.twist is None:
        K_e = (
            mat(p.at("EA", x), ds)
            + mat(p.at("EI_z", x), sh.curv_v)
            + mat(p.at("EI_y", x), sh.curv_w)
        )
    else:  # κᵀ D κ with κ_b = (−κ_w, κ_v), D = R(β) diag(EI_y, EI_z) R(β)ᵀ
        D = p.tensor("EI", x)
        K_e = (
            mat(p.at("EA", x), ds)
            + mat(D[..., 1, 1], sh.curv_v)
            + mat(D[..., 0, 0], sh.curv_w)
            - _pair(mat, D[..., 0, 1], sh.curv_v, sh.curv_w)
        )
    M_rot = np.zeros_like(K_e)
    if sh.shear_v is not None:
        g_v, g_w = sh.shear_v, sh.shear_w  # shear strains at the shear centre
        if p.sc_z is not None:
            g_v = g_v - p.at("sc_z", x)[..., None] * sh.dphi
        if p.sc_y is not None:
            g_w = g_w + p.at("sc_y", x)[..., None] * sh.dphi
        if p.twist is None:
            K_e += mat(p.at("GA_y", x), g_v) + mat(p.at("GA_z", x), g_w)
            M_rot += mat(p.at("rhoI_z", x), sh.rot_v) + mat(p.at("rhoI_y", x), sh.rot_w)
        else:
            S, J2 = p.tensor("GA", x), p.tensor("rhoI", x)
            K_e += (
                mat(S[..., 0, 0], g_v) + mat(S[..., 1, 1], g_w) + _pair(mat, S[..., 0, 1], g_v, g_w)
            )
            M_rot += (
                mat(J2[..., 1, 1], sh.rot_v)
                + mat(J2[..., 0, 0], sh.rot_w)
                - _pair(mat, J2[..., 0, 1], sh.rot_v, sh.rot_w)
            )
    section = {}  # the section's own terms by component name (docs/theory.md §5.1)
    if sh.phi is not None:
        K_e += mat(p.at("GJ", x), sh.dphi)
        M_rot += mat(p.at("rhoJ", x), sh.phi)
        _add(section, _torsion_terms(p, x, mat, vec, sh.phi))
    if cm:
        _add(section, _offset_terms(p, x, W, rhoA, e, Nc, R, mat, sh))

    tail_mass, tail_moment = p.tail_integrals(x)
    body = beam.tip_body
    m_tip, L = beam.tip_mass, beam.length
    c = np.zeros(3) if body is None else body.offset
    if bmodes and body is not None:  # BModes' tip mass: its mass matrix in M, nothing else
        Nt, Rt = tip_operators(beam)
        Nc = Nt - _skew(c) @ Rt
        M_rot[-1] += m_tip * Nc.T @ Nc + Rt.T @ body.inertia @ Rt
        body, m_tip, c = None, 0.0, np.zeros(3)
    n1 = tail_mass + m_tip
    n2 = tail_moment + m_tip * (L + c[0])
    K_N1 = mat(n1, sh.dv) + mat(n1, sh.dw)
    K_N2 = mat(n2, sh.dv) + mat(n2, sh.dw)

    f0 = {a: vec(rhoA, N[a]) for a in FIELDS}
    f1 = {a: vec(rhoA * x, N[a]) for a in FIELDS}

    extra = {}
    if body is not None:
        Nt, Rt = tip_operators(beam)
        Nc = Nt - _skew(c) @ Rt
        Nc_ = dict(zip(FIELDS, Nc, strict=True))
        for (a, b), Pab in P.items():
            if a <= b:  # P[b, a] is a transposed view of P[a, b] and follows it
                Pab[-1] += m_tip * np.outer(Nc_[a], Nc_[b])
        for a in FIELDS:
            f0[a][-1] += m_tip * Nc_[a]
            f1[a][-1] += m_tip * L * Nc_[a]
        M_rot[-1] += Rt.T @ body.inertia @ Rt
        unit_tension = mat(np.ones_like(x), sh.dv) + mat(np.ones_like(x), sh.dw)
        for key, (where, block) in tip_body_terms(body, L, Nc, Rt).items():
            name = key.split(":")[0]
            if where == "tip":
                full = np.zeros_like(K_e if np.ndim(block) == 2 else f0["s"])
                full[-1] = block
            else:  # a multiple of the unit-tension geometric stiffness of the span
                full = block * unit_tension
            extra[name] = extra[name] + full if name in extra else full
    _add(extra, section)

    return ElementMatrices(
        P=P, M_rot=M_rot, K_e=K_e, K_N1=K_N1, K_N2=K_N2, f0=f0, f1=f1, body=extra
    )


def _add(into: dict, terms: dict) -> None:
    for name, a in terms.items():
        into[name] = into[name] + a if name in into else a


def _pair(mat, coef, a, b):
    """``∫ coef (a bᵀ + b aᵀ)``: the cross terms of a symmetric 2×2 tensor."""
    ab = mat(coef, a, b)
    return ab + ab.transpose(0, 2, 1)


def _skew_field(a: np.ndarray) -> np.ndarray:
    """``[a×]`` for every vector of ``a`` (shape ``(..., 3)``): shape ``(..., 3, 3)``."""
    out = np.zeros(a.shape + (3,))
    out[..., 0, 1], out[..., 0, 2] = -a[..., 2], a[..., 1]
    out[..., 1, 0], out[..., 1, 2] = a[..., 2], -a[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -a[..., 1], a[..., 0]
    return out


def _section_inertia(p, x) -> np.ndarray:
    """The section's inertia tensor per length about its mass centre, ``(..., 3, 3)`` in ``b``.

    ``J_xx = ρJ`` and the twisted ``(y, z)`` block of ``ρI_y``, ``ρI_z``; ``x`` is
    a principal axis of every section (``J_xy = J_xz = 0``).
    """
    J = np.zeros(np.shape(x) + (3, 3))
    J[..., 0, 0] = p.at("rhoJ", x)
    J[..., 1:, 1:] = p.tensor("rhoI", x)
    return J


def _torsion_terms(p, x, mat, vec, phi) -> dict:
    """The rotating-frame terms of the section's rotary inertia on the twist ``φ``.

    The tip body's formulas (:func:`tip_body_terms`) with the section's inertia
    ``J`` per length and the rotation ``θ = φ x̂`` (bending slopes neglected):
    ``Q_ij += ∫ (…)₀₀ φφᵀ`` from ``[ω×]J[ω×] − sym([ω×][(Jω)×])``, which is
    ``(J_yy − J_zz)(ω_y² − ω_z²) + 4 J_yz ω_yω_z``, and ``fb_k += −∫ μ_kx φ`` with
    ``μ = Jα + ω × Jω``, i.e. ``−J_xx α_x − (J_zz − J_yy) ω_yω_z − J_yz(ω_y² − ω_z²)``.
    ``Jg`` and ``Ja`` have no ``φφ`` entry (skew, and ``J_xy = J_xz = 0``).
    """
    J = _section_inertia(p, x)
    E = np.eye(3)
    S = [_skew(v) for v in E]
    SJ = [_skew_field(J @ v) for v in E]

    def centrifugal(i, j):
        return (S[i] @ J @ S[j] - S[i] @ SJ[j])[..., 0, 0]

    out = {}
    for name, coef in zip(
        ("Q_xx", "Q_yy", "Q_zz", "Q_xy", "Q_xz", "Q_yz"), _quadratic(centrifugal), strict=True
    ):
        if np.any(coef):
            out[name] = mat(coef, phi)
    moment = dict(zip(_ALPHA, ((J @ v)[..., 0] for v in E), strict=True))
    moment.update(
        zip(_OMEGA2, _quadratic(lambda i, j: np.cross(E[i], J @ E[j])[..., 0]), strict=True)
    )
    for k, mu in moment.items():
        if np.any(mu):
            out[f"fb_{k}"] = vec(-mu, phi)
    return out


def _offset_terms(p, x, W, rhoA, e, Nc, R, mat, sh) -> dict:
    """The mass offset's terms beyond ``P_ij``, ``f⁰``, ``f¹`` on ``N_c``.

    The tip body's (:func:`tip_body_terms`) per length, with mass ``ρA``, offset
    ``e`` and the section's rotation ``θ = R q``: the load ``−ρA N_cᵀ a'_k`` of the
    offset's rigid acceleration ``a' = α × e + ω × (ω × e)`` (``fb_k``); the
    pendulum stiffness ``ρA Rᵀ(sym(a_k eᵀ) − (a_k·e) I)R`` of the second-order
    position ``½θ × (θ × e)`` under the point's rigid acceleration ``a_k``
    (``R₀ = x x̂ + e``), and the axial pull of ``a'_x`` on the slopes inboard,
    ``−∫ₓᴸ ρA a'_kx`` times ``N_v'N_v'ᵀ + N_w'N_w'ᵀ`` (both ``Kb_k``).
    """
    E = np.eye(3)
    R0 = e.copy()
    R0[..., 0] += x
    lever = dict(zip(_ALPHA, (np.cross(v, e) for v in E), strict=True))
    lever.update(
        zip(_OMEGA2, _quadratic(lambda i, j: np.cross(E[i], np.cross(E[j], e))), strict=True)
    )
    accel = dict(zip(_ALPHA, (np.cross(v, R0) for v in E), strict=True))
    accel.update(
        zip(_OMEGA2, _quadratic(lambda i, j: np.cross(E[i], np.cross(E[j], R0))), strict=True)
    )
    accel.update(zip(("A_x", "A_y", "A_z"), (np.broadcast_to(v, e.shape) for v in E), strict=True))
    out = {}
    for k, a in lever.items():
        if np.any(a):
            out[f"fb_{k}"] = np.einsum("eq,eqai,eqa->ei", -W * rhoA, Nc, a)
    # tail integrals of ρA e_y, ρA e_z, for the inboard pull of a'_x (linear in e)
    tails = [
        p.tail_integral(x, lambda t, c=c: p.at("rhoA", t) * p.at(c, t)) for c in ("cm_y", "cm_z")
    ]
    for k, a in accel.items():
        B = 0.5 * (a[..., :, None] * e[..., None, :] + e[..., :, None] * a[..., None, :])
        B = B - np.einsum("...a,...a->...", a, e)[..., None, None] * E
        B = B + _twist_about_normal(a, e)  # the section bends, then twists about its normal
        block = np.einsum("eq,eqai,eqab,eqbj->eij", W * rhoA, R, B, R, optimize=True)
        if k in lever:
            unit = {"y": E[1], "z": E[2]}
            coef = [_lever_x(k, unit[c]) for c in "yz"]
            tension = -(coef[0] * tails[0] + coef[1] * tails[1])
            if np.any(tension):
                block = block + mat(tension, sh.dv) + mat(tension, sh.dw)
        if np.any(block):
            out[f"Kb_{k}"] = block
    return out


def _twist_about_normal(ma, c) -> np.ndarray:
    """The second-order term of a point of a section that bends, then twists about its normal.

    The section's rotation is that of its bending (carrying x̂ onto the
    centre line's tangent) followed by the twist ``φ`` about the tangent, as
    in Hodges and Dowell's rotor-blade kinematics; to second order it is the
    rotation vector ``θ = (φ, −w', v')`` and a further ``δ = ½φ(0, θ_z, −θ_y)``
    (the Euler–Bernoulli section stays normal to the centre line only so).
    A point ``c`` of the section moves by ``δ × c`` more: the quadratic form
    ``½θᵀCθ`` of ``(m a)·(δ × c)`` in ``θ`` (``m a`` the force of the point's
    rigid acceleration), ``C_xy = ½(m a_x c_y − m a_y c_x)``, ``C_xz = ½(m a_x c_z
    − m a_z c_x)``, symmetric. ``ma``, ``c`` (..., 3).
    """
    ma = np.asarray(ma, dtype=float)
    c = np.asarray(c, dtype=float)
    cxy = 0.5 * (ma[..., 0] * c[..., 1] - ma[..., 1] * c[..., 0])
    cxz = 0.5 * (ma[..., 0] * c[..., 2] - ma[..., 2] * c[..., 0])
    C = np.zeros(np.broadcast_shapes(ma.shape, c.shape)[:-1] + (3, 3))
    C[..., 0, 1] = C[..., 1, 0] = cxy
    C[..., 0, 2] = C[..., 2, 0] = cxz
    return C


def _lever_x(k: str, c: np.ndarray) -> float:
    """The x component of the coefficient of motion scalar ``k`` in ``α × c + ω × (ω × c)``."""
    E = np.eye(3)
    if k in _ALPHA:
        return float(np.cross(E[_ALPHA.index(k)], c)[0])
    values = _quadratic(lambda i, j: np.cross(E[i], np.cross(E[j], c)))
    return float(values[_OMEGA2.index(k)][0])


def _skew(a) -> np.ndarray:
    """``[a×]``: the matrix of ``x ↦ a × x``."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def tip_operators(beam: Beam) -> tuple[np.ndarray, np.ndarray]:
    """``(N_tip, R_tip)``, each ``(3, e)`` on the last element's DOFs.

    ``N_tip q = (s, v, w)(L)``, the tip translation, and ``R_tip q = θ_tip``,
    the tip section's small rotation in ``b``: ``(φ, −θ_w, θ_v)`` (Euler–
    Bernoulli) or ``(φ, −ψ_w, ψ_v)`` (Timoshenko), ``φ = 0`` without a torsion field.
    The theory's shape functions at ``ξ = 1``.
    """
    h = np.diff(beam.nodes)
    tip = theory_of(beam).shapes(1.0, h[-1], *(phi[-1] for phi in shear_parameters(beam)))
    rot_v = tip.dv if tip.rot_v is None else tip.rot_v
    rot_w = tip.dw if tip.rot_w is None else tip.rot_w
    Nt = np.stack([tip.s, tip.v, tip.w])
    Rt = np.stack([np.zeros_like(tip.s) if tip.phi is None else tip.phi, -rot_w, rot_v])
    return Nt, Rt


#: Motion scalars (names of ``Q_NAMES`` in the model layer) the body's terms are indexed by.
_ALPHA = ("a_x", "a_y", "a_z")
_OMEGA2 = ("w_xx", "w_yy", "w_zz", "w_xy", "w_xz", "w_yz")
_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def _quadratic(X) -> list:
    """Coefficients of ``ω_x², ω_y², ω_z², ω_xω_y, ω_xω_z, ω_yω_z`` in ``Σᵢⱼ ωᵢωⱼ X(i, j)``."""
    return [X(i, j) if i == j else X(i, j) + X(j, i) for i, j in _PAIRS]


def tip_body_terms(body, L: float, Nc: np.ndarray, Rt: np.ndarray) -> dict:
    """The tip body's components that the point mass at its centre does not give.

    From the body's kinetic energy (``docs/theory.md`` §6, "Tip body"), with
    ``c`` its offset, ``J`` its inertia about the centre, ``R₀ = L x̂ + c``,
    ``θ = R_tip q`` and ``E = [e₁, e₂, e₃]``. Returns ``{name: (where,
    block)}``: ``where = "tip"`` for a block on the last element
    (``(e, e)`` matrix or ``(e,)`` load), ``"span"`` for a scalar multiple of
    the span's unit-tension stiffness ``∫ (N_v'N_v'ᵀ + N_w'N_w'ᵀ)``.

    * ``Jg_i`` (C, coefficient ``ω_i``): ``Rᵀ(J[eᵢ×] + [eᵢ×]J − [(Jeᵢ)×])R``, skew;
    * ``Ja_i`` (K, coefficient ``α_i``): ``Rᵀ(J[eᵢ×] − ½[(Jeᵢ)×])R``;
    * ``Q_ij`` (K, ``ω_iω_j``, added): ``Rᵀ([ω×]J[ω×] − sym([ω×][(Jω)×]))R`` by product;
    * ``Kb_k`` (K, motion scalar ``k`` of ``α``, ``ωᵢωⱼ``, ``A``, scaled with the
      motion-induced stiffness): the second-order position of the centre,
      ``−h(L) x̂ + ½θ × (θ × c)``, under its rigid acceleration ``a_k``:
      ``−m a_kx ∫(N_v'N_v'ᵀ + N_w'N_w'ᵀ) + m Rᵀ(sym(a_k cᵀ) − (a_k·c) I)R``
      (the ``A_x`` and ``(L + c_x)(ω_y² + ω_z²)`` parts of ``a_kx`` are in ``K_N1``, ``K_N2``);
    * ``fb_k`` (F, ``α_i`` and ``ωᵢωⱼ``): ``−m N_cᵀ a'_k − Rᵀ μ_k`` with ``a'_k`` the
      coefficient of ``q_k`` in ``α × c + ω × (ω × c)`` and ``μ_k`` in ``Jα + ω × Jω``.
    """
    m, c, J = body.mass, body.offset, body.inertia
    E = np.eye(3)
    S = [_skew(e) for e in E]
    SJ = [_skew(J @ e) for e in E]
    R0 = L * E[0] + c
    out = {}

    def rot(B):
        return Rt.T @ B @ Rt

    for i, ax in enumerate("xyz"):
        out[f"Jg_{ax}"] = ("tip", rot(J @ S[i] + S[i] @ J - SJ[i]))
        out[f"Ja_{ax}"] = ("tip", rot(J @ S[i] - 0.5 * SJ[i]))

    def centrifugal_J(i, j):
        B = S[i] @ J @ S[j] - S[i] @ SJ[j]
        return 0.5 * (B + B.T)

    q_names = ("Q_xx", "Q_yy", "Q_zz", "Q_xy", "Q_xz", "Q_yz")
    for name, B in zip(q_names, _quadratic(centrifugal_J), strict=True):
        out[name] = ("tip", rot(B))

    # rigid acceleration of the centre, a = A + α × R₀ + ω × (ω × R₀), per scalar
    accel = dict(zip(_ALPHA, (np.cross(e, R0) for e in E), strict=True))
    centrifugal = _quadratic(lambda i, j: np.cross(E[i], np.cross(E[j], R0)))
    accel.update(zip(_OMEGA2, centrifugal, strict=True))
    accel.update(zip(("A_x", "A_y", "A_z"), E, strict=True))
    in_K_N = {"A_x": 1.0, "w_yy": -(L + c[0]), "w_zz": -(L + c[0])}
    for k, a in accel.items():
        tension = -m * (a[0] - in_K_N.get(k, 0.0))
        B = m * (0.5 * (np.outer(a, c) + np.outer(c, a)) - (a @ c) * E)
        # the section bends, then twists about its normal: the body turns by a further
        # δ = ½φ(0, θ_z, −θ_y), which moves its centre by δ × c
        B += _twist_about_normal(m * a, c)
        out[f"Kb_{k}"] = ("tip", rot(B))
        if tension != 0.0:
            out[f"Kb_{k}:span"] = ("span", tension)

    # loads of the offset and of the rotary inertia
    lever = dict(zip(_ALPHA, (np.cross(e, c) for e in E), strict=True))
    lever.update(
        zip(_OMEGA2, _quadratic(lambda i, j: np.cross(E[i], np.cross(E[j], c))), strict=True)
    )
    moment = dict(zip(_ALPHA, (J @ e for e in E), strict=True))
    moment.update(zip(_OMEGA2, _quadratic(lambda i, j: np.cross(E[i], J @ E[j])), strict=True))
    for k in lever:
        out[f"fb_{k}"] = ("tip", -m * Nc.T @ lever[k] - Rt.T @ moment[k])
    return out
