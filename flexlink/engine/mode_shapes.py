"""The modes of a robot with flexible links: :class:`RobotModes` and the eigen solve.

The modes solve ``(λ² M + λ C + K) X = 0`` of a linear model (:mod:`.linear`): with
``C = 0`` and a symmetric ``K`` (an arm at rest, no damping) the real symmetric problem
``K X = ω² M X``; otherwise the first-order form ``z = (X, λX)``. Zero-frequency
modes (a free joint nothing holds: a free hub) are the rigid-body motions; they are
kept apart (:attr:`RobotModes.rigid`).

Labels are in robot words. A mode goes to the part of the arm that holds the largest
share of its kinetic energy ``Re Σ_{i∈part} conj(X_i)(M X)_i / X^H M X``: a flexible
link, or the joints. Within a link, the family with the largest share of the link's
own kinetic energy: ``bend (y)`` (the ``v`` plane: ``v`` and its rotation, deflection
along the link's ``b``-y), ``bend (z)`` (``w``), ``axial`` (``s``), ``torsion``
(``phi``); numbered in frequency order within the link and family:
``"forearm bend 1 (y)"``, ``"link4 torsion 1"``; a joint mode is ``"shoulder joint 1"``.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg as sl

from .. import _checks
from ..io import atomic

#: A link's mode families, their words, and the DOF fields that make them up.
FAMILIES = (("bend (y)", "v"), ("bend (z)", "w"), ("axial", ("s",)), ("torsion", ("phi",)))

#: Eigenvalues ``ω²`` this far below ``max|K| / max|M|`` count as rigid-body motion.
RIGID_TOL = 1e-12


@dataclass(frozen=True)
class RobotModes:
    """Modes of a robot with flexible links at one configuration, ascending in frequency.

    Attributes
    ----------
    eigenvalues : ndarray of complex, shape (n,)
        ``λ`` with ``Im λ ≥ 0`` (a divergence: real and positive).
    shapes : ndarray of complex, shape (n, n_coords)
        Each mode over the coordinates (the free joints' angles, then each link's
        DOFs), scaled to unit largest entry.
    coordinates : tuple of str
        The coordinates' names.
    labels : tuple of str
        A name per mode in robot words (module docstring).
    shares : ndarray, shape (n, 1 + n_links)
        Each mode's kinetic-energy share in the joints and in each link.
    rigid : ndarray, shape (r, n_coords)
        The rigid-body motions (zero frequency), real.
    n_free : int
        Coordinates that are joints (the first ``n_free``).
    links : tuple of (str, slice, BeamModel)
        Each link's name, coordinates and model.
    joint_names : tuple of str
        The free joints' names, one per free coordinate.
    point : OperatingPoint or None
        Where the modes were taken (for :meth:`animation`).
    robot : FlexibleRobot or None
    """

    eigenvalues: np.ndarray
    shapes: np.ndarray
    coordinates: tuple
    labels: tuple
    shares: np.ndarray
    rigid: np.ndarray
    n_free: int
    links: tuple
    joint_names: tuple
    mass: np.ndarray | None = field(default=None, repr=False, compare=False)
    point: object = field(default=None, repr=False, compare=False)
    robot: object = field(default=None, repr=False, compare=False)

    def __len__(self) -> int:
        return self.eigenvalues.size

    def __repr__(self) -> str:
        rows = ", ".join(f"{lab} {f:.4g} Hz" for lab, f in zip(self.labels, self.frequency_hz,
                                                                 strict=True))  # fmt: skip
        return f"RobotModes({rows})"

    @property
    def omega(self) -> np.ndarray:
        """Natural (damped) frequencies ``|Im λ|``, rad/s."""
        return np.abs(self.eigenvalues.imag)

    @property
    def frequency_hz(self) -> np.ndarray:
        """Frequencies, Hz."""
        return self.omega / (2.0 * np.pi)

    @property
    def growth(self) -> np.ndarray:
        """``Re λ``, 1/s (> 0: the mode grows)."""
        return self.eigenvalues.real

    @property
    def damping_ratio(self) -> np.ndarray:
        """``ζ = −Re λ / |λ|`` (0 undamped, < 0 growing)."""
        lam = self.eigenvalues
        size = np.abs(lam)
        return np.where(size > 0, -lam.real / np.where(size > 0, size, 1.0), 0.0)

    @property
    def stable(self) -> bool:
        """True when no mode grows (beyond round-off)."""
        return not bool(np.any(self.growth > 1e-8 * np.maximum(np.abs(self.eigenvalues), 1e-300)))

    def index(self, label: str) -> int:
        """The mode called ``label``."""
        return mode_index(label, self.labels)

    def _mode(self, k) -> int:
        if isinstance(k, str):
            return self.index(k)
        return _checks.integer("k", k, minimum=0, maximum=len(self) - 1)

    def link_shape(self, k, link: str) -> np.ndarray:
        """Mode ``k``'s (index or label) deformation of link ``link``, complex (n_dof,)."""
        k = self._mode(k)
        for name, sl_, _ in self.links:
            if name == link:
                return self.shapes[k, sl_]
        raise ValueError(f"no flexible link {link!r}; the links are {[x[0] for x in self.links]}")

    def joint_shape(self, k) -> np.ndarray:
        """Mode ``k``'s joint angles (the free joints'), complex (n_free,)."""
        return self.shapes[self._mode(k), : self.n_free]

    def mac(self, other: RobotModes) -> np.ndarray:
        """The mass-weighted MAC ``|X_aᴴ M X_b|² / (X_aᴴ M X_a · X_bᴴ M X_b)`` between these
        modes and ``other``'s (rows ours), with this configuration's mass matrix."""
        if not isinstance(other, RobotModes) or other.shapes.shape[1:] != self.shapes.shape[1:]:
            raise ValueError(
                "other must be a RobotModes of the same robot and coordinates "
                f"(fl.robot_modes(...)), got {type(other).__name__}"
            )
        return mac(self.shapes, other.shapes, self.mass)

    # ------------------------------------------------------------- output
    def to_csv(self, path) -> Path:
        """Write ``mode, label, frequency_hz, damping_ratio`` and each part's energy share."""
        path = _checks.output_file("path", path, suffix=".csv")
        parts = ["joints"] + [name for name, _, _ in self.links]
        with path.open("w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["mode", "label", "frequency_hz", "damping_ratio"]
                       + [f"share_{p}" for p in parts])  # fmt: skip
            for k in range(len(self)):
                w.writerow([k + 1, self.labels[k], repr(float(self.frequency_hz[k])),
                            repr(float(self.damping_ratio[k]))]
                           + [f"{x:.6g}" for x in self.shares[k]])  # fmt: skip
        return path

    def plot(self, modes=None, path=None, *, fields=("v", "w")):
        """Plot the links' mode shapes along their span (and the joints' share); a figure.

        ``modes``: indices or labels (default all); ``path`` saves the figure (PNG).
        Needs matplotlib.
        """
        if path is not None:  # before drawing: a bad path costs nothing
            path, fmt = _checks.plot_file("path", path)
        fields = (fields,) if isinstance(fields, str) else tuple(fields)
        known = [f for f in fields if any(model.dofs.has(f) for _, _, model in self.links)]
        if not fields or len(known) != len(fields):
            raise ValueError(f"fields must name the links' DOF fields ('v', 'w', 's', 'phi'), "
                             f"got {fields!r}")  # fmt: skip
        import matplotlib

        if path is not None:
            matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        if isinstance(modes, str | int | np.integer):  # one mode
            modes = [modes]
        ks = range(len(self)) if modes is None else [self._mode(k) for k in modes]
        ks = list(ks)
        fig, axes = plt.subplots(len(self.links), 1, figsize=(7, 2.6 * len(self.links)),
                                 squeeze=False)  # fmt: skip
        for ax, (name, sl_, model) in zip(axes[:, 0], self.links, strict=True):
            x = np.linspace(0.0, model.beam.length, 81)
            for k in ks:
                X = self.shapes[k, sl_]
                j = int(np.argmax(np.abs(X))) if np.any(X) else 0
                phase = np.conj(X[j]) / abs(X[j]) if abs(X[j]) > 0 else 1.0
                for f in fields:
                    if not model.dofs.has(f):
                        continue
                    y = model.interpolate((X * phase).real, f, x)
                    ax.plot(x, y, label=f"{self.labels[k]} ({self.frequency_hz[k]:.3g} Hz): {f}")
            ax.set_xlabel(f"{name}: x (m)")
            ax.set_ylabel("shape")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
        if path is not None:
            atomic.save_figure(fig, path, fmt)
            plt.close(fig)
        return fig

    def animation(self, k, *, amplitude: float | None = None, cycles: int = 2, frames: int = 24):
        """Mode ``k`` as a :class:`~flexlink.RobotResult` oscillating about its configuration,
        for the viewer (``flexlink.viewer.export_html(modes.animation(0), "mode.html")``).

        ``amplitude``: the largest link deflection drawn, m (default a tenth of the
        longest link); ``cycles`` periods of ``frames`` outputs each.
        """
        from .mode_animation import mode_result

        if self.robot is None or self.point is None:
            raise ValueError("these modes carry no robot and configuration to animate")
        k = self._mode(k)
        cycles = _checks.integer("cycles", cycles, minimum=1)
        frames = _checks.integer("frames", frames, minimum=4)
        if amplitude is not None:
            amplitude = _checks.positive("amplitude", amplitude)
        return mode_result(self, k, amplitude, cycles, frames)


def mode_index(mode, labels) -> int:
    """The place of mode ``mode`` (a label, or an index) among modes called ``labels``;
    a ``ValueError`` listing them where there is no such mode."""
    if isinstance(mode, str):
        if mode not in labels:
            raise ValueError(f"no mode {mode!r}; the modes are {list(labels)}")
        return list(labels).index(mode)
    k = _checks.integer("mode", mode)
    if not 0 <= k < len(labels):
        raise ValueError(f"no mode {k}; the modes are {list(labels)} (0..{len(labels) - 1})")
    return k


def mac(A: np.ndarray, B: np.ndarray, M: np.ndarray | None) -> np.ndarray:
    """``|aᴴ M b|² / (aᴴ M a · bᴴ M b)`` for each row ``a`` of ``A`` and ``b`` of ``B``."""
    MB = B.T if M is None else M @ B.T
    MA = A.T if M is None else M @ A.T
    cross = np.conj(A) @ MB
    na = np.real(np.einsum("ij,ji->i", np.conj(A), MA))
    nb = np.real(np.einsum("ij,ji->i", np.conj(B), MB))
    return np.abs(cross) ** 2 / np.maximum(np.outer(na, nb), 1e-300)


def second_order_modes(M, C, K, n: int | None = None):
    """``(λ, X, rigid)`` of ``(λ²M + λC + K) X = 0``: the ``n`` lowest modes (all for None)
    with ``Im λ ≥ 0`` ascending in ``|λ|``, shapes as rows, and the rigid-body motions.

    ``C`` None (or zero) with a symmetric ``K``: ``K X = ω² M X`` (real shapes;
    ``ω² < 0`` a divergence, ``λ = +√−ω²``); otherwise the first-order problem.
    """
    N = M.shape[0]
    scale = np.abs(K).max() / max(np.abs(M).max(), 1e-300)
    tol = RIGID_TOL * max(scale, 1e-300)
    symmetric = np.allclose(K, K.T, rtol=0.0, atol=1e-10 * max(np.abs(K).max(), 1e-300))
    if (C is None or not np.any(C)) and symmetric:
        w2, V = sl.eigh(0.5 * (K + K.T), 0.5 * (M + M.T))
        rigid = np.abs(w2) <= tol
        R = V[:, rigid].T
        w2, V = w2[~rigid], V[:, ~rigid]
        lam = np.where(w2 >= 0, 1j * np.sqrt(np.abs(w2)), np.sqrt(np.abs(w2)) + 0j)
        X = V.T.astype(complex)
    else:
        Cm = np.zeros_like(M) if C is None else C
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((N, N)), np.eye(N)], [-Minv @ K, -Minv @ Cm]])
        ev, Z = np.linalg.eig(A)
        small = np.abs(ev) <= np.sqrt(tol)
        R = Z[:N, small].real.T
        if R.size:
            R = sl.orth(R.T).T
        ev, Z = ev[~small], Z[:N, ~small]
        real = np.abs(ev.imag) <= 1e-10 * np.abs(ev)
        pos = np.flatnonzero(~real & (ev.imag > 0))
        reals = np.flatnonzero(real)
        reals = reals[np.argsort(np.abs(ev[reals]))]
        chosen = list(pos) + [int(p[np.argmax(ev[p].real)]) for p in
                              (reals[i : i + 2] for i in range(0, reals.size, 2))]  # fmt: skip
        lam = ev[chosen]
        lam = np.where(np.isin(chosen, reals), lam.real + 0j, lam)
        X = Z[:, chosen].T
    order = np.argsort(np.abs(lam), kind="stable")
    if n is not None:
        order = order[:n]
    lam, X = lam[order], X[order]
    for i, x in enumerate(X):
        j = int(np.argmax(np.abs(x)))
        if abs(x[j]) > 0:
            X[i] = x / x[j]
    return lam, X, R


def modes_of(M, C, K, T, coord_mass, n, coordinates, n_free, links, joint_names, point=None,
             robot=None) -> RobotModes:  # fmt: skip
    """The :class:`RobotModes` of ``M ξ̈ + C ξ̇ + K ξ = 0`` with the coordinates ``T ξ``
    (``coord_mass`` the coordinates' mass matrix, for the labels' energy shares)."""
    lam, Xr, Rr = second_order_modes(M, C if np.any(C) else None, K, n)
    X, R = Xr @ T.T, Rr @ T.T
    labels, shares = robot_labels(X, coord_mass, n_free, links, joint_names)
    for i, x in enumerate(X):
        j = int(np.argmax(np.abs(x)))
        if abs(x[j]) > 0:
            X[i] = x / x[j]
    return RobotModes(lam, X, coordinates, labels, shares, R, n_free, links, joint_names,
                      coord_mass, point, robot)  # fmt: skip


def energy_shares(X: np.ndarray, M: np.ndarray, parts: list) -> np.ndarray:
    """Each mode's (rows of ``X``) kinetic-energy share in each part (a list of index arrays)."""
    e = np.real(np.conj(X) * (X @ M.T))  # conj(X_i)(M X)_i per coordinate
    total = e.sum(axis=1)
    total = np.where(np.abs(total) > 0, total, 1.0)
    return np.stack([e[:, idx].sum(axis=1) for idx in parts], axis=1) / total[:, None]


def link_families(model) -> list:
    """``(word, indices)`` of each family of :data:`FAMILIES` that ``model``'s DOFs have."""
    dofs = model.dofs
    out = []
    for word, fields in FAMILIES:
        if isinstance(fields, str):
            try:
                fields = dofs.plane_fields(fields)
            except ValueError:
                continue
        elif not all(dofs.has(f) for f in fields):
            continue
        out.append((word, np.concatenate([np.atleast_1d(dofs.index(f)) for f in fields])))
    return out


def robot_labels(X, M, n_free, links, joint_names) -> tuple[tuple, np.ndarray]:
    """``(labels, shares)`` of the modes ``X`` (rows) in robot words (module docstring)."""
    parts = [np.arange(n_free)] + [np.arange(s.start, s.stop) for _, s, _ in links]
    shares = energy_shares(X, M, parts) if len(X) else np.zeros((0, len(parts)))
    count: dict = {}
    labels = []
    for k in range(len(X)):
        part = int(np.argmax(shares[k])) if n_free else 1 + int(np.argmax(shares[k, 1:]))
        if part == 0:
            e = np.real(np.conj(X[k, :n_free]) * (M[:n_free] @ X[k])[:n_free])
            name = f"{joint_names[int(np.argmax(e))]} joint"
        else:
            lname, s, model = links[part - 1]
            Xl, Ml = X[k, s], M[s, s]
            e = np.real(np.conj(Xl) * (Ml @ Xl))
            fams = link_families(model)
            word = fams[int(np.argmax([e[idx].sum() for _, idx in fams]))][0]
            name = (lname, word)
        count[name] = count.get(name, 0) + 1
        if isinstance(name, tuple):
            word = name[1]
            head, _, tail = word.partition(" (")
            labels.append(f"{name[0]} {head} {count[name]}" + (f" ({tail}" if tail else ""))
        else:
            labels.append(f"{name} {count[name]}")
    return tuple(labels), shares
