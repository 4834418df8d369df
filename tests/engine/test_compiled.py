"""The compiled per-link residual against the numpy path it replaces in Newton iterations.

Oracle: ``CoupledKernel.residual`` with ``derivatives=True`` evaluates every link's beam
rows and wrench with numpy (the component band products, ``wrench_of``,
``ForeshorteningInertia.evaluate``, ``QuarticBending.gradient``), the path the physics
tests validated before the compiled one existed; without derivatives the same residual
goes through ``engine/compiled.py``. At random states, far from rest (deflections of a
few per cent of the length, joint rates of rad/s), the two agree to round-off.
Tolerance: 1e-12 of each vector's largest entry: both sum the same products in
different orders, a few hundred terms of similar size (a relative error of
~1e-15 each). The last step of the wrench, its momentum balance, is one function both
paths call (``compiled.moments_wrench``): what is compared is everything before it (the
moments' linear parts and bilinear forms), the balance itself is checked by the physics
tests (the rigid limits, the free chain's conservation).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import flexlink as fl

pytest.importorskip("pinocchio")

DATA = Path(__file__).resolve().parents[1] / "data"


def _hinged():
    robot = fl.robots.load("hub_beam")
    link = robot.links[0]
    hinge = fl.RootHinge(flap=True, flap_spring=50.0, flap_damper=2.0)
    link = dataclasses.replace(link, model=fl.BeamModel(link.beam, root=hinge))
    return fl.FlexibleRobot(robot.model, [link], name="hinged_hub")


CASES = {
    # Euler-Bernoulli forearm with a tip payload, planar
    "planar": (lambda: fl.robots.load("planar_two_link"), {}),
    # Timoshenko link 4 carrying the wrist and hand: its tip is a carrier
    "panda": (lambda: fl.robots.load("panda_flexible"), {}),
    # a rotor-like hub with Rayleigh damping
    "hub_rayleigh": (
        lambda: fl.robots.load("hub_beam"),
        {"damping": fl.RayleighDamping(mass=0.3, stiffness=2e-4)},
    ),
    # a hinged root with its damper (a band on the rates)
    "hinged": (_hinged, {}),
    # two flexible links in series: the upper one carries the lower (the U terms)
    "two_flexible": (
        lambda: fl.FlexibleRobot.from_toml(DATA / "robots" / "two_flexible.toml"),
        {},
    ),  # fmt: skip
    # the UR5's tube: its beam frame is not its joint's (a non-identity placement)
    "ur5": (lambda: fl.robots.load("ur5_flexible"), {}),
}


def _kernel(name):
    if name == "panda_one_way":  # every joint prescribed: the links without T₃ + T₄
        robot = fl.robots.load("panda_flexible")
        m = robot.model
        q0 = 0.5 * (m.lowerPositionLimit + m.upperPositionLimit)
        traj = fl.JointTrajectory.from_samples(robot.model, [0.0, 1.0], [q0, q0])
        kernel = fl.CoupledIntegrator(robot, 1e-3, trajectory=traj)._kernel
        assert all(L.fore is None for L in kernel.links)
        return robot, kernel
    make, kwargs = CASES[name]
    robot = make()
    nv = robot.model.nv
    integ = fl.CoupledIntegrator(robot, 1e-3, torques=np.zeros(nv), **kwargs)
    return robot, integ._kernel


@pytest.mark.parametrize("name", [*sorted(CASES), "panda_one_way"])
def test_compiled_residual_equals_the_numpy_path(name):
    robot, kernel = _kernel(name)
    pin = kernel.pin
    model = robot.model
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        v, vdot = rng.uniform(-2.0, 2.0, model.nv), rng.uniform(-5.0, 5.0, model.nv)
        ds, dds, ddds = {}, {}, {}
        for L in kernel.links:
            scale = 0.03 * L.length
            ds[L.name] = scale * rng.standard_normal(L.n)
            dds[L.name] = 10.0 * scale * rng.standard_normal(L.n)
            ddds[L.name] = 100.0 * scale * rng.standard_normal(L.n)
        ref = kernel.residual(q, v, vdot, ds, dds, ddds, True, 1e-6, 1e-3)
        w_ref = {nm: w.copy() for nm, w in kernel.wrenches.items()}
        got = kernel.residual(q, v, vdot, ds, dds, ddds)
        for k, L in enumerate(kernel.links):
            R0, R1 = ref[3][k], got[3][k]
            assert np.abs(R1 - R0).max() <= 1e-12 * np.abs(R0).max(), (name, L.name)
            w0, w1 = w_ref[L.name], kernel.wrenches[L.name]
            assert np.abs(w1 - w0).max() <= 1e-12 * np.abs(w0).max(), (name, L.name)
        # the robot's torques through rnea with those wrenches
        assert np.abs(got[0] - ref[0]).max() <= 1e-12 * np.abs(ref[0]).max()
        # the torques and wrenches only (the outputs' torques): the same numbers
        only = kernel.residual(q, v, vdot, ds, dds, ddds, need_rows=False)
        assert np.abs(only[0] - ref[0]).max() <= 1e-12 * np.abs(ref[0]).max()
        for L in kernel.links:
            w0, w1 = w_ref[L.name], kernel.wrenches[L.name]
            assert np.abs(w1 - w0).max() <= 1e-12 * np.abs(w0).max(), (name, L.name)


def test_compiled_band_solve_equals_lapack():
    # Oracle: LAPACK's dgbtrs on the same factors, and the dense solve of the matrix.
    from scipy.linalg import lapack

    from flexlink.engine import compiled

    rng = np.random.default_rng(3)
    for n, kl in ((1, 0), (2, 1), (7, 2), (40, 9)):
        A = rng.standard_normal((n, n)) + 4.0 * np.eye(n)
        A[np.abs(np.subtract.outer(np.arange(n), np.arange(n))) > kl] = 0.0
        ab = np.zeros((3 * kl + 1, n))
        for j in range(n):
            for i in range(max(0, j - kl), min(n, j + kl + 1)):
                ab[2 * kl + i - j, j] = A[i, j]
        lu, piv, info = lapack.dgbtrf(ab, kl, kl)
        assert info == 0
        b = rng.standard_normal(n)
        x = b.copy()
        compiled.band_solve(lu, piv, kl, x)
        ref = lapack.dgbtrs(lu, kl, kl, b, piv)[0]
        assert np.abs(x - ref).max() <= 1e-12 * np.abs(ref).max()
        assert np.abs(A @ x - b).max() <= 1e-10 * np.abs(b).max()


@pytest.mark.parametrize("robot_name, link", [("planar_two_link", "forearm"),
                                              ("panda_flexible", "link4")])  # fmt: skip
def test_tip_map_rates_are_the_derivatives_of_its_coordinates(robot_name, link):
    # Oracle: central differences of e = E(d) along d(t) = d₀ + t ḋ + ½ t² d̈ (ė and ë at
    # t = 0) and along each DOF (G = ∂e/∂d). Step 1e-4 of the deformation's scale: the
    # differences' truncation error is ~1e-8 of the values and their round-off ~1e-11;
    # tolerance 1e-6 of the largest entry.
    from flexlink.engine.augmented import TipMap

    model = fl.robots.load(robot_name).link(link).model
    T = TipMap(model)
    rng = np.random.default_rng(5)
    n = model.n_dof
    d0, v, a = 0.05 * rng.standard_normal(n), 0.5 * rng.standard_normal(n), rng.standard_normal(n)
    e, e_dot, e_ddot, G = T.evaluate(d0, v, a)
    h = 1e-4

    def E(t):
        return T.evaluate(d0 + t * v + 0.5 * t * t * a, v, a)[0]

    fd_dot = (E(h) - E(-h)) / (2 * h)
    fd_ddot = (E(h) - 2 * E(0.0) + E(-h)) / h**2
    assert np.abs(fd_dot - e_dot).max() <= 1e-6 * np.abs(e_dot).max()
    assert np.abs(fd_ddot - e_ddot).max() <= 1e-6 * np.abs(e_ddot).max()
    eye = np.eye(n)
    fd_G = np.column_stack([
        (T.evaluate(d0 + h * eye[i], v, a)[0] - T.evaluate(d0 - h * eye[i], v, a)[0]) / (2 * h)
        for i in range(n)
    ])  # fmt: skip
    assert np.abs(fd_G - G).max() <= 1e-6 * np.abs(G).max()
    # a history's coordinates (placements over a result, TipMap.coordinates) are the
    # same E(d): the same compiled arithmetic row by row, to round-off (1e-15)
    D = d0 + rng.standard_normal((4, n)) * 0.05
    rows = np.array([T.evaluate(d, v, a)[0] for d in D])
    assert np.abs(T.coordinates(D) - rows).max() <= 1e-15 * np.abs(rows).max()


def test_without_numba_the_message_names_the_extra():
    # A fresh interpreter where `import numba` fails: the first coupled run says which
    # extra installs it (and `import flexlink` itself does not need it, tests/test_layers).
    import subprocess
    import sys

    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import numpy as np, flexlink as fl\n"
        "robot = fl.robots.load('planar_two_link')\n"
        "try:\n"
        "    fl.simulate_robot(robot, t_end=0.002, dt=1e-3, torques=np.zeros(2))\n"
        "except ImportError as exc:\n"
        "    print(exc)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert 'pip install "flexlink[engine]" (numba==0.68.1)' in done.stdout, done.stderr


def test_compiled_axial_transform_equals_the_numpy_one():
    # Oracle: the dense matrix of AxialTransform.apply (numpy) at a bent state: the
    # compiled T y is its product, the compiled Tᵀ R its transpose's (tolerance 1e-12 of
    # the largest entry, as above).
    _, kernel = _kernel("planar")
    L = kernel.links[0]
    rng = np.random.default_rng(11)
    T = L.fore.transform(0.05 * rng.standard_normal(L.n))
    Tm = T.apply(np.eye(L.n))
    R = rng.standard_normal((L.n, 4))
    ref = Tm.T @ R
    assert np.abs(kernel._apply_t(T, R) - ref).max() <= 1e-12 * np.abs(ref).max()
    out = np.empty(L.n)
    kernel.fn.axial_apply_t(R[:, 0].copy(), T.g, T.gidx, T.s_nodes, out)
    assert np.abs(out - ref[:, 0]).max() <= 1e-12 * np.abs(ref[:, 0]).max()
    fwd = Tm @ R[:, 1]
    kernel.fn.axial_apply(R[:, 1].copy(), T.g, T.gidx, T.s_nodes, out)
    assert np.abs(out - fwd).max() <= 1e-12 * np.abs(fwd).max()


def test_a_non_finite_beam_stops_the_step_it_happens_in():
    # The Panda's chain rides link 4's tip, so its one-way run goes through the coupled
    # step. A trajectory whose acceleration turns absurd (1e300 rad/s² from t = 5 ms)
    # overflows the link's accelerations only (every joint prescribed): the step at
    # t = 5 ms stops with "non-finite" and keeps the run before it (a NaN among the beam's
    # updates once lost to max() against the finite robot rows, and the run "completed").
    robot = fl.robots.load("panda_flexible")
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.8, 0.02, 0.02])
    traj = fl.JointTrajectory.point_to_point(robot.model, q0, q0, 1.0)
    smooth = traj.evaluate

    def evaluate(t):
        q, v, a = smooth(t)
        a = np.array(a, dtype=float)
        if t > 0.0045:
            a[3] = 1e300
        return q, v, a

    traj.evaluate = evaluate
    with pytest.raises(fl.SimulationError, match=r"non-finite at t = 0.005 s") as err:
        fl.simulate_robot(robot, traj, t_end=0.01, dt=1e-3)
    np.testing.assert_allclose(err.value.response.t, [0.0, 0.001, 0.002, 0.003, 0.004])
