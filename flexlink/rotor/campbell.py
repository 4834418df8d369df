"""Campbell diagrams: natural frequencies of a spinning beam against the speed, tracked by shape.

``campbell(model, speeds)`` solves the gyroscopic eigenproblem of
:func:`flexlink.modes` at each speed of a rotation about a fixed axis and
follows each of the ``n`` lowest modes of the lowest speed from speed to speed
by its shape: the modal assurance criterion (MAC) between neighbouring
speeds, assigned by the Hungarian algorithm on ``1 − MAC`` among ``n + extra``
solved modes, so that a line keeps its mode through a crossing instead of
swapping with its neighbour in frequency order.

Each speed is solved by :class:`flexlink.rotor.subspace.SubspaceSolver`, a
block subspace iteration warm-started from the previous speed's subspace.
This file holds the diagram (:class:`CampbellDiagram`: crossings, unstable
ranges, CSV/JSON files, the plot), :func:`campbell` and the tracking.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .. import _checks
from .._threads import single_threaded
from ..analysis import modal
from ..fe import banded as bd
from ..fe.dofs import DofMap
from ..fe.model import BeamModel
from ..io import atomic
from ..state import SupportState
from .subspace import SubspaceSolver

#: Default per-rev lines.
PER_REV = (1, 2, 3, 4, 5, 6)
#: Share of a family in a mode's kinetic energy above which its label is clear
#: (between equal flap and lag stiffnesses, the modes at rest are any mix of both).
CLEAR_SHARE = 0.9
#: File format tag of :meth:`CampbellDiagram.to_json`.
JSON_FORMAT = "flexlink.CampbellDiagram/1"

_RPM = 60.0 / (2.0 * math.pi)


class Crossing(NamedTuple):
    """A tracked mode's line crossing a per-rev line ``f = P Ω / 2π``."""

    speed_rpm: float
    frequency_hz: float
    mode: str
    per_rev: int

    @property
    def speed(self) -> float:
        """The crossing speed in rad/s."""
        return self.speed_rpm / _RPM


@dataclass(frozen=True)
class CampbellDiagram:
    """Tracked modes of a beam against the rotation speed.

    Attributes
    ----------
    speeds : ndarray, shape (n_speeds,)
        Rotation speeds Ω, rad/s, increasing.
    omega : ndarray, shape (n_speeds, n)
        Natural frequency of each tracked mode (one column per mode), rad/s.
    growth : ndarray, shape (n_speeds, n)
        Growth rates ``Re λ``, 1/s (> 0: the mode grows).
    eigenvalues : ndarray of complex, shape (n_speeds, n)
    labels : tuple of str
        One per column (``"flap 1"``, ``"lag 1"``, ...; see :attr:`flexlink.Modes.labels`).
    shapes : ndarray of complex, shape (n_speeds, n, n_dof), or None
        Each column's mode shape at each speed (unit largest entry); None for a
        diagram read from a compact file (``to_json(shapes=False)``).
    dofs : DofMap
        DOF numbering of the shapes.
    options : dict
        The arguments of :func:`campbell` (axis, hub radius, Coriolis, ...).
    """

    speeds: np.ndarray
    omega: np.ndarray
    growth: np.ndarray
    eigenvalues: np.ndarray
    labels: tuple[str, ...]
    shapes: np.ndarray | None
    dofs: DofMap
    options: dict = field(default_factory=dict)

    @property
    def speeds_rpm(self) -> np.ndarray:
        """Speeds in rev/min, shape (n_speeds,)."""
        return self.speeds * _RPM

    @property
    def frequency_hz(self) -> np.ndarray:
        """Frequencies in Hz, shape (n_speeds, n)."""
        return self.omega / (2.0 * math.pi)

    @property
    def unstable(self) -> np.ndarray:
        """Boolean mask (n_speeds, n): the mode grows at that speed (``growth > 0``)."""
        return modal.growing(self.growth, self.eigenvalues)

    @property
    def damping_ratio(self) -> np.ndarray:
        """Damping ratios ``ζ = −Re λ/|λ|``, shape (n_speeds, n) (0 undamped, < 0 growing)."""
        return modal.damping_ratios(self.eigenvalues)

    def unstable_ranges(self) -> list[tuple[str, float, float]]:
        """``(label, first rpm, last rpm)`` of each run of speeds where a mode grows."""
        out = []
        rpm = self.speeds_rpm
        for j, label in enumerate(self.labels):
            for lo, hi in _runs(self.unstable[:, j]):
                out.append((label, float(rpm[lo]), float(rpm[hi])))
        return out

    def crossings(self, per_rev=PER_REV) -> list[Crossing]:
        """Crossings of the tracked lines with the per-rev lines ``f = P Ω / 2π``.

        Found where ``f_mode − P Ω/2π`` changes sign between two speeds, by linear
        interpolation between them; sorted by speed, then P.
        """
        P = _per_rev(per_rev)
        f = self.frequency_hz
        hz = self.speeds / (2.0 * math.pi)
        found = []
        for p in P:
            g = f - p * hz[:, None]
            for j, label in enumerate(self.labels):
                gj = g[:, j]
                for i in range(gj.size - 1):
                    a, b = gj[i], gj[i + 1]
                    if a == 0.0 and i == 0 and self.speeds[0] > 0:
                        found.append(_crossing(self.speeds[0], p, label))
                    if (a > 0.0 and b <= 0.0) or (a < 0.0 and b >= 0.0):
                        t = a / (a - b)
                        speed = self.speeds[i] + t * (self.speeds[i + 1] - self.speeds[i])
                        found.append(_crossing(speed, p, label))
        return sorted(found, key=lambda c: (c.speed_rpm, c.per_rev, c.mode))

    # ------------------------------------------------------------------ files
    def to_csv(self, path) -> Path:
        """One row per speed: rad/s, rpm, each mode's Hz and growth rate (1/s).

        With structural damping (``campbell(..., damping=)``) each mode's damping
        ratio follows, in columns ``<label> damping ratio``.
        """
        path = _checks.output_file("path", path)
        header = ["speed_rad_s", "speed_rpm"]
        header += [f"{label} [Hz]" for label in self.labels]
        header += [f"{label} growth [1/s]" for label in self.labels]
        damped = self.options.get("damping") not in (None, "none")
        if damped:
            header += [f"{label} damping ratio" for label in self.labels]
        zeta = self.damping_ratio
        with atomic.replacing(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            for i, speed in enumerate(self.speeds):
                row = [speed, self.speeds_rpm[i], *self.frequency_hz[i], *self.growth[i]]
                if damped:
                    row += list(zeta[i])
                w.writerow([repr(float(v)) for v in row])
        return path

    def to_json(self, path, *, shapes: bool = True) -> Path:
        """Everything losslessly (``repr`` floats); see :meth:`from_json`.

        ``shapes=False`` leaves the mode shapes out: a compact file (a few kB
        instead of megabytes) of the speeds, eigenvalues (hence Hz, growth and
        damping ratios), labels and options, which :meth:`from_json` reads back
        with ``shapes`` None.
        """
        path = _checks.output_file("path", path)
        data = {
            "format": JSON_FORMAT,
            "speeds": self.speeds.tolist(),
            "eigenvalues_real": self.eigenvalues.real.tolist(),
            "eigenvalues_imag": self.eigenvalues.imag.tolist(),
            "labels": list(self.labels),
            "dofs": {"names": list(self.dofs.names), "n_nodes": self.dofs.n_nodes},
            "options": self.options,
        }
        if _checks.flag("shapes", shapes) and self.shapes is not None:
            data["shapes_real"] = self.shapes.real.tolist()
            data["shapes_imag"] = self.shapes.imag.tolist()
        return atomic.write_text(path, json.dumps(data))

    @classmethod
    def from_json(cls, path) -> CampbellDiagram:
        """Read a file of :meth:`to_json`; a foreign or damaged file raises ``ValueError``."""
        path = _checks.input_file("path", path, kind="Campbell diagram file")
        try:
            data = json.loads(path.read_text())
            if data.get("format") != JSON_FORMAT:
                raise ValueError(f"format is {data.get('format')!r}, not {JSON_FORMAT!r}")
            lam = np.array(data["eigenvalues_real"], float) + 1j * np.array(
                data["eigenvalues_imag"], float
            )
            shapes = None
            if "shapes_real" in data:
                shapes = np.array(data["shapes_real"], float) + 1j * np.array(
                    data["shapes_imag"], float
                )
            dofs = DofMap(tuple(data["dofs"]["names"]), int(data["dofs"]["n_nodes"]))
            speeds = np.array(data["speeds"], float)
            labels = tuple(str(s) for s in data["labels"])
            if lam.shape != (speeds.size, len(labels)) or (
                shapes is not None and shapes.shape != lam.shape + (dofs.n_free,)
            ):
                raise ValueError("array sizes do not match")
        except (OSError, KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ValueError(f"{path} is not a flexlink Campbell diagram file: {exc}") from None
        return cls(
            speeds=speeds,
            omega=np.abs(lam.imag),
            growth=lam.real,
            eigenvalues=lam,
            labels=labels,
            shapes=shapes,
            dofs=dofs,
            options=dict(data.get("options", {})),
        )

    # ------------------------------------------------------------------- plot
    def plot(self, path=None, ax=None, *, per_rev=PER_REV):
        """Frequencies (Hz) against speed (rpm), per-rev lines dashed, unstable speeds marked.

        Draws on ``ax`` (a matplotlib Axes) or on a new figure; with ``path`` the
        figure is saved there (a name without a suffix gets matplotlib's default
        format's, ``.png``), whole or not at all. Returns the Axes. matplotlib is
        imported here only.
        """
        if path is not None:  # before drawing: a bad path costs nothing
            path, fmt = _checks.plot_file("path", path)
        P = _per_rev(per_rev)
        if ax is None:
            from matplotlib.figure import Figure

            fig = Figure(figsize=(7.0, 5.0), layout="constrained")
            ax = fig.add_subplot()
        else:
            fig = ax.figure
        rpm, f = self.speeds_rpm, self.frequency_hz
        for j, label in enumerate(self.labels):
            ax.plot(rpm, f[:, j], "-", lw=1.6, label=label)
        top = float(np.nanmax(f)) * 1.05 if f.size else 1.0
        hz = self.speeds / (2.0 * math.pi)
        for p in P:
            ax.plot(rpm, p * hz, "--", color="0.55", lw=0.8)
            k = int(np.searchsorted(p * hz, top))  # label inside the frame
            k = min(max(k - 1, 0), rpm.size - 1)
            ax.annotate(f"{p}P", (rpm[k], p * hz[k]), fontsize=8, color="0.4")
        bad = self.unstable
        if np.any(bad):
            ax.plot(rpm[:, None].repeat(f.shape[1], 1)[bad], f[bad], "rx", ms=5, label="unstable")
            for lo, hi in _runs(np.any(bad, axis=1)):
                ax.axvspan(rpm[lo], rpm[hi], color="red", alpha=0.08, lw=0)
        ax.set_xlim(rpm[0], rpm[-1])
        ax.set_ylim(0.0, top)
        ax.set_xlabel("rotation speed (rpm)")
        ax.set_ylabel("frequency (Hz)")
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        if path is not None:
            atomic.save_figure(fig, path, fmt, dpi=120)
        return ax


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` index of each run of True in ``mask``."""
    runs, k = [], 0
    while k < mask.size:
        if mask[k]:
            s = k
            while k + 1 < mask.size and mask[k + 1]:
                k += 1
            runs.append((s, k))
        k += 1
    return runs


def _crossing(speed: float, p: int, label: str) -> Crossing:
    return Crossing(float(speed * _RPM), float(p * speed / (2.0 * math.pi)), label, p)


def _per_rev(per_rev) -> tuple[int, ...]:
    try:
        items = list(per_rev)
    except TypeError:
        items = [per_rev]
    out = []
    for p in items:
        if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 1:
            raise ValueError(
                f"per_rev: each entry must be a positive integer P (the P-per-rev line "
                f"f = P Ω / 2π), got {p!r}"
            )
        out.append(int(p))
    return tuple(out)


# ---------------------------------------------------------------------- solve
def campbell(
    model: BeamModel,
    speeds,
    axis=(0.0, 0.0, 1.0),
    n: int = 6,
    *,
    hub_radius: float = 0.0,
    hub_axis=(1.0, 0.0, 0.0),
    coriolis: bool = True,
    extra: int | None = None,
    gravity=None,
    damping=None,
) -> CampbellDiagram:
    """Campbell diagram of ``model`` spinning about ``axis`` at each of ``speeds``.

    Parameters
    ----------
    model : BeamModel
    speeds : sequence of float
        Rotation speeds Ω, rad/s: finite, ≥ 0, strictly increasing.
    axis : 3-vector
        Rotation axis in the root frame b (normalised); a blade along b-x
        spins about b-z (the default), so ``v`` is lag and ``w`` is flap.
    n : int
        Number of tracked modes: the ``n`` lowest at the lowest speed.
    hub_radius, hub_axis
        Root at ``hub_radius · hub_axis`` from the axis
        (:meth:`flexlink.SupportState.rotation`).
    coriolis : bool
        Keep the gyroscopic matrix ``C`` (default). ``False`` solves ``(K, M)``
        only, as BModes-type tools do.
    extra : int, optional
        Modes solved beyond ``n`` so that a tracked line that rises past others
        is still among the solved ones; default ``max(4, n)``, capped at the model.
    gravity : 3-vector, optional
        Gravity in b components, m/s² (constant: the frame does not turn
        against it in this frozen analysis).
    damping : RayleighDamping or ModalDamping, optional
        Structural damping added to the gyroscopic ``C(Ω)``; the diagram's
        :attr:`CampbellDiagram.damping_ratio` then holds each mode's ``ζ`` and its
        frequencies are the damped ones. A hinged root's dampers
        (:attr:`BeamModel.hinge_damping_band`) are always in ``C(Ω)``.

    Returns
    -------
    CampbellDiagram

    Notes
    -----
    The whole solve (bands, subspace iterations, the basis SVD, the labels) runs
    on one BLAS thread (:func:`flexlink._threads.single_thread`): at these sizes a
    threaded BLAS costs more than it saves.
    """
    return _campbell(
        model, speeds, axis, n, hub_radius=hub_radius, hub_axis=hub_axis, coriolis=coriolis,
        extra=extra, gravity=gravity, damping=damping,
    )  # fmt: skip


@single_threaded
def _campbell(model, speeds, axis, n, *, hub_radius, hub_axis, coriolis, extra, gravity, damping):
    _checks.instance("model", model, BeamModel)
    W = _speeds(speeds)
    e = np.array(_checks.unit_vector("axis", axis))
    N = model.n_dof
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= N:
        raise ValueError(f"n must be an integer in 1..{N} (the model's DOF count), got {n!r}")
    n = int(n)
    if extra is None:
        extra = max(4, n)
    extra = _checks.integer("extra", extra, minimum=0)
    k = min(n + extra, N)
    coriolis = _checks.flag("coriolis", coriolis)
    g = (0.0, 0.0, 0.0) if gravity is None else tuple(_checks.vector3("gravity", gravity))
    radius = _checks.positive("hub_radius", hub_radius, allow_zero=True)

    def state(speed):
        return SupportState.rotation(
            omega=speed * e, hub_radius=radius, hub_axis=hub_axis, gravity=g
        )

    # K(Ω) = K0 + Ω² K2 and C(Ω) = C0 + Ω C1 exactly (K is linear in ω_iω_j and in
    # Ā_O − g, with Ā_O = ω × (ω × r); C0 the structural and hinge dampers): two band
    # combinations per speed.
    with np.errstate(over="ignore", invalid="ignore"):
        s0, s1 = state(0.0), state(1.0)
        K0 = model.stiffness_band(s0, include_alpha=False)
        K2 = model.stiffness_band(s1, include_alpha=False) - K0
        C1 = model.damping_band(s1) if coriolis else np.zeros_like(K0)
    for speed in (W[0], W[-1]):
        st = state(speed)
        with np.errstate(over="ignore", invalid="ignore"):
            model.check_finite(st, K=K0 + speed * speed * K2, C=speed * C1)

    C_s, low_rank = modal.structural_damping(model, damping)
    C_s = modal.constant_damping(model, C_s)  # with a hinge's dampers: C(Ω) = C0 + Ω C1
    solver = SubspaceSolver(model, K0, K2, C1, k, C_s=C_s, low_rank=low_rank)
    omega, lam, shapes = _track(solver, W, n)
    labels = _labels(model, shapes, omega)
    options = {
        "axis": e.tolist(),
        "n": n,
        "extra": int(extra),
        "hub_radius": radius,
        "hub_axis": list(map(float, hub_axis)),
        "coriolis": coriolis,
        "gravity": list(g),
        "damping": _damping_record(damping),
        "model": repr(model),
        "from_scratch": solver.from_scratch,
        "iterations": solver.iterations,
    }
    return CampbellDiagram(
        speeds=W,
        omega=omega,
        growth=lam.real,
        eigenvalues=lam,
        labels=labels,
        shapes=shapes,
        dofs=model.dofs,
        options=options,
    )


def _damping_record(damping):
    """A JSON-safe description of the structural damping (``"none"`` without)."""
    if damping is None:
        return "none"
    if hasattr(damping, "ratios"):
        return {"type": "modal", "ratios": list(map(float, damping.ratios))}
    return {"type": "rayleigh", "mass": float(damping.mass), "stiffness": float(damping.stiffness)}


def _speeds(speeds) -> np.ndarray:
    try:
        W = np.array(speeds, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"speeds must be a sequence of numbers (rad/s), got {speeds!r}") from None
    if W.ndim == 0:
        W = W[None]
    if W.ndim != 1 or W.size == 0:
        raise ValueError(f"speeds must be a non-empty 1-D sequence (rad/s), got shape {W.shape}")
    bad = np.flatnonzero(~np.isfinite(W))
    if bad.size:
        raise ValueError(f"speeds must be finite: speeds[{bad[0]}] = {float(W[bad[0]])!r}")
    bad = np.flatnonzero(W < 0)
    if bad.size:
        raise ValueError(f"speeds must be >= 0 rad/s: speeds[{bad[0]}] = {float(W[bad[0]])!r}")
    bad = np.flatnonzero(np.diff(W) <= 0)
    if bad.size:
        i = bad[0]
        raise ValueError(
            f"speeds must be strictly increasing: speeds[{i}] = {float(W[i])!r} and "
            f"speeds[{i + 1}] = {float(W[i + 1])!r}"
        )
    return W


def _track(solver: SubspaceSolver, speeds: np.ndarray, n: int):
    """Follow the ``n`` lowest modes of the first speed through the others by MAC."""
    m, N = speeds.size, solver.N
    lam = np.empty((m, n), complex)
    shapes = np.empty((m, n, N), complex)
    first = solver.modes(speeds[0])[0]
    lam[0], shapes[0] = first.eigenvalues[:n], first.shapes[:n]
    for i in range(1, m):
        new, pick = solver.modes(speeds[i], shapes[i - 1])
        lam[i], shapes[i] = new.eigenvalues[pick], new.shapes[pick]
    return np.abs(lam.imag), lam, shapes


def _labels(model: BeamModel, shapes: np.ndarray, omega: np.ndarray) -> tuple[str, ...]:
    """Each column's family where its energy share is first clear, numbered by the lowest speed."""
    dofs = model.dofs
    families = modal.mode_families(dofs)
    Md = bd.to_dense(model.mass_band)
    energy = np.real(np.conj(shapes) * (shapes @ Md))  # (m, n, N); M symmetric
    total = energy.sum(axis=-1)
    share = np.stack(
        [
            energy[..., np.concatenate([dofs.index(f) for f in fields])].sum(axis=-1) / total
            for fields in families.values()
        ]
    )  # (families, m, n)
    names = list(families)
    fam = []
    for j in range(shapes.shape[1]):
        top = share[:, :, j].max(axis=0)
        clear = np.flatnonzero(top >= CLEAR_SHARE)
        i = int(clear[0]) if clear.size else 0
        fam.append(names[int(np.argmax(share[:, i, j]))])
    order = np.lexsort((np.arange(len(fam)), omega[0]))
    count = dict.fromkeys(names, 0)
    labels = [""] * len(fam)
    for j in order:
        count[fam[j]] += 1
        labels[j] = f"{fam[j]} {count[fam[j]]}"
    return tuple(labels)
