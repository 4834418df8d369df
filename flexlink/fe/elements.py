"""Beam theories: shape functions and their derivatives, nothing else.

A theory answers one question: at local coordinates ``xi`` of elements of
length ``h`` (and shear parameters ``phi``), what are the interpolation
functions of each field in the element's DOFs (those of its two nodes)? The generic integrator in
:mod:`flexlink.assembly` turns them into every matrix of the spec; the same
functions evaluate fields and stresses anywhere along the span.

Both theories share one bending interpolation, the interdependent element of
the paper's Appendix (Friedman & Kosmatka 1993): with
``φ = 12 EI / (µGA h²)`` it is exact for a uniform static Timoshenko beam, so
it does not lock, and at ``φ = 0`` it is the Hermite cubic with
``N_ψ = N_v'`` (Eqs. 57–58, 60–61).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..beam import theory_name
from . import dofs


@dataclass(frozen=True)
class Shapes:
    """Interpolation functions of the fields in element DOF space.

    Every array has shape ``(..., e)`` with ``e`` the element's DOFs (the
    leading shape is that of the evaluation points); ``None`` where a theory
    has no such field.

    Attributes
    ----------
    s, ds : stretch and its x-derivative.
    v, dv, w, dw : lateral deflections and their slopes.
    curv_v, curv_w : curvature operators (``v''`` for Euler–Bernoulli,
        ``ψ_v'`` for Timoshenko); bending strain energy ``½ EI κ²``.
    shear_v, shear_w : shear strains ``v' − ψ_v`` (Timoshenko only).
    rot_v, rot_w : section rotations ``ψ_v`` carrying rotary inertia
        (Timoshenko only).
    phi, dphi : the twist and its x-derivative (linear; only with a torsion field).
    """

    s: np.ndarray
    ds: np.ndarray
    v: np.ndarray
    dv: np.ndarray
    w: np.ndarray
    dw: np.ndarray
    curv_v: np.ndarray
    curv_w: np.ndarray
    shear_v: np.ndarray | None = None
    shear_w: np.ndarray | None = None
    rot_v: np.ndarray | None = None
    rot_w: np.ndarray | None = None
    phi: np.ndarray | None = None
    dphi: np.ndarray | None = None

    def field(self, name: str) -> np.ndarray:
        """The interpolation of a DOF field by its name (``"s"``, ``"v"``, ``"theta_v"`` ...)."""
        slope = {"theta_v": "dv", "theta_w": "dw", "psi_v": "rot_v", "psi_w": "rot_w"}
        value = getattr(self, slope.get(name, name))
        if value is None:
            raise ValueError(f"field {name!r} is not defined for this theory")
        return value


def interdependent_bending(xi, h, phi):
    """Interdependent bending interpolation for the DOFs ``(v₁, ψ₁, v₂, ψ₂)``.

    Parameters
    ----------
    xi : array
        Local coordinate ``(x − x_e)/h`` in [0, 1].
    h, phi : array
        Element length (m) and ``φ = 12 EI/(µGA h²)``, broadcastable with ``xi``.

    Returns
    -------
    N, dN, d2N, Npsi, dNpsi : ndarray, shape (..., 4)
        Deflection functions and their first and second x-derivatives, the
        rotation functions and their x-derivative.
    """
    xi = np.asarray(xi, dtype=float)
    h = np.asarray(h, dtype=float)
    phi = np.asarray(phi, dtype=float)
    xi, h, phi = np.broadcast_arrays(xi, h, phi)
    d = 1.0 / (1.0 + phi)
    x2, x3 = xi * xi, xi * xi * xi
    N = np.stack(
        [
            (1 - 3 * x2 + 2 * x3 + phi * (1 - xi)) * d,
            h * (xi - 2 * x2 + x3 + 0.5 * phi * (xi - x2)) * d,
            (3 * x2 - 2 * x3 + phi * xi) * d,
            h * (-x2 + x3 + 0.5 * phi * (x2 - xi)) * d,
        ],
        axis=-1,
    )
    dN = np.stack(
        [
            (-6 * xi + 6 * x2 - phi) * d / h,
            (1 - 4 * xi + 3 * x2 + 0.5 * phi * (1 - 2 * xi)) * d,
            (6 * xi - 6 * x2 + phi) * d / h,
            (-2 * xi + 3 * x2 + 0.5 * phi * (2 * xi - 1)) * d,
        ],
        axis=-1,
    )
    d2N = np.stack(
        [
            (-6 + 12 * xi) * d / h**2,
            (-4 + 6 * xi - phi) * d / h,
            (6 - 12 * xi) * d / h**2,
            (-2 + 6 * xi + phi) * d / h,
        ],
        axis=-1,
    )
    Npsi = np.stack(
        [
            6 * (x2 - xi) * d / h,
            (1 - 4 * xi + 3 * x2 + phi * (1 - xi)) * d,
            6 * (xi - x2) * d / h,
            (-2 * xi + 3 * x2 + phi * xi) * d,
        ],
        axis=-1,
    )
    # For this interpolation psi' equals v'' (the shear strain is constant).
    return N, dN, d2N, Npsi, d2N


def _embed(
    names: tuple[str, ...], parts: dict[str, tuple], shape: tuple[int, ...]
) -> dict[str, np.ndarray]:
    """Shape functions of single fields into the element DOF space of nodal ``names``."""
    out = {}
    size = 2 * len(names)
    for name, (fields, values) in parts.items():
        a = np.zeros(shape + (size,))
        a[..., dofs.element_positions(names, fields)] = values
        out[name] = a
    return out


class Theory:
    """Base class: a beam theory supplies shape functions only.

    ``torsion=True`` adds the twist ``phi`` as a sixth nodal field, linear in
    the element (docs/theory.md §5.1).
    """

    name: str = ""
    #: The nodal fields without torsion (the class's); an instance with
    #: ``torsion=True`` has ``"phi"`` appended.
    dof_names: tuple[str, ...] = ()
    needs_shear: bool = False

    def __init__(self, torsion: bool = False) -> None:
        self.torsion = bool(torsion)
        self.dof_names = type(self).dof_names + (("phi",) if self.torsion else ())

    def shapes(self, xi, h, phi_v, phi_w) -> Shapes:  # pragma: no cover - interface
        """Shape functions at local coordinates ``xi`` of elements ``h`` (broadcast)."""
        raise NotImplementedError

    def _torsion_parts(self, xi, h) -> dict:
        if not self.torsion:
            return {}
        Ns, dNs = self._axial(xi, h)
        return {"phi": (("phi",), Ns), "dphi": (("phi",), dNs)}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({'torsion=True' if self.torsion else ''})"

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and self.torsion == other.torsion

    def __hash__(self) -> int:
        return hash((type(self), self.torsion))

    @staticmethod
    def _axial(xi, h):
        xi = np.asarray(xi, dtype=float)
        h = np.asarray(h, dtype=float)
        xi, h = np.broadcast_arrays(xi, h)
        return np.stack([1 - xi, xi], axis=-1), np.stack([-1 / h, 1 / h], axis=-1)


class EulerBernoulli(Theory):
    """Euler–Bernoulli: linear stretch, Hermite cubic bending (Eqs. 57–58).

    Nodal DOFs ``(s, v, θ_v, w, θ_w)`` with ``θ = slope``.
    """

    name = "euler-bernoulli"
    dof_names = ("s", "v", "theta_v", "w", "theta_w")
    needs_shear = False

    def shapes(self, xi, h, phi_v=0.0, phi_w=0.0) -> Shapes:
        Ns, dNs = self._axial(xi, h)
        N, dN, d2N, _, _ = interdependent_bending(xi, h, 0.0)
        lead = Ns.shape[:-1]
        ax, pv, pw = ("s",), ("v", "theta_v"), ("w", "theta_w")
        f = _embed(
            self.dof_names,
            {
                "s": (ax, Ns),
                "ds": (ax, dNs),
                "v": (pv, N),
                "dv": (pv, dN),
                "curv_v": (pv, d2N),
                "w": (pw, N),
                "dw": (pw, dN),
                "curv_w": (pw, d2N),
                **self._torsion_parts(xi, h),
            },
            lead,
        )
        return Shapes(**f)


class Timoshenko(Theory):
    """Timoshenko: linear stretch, interdependent interpolation (paper's Appendix).

    Nodal DOFs ``(s, v, ψ_v, w, ψ_w)``; shear strains ``v' − ψ_v``,
    ``w' − ψ_w``; locking-free.
    """

    name = "timoshenko"
    dof_names = ("s", "v", "psi_v", "w", "psi_w")
    needs_shear = True

    def shapes(self, xi, h, phi_v, phi_w) -> Shapes:
        Ns, dNs = self._axial(xi, h)
        lead = Ns.shape[:-1]
        ax, pv, pw = ("s",), ("v", "psi_v"), ("w", "psi_w")
        parts = {"s": (ax, Ns), "ds": (ax, dNs)}
        for plane, index, phi in (("v", pv, phi_v), ("w", pw, phi_w)):
            N, dN, _, Npsi, dNpsi = interdependent_bending(xi, h, phi)
            parts[plane] = (index, N)
            parts["d" + plane] = (index, dN)
            parts["curv_" + plane] = (index, dNpsi)
            parts["shear_" + plane] = (index, dN - Npsi)
            parts["rot_" + plane] = (index, Npsi)
        parts.update(self._torsion_parts(xi, h))
        return Shapes(**_embed(self.dof_names, parts, lead))


THEORIES: dict[str, type[Theory]] = {"euler-bernoulli": EulerBernoulli, "timoshenko": Timoshenko}


def theory_from_name(name, torsion: bool = False) -> Theory:
    """The theory object for a name (see :func:`flexlink.beam.theory_name`) or a Theory."""
    return THEORIES[theory_name(name)](torsion=torsion)


def theory_of(beam) -> Theory:
    """The theory of a :class:`~flexlink.Beam`, with a torsion field if it has one."""
    return theory_from_name(beam.theory, torsion=beam.has_torsion)
