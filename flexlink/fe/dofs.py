"""DOF numbering: the one module that does index arithmetic.

The fields per node belong to the model's :class:`DofMap`: its ``names``
are the nodal DOFs of the theory in order (today five, ``(s, v, θ_v, w,
θ_w)`` for Euler–Bernoulli and ``(s, v, ψ_v, w, ψ_w)`` for Timoshenko, per
the spec's Eqs. 95 and 102; an optional torsion field makes six). DOFs are
node-major, so with ``p`` fields per node a DOF couples with those of the
next node only and every assembled matrix has half-bandwidth ``2p − 1``.
Node 0 is the root and is clamped, so the *free* vector that every matrix
acts on starts with node 1: ``free index = p (node − 1) + local``.

A *layout* of a map (:meth:`DofMap.layout`) keeps some of its fields, for
example the in-plane fields ``(s, v, θ_v)`` of a motion in the root's x–y
plane: it is a DofMap of its own (its own width and half-bandwidth) that
also knows where its DOFs sit in the parent's free vector. Everyone else
asks by name.
"""

from __future__ import annotations

import numpy as np

#: Fields of each bending plane, deflection then section rotation, for either theory.
PLANE_FIELDS = {"v": ("v", "theta_v", "psi_v"), "w": ("w", "theta_w", "psi_w")}


def element_positions(names: tuple[str, ...], fields: tuple[str, ...]) -> list[int]:
    """Element-local positions of ``fields`` at the element's first node, then its second.

    With nodal ``names`` (``p`` of them), an element's DOFs are the ``p`` of
    its first node then the ``p`` of its second. ``element_positions(names,
    ("s",))`` is the axial pair ``(s₁, s₂)``; ``("v", "theta_v")`` gives
    ``(v₁, θ₁, v₂, θ₂)``.
    """
    for f in fields:
        if f not in names:
            raise ValueError(f"DOF name must be one of {tuple(names)}, got {f!r}")
    first = [names.index(f) for f in fields]
    return first + [len(names) + k for k in first]


class DofMap:
    """Free-DOF numbering of a clamped–free beam.

    Parameters
    ----------
    names : tuple of str
        The DOF names per node, in nodal order.
    n_nodes : int
        Number of nodes, root included.

    Attributes
    ----------
    names : tuple of str
    per_node : int
        Fields per node.
    n_nodes, n_free : int
        Nodes (root included) and free DOFs ``per_node · (n_nodes − 1)``.
    half_bandwidth : int
        ``2 per_node − 1``: the widest coupling of an element matrix.
    parent : DofMap or None
        For a layout, the map it was taken from.
    in_parent : ndarray of int or None
        For a layout, the parent free index of each of its free DOFs.
    """

    def __init__(self, names: tuple[str, ...], n_nodes: int) -> None:
        names = tuple(names)
        if not names or len(set(names)) != len(names):
            raise ValueError(f"names must be distinct DOF names, got {names!r}")
        self.names = names
        self.per_node = len(names)
        self.n_nodes = int(n_nodes)
        if self.n_nodes < 2:
            raise ValueError(f"n_nodes must be >= 2 (root and tip), got {n_nodes!r}")
        self.n_free = self.per_node * (self.n_nodes - 1)
        self.half_bandwidth = 2 * self.per_node - 1
        self.parent: DofMap | None = None
        self.in_parent: np.ndarray | None = None

    def __repr__(self) -> str:
        return f"DofMap(names={self.names}, n_nodes={self.n_nodes})"

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, DofMap)
            and other.names == self.names
            and other.n_nodes == self.n_nodes
            and other.parent == self.parent
        )

    __hash__ = None  # mutable-looking attributes: compare, do not hash

    # ------------------------------------------------------------ positions
    def local(self, name: str) -> int:
        """Position ``0 .. per_node − 1`` of DOF ``name`` within a node."""
        if name not in self.names:
            raise ValueError(f"DOF name must be one of {self.names}, got {name!r}")
        return self.names.index(name)

    def has(self, name: str) -> bool:
        """Whether ``name`` is one of the nodal fields."""
        return name in self.names

    def index(self, name: str, node: int | None = None) -> np.ndarray | int:
        """Free-vector index of DOF ``name`` at ``node`` (1..n_nodes−1), or at every free node."""
        k = self.local(name)
        if node is None:
            return self.per_node * np.arange(self.n_nodes - 1) + k
        node = int(node)
        if node < 0:
            node += self.n_nodes
        if not 1 <= node < self.n_nodes:
            raise ValueError(
                f"node must be a free node in 1..{self.n_nodes - 1} "
                f"(node 0 is the clamped root), got {node}"
            )
        return self.per_node * (node - 1) + k

    def tip(self, name: str) -> int:
        """Free-vector index of DOF ``name`` at the tip node."""
        return self.index(name, self.n_nodes - 1)

    def node_indices(self, node: int) -> list[int]:
        """Free indices of every field at ``node`` (1..n_nodes−1), in nodal order."""
        return [self.index(name, node) for name in self.names]

    # ------------------------------------------------------------ elements
    @property
    def element_size(self) -> int:
        """DOFs of a two-node element, ``2 per_node``."""
        return 2 * self.per_node

    def element_positions(self, fields: tuple[str, ...]) -> list[int]:
        """Element-local positions of ``fields`` (see :func:`element_positions`)."""
        return element_positions(self.names, fields)

    def plane_fields(self, plane: str) -> tuple[str, str]:
        """``(deflection, rotation)`` names of bending plane ``"v"`` or ``"w"`` in this map."""
        found = tuple(f for f in PLANE_FIELDS[plane] if f in self.names)
        if len(found) != 2:
            raise ValueError(f"the DOF map {self.names} has no complete {plane!r} bending plane")
        return found

    def nodal(self, d: np.ndarray) -> np.ndarray:
        """Free vectors ``(..., n_free)`` to nodal arrays ``(..., n_nodes, per_node)`` (root 0)."""
        d = np.asarray(d)
        if d.shape[-1:] != (self.n_free,):
            raise ValueError(
                f"vector must have {self.n_free} free DOFs in its last axis, got shape {d.shape}"
            )
        out = np.zeros(d.shape[:-1] + (self.n_nodes, self.per_node), dtype=d.dtype)
        out[..., 1:, :] = d.reshape(d.shape[:-1] + (self.n_nodes - 1, self.per_node))
        return out

    def element_gather(self, d: np.ndarray) -> np.ndarray:
        """Free vectors ``(..., n_free)`` to element vectors ``(..., n_elements, 2 per_node)``."""
        nodal = self.nodal(d)
        lead = nodal.shape[:-2]
        flat = nodal.reshape(lead + (self.n_nodes * self.per_node,))
        return flat[..., self.element_full_indices()]

    def element_full_indices(self) -> np.ndarray:
        """Full (root-included) DOF indices of every element, shape (n_elements, 2 per_node)."""
        e = np.arange(self.n_nodes - 1)[:, None]
        return self.per_node * e + np.arange(self.element_size)[None, :]

    def element_free_indices(self) -> np.ndarray:
        """Free DOF indices of every element, shape (n_elements, 2 per_node); −1 where clamped."""
        g = self.element_full_indices() - self.per_node
        return np.where(g < 0, -1, g)

    # ------------------------------------------------------------- layouts
    def layout(self, fields: tuple[str, ...]) -> DofMap:
        """The sub-map of ``fields`` (kept in this map's nodal order).

        Its free vectors are those of this map restricted to the fields;
        :meth:`restrict` and :meth:`expand` move vectors between the two.
        """
        fields = tuple(fields)
        for f in fields:
            self.local(f)  # names the bad field
        keep = tuple(f for f in self.names if f in fields)
        sub = DofMap(keep, self.n_nodes)
        sub.parent = self
        local = np.array([self.local(f) for f in keep])
        sub._local_in_parent = local
        sub.in_parent = (self.per_node * np.arange(self.n_nodes - 1)[:, None] + local).ravel()
        return sub

    def complement(self) -> DofMap:
        """For a layout, the layout of the parent's other fields."""
        if self.parent is None:
            raise ValueError("complement() is defined for a layout of a DofMap only")
        return self.parent.layout(tuple(f for f in self.parent.names if f not in self.names))

    def restrict(self, x: np.ndarray) -> np.ndarray:
        """Parent free vectors ``(..., parent.n_free)`` to this layout's ``(..., n_free)``."""
        if self.parent is None:
            return x
        x = np.asarray(x)
        lead = x.shape[:-1]
        nodal = x.reshape(lead + (self.n_nodes - 1, self.parent.per_node))
        return nodal[..., self._local_in_parent].reshape(lead + (self.n_free,))

    def expand(self, x: np.ndarray) -> np.ndarray:
        """This layout's vectors ``(..., n_free)`` to the parent's, zeros in the other fields."""
        if self.parent is None:
            return x
        x = np.asarray(x)
        lead = x.shape[:-1]
        out = np.zeros(lead + (self.n_nodes - 1, self.parent.per_node), dtype=x.dtype)
        out[..., self._local_in_parent] = x.reshape(lead + (self.n_nodes - 1, self.per_node))
        return out.reshape(lead + (self.parent.n_free,))

    def is_zero_outside(self, x: np.ndarray) -> bool:
        """Whether a parent free vector is zero in every field this layout drops."""
        if self.parent is None:
            return True
        mask = np.ones(self.parent.n_free, dtype=bool)
        mask[self.in_parent] = False
        return not np.any(np.asarray(x)[..., mask])
