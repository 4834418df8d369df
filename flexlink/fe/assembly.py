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
from .elements import Shapes, theory_from_name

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
    if not theory_from_name(beam.theory).needs_shear:
        return np.zeros_like(h), np.zeros_like(h)
    p = beam.properties
    mid = 0.5 * (beam.nodes[:-1] + beam.nodes[1:])
    phi_v = 12.0 * p.at("EI_z", mid) / (p.at("GA_y", mid) * h**2)
    phi_w = 12.0 * p.at("EI_y", mid) / (p.at("GA_z", mid) * h**2)
    return phi_v, phi_w


def element_shapes(beam: Beam, xi) -> Shapes:
    """Shape functions of every element at local ``xi``; arrays ``(n_el, len(xi), e)``."""
    h = np.diff(beam.nodes)[:, None]
    phi_v, phi_w = shear_parameters(beam)
    xi = np.atleast_1d(np.asarray(xi, dtype=float))[None, :]
    return theory_from_name(beam.theory).shapes(xi, h, phi_v[:, None], phi_w[:, None])


def quadrature(beam: Beam) -> tuple[np.ndarray, np.ndarray, Shapes]:
    """Gauss points of every element: positions ``x`` and weights ``W`` (m), shape
    ``(n_el, n_q)``, and the shape functions there."""
    xi, wq = gauss_points()
    x0, h = beam.nodes[:-1], np.diff(beam.nodes)
    x = x0[:, None] + h[:, None] * xi[None, :]
    W = h[:, None] * wq[None, :]
    return x, W, element_shapes(beam, xi)


def integrate(beam: Beam) -> ElementMatrices:
    """Integrate every component matrix of ``beam`` by Gauss quadrature."""
    x, W, sh = quadrature(beam)
    p = beam.properties

    def mat(coef, a, b=None):
        b = a if b is None else b
        return np.einsum("eq,eqi,eqj->eij", W * coef, a, b, optimize=True)

    def vec(coef, a):
        return np.einsum("eq,eqi->ei", W * coef, a)

    rhoA = p.at("rhoA", x)
    N = {"s": sh.s, "v": sh.v, "w": sh.w}
    P = {}
    for i, a in enumerate(FIELDS):
        for b in FIELDS[i:]:
            P[a, b] = mat(rhoA, N[a], N[b])
            if a != b:
                P[b, a] = P[a, b].transpose(0, 2, 1)

    K_e = (
        mat(p.at("EA", x), sh.ds)
        + mat(p.at("EI_z", x), sh.curv_v)
        + mat(p.at("EI_y", x), sh.curv_w)
    )
    M_rot = np.zeros_like(K_e)
    if sh.shear_v is not None:
        K_e += mat(p.at("GA_y", x), sh.shear_v) + mat(p.at("GA_z", x), sh.shear_w)
        M_rot += mat(p.at("rhoI_z", x), sh.rot_v) + mat(p.at("rhoI_y", x), sh.rot_w)

    tail_mass, tail_moment = p.tail_integrals(x)
    body = beam.tip_body
    m_tip, L = beam.tip_mass, beam.length
    c = np.zeros(3) if body is None else body.offset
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

    return ElementMatrices(
        P=P, M_rot=M_rot, K_e=K_e, K_N1=K_N1, K_N2=K_N2, f0=f0, f1=f1, body=extra
    )


def _skew(a) -> np.ndarray:
    """``[a×]``: the matrix of ``x ↦ a × x``."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def tip_operators(beam: Beam) -> tuple[np.ndarray, np.ndarray]:
    """``(N_tip, R_tip)``, each ``(3, e)`` on the last element's DOFs.

    ``N_tip q = (s, v, w)(L)``, the tip translation, and ``R_tip q = θ_tip``,
    the tip section's small rotation in ``b``: ``(0, −θ_w, θ_v)`` (Euler–
    Bernoulli) or ``(0, −ψ_w, ψ_v)`` (Timoshenko); no twist (no torsion field).
    The theory's shape functions at ``ξ = 1``.
    """
    h = np.diff(beam.nodes)
    tip = theory_from_name(beam.theory).shapes(
        1.0, h[-1], *(phi[-1] for phi in shear_parameters(beam))
    )
    rot_v = tip.dv if tip.rot_v is None else tip.rot_v
    rot_w = tip.dw if tip.rot_w is None else tip.rot_w
    Nt = np.stack([tip.s, tip.v, tip.w])
    Rt = np.stack([np.zeros_like(tip.s), -rot_w, rot_v])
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
        out[f"Kb_{k}"] = ("tip", m * rot(0.5 * (np.outer(a, c) + np.outer(c, a)) - (a @ c) * E))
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
