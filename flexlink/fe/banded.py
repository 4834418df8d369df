"""Banded storage of the assembled matrices and the LAPACK calls on it.

Every assembled matrix of a beam has half-bandwidth ``KL = KU = 9``. It is
stored as an array ``data`` of shape ``(n, LDAB)`` in C order, ``LDAB =
2·KL + KU + 1 = 28``, so that ``data.T`` is exactly LAPACK's ``dgbtrf``
band layout in Fortran order (``A[i, j]`` at ``ab[KL + KU + i − j, j]``,
the top ``KL`` rows being the factorisation's workspace). A linear
combination of stacked components, ``coef @ stack.reshape(k, -1)``, is then
already a factorisable band: no copy, no transposition, no index work.

The scipy LAPACK/BLAS wrappers are called directly (``dgbtrf``, ``dgbtrs``,
``dgbmv``): at tens of DOFs ``scipy.linalg.solve_banded`` costs ten times
more in argument checks than the arithmetic.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.linalg import blas, lapack

from .dofs import HALF_BANDWIDTH

KL = KU = HALF_BANDWIDTH
LDAB = 2 * KL + KU + 1
_DIAG = KL + KU  # row of the main diagonal in the LAPACK band


class Assembler:
    """Scatters element stacks into banded global storage.

    Parameters
    ----------
    element_free : ndarray of int, shape (n_elements, 10)
        Free DOF index of each element DOF, −1 where the DOF is clamped.
    n : int
        Number of free DOFs.
    """

    def __init__(self, element_free: np.ndarray, n: int) -> None:
        self.n = int(n)
        gi = element_free[:, :, None]
        gj = element_free[:, None, :]
        keep = (gi >= 0) & (gj >= 0)
        gi, gj = np.broadcast_arrays(gi, gj)
        self._keep = keep
        self._flat = (gj * LDAB + _DIAG + gi - gj)[keep]
        self._vkeep = element_free >= 0
        self._vflat = element_free[self._vkeep]

    def matrix(self, stack: np.ndarray) -> np.ndarray:
        """Element matrices ``(n_elements, 10, 10)`` to a band ``(n, LDAB)``."""
        out = np.bincount(self._flat, weights=stack[self._keep], minlength=self.n * LDAB)
        return out.reshape(self.n, LDAB)

    def vector(self, stack: np.ndarray) -> np.ndarray:
        """Element vectors ``(n_elements, 10)`` to a global vector ``(n,)``."""
        return np.bincount(self._vflat, weights=stack[self._vkeep], minlength=self.n)


def matvec(band: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``A @ x`` for a band ``(n, LDAB)`` and a vector ``(n,)``."""
    n = band.shape[0]
    if n < LDAB:  # the BLAS wrapper insists on n >= kl + ku + 1
        return to_dense(band) @ x
    # The KL workspace rows are zero, so they read as extra (empty) upper diagonals.
    return blas.dgbmv(n, n, KL, KU + KL, 1.0, band.T, x)


def factor(band: np.ndarray, *, overwrite: bool = False):
    """LU-factorise a band; returns ``(lu, piv, info)`` (``info > 0``: singular)."""
    return lapack.dgbtrf(band.T, KL, KU, overwrite_ab=overwrite)


def solve(lu: np.ndarray, piv: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve with a factorisation from :func:`factor`; ``b`` of shape (n,) or (n, k)."""
    x, info = lapack.dgbtrs(lu, KL, KU, b, piv)
    if info != 0:  # pragma: no cover - only for malformed arguments
        raise RuntimeError(f"dgbtrs failed with info={info}")
    return x


def half_bandwidth(band: np.ndarray) -> int:
    """``KL`` of a band stored as ``(n, 3 KL + 1)`` (the model's, or a narrower sub-band)."""
    return (band.shape[1] - 1) // 3


def to_dense(band: np.ndarray) -> np.ndarray:
    """A band ``(n, 3 kl + 1)`` to a dense ``(n, n)`` array (tests and small models only)."""
    n, kl = band.shape[0], half_bandwidth(band)
    out = np.zeros((n, n))
    for off in range(-kl, kl + 1):  # off = i - j
        j = np.arange(max(0, -off), min(n, n - off))
        out[j + off, j] = band[j, 2 * kl + off]
    return out


def to_sparse(band: np.ndarray) -> sp.csr_array:
    """A band ``(n, LDAB)`` to a ``scipy.sparse.csr_array``."""
    n = band.shape[0]
    offsets = np.arange(-KU, KL + 1)
    diags = []
    for off in offsets:  # off = i - j; dia_array wants data indexed by column j
        d = np.zeros(n)
        j = np.arange(max(0, -off), min(n, n - off))
        d[j] = band[j, _DIAG + off]
        diags.append(d)
    # dia offset k holds A[i, i + k], i.e. off = -k.
    return sp.dia_array((np.array(diags), -offsets), shape=(n, n)).tocsr()


def symmetric_part_is_positive_definite(band: np.ndarray) -> bool:
    """Cholesky test of a symmetric band ``(n, 3 kl + 1)`` (upper triangle read)."""
    n, kl = band.shape[0], half_bandwidth(band)
    if n == 0:
        return True
    # LAPACK dpbtrf upper storage: A[i, j] (i <= j) at ab[kl + i - j, j].
    ab = np.asfortranarray(band[:, kl : 2 * kl + 1].T)
    _, info = lapack.dpbtrf(ab, lower=0)
    return info == 0


class BandMatrix:
    """A square banded matrix as returned by :meth:`BeamModel.system`.

    Attributes
    ----------
    data : ndarray, shape (n, 28)
        The band (see the module docstring for the layout).
    shape : tuple of int
        ``(n, n)``.
    """

    __array_priority__ = 100

    def __init__(self, data: np.ndarray) -> None:
        self.data = data
        self.shape = (data.shape[0], data.shape[0])

    def __repr__(self) -> str:
        return f"BandMatrix(n={self.shape[0]}, half_bandwidth={KL})"

    def __matmul__(self, x):
        x = np.asarray(x, dtype=float)
        if x.ndim == 1:
            return matvec(self.data, x)
        return np.column_stack([matvec(self.data, c) for c in x.T])

    def toarray(self) -> np.ndarray:
        """Dense copy, shape ``(n, n)``."""
        return to_dense(self.data)

    def tosparse(self) -> sp.csr_array:
        """``scipy.sparse.csr_array`` copy."""
        return to_sparse(self.data)

    def diagonal(self) -> np.ndarray:
        """Main diagonal, shape ``(n,)``."""
        return self.data[:, _DIAG].copy()
