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
- ``f0[a] = ∫ρA N_a`` and ``f1[a] = ∫ρA x N_a`` (rigid-acceleration loads).

The tip mass enters every translational integral as a point mass at x = L.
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
    """Element stacks of every component: ``(n_elements, e, e)`` or ``(n_elements, e)``."""

    P: dict[tuple[str, str], np.ndarray]
    M_rot: np.ndarray
    K_e: np.ndarray
    K_N1: np.ndarray
    K_N2: np.ndarray
    f0: dict[str, np.ndarray]
    f1: dict[str, np.ndarray]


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
    h = np.diff(beam.nodes)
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
    m_tip, L = beam.tip_mass, beam.length
    n1 = tail_mass + m_tip
    n2 = tail_moment + m_tip * L
    K_N1 = mat(n1, sh.dv) + mat(n1, sh.dw)
    K_N2 = mat(n2, sh.dv) + mat(n2, sh.dw)

    f0 = {a: vec(rhoA, N[a]) for a in FIELDS}
    f1 = {a: vec(rhoA * x, N[a]) for a in FIELDS}

    if m_tip > 0.0:
        tip = theory_from_name(beam.theory).shapes(
            1.0, h[-1], *(phi[-1] for phi in shear_parameters(beam))
        )
        Nt = {"s": tip.s, "v": tip.v, "w": tip.w}
        for (a, b), Pab in P.items():
            if a <= b:  # P[b, a] is a transposed view of P[a, b] and follows it
                Pab[-1] += m_tip * np.outer(Nt[a], Nt[b])
        for a in FIELDS:
            f0[a][-1] += m_tip * Nt[a]
            f1[a][-1] += m_tip * L * Nt[a]

    return ElementMatrices(P=P, M_rot=M_rot, K_e=K_e, K_N1=K_N1, K_N2=K_N2, f0=f0, f1=f1)
