"""DOF numbering: the one module that does index arithmetic.

Nodal DOFs are node-major with 5 DOFs per node in the order of the spec
(Eqs. 95, 102): ``(s, v, θ_v, w, θ_w)`` for Euler–Bernoulli and
``(s, v, ψ_v, w, ψ_w)`` for Timoshenko. Node 0 is the root and is clamped,
so the *free* vector that every matrix acts on starts with node 1:
``free index = 5 (node − 1) + local``. Everyone else asks by name.
"""

from __future__ import annotations

import numpy as np

DOFS_PER_NODE = 5
ELEMENT_DOFS = 2 * DOFS_PER_NODE
#: Element-local indices of the axial DOFs ``(s₁, s₂)``.
ELEMENT_AXIAL = [0, 5]
#: Element-local indices of each bending plane's ``(v₁, θ₁, v₂, θ₂)``.
ELEMENT_PLANE = {"v": [1, 2, 6, 7], "w": [3, 4, 8, 9]}
#: Half-bandwidth of every assembled matrix (a DOF couples with the next node's 5).
HALF_BANDWIDTH = 2 * DOFS_PER_NODE - 1

#: Position of each field in a node's DOFs, for either theory's names.
_LOCAL = {"s": 0, "v": 1, "theta_v": 2, "psi_v": 2, "w": 3, "theta_w": 4, "psi_w": 4}


class DofMap:
    """Free-DOF numbering of a clamped–free beam.

    Parameters
    ----------
    names : tuple of str
        The five DOF names per node of the theory.
    n_nodes : int
        Number of nodes, root included.
    """

    def __init__(self, names: tuple[str, ...], n_nodes: int) -> None:
        if len(names) != DOFS_PER_NODE:
            raise ValueError(f"names must hold {DOFS_PER_NODE} DOF names, got {names!r}")
        self.names = tuple(names)
        self.n_nodes = int(n_nodes)
        self.n_free = DOFS_PER_NODE * (self.n_nodes - 1)

    def __repr__(self) -> str:
        return f"DofMap(names={self.names}, n_nodes={self.n_nodes})"

    def local(self, name: str) -> int:
        """Position (0..4) of DOF ``name`` within a node."""
        if name not in self.names:
            raise ValueError(f"DOF name must be one of {self.names}, got {name!r}")
        return _LOCAL[name]

    def index(self, name: str, node: int | None = None) -> np.ndarray | int:
        """Free-vector index of DOF ``name`` at ``node`` (1..n_nodes−1), or at every free node."""
        k = self.local(name)
        if node is None:
            return DOFS_PER_NODE * np.arange(self.n_nodes - 1) + k
        node = int(node)
        if node < 0:
            node += self.n_nodes
        if not 1 <= node < self.n_nodes:
            raise ValueError(
                f"node must be a free node in 1..{self.n_nodes - 1} "
                f"(node 0 is the clamped root), got {node}"
            )
        return DOFS_PER_NODE * (node - 1) + k

    def tip(self, name: str) -> int:
        """Free-vector index of DOF ``name`` at the tip node."""
        return self.index(name, self.n_nodes - 1)

    def nodal(self, d: np.ndarray) -> np.ndarray:
        """Free vectors ``(..., n_free)`` to nodal arrays ``(..., n_nodes, 5)``, root zeros."""
        d = np.asarray(d)
        if d.shape[-1] != self.n_free:
            raise ValueError(
                f"vector must have {self.n_free} free DOFs in its last axis, got shape {d.shape}"
            )
        out = np.zeros(d.shape[:-1] + (self.n_nodes, DOFS_PER_NODE), dtype=d.dtype)
        out[..., 1:, :] = d.reshape(d.shape[:-1] + (self.n_nodes - 1, DOFS_PER_NODE))
        return out

    def element_gather(self, d: np.ndarray) -> np.ndarray:
        """Free vectors ``(..., n_free)`` to element DOF vectors ``(..., n_elements, 10)``."""
        nodal = self.nodal(d)
        lead = nodal.shape[:-2]
        flat = nodal.reshape(lead + (self.n_nodes * DOFS_PER_NODE,))
        return flat[..., self.element_full_indices()]

    def element_full_indices(self) -> np.ndarray:
        """Full (root-included) DOF indices of every element, shape (n_elements, 10)."""
        e = np.arange(self.n_nodes - 1)[:, None]
        return DOFS_PER_NODE * e + np.arange(ELEMENT_DOFS)[None, :]

    def element_free_indices(self) -> np.ndarray:
        """Free DOF indices of every element, shape (n_elements, 10); −1 marks clamped DOFs."""
        g = self.element_full_indices() - DOFS_PER_NODE
        return np.where(g < 0, -1, g)
