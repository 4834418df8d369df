"""ElastoDyn blade mode shapes: the 6th-order polynomials OpenFAST reads.

ElastoDyn describes a blade mode by ``φ(ξ) = Σ_{k=2..6} c_k ξ^k`` of the
normalised span ``ξ = x/L``: no constant or linear term, so the shape and
its slope vanish at the root, and ``Σ c_k = φ(1) = 1`` (the shape is
normalised to a unit tip). :func:`fit_mode_shape` is the least-squares fit
under that constraint (``c_6 = 1 − Σ_{k<6} c_k`` eliminated, as BModes'
and OpenFAST's ``ModeShape`` tools do); :func:`elastodyn_block` writes the
``BldFl1Sh(2)`` … ``BldEdgSh(6)`` lines of a blade file.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

#: ElastoDyn's names for the three blade modes, and flexlink's label and field of each.
ELASTODYN_MODES = {
    "BldFl1Sh": ("flap 1", "w"),
    "BldFl2Sh": ("flap 2", "w"),
    "BldEdgSh": ("lag 1", "v"),
}


def fit_mode_shape(xi, shape) -> np.ndarray:
    """Coefficients ``c_2 … c_6`` of the constrained fit of ``shape`` sampled at ``xi``.

    ``shape`` is normalised by its value at ``xi = 1`` (which must be among the
    samples); the coefficients sum to 1 exactly.
    """
    xi = np.asarray(xi, dtype=float)
    phi = np.asarray(shape, dtype=float)
    if xi.ndim != 1 or xi.shape != phi.shape or xi.size < 5:
        raise ValueError("xi and shape must be 1-D of the same length, at least 5 samples")
    tip = np.flatnonzero(np.isclose(xi, 1.0))
    if tip.size == 0 or phi[tip[-1]] == 0.0:
        raise ValueError("the shape needs a non-zero sample at the tip (xi = 1)")
    phi = phi / phi[tip[-1]]
    powers = np.arange(2, 6)
    A = xi[:, None] ** powers[None, :] - xi[:, None] ** 6
    c, *_ = np.linalg.lstsq(A, phi - xi**6, rcond=None)
    return np.append(c, 1.0 - c.sum())


def evaluate(coefficients, xi) -> np.ndarray:
    """The polynomial ``Σ c_k ξ^k`` (k = 2..6) at ``xi``."""
    c = np.asarray(coefficients, dtype=float)
    xi = np.asarray(xi, dtype=float)
    return sum(c[k] * xi ** (k + 2) for k in range(c.size))


def elastodyn_block(coefficients: dict) -> str:
    """The blade-file lines ``<value>  BldFl1Sh(2) - ...`` for each mode in ``coefficients``."""
    what = {
        "BldFl1Sh": "Flap mode 1, coeff of x^{k}",
        "BldFl2Sh": "Flap mode 2, coeff of x^{k}",
        "BldEdgSh": "Edge mode 1, coeff of x^{k}",
    }
    lines = []
    for name in ELASTODYN_MODES:
        if name not in coefficients:
            continue
        for k, value in zip(range(2, 7), coefficients[name], strict=True):
            tag = f"{name}({k})"
            lines.append(f"{value:14.6E}   {tag:<12} - {what[name].format(k=k)} (-)")
    return "\n".join(lines) + "\n"


def write_block(path, coefficients: dict, header: str = "") -> Path:
    path = Path(path)
    text = "---------------------- BLADE MODE SHAPES ---------------------------------------\n"
    if header:
        text = f"! {header}\n" + text
    path.write_text(text + elastodyn_block(coefficients))
    return path
