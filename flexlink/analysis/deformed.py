"""The deformed beam as geometry: centre line, section rotations, tip pose (pure functions).

For a deformation vector ``d`` the neutral-axis point at span position ``x``
is at ``(x + u_x, v, w)`` in the root frame ``b``, with the Cartesian axial
displacement ``u_x = s − h_v − h_w`` and the foreshortening ``h_v(x) =
½∫₀ˣ v'² dη``, ``h_w(x) = ½∫₀ˣ w'² dη`` (docs/theory.md §2): the stretch ``s``
is measured along the bent axis, so a bent beam's points come back towards
the root. The section at ``x`` is turned by the bending rotations: about
``z`` by ``θ_v`` (``v'`` for Euler–Bernoulli, ``ψ_v`` for Timoshenko), about
``y`` by ``−θ_w``; with no torsion field, not about ``x``. Rotations are made
orthonormal by Rodrigues' formula of that rotation vector.

Everything here is vectorised over leading axes of ``d`` (time).
"""

from __future__ import annotations

import numpy as np

from ..fe.assembly import gauss_points
from ..fe.model import BeamModel


def _rotation_names(model: BeamModel) -> tuple[str, str]:
    return model.dofs.plane_fields("v")[1], model.dofs.plane_fields("w")[1]


def foreshortening(model: BeamModel, d, x) -> np.ndarray:
    """``h_v + h_w`` at span positions ``x`` (m), shape ``(..., k)``: ``½∫₀ˣ (v'² + w'²)``.

    Integrated with 5 Gauss points per element on the shape functions' slopes
    (exact for the cubic deflections of Euler–Bernoulli elements).
    """
    x = np.atleast_1d(np.asarray(x, dtype=float))
    nodes = model.beam.nodes
    xi, wq = gauss_points()
    h = np.diff(nodes)
    xg = (nodes[:-1, None] + h[:, None] * xi[None, :]).ravel()
    wg = (h[:, None] * wq[None, :]).ravel()
    d = np.asarray(d, dtype=float)
    slopes = model.interpolate(d, "dv", xg) ** 2 + model.interpolate(d, "dw", xg) ** 2
    # cumulative integral at the element ends, then the partial element up to x
    per_el = (0.5 * slopes * wg).reshape(d.shape[:-1] + (h.size, xi.size)).sum(axis=-1)
    at_nodes = np.concatenate([np.zeros(d.shape[:-1] + (1,)), np.cumsum(per_el, axis=-1)], axis=-1)
    k = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, h.size - 1)
    out = at_nodes[..., k]
    # the partial element [x_k, x]: Gauss points on it
    a, b = nodes[k], x
    xp = a[:, None] + (b - a)[:, None] * xi[None, :]
    wp = (b - a)[:, None] * wq[None, :]
    sp = model.interpolate(d, "dv", xp.ravel()) ** 2 + model.interpolate(d, "dw", xp.ravel()) ** 2
    part = (0.5 * sp.reshape(d.shape[:-1] + xp.shape) * wp).sum(axis=-1)
    return out + part


def centre_line(model: BeamModel, d, x=None, *, scale: float = 1.0) -> np.ndarray:
    """Points of the deformed neutral axis in ``b`` (m), shape ``(..., k, 3)``.

    Parameters
    ----------
    model : BeamModel
    d : array, shape (..., n_dof)
    x : array (k,), optional
        Span positions, m (default: the nodes).
    scale : float
        Deformation scale factor (1: true size); the foreshortening scales with
        its square, as it does with the slopes.
    """
    xs = model.beam.nodes if x is None else np.atleast_1d(np.asarray(x, dtype=float))
    d = scale * np.asarray(d, dtype=float)
    s = model.interpolate(d, "s", xs)
    v = model.interpolate(d, "v", xs)
    w = model.interpolate(d, "w", xs)
    ux = s - foreshortening(model, d, xs)
    return np.stack([xs + ux, v, w], axis=-1)


def rotation_vectors(model: BeamModel, d, x=None, *, scale: float = 1.0) -> np.ndarray:
    """Section rotation vectors ``(0, −θ_w, θ_v)`` at ``x`` (rad), shape ``(..., k, 3)``."""
    xs = model.beam.nodes if x is None else np.atleast_1d(np.asarray(x, dtype=float))
    d = scale * np.asarray(d, dtype=float)
    rv, rw = _rotation_names(model)
    tz = model.interpolate(d, rv, xs)
    ty = -model.interpolate(d, rw, xs)
    return np.stack([np.zeros_like(tz), ty, tz], axis=-1)


def rotation_matrices(theta: np.ndarray) -> np.ndarray:
    """Rodrigues: rotation vectors ``(..., 3)`` to matrices ``(..., 3, 3)``."""
    theta = np.asarray(theta, dtype=float)
    angle = np.linalg.norm(theta, axis=-1)[..., None, None]
    K = np.zeros(theta.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -theta[..., 2], theta[..., 1], -theta[..., 0]
    K[..., 1, 0], K[..., 2, 0], K[..., 2, 1] = theta[..., 2], -theta[..., 1], theta[..., 0]
    safe = np.where(angle > 1e-12, angle, 1.0)
    a = np.where(angle > 1e-12, np.sin(angle) / safe, 1.0)
    b = np.where(angle > 1e-12, (1.0 - np.cos(angle)) / safe**2, 0.5)
    return np.eye(3) + a * K + b * (K @ K)


def tip_pose(model: BeamModel, d, *, scale: float = 1.0) -> np.ndarray:
    """The deformed tip section's frame in ``b`` as 4×4 transforms, shape ``(..., 4, 4)``.

    Translation: the tip point ``(L + u_x, v, w)``; rotation: the tip
    section's bending rotations. The undeformed beam gives ``T(L)``, a pure
    translation along ``b``-x.
    """
    L = model.beam.length
    p = centre_line(model, d, [L], scale=scale)[..., 0, :]
    R = rotation_matrices(rotation_vectors(model, d, [L], scale=scale)[..., 0, :])
    out = np.zeros(p.shape[:-1] + (4, 4))
    out[..., :3, :3] = R
    out[..., :3, 3] = p
    out[..., 3, 3] = 1.0
    return out


class DeformedSampler:
    """:func:`centre_line` and :func:`rotation_vectors` at fixed span positions, precomputed.

    The same quantities as those functions (equal to round-off), for a
    viewer that draws many frames at the same stations: the shape functions
    at ``x`` and at the foreshortening's Gauss points are evaluated once, as
    matrices, so a frame costs a few small matrix products, and any number
    of deformations (leading axes of ``d``) go through at once.

    Parameters
    ----------
    model : BeamModel
    x : array (k,), optional
        Span positions, m (default: the nodes).
    """

    def __init__(self, model: BeamModel, x=None) -> None:
        xs = model.beam.nodes if x is None else np.atleast_1d(np.asarray(x, dtype=float))
        self.model, self.x = model, xs
        eye = np.eye(model.n_dof)
        rv, rw = _rotation_names(model)
        # rows of d -> field at x: interpolate(eye) is (n_dof, k), one column per position
        self._lin = np.stack(
            [model.interpolate(eye, name, xs).T for name in ("s", "v", "w", rv, rw)]
        )  # (5, k, n_dof)
        # foreshortening: h(x_i) = ½ Σ_g W[i, g] (v'(x_g)² + w'(x_g)²), the Gauss rule of
        # foreshortening() (full elements below x_i, then the partial element up to x_i)
        nodes = model.beam.nodes
        xi, wq = gauss_points()
        h = np.diff(nodes)
        xg = (nodes[:-1, None] + h[:, None] * xi[None, :]).ravel()
        k = np.clip(np.searchsorted(nodes, xs, side="right") - 1, 0, h.size - 1)
        a = nodes[k]
        xp = (a[:, None] + (xs - a)[:, None] * xi[None, :]).ravel()
        pts = np.concatenate([xg, xp])
        n_full = xg.size
        W = np.zeros((xs.size, pts.size))
        full_w = (h[:, None] * wq[None, :]).ravel()
        for i, ki in enumerate(k):
            W[i, : ki * xi.size] = full_w[: ki * xi.size]
            W[i, n_full + i * xi.size : n_full + (i + 1) * xi.size] = (xs[i] - a[i]) * wq
        self._W = 0.5 * W
        self._slopes = np.stack(
            [model.interpolate(eye, "dv", pts).T, model.interpolate(eye, "dw", pts).T]
        )  # (2, g, n_dof)

    def fields(self, d, *, scale: float = 1.0) -> np.ndarray:
        """``(s, v, w, θ_v, θ_w)`` at the stations, shape ``(5, ..., k)``."""
        d = scale * np.asarray(d, dtype=float)
        return np.einsum("fkn,...n->f...k", self._lin, d)

    def foreshortening(self, d, *, scale: float = 1.0) -> np.ndarray:
        """``h_v + h_w`` at the stations, shape ``(..., k)`` (as :func:`foreshortening`)."""
        d = scale * np.asarray(d, dtype=float)
        sl = np.einsum("pgn,...n->p...g", self._slopes, d)
        return (sl[0] ** 2 + sl[1] ** 2) @ self._W.T

    def centre_line(self, d, *, scale: float = 1.0) -> np.ndarray:
        """Points of the deformed neutral axis in ``b``, shape ``(..., k, 3)``."""
        s, v, w, _, _ = self.fields(d, scale=scale)
        ux = s - self.foreshortening(d, scale=scale)
        return np.stack([self.x + ux, v, w], axis=-1)

    def rotation_vectors(self, d, *, scale: float = 1.0) -> np.ndarray:
        """Section rotation vectors ``(0, −θ_w, θ_v)``, shape ``(..., k, 3)``."""
        _, _, _, tv, tw = self.fields(d, scale=scale)
        return np.stack([np.zeros_like(tv), -tw, tv], axis=-1)

    def frames(self, d, *, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """``(centre points (..., k, 3), section rotations (..., k, 3, 3))`` in ``b``."""
        f = self.fields(d, scale=scale)
        s, v, w, tv, tw = f
        ux = s - self.foreshortening(d, scale=scale)
        p = np.stack([self.x + ux, v, w], axis=-1)
        R = rotation_matrices(np.stack([np.zeros_like(tv), -tw, tv], axis=-1))
        return p, R
