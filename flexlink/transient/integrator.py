"""Time response: a step-wise integrator, and :func:`simulate` as a short loop over it.

:class:`Integrator`, modelled on scipy's ``OdeSolver``, keeps the time, the
state, a status and counters; its :meth:`~Integrator.step` does the
bookkeeping (which step size, which time the motion is evaluated at, the
checks) and leaves the arithmetic to :class:`~.kernel.StepKernel`, whose
data come from the pure :func:`~.kernel.fold_scheme`. A controller, a live
viewer or a coupled solver drives it step by step; :func:`simulate` runs it
to ``t_end`` with a :class:`~.recorder.Recorder` and a
:class:`~.monitor.StabilityMonitor`, and returns a :class:`Response`.
"""

from __future__ import annotations

import math
import sys
import time as _time
import warnings
import weakref
from collections.abc import Callable

import numpy as np

from .. import _checks
from .._threads import single_thread
from ..fe.model import IN_PLANE_SCALARS, BeamModel, motion_scalars
from ..motion import Motion, as_motion, checked_kinematics, jsonable, state_from_kinematics
from .damping import ModalDamping, RayleighDamping
from .kernel import Problem, StepKernel, fold_scheme, initial_acceleration
from .monitor import InstabilityEvent, InstabilityWarning, StabilityMonitor
from .recorder import Recorder, output_plan
from .response import Response, SimulationError
from .schemes import Newmark, Scheme

__all__ = ["Integrator", "InstabilityEvent", "InstabilityWarning", "simulate"]

#: Most steps one run may take (a dt far too small for t_end is a mistake).
MAX_STEPS = 10**10
#: What to do when the stability monitor finds the model unstable.
ON_INSTABILITY = ("warn", "raise", "stop", "ignore")


#: A window that q never leaves (no stability checks).
_NEVER = (-math.inf, math.inf, -math.inf, math.inf)


def _quiet():
    """Overflow in a step shows as a non-finite state, which the integrator reports."""
    return np.errstate(over="ignore", invalid="ignore")


#: The motion scalars an in-plane motion keeps zero.


# Component bands of the runs: per model and layout, outside the (constant) model.
_problems: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _problem(model: BeamModel, in_plane: bool) -> Problem:
    per_model = _problems.setdefault(model, {})
    problem = per_model.get(in_plane)
    if problem is None:
        layout = model.in_plane_layout() if in_plane else model.dofs
        comps, loads = model.restricted(layout)
        problem = Problem(
            layout=layout,
            comps=comps,
            loads=loads,
            q_rows=IN_PLANE_SCALARS if in_plane else tuple(range(16)),
            axes=(2,) if in_plane else (0, 1, 2),
        )
        per_model[in_plane] = problem
    return problem


class Integrator:
    """Step-wise generalised-α integration of ``M d̈ + C(t) ḋ + K(t) d = F(t)``.

    Parameters
    ----------
    model : BeamModel
    motion : Motion, object with ``state(t)``, or callable ``t -> SupportState``
        The rigid motion of the root frame (see :mod:`flexlink.motion`).
    dt : float
        Time step, s.
    t_end : float, optional
        End time, s. The step that reaches it is shortened to land on it, and
        the status becomes ``"finished"``. Without it the integrator runs on.
    scheme, initial, damping, load, in_plane, check_stability, on_instability
        As for :func:`simulate`.

    Attributes
    ----------
    t : float
        Time of the current state, s.
    d, d_dot, d_ddot : ndarray, shape (n_dof,)
        The current state (copies, on the model's full DOF map).
    status : str
        ``"running"``, ``"finished"`` (reached ``t_end``), ``"stopped"``
        (``on_instability="stop"``) or ``"failed"``.
    message : str
        Why the run is not running.
    n_steps, n_factorizations : int
        Steps taken, and banded LU factorisations made (the LU is reused while
        the support state is constant).
    events : list of InstabilityEvent
        What the stability monitor found.
    in_plane : bool
        Whether only the in-plane fields are integrated.
    layout : DofMap
        The DOF map of the unknowns integrated.
    """

    def __init__(
        self,
        model: BeamModel,
        motion,
        dt: float,
        *,
        t_end: float | None = None,
        scheme: Scheme | None = None,
        initial="rest",
        damping: RayleighDamping | ModalDamping | None = None,
        load=None,
        in_plane: bool | None = None,
        check_stability: bool = True,
        on_instability: str = "warn",
    ) -> None:
        if not isinstance(model, BeamModel):
            raise ValueError(f"model must be a flexlink.BeamModel, got {type(model).__name__}")
        mot: Motion = as_motion(motion)
        if t_end is not None:
            h, t_end, self._n_total = _checks.step_count(dt, t_end, MAX_STEPS)
        else:
            h = _checks.positive("dt", dt)
            self._n_total = None
        scheme = Newmark() if scheme is None else scheme
        if not isinstance(scheme, Scheme):
            raise ValueError(
                "scheme must be a flexlink Scheme: Newmark(), HHT(alpha) or "
                "GeneralizedAlpha(rho_inf)"
            )
        if damping is not None and not isinstance(damping, RayleighDamping | ModalDamping):
            raise ValueError("damping must be a flexlink.RayleighDamping or flexlink.ModalDamping")
        self.on_instability = _checks.choice("on_instability", on_instability, ON_INSTABILITY)
        if not isinstance(check_stability, bool | np.bool_):
            raise ValueError(f"check_stability must be True or False, got {check_stability!r}")
        self.model, self.motion, self.scheme = model, mot, scheme
        self._damping = damping
        self._has_load = load is not None
        self.dt, self.t_end = h, t_end
        self.af = scheme.alpha_f
        n = model.n_dof
        self._load_fn: Callable | None = None
        load_vec = None
        if callable(load):
            self._load_fn = load
        elif load is not None:
            load_vec = _checks.dof_vector("load", load, n)
        self._kinematics = (
            mot.kinematics if getattr(mot, "trusted", False) else self._user_kinematics
        )
        kin0 = self._kinematics(0.0)
        state0 = state_from_kinematics(kin0)
        F0load = load_vec if self._load_fn is None else self._load_at(0.0)
        d0, v0 = self._initial(initial, model, state0, F0load)
        self.in_plane = self._decide_in_plane(in_plane, mot, damping, load_vec, d0, v0)
        problem = _problem(model, self.in_plane)
        layout = self.layout = problem.layout
        modal = damping.factors(model, layout) if isinstance(damping, ModalDamping) else None
        modal_full = None if modal is None else (layout.expand(modal[0].T).T, modal[1])
        with np.errstate(over="ignore", invalid="ignore"):
            a0 = initial_acceleration(model, state0, d0, v0, damping, F0load, modal_full)
        if not (np.all(np.isfinite(a0)) and math.isfinite(sum(motion_scalars(kin0)))):
            raise SimulationError(
                "the initial state is not finite: the support state at t = 0 "
                f"({_describe(kin0)}) or the load overflows the model's forces; check the "
                f"motion {type(mot).__name__} and the load",
                None,
            )
        self._problem = problem
        on = 1.0 if model.motion_induced_stiffness else 0.0
        rayleigh = damping if isinstance(damping, RayleighDamping) else None
        load_sub = None if load_vec is None else layout.restrict(load_vec)

        def kernel_for(hk: float) -> StepKernel:
            folded = fold_scheme(
                problem, scheme, hk, motion_induced=on, rayleigh=rayleigh, load=load_sub
            )
            return StepKernel(folded, modal)

        self._kernel_for = kernel_for
        self._kernel = kernel_for(h)
        self._lag = self.af * h  # t* = t_{n+1} − α_f h
        self._kernel.set_state(layout.restrict(d0), layout.restrict(v0), layout.restrict(a0))
        self._spent_factorizations = 0
        self.t = 0.0
        self.n_steps = 0
        self.status = "running"
        self.message = ""
        self.events: list[InstabilityEvent] = []
        self.kinematics = kin0
        self._q = motion_scalars(kin0)
        self._steady_from = math.inf
        self._is_steady = mot.is_steady
        self._monitor = StabilityMonitor(model, problem) if check_stability else None
        self._window = self._monitor.window if check_stability else _NEVER
        self._last_step = self._n_total if self._n_total is not None else math.inf

    # ------------------------------------------------------------ set-up
    def _initial(self, initial, model, state0, F0load):
        n = model.n_dof
        if isinstance(initial, str):
            mode = _checks.choice("initial", initial, ("rest", "static"))
            v0 = np.zeros(n)
            if mode == "rest":
                return np.zeros(n), v0
            with np.errstate(over="ignore", invalid="ignore"):
                d0 = model.static(state0, load=F0load)
            return d0, v0
        try:
            d0, v0 = initial
        except (TypeError, ValueError):
            raise ValueError(
                f"initial must be 'rest', 'static' or a pair (d0, v0) of arrays of shape ({n},)"
            ) from None
        return (
            _checks.dof_vector("initial d0", d0, n),
            _checks.dof_vector("initial v0", v0, n),
        )

    def _decide_in_plane(self, in_plane, mot, damping, load_vec, d0, v0) -> bool:
        layout = self.model.in_plane_layout()
        planar_damping = not isinstance(damping, ModalDamping) or damping.in_plane()
        vectors = [("initial d0", d0), ("initial v0", v0), ("load", load_vec)]
        planar_body = self.model.in_plane_symmetric
        if in_plane is None:
            return bool(
                mot.in_plane()
                and planar_body
                and planar_damping
                and self._load_fn is None
                and all(layout.is_zero_outside(x) for _, x in vectors if x is not None)
            )
        if not isinstance(in_plane, bool | np.bool_):
            raise ValueError(f"in_plane must be True, False or None, got {in_plane!r}")
        if in_plane:
            if not mot.in_plane():
                raise ValueError(
                    "in_plane=True needs a motion in the b x-y plane (omega along z, root "
                    "acceleration and gravity in the plane); leave in_plane=None to decide"
                )
            if not planar_body:
                raise ValueError(
                    "in_plane=True needs a tip body symmetric about the b x-y plane "
                    "(TipBody offset c_z = 0 and inertia J_xz = J_yz = 0) and sections "
                    "without twist or z offsets: this beam couples the in-plane fields to "
                    "(w, theta_w); leave in_plane=None"
                )
            if self._load_fn is not None:
                raise ValueError(
                    "in_plane=True cannot take a load callable (its out-of-plane part is not "
                    "known in advance); leave in_plane=None"
                )
            if not planar_damping:
                raise ValueError(
                    "in_plane=True needs modal damping whose reference state lies in the b "
                    "x-y plane; leave in_plane=None"
                )
            for name, x in vectors:
                if x is not None and not layout.is_zero_outside(x):
                    raise ValueError(
                        f"in_plane=True would drop the out-of-plane (w, theta_w) entries of "
                        f"{name}; leave in_plane=None to integrate them"
                    )
        return bool(in_plane)

    def _user_kinematics(self, t: float):
        return checked_kinematics(self.motion, t)

    def _load_at(self, t: float):
        return _checks.dof_vector(f"load({t:g})", self._load_fn(t), self.model.n_dof)

    # ------------------------------------------------------------ state
    @property
    def state(self) -> np.ndarray:
        """``(3, n)`` read-only view of ``(d, ḋ, d̈)`` on :attr:`layout` (no copy)."""
        return self._kernel.current

    @property
    def previous(self) -> np.ndarray:
        """``(3, n)`` view of the state one step before :attr:`state`."""
        return self._kernel.previous

    @property
    def d(self) -> np.ndarray:
        return self.layout.expand(self._kernel.current[0].copy())

    @property
    def d_dot(self) -> np.ndarray:
        return self.layout.expand(self._kernel.current[1].copy())

    @property
    def d_ddot(self) -> np.ndarray:
        return self.layout.expand(self._kernel.current[2].copy())

    @property
    def n_factorizations(self) -> int:
        return self._spent_factorizations + self._kernel.factorizations

    def placement(self):
        """``oMb`` of the root at :attr:`t` (4×4), or None when the motion does not say."""
        f = getattr(self.motion, "placement", None)
        return f(self.t) if callable(f) else None

    def __repr__(self) -> str:
        return (
            f"Integrator(t={self.t:g} s, dt={self.dt:g} s, steps={self.n_steps}, "
            f"status={self.status!r}, in_plane={self.in_plane})"
        )

    # ------------------------------------------------------------ stepping
    def step(self, load=None) -> None:
        """Advance one step (the last one shortened to land on ``t_end``).

        Parameters
        ----------
        load : array (n_dof,), optional
            An applied load for this step only (for example a controller's),
            added to the run's ``load``.

        Raises
        ------
        SimulationError
            When the step matrix is singular, the solution turns non-finite,
            the motion gives a non-finite or invalid state, or the model turns
            unstable with ``on_instability="raise"``; the status is then
            ``"failed"`` and the state stays at the last good step.
        RuntimeError
            When the integrator is not running.
        """
        if self.status != "running":
            raise RuntimeError(
                f"the integrator is {self.status} at t = {self.t:g} s ({self.message}); "
                "build a new one to go on"
            )
        with single_thread(), _quiet():
            self._step(load)

    def advance(self, t: float) -> None:
        """Step until :attr:`t` reaches ``t`` (s) or the run ends (one BLAS thread throughout)."""
        target = _checks.finite("t", t)
        with single_thread(), _quiet():
            while self.status == "running" and self.t < target - 1e-12 * self.dt:
                self._step(None)

    def _step(self, extra) -> None:
        # The caller holds one BLAS thread and np.errstate(over/invalid="ignore"):
        # overflow shows as a non-finite tip value, checked below.
        k = self.n_steps + 1
        kernel = self._kernel
        last = k >= self._last_step
        if last:
            t_new = self.t_end
            h_last = t_new - self.t
            if abs(h_last - kernel.h) > 1e-12 * self.dt:  # the shortened final step
                short = self._kernel_for(h_last)
                short.set_state(*kernel.current)
                self._spent_factorizations += kernel.factorizations
                self._kernel = kernel = short
            t_star = t_new - self.af * kernel.h
        else:
            t_new = k * self.dt
            t_star = t_new - self._lag
        if t_star < self._steady_from:
            try:
                kin = self._kinematics(t_star)
            except ValueError as err:
                self._fail(str(err))
            q = motion_scalars(kin)
            if self._is_steady(t_star):
                self._steady_from = t_star
            # an in-plane motion keeps ω_x, ω_y, α_x, α_y and A_z zero (the other
            # out-of-plane scalars are products of these)
            if self.in_plane and (q[1] or q[2] or q[4] or q[5] or q[15]):
                self._fail(
                    f"the motion left the b x-y plane at t = {t_star:g} s although it "
                    "declared in_plane(); run with in_plane=False"
                )
            self.kinematics, self._q = kin, q
        else:
            q = self._q
        if self._load_fn is not None:
            fl = self.layout.restrict(self._load_at(t_star))
            extra = fl if extra is None else fl + self.layout.restrict(extra)
        elif extra is not None:
            extra = self.layout.restrict(_checks.dof_vector("load", extra, self.model.n_dof))
        info = kernel.advance(q, extra)
        if info or not math.isfinite(kernel.tip_value):
            self._diagnose(info, q, t_star, t_new, k)
        self.t = t_new
        self.n_steps = k
        if last:
            self.status, self.message = "finished", f"reached t_end = {self.t_end:g} s"
        lo, hi, alo, ahi = self._window  # the monitor's, inlined: it is read every step
        s = q[7] + q[8] + q[9]
        if not (lo <= s <= hi and alo <= q[13] <= ahi):
            event = self._monitor.check(t_star, q, self.kinematics, self._kinematics)
            self._window = self._monitor.window
            if event is not None:
                self._on_event(event)

    def _diagnose(self, info: int, q, t_star: float, t_new: float, k: int) -> None:
        """Why a step failed (checked only then, so that a good step costs nothing)."""
        if not info:  # the kernel flipped to the bad state: go back to the last good one
            self._kernel._which ^= 1
        if not math.isfinite(sum(q)):
            self._fail(
                f"the motion {type(self.motion).__name__} gives a non-finite support state "
                f"at t = {t_star:g} s ({_describe(self.kinematics)})"
            )
        if info:
            self._fail(
                f"the step matrix is singular at t = {t_new:g} s; the support state makes "
                "the model lose stiffness (a divergence speed)"
            )
        self._fail(f"the solution turned non-finite at t = {t_new:g} s (step {k})")

    def _on_event(self, event: InstabilityEvent) -> None:
        self.events.append(event)
        action = self.on_instability
        if action == "warn":
            warnings.warn(event.message, InstabilityWarning, stacklevel=4)
        elif action == "raise":
            self.status, self.message = "failed", event.message
            raise SimulationError(event.message, None)
        elif action == "stop":
            self.status, self.message = "stopped", f"stopped on instability: {event.message}"

    def _fail(self, message: str) -> None:
        self.status, self.message = "failed", message
        raise SimulationError(message, None)


def _describe(kin) -> str:
    v, w, a, al, g = kin
    return f"V_O = {list(v)}, omega = {list(w)}, A_O = {list(a)}, alpha = {list(al)}, g = {list(g)}"


class _Progress:
    """A one-line progress bar on stderr, shown only for a terminal and long runs."""

    def __init__(self, enabled, t_end: float) -> None:
        self.auto = enabled is None
        self.enabled = bool(enabled) if enabled is not None else sys.stderr.isatty()
        self.t_end = t_end
        self.start = _time.perf_counter()
        self.last = self.start
        self.shown = False

    def update(self, t: float) -> None:
        now = _time.perf_counter()
        if not self.enabled or now - self.last < 0.25:
            return
        self.last = now
        elapsed = now - self.start
        frac = min(t / self.t_end, 1.0) if self.t_end > 0 else 1.0
        if self.auto and not self.shown and (frac <= 0 or elapsed / frac < 3.0):
            return  # a short run: stay quiet
        self.shown = True
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else float("inf")
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\rflexlink [{bar:<30}] {100 * frac:5.1f}%  t={t:.4g} s  eta {eta:.1f} s")
        sys.stderr.flush()

    def close(self, t: float | None = None) -> None:
        """End the line; an explicitly requested bar always shows its final state."""
        if self.enabled and not self.auto and t is not None:
            self.last = -math.inf
            self.shown = True
            self.update(t)
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def simulate(
    model: BeamModel,
    motion,
    t_end: float,
    dt: float,
    *,
    scheme: Scheme | None = None,
    initial="rest",
    damping: RayleighDamping | ModalDamping | None = None,
    load=None,
    output_every: int | None = None,
    output_dt: float | None = None,
    check_stability: bool = True,
    on_instability: str = "warn",
    in_plane: bool | None = None,
    progress: bool | None = None,
    callback: Callable | None = None,
) -> Response:
    """Integrate ``M d̈ + C(t) ḋ + K(t) d = F(t)`` under a prescribed support motion.

    Parameters
    ----------
    model : BeamModel
    motion : Motion, object with ``state(t)``, or callable ``t -> SupportState``
        The rigid motion of the root frame (see :mod:`flexlink.motion`).
    t_end : float
        End time, s (the run starts at 0).
    dt : float
        Time step, s. The last step is shortened to end exactly at ``t_end``.
    scheme : Scheme, optional
        ``Newmark()`` (average acceleration, default), ``Newmark(beta, gamma)``,
        ``HHT(alpha)`` or ``GeneralizedAlpha(rho_inf)``.
    initial : "rest", "static", or (d0, v0)
        Initial deformation and rate: zero; the static equilibrium
        ``K(0)⁻¹ F(0)`` of the initial support state; or given arrays of
        shape ``(n_dof,)``. The initial acceleration follows from the equation
        of motion.
    damping : RayleighDamping or ModalDamping, optional
        Structural damping added to the gyroscopic ``C(t)``.
    load : array (n_dof,) or callable ``t -> array``, optional
        Applied nodal loads ``F_p`` (:meth:`BeamModel.tip_load`,
        :meth:`BeamModel.distributed_load`).
    output_every : int, optional
        Store every k-th step (and the last); default 1.
    output_dt : float, optional
        Store every ``output_dt`` seconds instead (s, >= dt); between steps
        the state is interpolated (see :mod:`flexlink.transient.recorder`).
    check_stability : bool
        Check the frozen-state linearized model along the run; each onset of
        an instability is an :class:`InstabilityEvent` in ``Response.events``.
    on_instability : {"warn", "raise", "stop", "ignore"}
        On an event: warn (:class:`InstabilityWarning`) and go on; raise
        :class:`SimulationError`; stop the run cleanly (``status ==
        "stopped"``); or only record it.
    in_plane : bool, optional
        Integrate only the in-plane fields ``(s, v, θ_v)`` (exact when the
        motion stays in the ``b`` x–y plane and nothing loads ``w``; 3 DOFs
        per node and a narrower band). Default: decided from
        :meth:`Motion.in_plane`, the damping, the loads and the initial state.
    progress : bool, optional
        Progress bar on stderr; default: only on a terminal and for runs
        that take more than a few seconds.
    callback : callable, optional
        ``callback(integrator)``, called after each stored output (the
        :class:`Integrator`: ``t``, ``d``, ``status``, ...); returning
        ``False`` stops the run cleanly (``status == "stopped"``).

    Returns
    -------
    Response
        With ``status`` ``"completed"``, ``"stopped"`` (by the callback or
        ``on_instability="stop"``), or ``"interrupted"`` after Ctrl-C
        (everything computed so far is kept).

    Raises
    ------
    SimulationError
        When the solution turns non-finite, a step matrix is singular, the
        motion gives an invalid state, or the model turns unstable with
        ``on_instability="raise"``; ``err.response`` holds every output up
        to then.
    """
    if callback is not None and not callable(callback):
        raise ValueError(f"callback must be callable as callback(integrator), got {callback!r}")
    try:
        integ = Integrator(
            model,
            motion,
            dt,
            t_end=t_end,
            scheme=scheme,
            initial=initial,
            damping=damping,
            load=load,
            in_plane=in_plane,
            check_stability=check_stability,
            on_instability=on_instability,
        )
    except SimulationError as err:
        raise SimulationError(
            f"{err}. Nothing was computed (err.response has no outputs)", _empty(model, str(err))
        ) from None
    n_steps = integ._n_total
    every, times = output_plan(integ.t_end, integ.dt, n_steps, output_every, output_dt)
    rec = Recorder(integ.layout.n_free, n_steps, every, times)
    rec.record(0.0, integ.state, integ.kinematics)
    status, message, error = "completed", "", None
    progress_bar = _Progress(progress, integ.t_end)
    kinematics = integ._kinematics
    af = integ.af
    try:
        with single_thread(), _quiet():
            step, record = integ._step, rec.record
            if every is not None and callback is None:  # the common case, kept lean
                times, states, kins = rec.t, rec.states, rec.kin  # Recorder.record, inlined
                while integ.status == "running":
                    step(None)
                    k = integ.n_steps
                    if k % every == 0 or k == n_steps:
                        kin = integ.kinematics if af == 0.0 else kinematics(integ.t)
                        j = rec.count
                        times[j] = integ.t
                        states[j] = integ._kernel.current
                        kins += kin[0] + kin[1] + kin[2] + kin[3] + kin[4]
                        rec.count = j + 1
                    if (k & 1023) == 0:
                        progress_bar.update(integ.t)
            while integ.status == "running":
                t0 = integ.t
                j = rec.count
                step(None)
                k = integ.n_steps
                if every is None:
                    rec.after_step(k, n_steps, t0, integ.t, integ, kinematics)
                elif k % every == 0 or k == n_steps:
                    kin = integ.kinematics if af == 0.0 else kinematics(integ.t)
                    record(integ.t, integ.state, kin)
                if callback is not None and rec.count > j and _call_back(callback, integ) is False:
                    status, message = "stopped", f"stopped by the callback at t = {integ.t:g} s"
                    break
                if (k & 1023) == 0:
                    progress_bar.update(integ.t)
        if integ.status == "stopped":
            status, message = "stopped", integ.message
            if rec.count == 0 or rec.t[rec.count - 1] != integ.t:
                rec.record(integ.t, integ.state, integ.kinematics)
    except SimulationError as err:
        status, message, error = "failed", str(err), err
        if rec.count == 0 or rec.t[rec.count - 1] < integ.t:
            rec.record(integ.t, integ.state, integ.kinematics)  # the last good step
    except KeyboardInterrupt:
        status, message = "interrupted", f"interrupted by the user at t = {integ.t:g} s"
        warnings.warn(
            f"simulation {message}; the response holds the {rec.count} outputs computed so far",
            stacklevel=2,
        )
    finally:
        progress_bar.close(integ.t)
    j = rec.trim()
    if j < rec.count and error is None:
        status = "failed"
        message = f"the solution turned non-finite after t = {rec.t[j - 1]:g} s"
        error = SimulationError(message, None)
    resp = _response(integ, rec, j, status, message)
    if error is not None:
        kept = f"{resp.t.size} outputs up to t = {resp.t[-1]:g} s" if resp.t.size else "nothing"
        earlier = [e for e in integ.events if e.message not in message]
        raise SimulationError(
            f"{message}. {kept} were kept in err.response"
            + (f"; earlier warning: {earlier[0].message}" if earlier else ""),
            resp,
        ) from None
    return resp


def _response(integ: Integrator, rec: Recorder, j: int, status: str, message: str) -> Response:
    layout, scheme = integ.layout, integ.scheme
    t = rec.t[:j].copy()
    placements = _placements(integ.motion, t)
    return Response(
        model=integ.model,
        t=t,
        d=layout.expand(rec.states[:j, 0]),
        d_dot=layout.expand(rec.states[:j, 1]),
        d_ddot=layout.expand(rec.states[:j, 2]),
        kinematics=rec.kinematics(j),
        status=status,
        message=message,
        warnings=tuple(e.message for e in integ.events),
        info={
            "motion": jsonable(integ.motion.params()),
            "scheme": {
                "beta": scheme.beta,
                "gamma": scheme.gamma,
                "alpha_m": scheme.alpha_m,
                "alpha_f": scheme.alpha_f,
            },
            "dt": integ.dt,
            "t_end": integ.t_end,
            "steps": integ.n_steps,
            "output_every": rec.every,
            "output_dt": None if rec.times_wanted is None else float(rec.times_wanted[1]),
            "damping": _damping_params(integ),
            "applied_load": integ._has_load,
            "in_plane": integ.in_plane,
            "factorizations": integ.n_factorizations,
        },
        placements=placements,
        events=tuple(integ.events),
    )


def _call_back(callback, integ):
    """The user's callback; whatever it raises (but Ctrl-C) becomes a SimulationError."""
    try:
        return callback(integ)
    except KeyboardInterrupt:
        raise
    except Exception as exc:
        raise SimulationError(
            f"the callback raised at t = {integ.t:g} s: {type(exc).__name__}: {exc}", None
        ) from exc


def _empty(model: BeamModel, message: str) -> Response:
    """A response with no outputs (a run that could not start)."""
    n = model.n_dof
    return Response(
        model=model,
        t=np.empty(0),
        d=np.empty((0, n)),
        d_dot=np.empty((0, n)),
        d_ddot=np.empty((0, n)),
        kinematics=np.empty((0, 5, 3)),
        status="failed",
        message=message,
    )


def _placements(motion, t: np.ndarray):
    """``oMb`` at the output times, ``(m, 4, 4)``, or None when the motion does not say."""
    many = getattr(motion, "placements", None)
    if callable(many):
        return many(t)
    one = getattr(motion, "placement", None)  # an object that is not a flexlink Motion
    if not callable(one) or t.size == 0 or one(float(t[0])) is None:
        return None
    return np.stack([one(float(tk)) for tk in t])


def _damping_params(integ) -> dict:
    damping = integ._damping
    if isinstance(damping, RayleighDamping):
        return {"type": "rayleigh", "mass": damping.mass, "stiffness": damping.stiffness}
    if isinstance(damping, ModalDamping):
        return {"type": "modal", "ratios": list(damping.ratios)}
    return {"type": "none"}
