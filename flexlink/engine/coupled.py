"""Two-way coupling: the robot moves under joint torques, and its flexible links react on it.

Unknowns: the robot's configuration ``q`` (Pinocchio's, quaternion joints
included) and velocity ``v``, and every flexible link's deformation ``d``.
The equations are the Lagrange equations of one kinetic and potential energy
(``docs/theory.md`` §13, "One Lagrangian"): the robot's rigid bodies, each
beam's kinetic energy to fourth order in its deformation (``T₂`` of the
paper, and in a run with free joints the motion-induced ``T₃ + T₄`` of
:mod:`flexlink.analysis.foreshortening`), its bending energy with the exact
curvature to fourth order (:mod:`flexlink.fe.curvature`), and everything
downstream of a flexible link riding its deformed tip
(:mod:`flexlink.engine.augmented`).

* **Beam rows**: each link's ``M d̈ + C(ω) ḋ + K(q₁₆) d = F(q₁₆)`` with its root's
  kinematics from the robot (``V_O``, ``ω``, ``Ā_O``, ``α``, gravity in ``b``),
  the higher-order terms, and ``G(d)ᵀ τ_e``, the load of what its tip carries.
* **Robot rows**: ``rnea`` of the augmented model (the tips as joints slaved to the
  beams), with each beam's wrench on its support, by momentum balance of the
  same kinetic energy, as an external force.
* **Integration**: the generalised-α family of :mod:`flexlink.transient.schemes`
  (the same coefficients and meaning as for one beam), with the configuration
  updated on the Lie group. ``GeneralizedAlpha(1.0)``, the default of a
  torque-driven run, is the implicit midpoint rule: a controller is called once
  per step and its torque held over the step (a zero-order hold whose impulse
  is exact). Newton iterations on the accelerations, the beams in their
  Cartesian axial coordinates and eliminated by Schur complements
  (:mod:`.coupled_kernel`); inputs and limits in :mod:`.coupled_inputs` and
  :mod:`.limits`, the run's state in :mod:`.robot_state`.

Joints may be free (driven by torques) or prescribed (following a joint
trajectory); a prescribed joint's torque is an output.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np

from .. import _checks
from .._progress import Progress
from .._threads import single_thread
from ..motion import state_from_kinematics
from ..transient.damping import ModalDamping, RayleighDamping
from ..transient.recorder import Recorder, check_every
from ..transient.response import Response, SimulationError
from ..transient.schemes import GeneralizedAlpha, Newmark, Scheme
from ..transient.status import TIME_TOL, Clock, NotRunningError, Status, check_running
from ._pin import pinocchio
from .augmented import AugmentedModel
from .coupled_inputs import (
    coupled_initial,
    damping_of,
    free_indices,
    kinds_of_torque,
    robot_initial,
)
from .coupled_kernel import CoupledKernel, LinkBlock, impose
from .limits import (
    LIMITS,
    JointLimits,
    LimitEvent,
    clip_efforts,
    effort_events,
    joint_of,
    motion_events,
)
from .robot_state import RobotState
from .sources import torque_vector

__all__ = [
    "CoupledIntegrator",
    "LimitEvent",
    "NotRunningError",
    "RobotState",
    "simulate_coupled",
]


#: Most steps one coupled run may take (its outputs are kept in memory).
MAX_STEPS = 10**7


class CoupledIntegrator:
    """Step-wise two-way coupled run of a robot with flexible links.

    The stepping of :func:`simulate_coupled` (``simulate_robot(robot, torques=...)``),
    one step at a time, so that a controller of any form runs in the loop:
    :meth:`step` takes the joint torques of the step (held over it, a zero-order
    hold), :attr:`state` is what a controller sees, :meth:`result` the run so far.
    It follows the stepper contract of :mod:`flexlink.transient.status`, as
    :class:`flexlink.Integrator` does; a run step by step equals
    :func:`simulate_coupled` with the same torques bit for bit.

    Parameters
    ----------
    robot : FlexibleRobot
    dt : float
        Time step, s.
    torques : array (nv,), callable ``tau(t)`` or controller ``tau(t, state)``, optional
        The torque source :meth:`step` and :meth:`advance` use when given no
        torques. A controller is called at the start of each step, ``t_n``, with
        the state there (:class:`RobotState`), and its torque is held over the
        step (a zero-order hold); ``tau(t)`` is sampled where the scheme writes the
        step's equations, ``t_{n+1−α_f}``: the step's midpoint with the default
        ``GeneralizedAlpha(1.0)`` (exact for torques that jump at step boundaries,
        second order for smooth ones), its end with ``Newmark()``.
    trajectory : JointTrajectory, optional
        The motion of the prescribed joints (every joint not in ``free``).
    free : sequence of str, optional
        The joints driven by torques (default: all, or none with a trajectory).
    initial : "static", "rest", (q0, v0) or dict with q, v, links
        The robot's initial state (default: the trajectory's start, or the neutral
        configuration at rest) and the links': their static deflection there
        (default), zero, or ``links={name: (d0, d0_dot)}``.
    t_end : float, optional
        End time, s (the last step shortened to land on it); open-ended without.
    scheme : Scheme, optional
        ``GeneralizedAlpha(1.0)`` by default when a joint is free (the
        average-acceleration rule, equations at the steps' midpoints), ``Newmark()``
        when every joint is prescribed (the one-way runs' default); ``rho_inf``
        is an alias of ``scheme=GeneralizedAlpha(rho_inf)``.
    damping : RayleighDamping, ModalDamping or dict name -> one of them, optional
        Structural damping of the links.
    limits : {"warn", "raise", "clip", "ignore"}
        What a joint passing its URDF effort, velocity or position limit does:
        an event in the result and a warning (default), an error, the applied
        torque clipped to the effort limit (velocity and position warned), or
        nothing. The limits are the robot model's when the integrator is built.
    output_every : int
        Record every this many steps; :meth:`result` adds the current state.
    tol, max_iterations
        Newton tolerance (relative to the accelerations' scale) and iteration cap.

    Attributes
    ----------
    t : float
        Time of the current state, s.
    q, v, a : ndarray
        The robot's configuration, velocity and acceleration at ``t``.
    d, d_dot, d_ddot : dict name -> ndarray
        Each flexible link's deformation, rate and acceleration at ``t``.
    tau : ndarray (nv,)
        The torques of the last step (applied at free joints).
    n_steps : int
    status : Status
        ``"running"``, ``"completed"``, ``"stopped"``, ``"interrupted"`` or ``"failed"``.
        A step that fails without changing the state (Newton iterations that do
        not converge, a controller that raises, bad torques) raises and may be
        tried again, with a smaller ``dt`` or other torques; a solution that
        turns non-finite ends the run (``"failed"``).
    events : list of LimitEvent
    """

    def __init__(
        self,
        robot,
        dt: float,
        *,
        torques=None,
        trajectory=None,
        free=None,
        initial=None,
        t_end: float | None = None,
        scheme: Scheme | None = None,
        rho_inf: float | None = None,
        damping=None,
        limits: str = "warn",
        output_every: int = 1,
        tol: float = 1e-9,
        max_iterations: int = 12,
    ) -> None:
        from .robot import check_robot

        check_robot(robot)
        pin = self._pin = pinocchio()
        self.robot = robot
        model = self._model = robot.model
        nq, nv = model.nq, model.nv
        if t_end is not None:
            self.dt, t_end, self._n_total = _checks.step_count(
                dt, t_end, MAX_STEPS, " for a coupled run"
            )
        else:
            self.dt, self._n_total = _checks.positive("dt", dt), None
        self.t_end = t_end
        if isinstance(free, str):
            free = [free]
        if free is not None and not isinstance(free, list | tuple):
            raise ValueError(f"free must be a joint name or a list of joint names, got {free!r}")
        output_every = check_every(output_every)
        tol = _checks.positive("tol", tol)
        if tol >= 1e-2:
            raise ValueError(
                f"tol is relative to the accelerations' scale: give tol < 0.01, got {tol!r}"
            )
        if isinstance(max_iterations, bool) or not (
            isinstance(max_iterations, int | np.integer) and max_iterations >= 2
        ):
            raise ValueError(
                "max_iterations must be an integer >= 2 (the stop estimates the contraction "
                f"of two updates), got {max_iterations!r}"
            )
        if trajectory is not None and not callable(getattr(trajectory, "evaluate", None)):
            raise ValueError(
                "trajectory must be a fl.JointTrajectory (for the prescribed joints), got "
                f"{type(trajectory).__name__}"
            )
        self.limits = _checks.choice("limits", limits, LIMITS)
        self._lims = JointLimits.of(self._model)
        self._kind, self._tau_src = (
            (None, None) if torques is None else kinds_of_torque(torques, nv)
        )
        start, links_initial = coupled_initial(initial, robot)
        free_idx = free_indices(self._model, free, trajectory)
        pres_idx = np.array([k for k in range(nv) if k not in set(free_idx.tolist())], dtype=int)
        if pres_idx.size and trajectory is None:
            raise ValueError("prescribed joints need a trajectory (give trajectory=, or free=None)")
        self._trajectory, self._pres_idx, self._free_idx = trajectory, pres_idx, free_idx
        default = Newmark() if free_idx.size == 0 else GeneralizedAlpha(1.0)
        self.scheme = coupled_scheme(scheme, rho_inf, default)
        dampings = damping_of(damping, robot)
        # initial robot state
        if trajectory is not None:
            q0, v0, a0 = (np.asarray(x, dtype=float) for x in trajectory.evaluate(0.0))
        else:
            q0, v0, a0 = np.asarray(pin.neutral(model)), np.zeros(nv), np.zeros(nv)
        if start is not None:
            q0, v0 = robot_initial(start, nq, nv)
        # the augmented model (tips as joints where something with mass rides them)
        self.aug = AugmentedModel(robot, frames=False)
        self._view = None  # the kinematic one, with every frame on its tip (built on demand)
        links = []
        for lk in robot.links:
            dmp = dampings[lk.name]
            rayleigh = (dmp.mass, dmp.stiffness) if isinstance(dmp, RayleighDamping) else None
            links.append(LinkBlock(self.aug, lk, lk.model, rayleigh, full=free_idx.size > 0))
            if isinstance(dmp, ModalDamping):
                links[-1].modal = dmp.factors(lk.model, lk.model.dofs)
            else:
                links[-1].modal = None
        self._links = links
        self._kernel = CoupledKernel(self.aug, links, free_idx, pres_idx, tol, max_iterations)
        self._kernel.controlled = self._kind == "controller"
        self._h_coef = None
        self._y_prev = self._y_older = self._h_prev = None
        self._light_noted, self._light_note = False, None
        self.t, self.n_steps, self.status, self.message = 0.0, 0, Status.RUNNING, ""
        self.events: list[LimitEvent] = []
        self._clock = Clock(self.dt, t_end)
        # initial deformations: static under the initial motion (with what the tips carry)
        ds, dds = self._initial_links(links_initial, q0, v0, a0)
        self.q, self.v, self.d, self.d_dot = q0.copy(), v0.copy(), ds, dds
        # before the first torque acts a sensor reads the state at rest accelerations
        self.a, self.d_ddot = np.zeros(nv), {L.name: np.zeros(L.n) for L in links}
        self._held = None
        tau = np.zeros(nv) if self._kind is None else self._first_torque()
        self._held = tau if self._kind == "controller" else None  # the first step's torque
        # the initial accelerations: one coupled solve with the state fixed (cd = cv = 0)
        ddds = {L.name: np.zeros(L.n) for L in links}
        with single_thread():
            out = self._kernel.solve(
                self.q, None, self.v, 0.0, 0.0,
                {nm: np.array([ds[nm], dds[nm]]) for nm in ds},
                a0.copy(), ddds, tau, (q0, v0) if pres_idx.size else None, 0.0, False,
            )  # fmt: skip
        vdot, ddds, q, v, ds, dds, _, kins = out
        self.q, self.v, self.a, self.d, self.d_dot, self.d_ddot = q, v, vdot, ds, dds, ddds
        self.tau = tau
        self._width = nq + 3 * nv + sum(3 * L.n for L in links)
        self._recorder = Recorder(
            (self._width,), self._n_total, output_every, None, kin_width=15 * len(links)
        )
        self._kins = kins
        self._record()

    # -------------------------------------------------------------- set-up
    def _first_torque(self) -> np.ndarray:
        try:
            return self._source_torque(0.0, self.dt)
        except ValueError:
            raise
        except Exception as exc:
            raise ValueError(
                f"the torques callable raised at t = 0 s: {type(exc).__name__}: {exc}"
            ) from exc

    def _initial_links(self, links_initial, q0, v0, a0):
        """Each link's initial ``(d, ḋ)``: given, zero, or static (with the tips' loads)."""
        links = self._links
        zero = {L.name: np.zeros(L.n) for L in links}
        if isinstance(links_initial, dict):
            return (
                {nm: d.copy() for nm, (d, _) in links_initial.items()},
                {nm: v.copy() for nm, (_, v) in links_initial.items()},
            )
        if links_initial == "rest":
            return zero, {nm: x.copy() for nm, x in zero.items()}
        # static: K d = F(kin) − Gᵀ τ_e with ḋ = d̈ = 0, the robot moving with (v0, a0);
        # a fixed point over what the tips carry (it converges in a few sweeps)
        kernel, ds = self._kernel, dict(zero)
        for _ in range(MAX_STATIC_SWEEPS):
            _, tau_aug, kins, _, _ = kernel.residual(q0, v0, a0, ds, zero, zero)
            change = 0.0
            for k, L in enumerate(links):
                load = None
                if L.tip is not None:
                    G = L.tip.evaluate(ds[L.name], zero[L.name], zero[L.name])[3]
                    load = -G.T @ tau_aug[L.tip_v]
                kin = kins[k]
                state = state_from_kinematics((kin[0:3], kin[3:6], kin[6:9], kin[9:12],
                                               kin[12:15]))  # fmt: skip
                d = L.model.static(state, load=load)
                change = max(change, float(np.abs(d - ds[L.name]).max(initial=0.0)))
                ds[L.name] = d
            scale = max(float(np.abs(x).max(initial=0.0)) for x in ds.values())
            if change <= 1e-12 * max(scale, 1e-300):
                break
        return ds, {nm: x.copy() for nm, x in zero.items()}

    # -------------------------------------------------------------- state
    @property
    def state(self) -> RobotState:
        """What a controller sees now: time, joints, each link's deformation and rate."""
        return RobotState(self.t, self.q.copy(), self.v.copy(), dict(self.d), dict(self.d_dot),
                          {lk.name: lk.model for lk in self._links}, _Probe(self))  # fmt: skip

    def _source_torque(self, t: float, h: float) -> np.ndarray:
        """The torques held over the step from ``t`` of size ``h``."""
        kind, src, nv = self._kind, self._tau_src, self._model.nv
        if kind == "controller" and self._held is not None:
            tau, self._held = self._held, None  # called once at t = 0 already
            return tau
        if kind == "array":
            tau = src
        elif kind == "time":
            tau = src(t + (1.0 - self.scheme.alpha_f) * h)  # at the equations' time t*
        else:
            tau = src(t, self.state)  # a controller: the state at the step's start
        return torque_vector(tau, nv, lambda: f"torques at t = {t:g} s")

    def _row(self) -> np.ndarray:
        """The current state as one recorder row (q, v, a, tau, then each link's d, ḋ, d̈)."""
        parts = [self.q, self.v, self.a, self.tau]
        for L in self._links:
            nm = L.name
            parts += [self.d[nm], self.d_dot[nm], self.d_ddot[nm]]
        return np.concatenate(parts)

    # -------------------------------------------------------------- stepping
    def step(self, torques=None, *, dt: float | None = None) -> CoupledIntegrator:
        """Advance one step under ``torques`` (nv,), held over the step; returns ``self``.

        Without ``torques`` the source given at construction gives them (a
        controller sees the state at the step's start). ``dt`` shortens (or
        changes) this step. Raises :class:`~flexlink.SimulationError` when the
        Newton iterations fail (the state stays at the step's start, the run so
        far in :meth:`result`); a bad torque vector raises ``ValueError`` and
        leaves the integrator as it was; :class:`NotRunningError` when the
        integrator is not running.
        """
        check_running(self)
        if dt is not None:
            dt = _checks.positive("dt", dt)
        with single_thread(), np.errstate(over="ignore", invalid="ignore"):
            self._step(torques, dt, None)
        return self

    def _step(self, torques, dt, target):
        """:meth:`step` inside the caller's single-thread and errstate blocks."""
        k = self.n_steps + 1
        if dt is not None:  # a step of its own size: the grid starts again after it
            t_new, regular = self.t + dt, dt == self.dt
            if self.t_end is not None and t_new > self.t_end:
                t_new, regular = self.t_end, False
        else:
            t_new, regular = self._clock.next(k, self.t, target)
        # a regular step is dt itself (t_new − t carries round-off that would change the
        # coefficients, and with them the Jacobian held, at each step)
        h = self.dt if regular else t_new - self.t
        if not t_new > self.t:
            raise ValueError(
                f"dt = {dt!r} does not move the time t = {self.t!r} s (below its resolution)"
            )
        if torques is None and self._kind is None and self._free_idx.size == 0:
            tau = np.zeros(self._model.nv)  # every joint prescribed: the torques are outputs
        elif torques is None:
            if self._kind is None:
                raise ValueError(
                    "step() needs the step's torques: give step(torques) or torques= when "
                    "building the integrator"
                )
            try:
                tau = self._source_torque(self.t, h)  # zero-order hold
            except ValueError:
                raise
            except Exception as exc:
                raise SimulationError(
                    f"the controller raised at t = {self.t:g} s: {type(exc).__name__}: {exc}",
                    None,
                ) from exc
        else:
            tau = torque_vector(torques, self._model.nv, lambda: f"torques at t = {self.t:g} s")
        if self.limits != "ignore":
            tau = self._check_efforts(tau, t_new)
        try:
            self._advance(tau, h, t_new)
        except SimulationError as exc:
            # the state is still the step's start: the step may be tried again (smaller
            # dt, other torques), unless the solution turned non-finite
            self.message = str(exc)
            if self._kernel.nonfinite:
                self.status = Status.FAILED
            raise
        self.message = ""
        if self._kernel.light and not self._light_noted:
            self._note_light()
        self.n_steps = k
        if dt is not None and not regular:
            self._clock.t0, self._clock.k0 = t_new, k
        else:
            self._clock.landed(k, t_new)
        if self.limits != "ignore":
            self._check_motion_limits()
        if t_new == self.t_end:
            self.status, self.message = Status.COMPLETED, f"reached t_end = {self.t_end:g} s"
        if self._recorder.is_output(k) or self.status is not Status.RUNNING:
            self._record()

    def _note_light(self) -> None:
        """Say once which free joints carry (almost) no inertia of their own."""
        self._light_noted = True
        model = self._model
        parts = [
            f"{joint_of(model, v)!r} ({eff:.2g} kg·m² over a step, {own:.2g} with the beams "
            "held rigid)"
            for v, eff, own in self._kernel.light
        ]
        which = "joint" if len(parts) == 1 else "joints"
        verb = "carries" if len(parts) == 1 else "carry"
        text = (
            f"the {which} {', '.join(parts)} {verb} almost no inertia of its own: over a "
            "step only a beam's near-root share answers a torque, so a held (zero-order) "
            "controller's gains are bounded by it and the iterations work hard; a real "
            "joint's motor adds its rotor's armature (robot file: armature = {joint = "
            "kg·m²}), or damp the stiff modes (rho_inf=0.5)"
        )
        self._light_note = text
        warnings.warn(text, RuntimeWarning, stacklevel=4)

    def _advance(self, tau, h, t_new):
        """One generalised-α step to ``t_new``: Newton at ``t_{n+1−α_f}`` on ``a_{n+1−α_m}``.

        With ``α_m = α_f = ½`` (``GeneralizedAlpha(1.0)``) this is the implicit
        midpoint rule: ``q_{n+1} = q_n ⊕ h(v_n + ½h y)``, ``v_{n+1} = v_n + h y`` with
        ``y`` the midpoint acceleration, which no node acceleration enters; the
        node accelerations reported are extrapolated from the midpoints,
        ``(3y_{n+½} − y_{n−½})/2`` (second order, no oscillation).
        """
        sch = self.scheme
        am, af, gam, beta = sch.alpha_m, sch.alpha_f, sch.gamma, sch.beta
        if h != self._h_coef:
            cd = (1.0 - af) * h * h * beta / (1.0 - am)
            cv = (1.0 - af) * h * gam / (1.0 - am)
            self._h_coef, self._cd, self._cv = h, cd, cv
        cd, cv = self._cd, self._cv
        midpoint = am == af == 0.5 and beta == 0.25 and gam == 0.5
        q, v, a = self.q, self.v, self.a
        # the interpolated state is affine in y = a_{n+1−α_m}: q* = q_n ⊕ (U0 + cd y), ...
        if midpoint:
            U0, V0 = 0.5 * h * v, v.copy()
        else:
            U0 = (1.0 - af) * (h * v + h * h * (0.5 - beta) * a) - cd * am * a
            V0 = v + (1.0 - af) * h * (1.0 - gam) * a - cv * am * a
        base = {}
        for L in self._links:
            nm = L.name
            d, dd, ddd = self.d[nm], self.d_dot[nm], self.d_ddot[nm]
            if midpoint:
                D0, DD0 = d + 0.5 * h * dd, dd
            else:
                D0 = d + (1.0 - af) * (h * dd + h * h * (0.5 - beta) * ddd) - cd * am * ddd
                DD0 = dd + (1.0 - af) * h * (1.0 - gam) * ddd - cv * am * ddd
            base[nm] = np.array([D0, DD0])
        t_star = t_new - af * h
        prev = self._y_prev  # the last steps' interpolated accelerations: the predictor
        older = self._y_older if h == self._h_prev else None
        if prev is None:
            guess, guess_d = a.copy(), dict(self.d_ddot)
        elif older is None:
            guess, guess_d = prev[0].copy(), dict(prev[1])
        else:  # extrapolated linearly (second order on a smooth motion)
            guess = 2.0 * prev[0] - older[0]
            guess_d = {nm: 2.0 * z - older[1][nm] for nm, z in prev[1].items()}
        imposed = None
        pres = self._pres_idx
        if pres.size:  # the prescribed joints at t*, from their trajectory
            qt, vt, at = (np.asarray(x, dtype=float) for x in self._trajectory.evaluate(t_star))
            guess[pres] = at[pres]
            imposed = (qt, vt)
        y, yd, _, _, _, _, _, kins = self._kernel.solve(
            q, U0, V0, cd, cv, base, guess, guess_d, tau, imposed, t_new, True
        )
        pin = self._pin
        if midpoint:
            q_new = pin.integrate(self._model, q, h * v + 0.5 * h * h * y)
            v_new = v + h * y
            x = 1.5 * y - 0.5 * prev[0] if prev is not None else 2.0 * y - a
        else:
            x = (y - am * a) / (1.0 - am)
            q_new = pin.integrate(self._model, q, h * v + h * h * ((0.5 - beta) * a + beta * x))
            v_new = v + h * ((1.0 - gam) * a + gam * x)
        if pres.size:
            qt, vt, at = (np.asarray(x_, dtype=float) for x_ in self._trajectory.evaluate(t_new))
            q_new, v_new = impose(self._model, q_new, v_new, qt, vt, pres, pin)
            x = x.copy()
            x[pres] = at[pres]
        ds, dds, ddds = {}, {}, {}
        for L in self._links:
            nm = L.name
            d, dd, ddd = self.d[nm], self.d_dot[nm], self.d_ddot[nm]
            z = yd[nm]
            if midpoint:
                ds[nm] = d + h * dd + 0.5 * h * h * z
                dds[nm] = dd + h * z
                ddds[nm] = 1.5 * z - 0.5 * prev[1][nm] if prev is not None else 2.0 * z - ddd
            else:
                xd = (z - am * ddd) / (1.0 - am)
                ds[nm] = d + h * dd + h * h * ((0.5 - beta) * ddd + beta * xd)
                dds[nm] = dd + h * ((1.0 - gam) * ddd + gam * xd)
                ddds[nm] = xd
        self._y_older, self._y_prev, self._h_prev = prev, (y, yd), h
        self.t, self.q, self.v, self.a = t_new, q_new, v_new, x
        self.d, self.d_dot, self.d_ddot, self.tau = ds, dds, ddds, tau
        # the kinematics recorded are the node's (the equations' are at t* when α_f ≠ 0)
        self._kins = kins if af == 0.0 else None

    def _node_kinematics(self):
        """The links' kinematics at the current node (computed when the scheme's equations
        were at an interpolated time)."""
        if self._kins is None:
            self._kins = self._kernel.kinematics(
                self.q, self.v, self.a, self.d, self.d_dot, self.d_ddot
            )
        return self._kins

    def advance(self, t: float, *, callback=None, progress=None) -> CoupledIntegrator:
        """Step with the torque source to time ``t``, the last step shortened to land on it.

        ``t`` past ``t_end`` stops at ``t_end``. ``callback(integrator)`` is
        called after each recorded output (``False`` stops the run: status
        ``"stopped"``); ``progress`` as for :func:`flexlink.simulate`. Returns ``self``.
        """
        t = _checks.finite("t", t)
        check_running(self)
        if t < self.t - TIME_TOL * self.dt:
            raise ValueError(
                f"advance(t): t = {t:g} s is before the integrator's time {self.t:g} s; "
                "it steps forward only"
            )
        if self.t_end is not None:
            t = min(t, self.t_end)
        if (t - self.t) / self.dt > MAX_STEPS:
            raise ValueError(
                f"advance(t): t = {t:g} s is more than {MAX_STEPS:.0e} steps of dt = "
                f"{self.dt:g} s away"
            )
        if callback is not None and not callable(callback):
            raise ValueError(f"callback must be callable as callback(integrator), got {callback!r}")
        if self._kind is None and self._free_idx.size:
            raise ValueError(
                "advance() needs a torque source: give torques= when building the integrator"
            )
        bar = Progress(progress, t, describe=lambda done, total: f"t={done:.4g} s")
        rec, end = self._recorder, t - TIME_TOL * self.dt
        try:
            with single_thread(), np.errstate(over="ignore", invalid="ignore"):
                while self.status is Status.RUNNING and self.t < end:
                    count = rec.count
                    self._step(None, None, t)
                    if callback is not None and rec.count > count:
                        if self._call_back(callback) is False:
                            self.status = Status.STOPPED
                            self.message = f"stopped by the callback at t = {self.t:g} s"
                    if (self.n_steps & 255) == 0:
                        bar.update(self.t)
        finally:
            bar.close(self.t)
        return self

    def _call_back(self, callback):
        """The user's callback; whatever it raises (but Ctrl-C) fails the run, named."""
        try:
            return callback(self)
        except KeyboardInterrupt:
            raise
        except Exception as exc:
            self.status = Status.FAILED
            self.message = f"the callback raised at t = {self.t:g} s: {type(exc).__name__}: {exc}"
            raise SimulationError(self.message, None) from exc

    def interrupt(self, message: str) -> None:
        """Mark the run interrupted (Ctrl-C in a driver): status ``"interrupted"``."""
        self.status, self.message = Status.INTERRUPTED, message

    # -------------------------------------------------------------- limits
    def _check_efforts(self, tau, t_new):
        events, over = effort_events(self._model, tau, self._free_idx, self.t, self._lims)
        for event in events:
            self._event(event)
        return clip_efforts(tau, over, self._lims) if self.limits == "clip" and over.size else tau

    def _check_motion_limits(self):
        for event in motion_events(self._model, self.q, self.v, self.t, self._lims):
            self._event(event)

    def _event(self, event: LimitEvent) -> None:
        """Record a limit event once per joint and kind (its first time), and act on it."""
        seen = {(e.joint, e.kind) for e in self.events}
        if (event.joint, event.kind) in seen:
            return
        self.events.append(event)
        if self.limits == "raise":
            raise SimulationError(event.message, None)
        warnings.warn(event.message, RuntimeWarning, stacklevel=5)

    # -------------------------------------------------------------- output
    def result(self):
        """The run so far as a :class:`~flexlink.engine.result.RobotResult` (its status ours).

        The recorded outputs, and the current state when ``output_every``
        skipped it.
        """
        rec = self._recorder
        with rec.with_current(self.t, self._row(), [k.tolist() for k in self._node_kinematics()]):
            return self._result_of(rec, rec.count)

    def snapshot(self):
        """The current state alone as a one-output ``RobotResult`` (what a live viewer draws)."""
        rec = Recorder((self._width,), 0, 1, None, kin_width=15 * len(self._links))
        rec.record(self.t, self._row(), [k.tolist() for k in self._node_kinematics()])
        return self._result_of(rec, 1, torques=False)

    def _record(self) -> None:
        """Store the current state and the links' kinematics (at the node) as an output."""
        self._recorder.record(self.t, self._row(), [k.tolist() for k in self._node_kinematics()])

    def view(self):
        """The kinematic augmented model (every frame on its tip), built on first use."""
        if self._view is None:
            self._view = AugmentedModel(self.robot, frames=True)
        return self._view

    def _result_of(self, rec: Recorder, m: int, torques: bool = True):
        from .result import LazyWrenches, RobotResult

        model, robot = self._model, self.robot
        nq, nv = model.nq, model.nv
        status, message = self.status, self.message
        T = rec.t[:m].copy()
        rows = rec.states[:m]
        kin = rec.kinematics(m)  # (m, 5 n_links, 3)
        Q, V, A, tau = (rows[:, :nq], rows[:, nq : nq + nv], rows[:, nq + nv : nq + 2 * nv],
                        rows[:, nq + 2 * nv : nq + 3 * nv])  # fmt: skip
        view = self.view()
        hist, at = {}, nq + 3 * nv
        for L in self._links:
            hist[L.name] = rows[:, at : at + 3 * L.n].reshape(m, 3, L.n)
            at += 3 * L.n
        responses = {}
        ds = {nm: hist[nm][:, 0] for nm in view.carriers}
        placements = {}
        for L in self._links:
            fid = int(robot.model.getFrameId(L.link.frame))
            placements[L.name] = view.placements(fid, Q, ds) @ L.fMb.homogeneous
        for j, L in enumerate(self._links):
            arr = hist[L.name]
            responses[L.name] = Response(
                model=L.model, t=T, d=arr[:, 0].copy(), d_dot=arr[:, 1].copy(),
                d_ddot=arr[:, 2].copy(), kinematics=kin[:, 5 * j : 5 * j + 5].copy(),
                status=status, message=message,
                info={"motion": {"type": "coupled", "robot": robot.name}, "dt": self.dt,
                      "t_end": float(T[-1]), "steps": self.n_steps,
                      "scheme": dataclasses.asdict(self.scheme)},
                placements=placements[L.name],
            )  # fmt: skip
        if self._pres_idx.size:  # the prescribed joints' torques: with the wrenches, now
            tau_out, wrenches = self._torques_and_wrenches(Q, V, A, tau, hist)
        else:  # the torques are the ones applied; the wrenches when first read
            tau_out = tau.copy()
            wrenches = LazyWrenches(lambda: self._torques_and_wrenches(Q, V, A, tau, hist)[1])
        notes = self._notes()
        result = RobotResult(robot, T, Q.copy(), V.copy(), A.copy(), responses, tau_out,
                             _rigid_torques(robot, Q, V, A) if torques else None, wrenches,
                             notes=notes)  # fmt: skip
        result.status, result.message = status, message
        result.events = list(self.events)
        return result

    def _torques_and_wrenches(self, Q, V, A, tau, hist):
        """The joints' torques (applied at free joints, needed at prescribed ones) and each
        link's wrench at its root (the beam and what it carries) at the outputs."""
        kernel, links = self._kernel, self._links
        m = len(Q)
        wrenches = {L.name: np.empty((m, 6)) for L in links}
        tau_out = tau.copy()
        for i in range(m):
            ds = {L.name: hist[L.name][i, 0] for L in links}
            dds = {L.name: hist[L.name][i, 1] for L in links}
            ddds = {L.name: hist[L.name][i, 2] for L in links}
            tau_need, _, _, _, _ = kernel.residual(Q[i], V[i], A[i], ds, dds, ddds, need_rows=False)
            if self._pres_idx.size:
                tau_out[i, self._pres_idx] = tau_need[self._pres_idx]
            for L in links:
                wrenches[L.name][i] = kernel.root_wrench(L.name)
        return tau_out, wrenches

    def _notes(self) -> list[str]:
        notes = ["two-way coupled run" if self._free_idx.size else
                 "every joint prescribed (one way): the links ride the trajectory"]  # fmt: skip
        for name in self.aug.carriers:
            notes.append(
                f"the joints and bodies after link {name!r} ride its deformed tip and load it"
            )
        if self.robot.removed:
            notes.append(
                f"the URDF inertia of the replaced links {self.robot.removed} is left out: the "
                "beams carry them"
            )
        if self._light_note is not None:
            notes.append(self._light_note)
        notes.append(f"scheme: {_scheme_name(self.scheme)}")
        return notes


def _scheme_name(s: Scheme) -> str:
    return f"beta={s.beta:g}, gamma={s.gamma:g}, alpha_m={s.alpha_m:g}, alpha_f={s.alpha_f:g}"


class _Probe:
    """What a controller's state can ask of the integrator: frames and root wrenches now."""

    def __init__(self, integ: CoupledIntegrator) -> None:
        self.integ = integ

    def frame_placement(self, q, ds, frame) -> np.ndarray:
        from .topology import frame_id

        integ = self.integ
        view = integ.view()
        fid = frame_id(integ.robot.model, frame)
        hist = {nm: ds[nm][None] for nm in view.carriers}
        return view.placements(fid, np.asarray(q)[None], hist)[0]

    def root_wrench(self, link: str) -> np.ndarray:
        integ = self.integ
        integ._kernel.residual(integ.q, integ.v, integ.a, integ.d, integ.d_dot, integ.d_ddot,
                               need_rows=False)  # fmt: skip
        return integ._kernel.root_wrench(link)


#: Sweeps of the static start's fixed point over the tips' loads at the most.
MAX_STATIC_SWEEPS = 20


def _rigid_torques(robot, Q, V, A) -> np.ndarray:
    """``rnea`` of the rigid model (every beam a rigid body on its parent joint) at the outputs."""
    from .rigid import rigid_model

    pin = pinocchio()
    rmodel = rigid_model(robot)
    rdata = rmodel.createData()
    return np.array([pin.rnea(rmodel, rdata, Q[k], V[k], A[k]) for k in range(len(Q))])


def simulate_coupled(
    robot,
    torques,
    t_end: float,
    dt: float,
    *,
    trajectory=None,
    free=None,
    initial=None,
    scheme: Scheme | None = None,
    rho_inf: float | None = None,
    damping=None,
    limits: str = "warn",
    output_every: int = 1,
    tol: float = 1e-9,
    max_iterations: int = 12,
    progress=None,
    callback=None,
):
    """Torque-driven (two-way coupled) run of a robot with flexible links to ``t_end``.

    A short driver over :class:`CoupledIntegrator` (see :mod:`flexlink.engine.coupled`
    for the equations): it advances the integrator to ``t_end``, turns Ctrl-C into an
    ``"interrupted"`` result and a failure into a :class:`~flexlink.SimulationError`
    whose ``response`` keeps the run.

    Parameters
    ----------
    robot : FlexibleRobot
    torques : array (nv,), callable ``tau(t)`` or controller ``tau(t, state)``
        The joint torques (N·m, N), held over each step (see :class:`CoupledIntegrator`).
    t_end, dt : float
        End time and time step, s.
    trajectory, free, initial, scheme, rho_inf, damping, limits, output_every, tol, max_iterations
        As for :class:`CoupledIntegrator`.
    progress : bool, optional
        Progress bar on stderr (default: on a terminal, for long runs).
    callback : callable, optional
        ``callback(integrator)`` after each recorded output; ``False`` stops the run.

    Returns
    -------
    RobotResult
        Its ``torques`` are the joint torques applied (free joints) and needed
        (prescribed ones); ``events`` the limits passed.
    """
    if torques is None and not (free is not None and len(free) == 0 and trajectory is not None):
        raise ValueError("torques is required for a coupled run with free joints")
    integ = CoupledIntegrator(robot, dt, t_end=t_end, torques=torques, trajectory=trajectory,
                              free=free, initial=initial, scheme=scheme, rho_inf=rho_inf,
                              damping=damping, limits=limits, output_every=output_every,
                              tol=tol, max_iterations=max_iterations)  # fmt: skip
    try:
        integ.advance(integ.t_end, callback=callback, progress=progress)
    except (SimulationError, ValueError) as exc:
        integ.status, integ.message = Status.FAILED, str(exc)
    except KeyboardInterrupt:
        integ.interrupt(f"interrupted by the user at t = {integ.t:g} s")
        warnings.warn(
            f"coupled run {integ.message}; the result holds what was computed", stacklevel=2
        )
    result = integ.result()
    if result.status == Status.FAILED:
        raise SimulationError(
            f"{result.message}. The result up to t = {result.t[-1]:g} s is in err.response",
            result,
        ) from None
    return result


def coupled_scheme(scheme, rho_inf, default: Scheme | None = None) -> Scheme:
    """The scheme of a coupled run from ``scheme=`` or its alias ``rho_inf=``."""
    if scheme is not None and rho_inf is not None:
        raise ValueError("give scheme= or rho_inf= (its alias), not both")
    if scheme is None:
        if rho_inf is not None:
            return GeneralizedAlpha(rho_inf)
        return default if default is not None else GeneralizedAlpha(1.0)
    if not isinstance(scheme, Scheme):
        raise ValueError(
            "scheme must be a flexlink Scheme: Newmark(), HHT(alpha) or GeneralizedAlpha(rho_inf)"
        )
    return scheme
