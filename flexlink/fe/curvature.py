"""The exact curvature's quartic bending energy: what the linear ``½ EI v''²`` leaves out.

The curvature of the deformed axis, with ``v'`` the slope of the lateral
deflection along the undeformed length and ``sin ψ = v'`` (the stretch
formulation's axial strain is ``s'`` apart), is ``κ = v''/√(1 − v'²)``, so

    ½ EI κ² = ½ EI v''² (1 + v'² + …).

The quartic term is of the same order as the kinetic energy's terms that
the second-order displacement field carries (``analysis/foreshortening.py``)
when a light hub lets the whole beam swing: a 10 m beam bent by a tenth of its
length on a 1 kg·m² hub comes out 3 % off a geometrically exact model
without it, and within 0.1 % with it. In space the axis's curvature is
``|r''|² = v''² + w''² + (v'v'' + w'w'')²`` to fourth order; this module uses

    U₄ = ½ ∫ (√EI_v v'v'' + √EI_w w'w'')²,

exact for bending in one plane and for an isotropic section (where it is
``½ EI (v'v'' + w'w'')²``), an interpolation between them otherwise (the exact
split of a non-isotropic section's bending between its axes needs the
section's twist, a torsion model). ``EI_v``, ``EI_w`` are the bending
stiffnesses of ``v''`` and ``w''`` in ``b`` (the twisted tensor's diagonal).
Timoshenko elements use the section rotations ``ψ`` and their rates.
"""

from __future__ import annotations

import numpy as np

from . import banded as bd
from .assembly import quadrature, weighted_gram


class QuarticBending:
    """``U₄`` of a beam model on its Gauss points: the energy, its gradient and Hessian.

    Parameters
    ----------
    model : BeamModel
    """

    def __init__(self, model) -> None:
        beam = model.beam
        x, W, sh = quadrature(beam)
        p = beam.properties
        if p.twist is None:
            EI_v, EI_w = p.at("EI_z", x), p.at("EI_y", x)
        else:
            D = p.tensor("EI", x)
            EI_v, EI_w = D[..., 1, 1], D[..., 0, 0]
        self.W = W
        self.root_v, self.root_w = np.sqrt(EI_v), np.sqrt(EI_w)
        self.slope_v = sh.dv if sh.rot_v is None else sh.rot_v  # (n_el, nq, e)
        self.slope_w = sh.dw if sh.rot_w is None else sh.rot_w
        self.curv_v, self.curv_w = sh.curv_v, sh.curv_w
        self.idx = model.dofs.element_free_indices()
        self.keep = self.idx >= 0
        self.assembler = bd.Assembler(self.idx, model.n_dof, model.dofs.half_bandwidth)

    def _parts(self, d):
        de = np.where(self.keep, np.asarray(d, dtype=float)[np.maximum(self.idx, 0)], 0.0)
        pv = np.einsum("eqi,ei->eq", self.slope_v, de)
        pw = np.einsum("eqi,ei->eq", self.slope_w, de)
        cv = np.einsum("eqi,ei->eq", self.curv_v, de)
        cw = np.einsum("eqi,ei->eq", self.curv_w, de)
        a = self.root_v * pv * cv + self.root_w * pw * cw
        # ∂a/∂d on each element's DOFs
        g = self.root_v[..., None] * (cv[..., None] * self.slope_v + pv[..., None] * self.curv_v)
        g += self.root_w[..., None] * (cw[..., None] * self.slope_w + pw[..., None] * self.curv_w)
        return a, g

    def energy(self, d) -> float:
        """``U₄`` (J) of a deformation ``d`` (n_dof,)."""
        a, _ = self._parts(d)
        return float(0.5 * np.sum(self.W * a * a))

    def gradient(self, d) -> np.ndarray:
        """``∂U₄/∂d`` (n_dof,): added to the beam rows."""
        a, g = self._parts(d)
        return self.assembler.vector(np.einsum("eq,eqi->ei", self.W * a, g))

    def hessian(self, d) -> np.ndarray:
        """``∂²U₄/∂d²``, banded ``(n_dof, ldab)``: the Newton matrix's share."""
        a, g = self._parts(d)
        Wa = self.W * a
        H = weighted_gram(self.W, g, g)
        for r, s, c in ((self.root_v, self.slope_v, self.curv_v),
                        (self.root_w, self.slope_w, self.curv_w)):  # fmt: skip
            sc = weighted_gram(Wa * r, s, c)
            H += sc + sc.transpose(0, 2, 1)
        return self.assembler.matrix(H)
