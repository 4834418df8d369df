"""A linear model of a robot with flexible links: :class:`LinearModel` (``A, B, C, D``).

What :func:`~flexlink.engine.linear.linearize` returns: the state-space model of the
deviations from an operating point, with named states, inputs and outputs, and the
second-order matrices it came from (for its modes and joint feedback). It converts
to ``scipy.signal`` and python-control (the ``control`` extra) and discretises.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .. import _checks
from .._threads import single_thread
from .topology import joint_holding

#: Methods of :meth:`LinearModel.discretize` (scipy's ``cont2discrete`` names; "tustin"
#: is "bilinear", the implicit midpoint rule of the two-way runs).
DISCRETIZATIONS = ("zoh", "foh", "bilinear", "tustin", "euler", "backward_diff", "impulse")


def coordinate_names(robot, free_idx) -> tuple[str, ...]:
    """Names of the coordinates: each free joint's (``"elbow"``; ``"base[3]"`` for a joint
    with several velocities), then each link's DOFs (``"forearm v[3]"``: ``v`` at node 3)."""
    model = robot.model
    names = []
    for i in free_idx:
        j = joint_holding(model, int(i))
        js = model.joints[j]
        names.append(model.names[j] if js.nv == 1 else f"{model.names[j]}[{i - js.idx_v}]")
    for lk in robot.links:
        dofs = lk.model.dofs
        for i in range(lk.model.n_dof):
            if i < dofs.n_root:
                names.append(f"{lk.name} {dofs.root_free[i]}[0]")
            else:
                node, f = divmod(i - dofs.n_root, dofs.per_node)
                names.append(f"{lk.name} {dofs.names[f]}[{node + 1}]")
    return tuple(names)


@dataclass(frozen=True)
class LinearModel:
    """``ẋ = A x + B u``, ``y = C x + D u`` (or ``x⁺ = A x + B u`` with ``dt``) of the
    deviations of a robot with flexible links from an operating point.

    Attributes
    ----------
    A, B, C, D : ndarray
        The state-space matrices, shapes ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)``.
    states, inputs, outputs : tuple of str
        Their names: ``x = [positions, rates]`` (the free joints' angles and each link's
        modal or nodal coordinates, then their rates, named ``"... rate"``), ``u`` the
        joint torques (``"tau elbow"``) and tip forces (``"forearm tip force y"``), ``y``
        as asked (``"elbow"``, ``"forearm tip v"``, ``"forearm curv_v@0"``, ``"tool x"``,
        ``"forearm wrench fz"``, ...).
    dt : float or None
        The sampling time of a discrete model (:meth:`discretize`), s; None: continuous.
    mass, stiffness, damping, input_matrix : ndarray
        The second-order model ``M ξ̈ + C ξ̇ + K ξ = B₂ u`` in the positions ``ξ``.
    basis : ndarray, shape (n_coords, r)
        The coordinates (free joints' tangent, each link's DOFs) of each position
        ``ξ``: the identity or the links' clamped modes.
    coordinates : tuple of str
        The coordinates' names.
    point : OperatingPoint
        The state and torques the model is taken about.
    u0, y0 : ndarray
        The inputs' and outputs' values at the operating point.
    n_free : int
        Free joints' velocities (the first coordinates).
    links : tuple of (str, slice, BeamModel)
        Each link's name, its coordinates and its model.
    joint_names : tuple of str
        The free coordinates' joint names.
    robot : FlexibleRobot
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: tuple
    inputs: tuple
    outputs: tuple
    dt: float | None
    mass: np.ndarray = field(repr=False)
    stiffness: np.ndarray = field(repr=False)
    damping: np.ndarray = field(repr=False)
    input_matrix: np.ndarray = field(repr=False)
    basis: np.ndarray = field(repr=False)
    coordinates: tuple = field(repr=False)
    point: object = field(repr=False)
    u0: np.ndarray = field(repr=False)
    y0: np.ndarray = field(repr=False)
    n_free: int = 0
    links: tuple = field(default=(), repr=False)
    joint_names: tuple = field(default=(), repr=False)
    robot: object = field(default=None, repr=False, compare=False)
    coord_mass: np.ndarray | None = field(default=None, repr=False, compare=False)

    def __repr__(self) -> str:
        kind = "continuous" if self.dt is None else f"discrete, dt = {self.dt:g} s"
        return (
            f"LinearModel({len(self.states)} states, {len(self.inputs)} inputs, "
            f"{len(self.outputs)} outputs, {kind})"
        )

    # ------------------------------------------------------------- names
    def state_index(self, name: str) -> int:
        """The position of state ``name``."""
        return _index("state", name, self.states)

    def input_index(self, name: str) -> int:
        """The position of input ``name``."""
        return _index("input", name, self.inputs)

    def output_index(self, name: str) -> int:
        """The position of output ``name``."""
        return _index("output", name, self.outputs)

    @property
    def n_positions(self) -> int:
        """The number of positions ``ξ`` (half the states)."""
        return self.basis.shape[1]

    def coordinates_of(self, x) -> np.ndarray:
        """The coordinates' deviations (free joints' tangent, each link's DOFs) of states
        ``x`` (``(n,)`` or ``(m, n)``): ``basis @ ξ``."""
        x = np.asarray(x, dtype=float)
        if x.shape[-1:] not in ((len(self.states),), (self.n_positions,)):
            raise ValueError(f"x must have {len(self.states)} entries (the states) or "
                             f"{self.n_positions} (the positions) in its last axis, got shape "
                             f"{x.shape}")  # fmt: skip
        return x[..., : self.n_positions] @ self.basis.T

    def deformation(self, x) -> dict:
        """Each link's deformation ``d = d₀ + δd`` at states ``x`` (``(n,)`` or ``(m, n)``)."""
        c = self.coordinates_of(x)
        return {name: self.point.d[name] + c[..., s] for name, s, _ in self.links}

    # ------------------------------------------------------------- conversions
    def to_scipy(self):
        """``scipy.signal.StateSpace`` (with ``dt`` for a discrete model)."""
        from scipy import signal

        if self.dt is None:
            return signal.StateSpace(self.A, self.B, self.C, self.D)
        return signal.StateSpace(self.A, self.B, self.C, self.D, dt=self.dt)

    def to_control(self):
        """A python-control ``StateSpace`` with the named states, inputs and outputs
        (``pip install "flexlink[control]"``; a ``.`` in a name becomes ``_``, which
        python-control requires: ``"forearm curv_v@0_4"``)."""
        try:
            import control
        except ImportError as exc:  # pragma: no cover - the extra is in the test set
            raise ImportError(
                'to_control() needs python-control: pip install "flexlink[control]" '
                f"(control==0.10.2) ({exc})"
            ) from exc

        def names(xs):  # python-control refuses "." in a signal's name
            return [x.replace(".", "_") for x in xs]

        return control.ss(self.A, self.B, self.C, self.D, 0 if self.dt is None else self.dt,
                          inputs=names(self.inputs), outputs=names(self.outputs),
                          states=names(self.states))  # fmt: skip

    def discretize(self, dt: float, method: str = "zoh") -> LinearModel:
        """The model sampled every ``dt`` s (``scipy.signal.cont2discrete``).

        ``"zoh"`` (default): exact for inputs held over each step (a digital
        controller); ``"tustin"`` (``"bilinear"``): the implicit midpoint rule, the
        scheme of the two-way runs (a held torque, the step's midpoint state), so the
        discrete model and a two-way run with the same ``dt`` step alike.
        """
        from scipy.signal import cont2discrete

        if self.dt is not None:
            raise ValueError(f"the model is discrete already (dt = {self.dt:g} s)")
        dt = _checks.positive("dt", dt)
        method = _checks.choice("method", method, DISCRETIZATIONS)
        method = "bilinear" if method == "tustin" else method
        Ad, Bd, Cd, Dd, _ = cont2discrete((self.A, self.B, self.C, self.D), dt, method=method)
        return dataclasses.replace(self, A=Ad, B=Bd, C=Cd, D=Dd, dt=dt)

    # ------------------------------------------------------------- analysis
    def poles(self) -> np.ndarray:
        """The eigenvalues of ``A`` (1/s; for a discrete model the z-plane poles)."""
        return np.linalg.eigvals(self.A)

    def modes(self, n: int | None = None):
        """The model's modes (:class:`~flexlink.engine.mode_shapes.RobotModes`), from its
        second-order matrices, over the coordinates; the ``n`` lowest (default all)."""
        if n is not None:
            n = _checks.integer("n", n, minimum=1, maximum=self.mass.shape[0])
        with single_thread():
            return self._modes(n)

    def _modes(self, n):
        from .mode_shapes import modes_of

        Mc = self.coord_mass if self.coord_mass is not None else _coord_mass(self)
        return modes_of(self.mass, self.damping, self.stiffness, self.basis, Mc, n,
                        self.coordinates, self.n_free, self.links, self.joint_names,
                        self.point, self.robot)  # fmt: skip

    def closed_loop(self, Kp=None, Kd=None, *, gain=None) -> LinearModel:
        """The model under linear feedback ``u = r − G x`` (the inputs become references).

        ``Kp``, ``Kd``: joint PD gains on the free joints' torques, ``τ = r − Kp δq −
        Kd δq̇`` (a number, one per free joint, or a matrix; N·m/rad, N·m·s/rad);
        ``gain``: any ``G`` of shape ``(inputs, states)``. Joint gains keep the
        second-order form (its modes are the arm's under PD); a general gain acts on
        ``A``, ``C`` only (and :meth:`modes` then describes the open loop).
        """
        if self.dt is not None:
            raise ValueError("closed_loop needs the continuous model (close it before discretize)")
        n, m, nF = len(self.states), len(self.inputs), self.n_free
        second = (self.mass, self.damping, self.stiffness)
        if gain is not None:
            if Kp is not None or Kd is not None:
                raise ValueError("give Kp and Kd (joint PD) or gain (a state feedback), not both")
            G = _checks.array("gain", gain, (m, n))
        else:
            cols = [i for i, nm in enumerate(self.inputs) if nm.startswith("tau ")]
            if len(cols) != nF:
                raise ValueError(
                    "joint gains need the torques among the inputs (inputs=('torques',))"
                )
            Kp_, Kd_ = gain_matrix("Kp", Kp, nF), gain_matrix("Kd", Kd, nF)
            E = self.basis[:nF]  # δq_F = E ξ
            r = self.n_positions
            G = np.zeros((m, n))
            G[cols, :r] = Kp_ @ E
            G[cols, r:] = Kd_ @ E
            Bt = self.input_matrix[:, cols]
            second = (self.mass, self.damping + Bt @ Kd_ @ E, self.stiffness + Bt @ Kp_ @ E)
        return dataclasses.replace(self, A=self.A - self.B @ G, C=self.C - self.D @ G,
                                   mass=second[0], damping=second[1],
                                   stiffness=second[2])  # fmt: skip


def _coord_mass(lm: LinearModel) -> np.ndarray:
    """The coordinates' mass matrix from the reduced one (exact for a full basis)."""
    T = lm.basis
    Tp = np.linalg.pinv(T)
    return Tp.T @ lm.mass @ Tp


def gain_matrix(name: str, K, n: int) -> np.ndarray:
    """A joint gain as an ``(n, n)`` matrix: None (zero), a number, one per joint, a matrix."""
    if K is None:
        return np.zeros((n, n))
    what = f"{name} must be a number, one per free joint ({n}) or a ({n}, {n}) matrix"
    if isinstance(K, bool | np.bool_ | dict | str):
        raise ValueError(f"{what}, got {K!r}")
    try:
        K = np.asarray(K, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what}, got {K!r}") from None
    if not np.all(np.isfinite(K)):
        raise ValueError(f"{name} must be finite, got {K.tolist()!r}")
    if K.ndim == 0:
        return float(K) * np.eye(n)
    if K.shape == (n,):
        return np.diag(K)
    if K.shape != (n, n):
        raise ValueError(f"{what}, got shape {K.shape}")
    return K


def _index(what, name, names) -> int:
    if name not in names:
        import difflib

        close = difflib.get_close_matches(str(name), names, n=5, cutoff=0.3)
        raise ValueError(f"no {what} {name!r}; close names: {', '.join(close) or names[:6]}")
    return names.index(name)
