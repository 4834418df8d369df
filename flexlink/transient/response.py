"""The result of a time integration: time-major arrays and named accessors."""

from __future__ import annotations

import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..analysis.energies import Energies
from ..analysis.energies import energies as _energies
from ..analysis.reactions import root_wrench
from ..analysis.stress import Stresses, stresses
from ..beam import _PROPERTY_NAMES, Beam, SpanProperties
from ..fe.model import BeamModel
from .damping import RayleighDamping


class SimulationError(RuntimeError):
    """A run that could not continue; ``response`` holds what was computed before it stopped."""

    def __init__(self, message: str, response: Response) -> None:
        super().__init__(message)
        self.response = response


@dataclass(frozen=True)
class Response:
    """Time history of a beam under a support motion (from :func:`flexlink.simulate`).

    Attributes
    ----------
    model : BeamModel
    t : ndarray, shape (m,)
        Output times, s.
    d, d_dot, d_ddot : ndarray, shape (m, n_dof)
        Deformation, its rate and its second rate (time-major), free-DOF order.
    kinematics : ndarray, shape (m, 5, 3)
        Support state at the output times, rows ``(V_O, ω, Ā_O, α, g)`` in ``b``.
    status : str
        ``"completed"``, ``"interrupted"`` (Ctrl-C) or ``"failed"``.
    message : str
        Why a run did not complete.
    warnings : tuple of str
        Warnings raised during the run (for example, the instability warning).
    info : dict
        Run parameters: motion, scheme, dt, steps, damping.
    placements : ndarray, shape (m, 4, 4), or None
        ``oMb``, the root frame's placement in the world at the output times
        (rotation in ``[:3, :3]``, position in ``[:3, 3]``); None when the
        motion does not say where the root is.
    events : tuple of InstabilityEvent
        What the stability monitor found (time, speed, growth rate, kind).
    """

    model: BeamModel
    t: np.ndarray
    d: np.ndarray
    d_dot: np.ndarray
    d_ddot: np.ndarray
    kinematics: np.ndarray
    status: str = "completed"
    message: str = ""
    warnings: tuple = ()
    info: dict = field(default_factory=dict)
    placements: np.ndarray | None = None
    events: tuple = ()

    def __repr__(self) -> str:
        t1 = self.t[-1] if self.t.size else 0.0
        return (
            f"Response({self.t.size} outputs, t = 0 .. {t1:g} s, {self.model.n_dof} DOFs, "
            f"status={self.status!r})"
        )

    # ------------------------------------------------------------- accessors
    def tip(self, name: str, derivative: int = 0) -> np.ndarray:
        """History of DOF ``name`` at the tip node, shape (m,); ``derivative`` 0, 1 or 2."""
        if derivative not in (0, 1, 2):
            raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")
        arr = (self.d, self.d_dot, self.d_ddot)[derivative]
        return arr[:, self.model.dofs.tip(name)].copy()

    def deformation_at(self, t) -> np.ndarray:
        """``d`` at arbitrary times, shape (k, n_dof): cubic Hermite in time from ``d``, ``ḋ``."""
        tq = np.atleast_1d(np.asarray(t, dtype=float))
        if tq.ndim != 1 or not np.all(np.isfinite(tq)):
            raise ValueError("t must be a time or a 1-D array of times, s")
        t0, t1 = self.t[0], self.t[-1]
        if np.any(tq < t0 - 1e-12) or np.any(tq > t1 + 1e-12):
            raise ValueError(f"t must lie within the run, [{t0:g}, {t1:g}] s")
        if self.t.size == 1:
            return np.repeat(self.d[:1], tq.size, axis=0)
        k = np.clip(np.searchsorted(self.t, tq, side="right") - 1, 0, self.t.size - 2)
        h = (self.t[k + 1] - self.t[k])[:, None]
        s = ((tq - self.t[k])[:, None]) / h
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        return (
            h00 * self.d[k]
            + h10 * h * self.d_dot[k]
            + h01 * self.d[k + 1]
            + h11 * h * self.d_dot[k + 1]
        )

    def field(self, name: str, x, t=None) -> np.ndarray:
        """Field ``name`` (see :meth:`BeamModel.interpolate`) at span positions ``x``.

        Parameters
        ----------
        name : str
            A DOF name or a derivative field (``"ds"``, ``"curv_v"``, ...).
        x : float or array (k,)
            Span positions, m.
        t : float or array (j,), optional
            Times, s (default: the output times); values between outputs
            are interpolated in time (cubic Hermite).

        Returns
        -------
        ndarray, shape (j, k) (scalar axes dropped)
        """
        d = self.d if t is None else self.deformation_at(t)
        out = self.model.interpolate(d, name, x)
        return out[0] if (t is not None and np.ndim(t) == 0) else out

    def stress(self, x=None, t=None, *, r_v: float, r_w: float) -> Stresses:
        """Axial and bending stresses (Eqs. 82–84) at ``x`` (default nodes) and times ``t``."""
        d = self.d if t is None else self.deformation_at(t)
        return stresses(self.model, d, x, r_v=r_v, r_w=r_w)

    # -------------------------------------------------------------- energies
    def energies(self) -> Energies:
        """Kinetic, strain and motion energies at the output times (see :class:`Energies`)."""
        return _energies(self.model, self.kinematics, self.d, self.d_dot)

    # ------------------------------------------------------------- reactions
    def root_loads(self) -> tuple[np.ndarray, np.ndarray]:
        """Force and moment the beam exerts on its support at O, in ``b``, shapes (m, 3).

        :func:`flexlink.root_wrench` of the history: the inertia of the
        deformation, the gyroscopic, elastic and motion-induced forces, and
        the rigid-motion loads. Rayleigh damping is included; modal damping
        is not (it has no root rows), nor the root-node share of applied
        loads (``simulate(load=...)``), which the response does not keep:
        call ``fl.root_wrench(resp.model, resp.kinematics, resp.d, resp.d_dot,
        resp.d_ddot, load=model.distributed_load(..., root=True))`` for it.
        """
        if self.info.get("applied_load"):
            warnings.warn(
                "root_loads leaves out the applied loads' share on the root node "
                "(simulate(load=...)); pass them as a fl.Load to fl.root_wrench for it",
                stacklevel=2,
            )
        damp = self.info.get("damping", {})
        damping = None
        if damp.get("type") == "rayleigh":
            damping = RayleighDamping(mass=damp["mass"], stiffness=damp["stiffness"])
        w = root_wrench(
            self.model, self.kinematics, self.d, self.d_dot, self.d_ddot, damping=damping
        )
        return w.force, w.moment

    # ---------------------------------------------------------------- saving
    def save(self, path) -> Path:
        """Write the response, the beam and the run parameters to a ``.npz`` file."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(path.suffix + ".npz")
        beam = self.model.beam
        arrays = {
            "t": self.t,
            "d": self.d,
            "d_dot": self.d_dot,
            "d_ddot": self.d_ddot,
            "kinematics": self.kinematics,
            "beam_nodes": beam.nodes,
        }
        for name in ("station", *_PROPERTY_NAMES):
            value = getattr(beam.properties, name)
            if value is not None:
                arrays[f"beam_{name}"] = np.asarray(value)
        meta = {
            "format": "flexlink.Response/1",
            "theory": beam.theory,
            "tip_mass": beam.tip_mass,
            "motion_induced_stiffness": self.model.motion_induced_stiffness,
            "status": self.status,
            "message": self.message,
            "warnings": list(self.warnings),
            "info": self.info,
        }
        np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
        return path

    @classmethod
    def load(cls, path) -> Response:
        """Read a file written by :meth:`save`; the model is rebuilt from the stored beam."""
        path = Path(path)
        if not path.exists():
            raise ValueError(f"path {str(path)!r} does not exist")
        with np.load(path, allow_pickle=False) as f:
            if "meta" not in f:
                raise ValueError(f"{str(path)!r} is not a flexlink response file (no 'meta')")
            meta = json.loads(str(f["meta"]))
            props = {
                name: f[f"beam_{name}"]
                for name in ("station", *_PROPERTY_NAMES)
                if f"beam_{name}" in f
            }
            beam = Beam(
                properties=SpanProperties(**props),
                nodes=f["beam_nodes"],
                theory=meta["theory"],
                tip_mass=meta["tip_mass"],
            )
            model = BeamModel(beam, motion_induced_stiffness=meta["motion_induced_stiffness"])
            return cls(
                model=model,
                t=f["t"],
                d=f["d"],
                d_dot=f["d_dot"],
                d_ddot=f["d_ddot"],
                kinematics=f["kinematics"],
                status=meta["status"],
                message=meta["message"],
                warnings=tuple(meta["warnings"]),
                info=meta["info"],
            )
