"""One flexible link's constant data for the coupled step, and its wrench on the support.

:class:`LinkBlock` precomputes a link's components, maps and shapes once;
:func:`wrench_of` evaluates its ``T₂`` wrench (by momentum balance, float
arithmetic on the products of one batched band product) and
:func:`wrench_derivatives` the wrench's derivatives the Newton step needs.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from ..analysis.foreshortening import ForeshorteningInertia
from ..analysis.momentum import PAIRS, BeamInertia
from ..fe.curvature import QuarticBending
from ..fe.scalars import gyro_map, load_map, stiffness_map
from ._pin import pinocchio
from .augmented import TipMap

#: The symmetric basis tensors ``E_k`` of the six inertia entries (:data:`PAIRS` order).
_BASIS = np.zeros((6, 3, 3))
for _k, (_i, _j) in enumerate(PAIRS):
    _BASIS[_k, _i, _j] = _BASIS[_k, _j, _i] = 1.0


#: The vectors ``x`` of the wrench's four bilinear forms ``xᵀ Q y`` (rows of ``[d, ḋ, d̈]``).
PAIR_ROWS = np.array([0, 1, 2, 1])


def skew(a) -> np.ndarray:
    """``[a]×``: the matrix of ``x ↦ a × x`` (3 × 3)."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _rowband(band: np.ndarray) -> np.ndarray:
    """A stored band ``(n, 3kl + 1)`` row-oriented: ``R[i, k] = A[i, i + k − kl]``, (n, 2kl + 1)."""
    n, ld = band.shape
    kl = (ld - 1) // 3
    out = np.zeros((n, 2 * kl + 1))
    for k in range(2 * kl + 1):  # column j = i + k − kl holds A[i, j] at band[j, 2kl + i − j]
        i = np.arange(max(0, kl - k), min(n, n + kl - k))
        out[i, k] = band[i + k - kl, 3 * kl - k]
    return out


class LinkBlock:
    """One flexible link's constant data for the coupled step, all precomputed.

    Attributes
    ----------
    name : str
    n, kl : int
        Free DOFs and half-bandwidth of the beam.
    used : ndarray of int
        The model's components that ever enter ``K``, ``C`` or the wrench (the mass first).
    rows : ndarray, shape (n, n_used, 2 kl + 1)
        Those components row-oriented, for one batched product with ``[d, ḋ]``.
    kmap, gmap : ndarray, shape (n_used, 16)
        ``K``'s and ``C``'s coefficient of each used component per motion scalar.
    load_rows : ndarray, shape (16, n)
        ``F = q16 @ load_rows``.
    quad : ndarray, shape (n_used, 12)
        The wrench's 12 quadratic parts as combinations of the used components.
    joint : int
        The augmented model's joint carrying the root; ``X`` (6, 6) maps its twist
        to ``b``'s, ``R_jb`` its rotation.
    tip : TipMap or None
        For a link whose tip carries part of the robot; ``tip_v`` its six
        augmented velocity indices.
    """

    def __init__(self, aug, link, model, damping=None, full=True) -> None:
        pin = pinocchio()
        self.name, self.link, self.model = link.name, link, model
        self.length = float(link.length)
        n = model.n_dof
        comps = model.components
        nc, _, ld = comps.shape
        self.n, self.kl, self.ldab = n, (ld - 1) // 3, ld
        self.ku = 2 * self.kl
        self.inertia = inertia = BeamInertia(model)
        # the kinetic energy beyond T₂ (two-way runs: one positive Lagrangian)
        self.fore = ForeshorteningInertia(model) if full else None
        self.quartic = QuarticBending(model) if full else None  # the exact curvature's
        self.modal = None
        K = stiffness_map(model.motion_induced_stiffness)
        G = gyro_map()
        quad = inertia.quad_coef.T  # (nc, 12)
        used = np.any(K != 0.0, axis=1) | np.any(G != 0.0, axis=1) | np.any(quad != 0.0, axis=1)
        used &= np.any(comps.reshape(nc, -1) != 0.0, axis=1)
        used[0] = True
        self.used = np.flatnonzero(used)
        self.elastic = int(np.flatnonzero(self.used == 1)[0])  # K_e's place among them
        self.rows = np.ascontiguousarray(
            np.stack([_rowband(comps[c]) for c in self.used], axis=1)
        )  # (n, n_used, 2kl+1)
        self.kmap, self.gmap = K[self.used], G[self.used]
        self.quad = np.ascontiguousarray(quad[self.used])
        self.flat = comps.reshape(nc, -1)[self.used]  # the used bands, for K, C and S
        self.coef_map = np.ascontiguousarray(np.concatenate([self.kmap, self.gmap], axis=0))
        # the 12 quadratic parts of the wrench, compact bands (12, n (2kl + 1)): their
        # bilinear forms xᵀ Q y are one product with windows of x times y (wrench_of)
        kl = self.kl
        Q = np.stack([q @ comps.reshape(nc, -1) for q in quad.T]).reshape(12, n, ld)
        self.quad_bands = np.ascontiguousarray(Q[:, :, kl:].reshape(12, -1))
        self.xpad = np.zeros((3, n + 2 * kl))  # d, ḋ, d̈ padded by kl on both sides
        self.windows = sliding_window_view(self.xpad, 2 * kl + 1, axis=1)  # (3, n, 2kl+1)
        self.pairs = np.zeros((4, n, 2 * kl + 1))  # window(x) × y for (d,d), (ḋ,d), (d̈,d), (ḋ,ḋ)
        self.ys = np.zeros((4, n))
        self.X3 = np.zeros((n, 3))
        J0 = inertia.inertia  # m, S₀, J₀ (xx, yy, zz, xy, xz, yz)
        self.inert_vec = np.array([inertia.mass, *inertia.first_moment, J0[0, 0], J0[1, 1],
                                   J0[2, 2], J0[0, 1], J0[0, 2], J0[1, 2]])  # fmt: skip
        self.load_rows = np.ascontiguousarray(load_map().T @ model.load_stack)  # (16, n)
        self.lin = inertia.lin  # (12, n)
        self.mass_t = model.mass_band.T
        self.damping = damping  # (a, b) Rayleigh on M, K_e; or None
        # a hinged root's dampers, a constant band on ḋ (RootHinge); None without
        hinge = model.hinge_damping_band
        self.hinge_c = None if hinge is None else np.asarray(hinge)
        self.hinge_ct = None if hinge is None else np.ascontiguousarray(self.hinge_c.T)
        self.hinge_rows = None if hinge is None else _rowband(self.hinge_c)  # row-oriented
        self.pad = np.zeros((n + 2 * self.kl, 2))
        self.window = sliding_window_view(self.pad, (2 * self.kl + 1, 2))[:, 0]  # (n, 2kl+1, 2)
        # where the root hangs in the augmented model: b in the joint j
        self.joint = int(aug.root_joint[link.name])
        jMb = aug.jMb[link.name]
        self.X = np.array(jMb.inverse().action)
        self.XT = self.X.T.copy()
        self.R_jb = np.array(jMb.rotation)
        self.identity = bool(np.array_equal(self.X, np.eye(6)))
        carrier = aug.carriers.get(link.name)
        self.tip = TipMap(model) if carrier is not None else None
        self.tip_v = np.arange(carrier.idx_v, carrier.idx_v + 6) if carrier is not None else None
        # the frame of the root, for placements
        self.frame_id = int(aug.frames[aug.robot.model.getFrameId(link.frame)])
        self.fMb = pin.SE3(link.root_placement[:3, :3].copy(), link.root_placement[:3, 3].copy())

    def products(self, d, dd) -> np.ndarray:
        """``[A_c d, A_c ḋ]`` for every used component: ``(n, n_used, 2)``."""
        kl = self.kl
        self.pad[kl : kl + self.n, 0] = d
        self.pad[kl : kl + self.n, 1] = dd
        return np.matmul(self.rows, self.window)


def wrench_of(L: LinkBlock, kin, d, dd, ddd):
    """The wrench ``[f, n]`` link ``L`` exerts on its support (``b``), and its parts.

    The first moment ``S``, inertia ``J`` and relative momentum ``h`` to second
    order and their rates (``docs/theory.md`` §13, "One Lagrangian"): the linear
    parts as one product with ``[d, ḋ, d̈]``, the quadratic parts as their
    bilinear forms ``dᵀQd``, ``ḋᵀQd``, ``d̈ᵀQd``, ``ḋᵀQḋ`` in one product of the
    compact bands with windows of the vectors. Returns ``(w, parts)`` with
    ``parts = (S, Ṡ, J, J̇, h)`` for the Jacobian.
    """
    kl, n = L.kl, L.n
    xp = L.xpad
    xp[0, kl : kl + n], xp[1, kl : kl + n], xp[2, kl : kl + n] = d, dd, ddd
    ys = L.ys
    ys[0], ys[1], ys[2], ys[3] = d, d, d, dd
    np.multiply(L.windows[PAIR_ROWS], ys[:, :, None], out=L.pairs)
    qf = L.quad_bands @ L.pairs.reshape(4, -1).T  # (12, 4)
    X3 = L.X3
    X3[:, 0], X3[:, 1], X3[:, 2] = d, dd, ddd
    lin = L.lin @ X3  # (12, 3)
    from . import compiled  # numba, the engine extra

    w = np.empty(6)
    compiled.moments_wrench(kin, lin, np.ascontiguousarray(qf), L.inert_vec, w)
    S = L.inert_vec[1:4] + lin[:3, 0] + 0.5 * qf[:3, 0]
    S_dot = lin[:3, 1] + qf[:3, 1]
    Jv = L.inert_vec[4:10] + lin[3:9, 0] + 0.5 * qf[3:9, 0]  # xx, yy, zz, xy, xz, yz
    Jd = lin[3:9, 1] + qf[3:9, 1]
    h = lin[9:12, 1] + qf[9:12, 1]
    return w, (S, S_dot, _sym(Jv), _sym(Jd), h)


def _sym(j6) -> np.ndarray:
    """The symmetric 3 × 3 of ``(xx, yy, zz, xy, xz, yz)``."""
    return np.array(((j6[0], j6[3], j6[4]), (j6[3], j6[1], j6[5]), (j6[4], j6[5], j6[2])))


def wrench_derivatives(L, kin, parts, Y, cd, cv):
    """``(∂w/∂kin (6 × 15), ∂w/∂d̈ (6 × n))`` of link ``L``'s wrench (:func:`wrench_of`).

    The kinematic part is exact; ``∂w/∂d̈`` holds ``−[∂S/∂d; ∂h/∂ḋ]`` (the momentum's
    coefficient of the accelerations) and the ``cv``, ``cd`` parts of the first-order
    terms (their second-order remainders steer the iterations only).
    """
    S, S_dot, J, J_dot, h = parts
    P = Y[:, :, 0] @ L.quad  # (n, 12): the quadratic parts times d
    bi = L.inertia
    m = bi.mass
    w, al = kin[3:6], kin[9:12]
    A = kin[6:9] - kin[12:15]
    BS = L.lin[:3] + P[:, :3].T  # ∂S/∂d (3, n)
    BJ = L.lin[3:9] + P[:, 3:9].T  # ∂J_k/∂d (6, n)
    Bh = L.lin[9:] + P[:, 9:].T  # ∂h/∂ḋ (3, n)
    Wk = np.zeros((6, 15))
    Wk[0:3, 6:9] = -m * np.eye(3)
    Wk[0:3, 12:15] = m * np.eye(3)
    Wk[0:3, 9:12] = skew(S)
    Wk[0:3, 3:6] = -((w @ S) * np.eye(3) + np.outer(w, S) - 2.0 * np.outer(S, w)) + 2.0 * skew(
        S_dot
    )
    Wk[3:6, 6:9] = -skew(S)
    Wk[3:6, 12:15] = skew(S)
    Wk[3:6, 9:12] = -J
    Jw = J @ w
    Wk[3:6, 3:6] = -(skew(w) @ J - skew(Jw)) - J_dot + skew(h)
    sw = skew(w)
    Ew = np.einsum("kab,b->ak", _BASIS, w)  # (3, 6): column k = E_k ω
    Ea = np.einsum("kab,b->ak", _BASIS, al)
    Wd = np.empty((6, L.n))
    Wd[0:3] = -BS - cv * 2.0 * sw @ BS - cd * (skew(al) + sw @ sw) @ BS
    Wd[3:6] = -Bh - cv * (Ew @ BJ + sw @ Bh) - cd * (-skew(A) @ BS + Ea @ BJ + sw @ Ew @ BJ)
    return Wk, Wd
