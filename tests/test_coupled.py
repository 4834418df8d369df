"""Two-way coupling: torque-driven robots whose flexible links react on them.

Oracles: the one-way run (every joint prescribed), Pinocchio's forward dynamics
of the rigid model (a very stiff beam), the conservation of angular momentum of a
free hub computed from the beam's fields, and errors that name the item.
"""

import numpy as np
import pytest

import flexlink as fl

pin = pytest.importorskip("pinocchio", reason="the engine extra (pin) is not installed")


def test_every_joint_prescribed_equals_the_one_way_run():
    # Oracle: simulate_robot along the trajectory (the prescribed-motion layer). With
    # every joint prescribed the coupled solver solves the same beam equations with the
    # same average-acceleration rule: the same numbers to round-off (1e-9).
    robot = fl.robots.load("planar_two_link")
    traj = fl.JointTrajectory.point_to_point(robot.model, [0.0, 0.3], [1.2, -0.6], 0.8)
    one = fl.simulate_robot(robot, traj, t_end=1.0, dt=1e-3, output_every=10)
    two = fl.simulate_robot(robot, traj, t_end=1.0, dt=1e-3, torques=np.zeros(2), free=[],
                            output_every=10)  # fmt: skip
    a, b = one.responses["forearm"], two.responses["forearm"]
    np.testing.assert_allclose(b.d, a.d, rtol=0, atol=1e-9 * np.abs(a.d).max())
    # the torques the prescribed joints need are the one-way run's
    np.testing.assert_allclose(two.torques, one.torques, rtol=0,
                               atol=1e-8 * np.abs(one.torques).max())  # fmt: skip


def _stiff_arm():
    urdf = fl.robots.directory() / "planar_two_link.urdf"
    E = 70e9 * 1e6
    spec = dict(
        name="forearm", frame="forearm", replaces="forearm", theory="euler-bernoulli",
        n_elements=6,
        table=dict(station=[0.0, 0.8], EA=E * 8e-5, EI_y=E * 2.667e-9, EI_z=E * 1.067e-10,
                   rhoA=0.216, rhoI_y=0.0, rhoI_z=0.0),
        payload=dict(mass=0.2, offset=[0.01, 0.005, 0.0],
                     inertia=[[2e-5, 0, 0], [0, 3e-5, 0], [0, 0, 4e-5]]),
    )  # fmt: skip
    return fl.FlexibleRobot.from_urdf(urdf, [spec])


def test_rigid_limit_equals_the_forward_dynamics_of_the_rigid_model():
    # Oracle: Pinocchio's aba on the model with the beam and payload appended as one rigid
    # body (JointTrajectory.from_torques, RK4 at 1e-4 s: 1e-12). A beam 1e6 times stiffer
    # than aluminium moves as a rigid body to ~1e-7; generalised-α (ρ∞ = 0, which damps
    # the stiff beam modes with ωh ≫ 1) errs by O(h²) ≈ 1e-6 of the joint angles at
    # h = 2.5e-4 s on motions of a few rad/s: 2e-6 relative.
    from flexlink.engine.torques import rigid_model

    robot = _stiff_arm()

    def tau(t):
        return np.array([0.8 * np.sin(3 * t), 0.3 * np.cos(2 * t)])

    res = fl.simulate_robot(robot, t_end=0.5, dt=2.5e-4, torques=tau, rho_inf=0.0,
                            output_every=40)  # fmt: skip
    ref = fl.JointTrajectory.from_torques(rigid_model(robot), np.zeros(2), np.zeros(2), tau,
                                          0.5, dt=1e-4)  # fmt: skip
    Q = np.array([ref(t)[0] for t in res.t])
    np.testing.assert_allclose(res.q, Q, rtol=0, atol=2e-6 * np.abs(Q).max())


def test_a_free_hub_keeps_its_angular_momentum():
    # Oracle: the total angular momentum about the hub axis, H = I_hub Ω + ∫ρA (R × V)_z,
    # computed here from the beam's fields (R = (a + x + s, v), V = Ω ẑ × R + (ṡ, v̇)) by
    # Gauss quadrature. No torque acts, so H is constant; the beam, released undeformed
    # while spinning, stretches and swings and trades momentum with the hub (its speed
    # moves by 4e-5). The linear model conserves H up to terms of second order in the
    # deformation (s/L ~ 1e-5): measured 1.5e-9; 1e-7.
    from flexlink.fe.assembly import quadrature

    robot = fl.robots.load("hub_beam")
    res = fl.simulate_robot(robot, t_end=2.0, dt=1e-3, torques=np.zeros(1),
                            initial={"q": np.zeros(1), "v": np.array([2.0]), "links": "rest"},
                            output_every=50)  # fmt: skip
    r = res.responses["beam"]
    m = r.model
    x, W, _ = quadrature(m.beam)
    x, W = x.ravel(), W.ravel()
    H = []
    for k in range(r.t.size):
        Om = res.v[k, 0]
        s, v = m.interpolate(r.d[k], "s", x), m.interpolate(r.d[k], "v", x)
        sd, vd = m.interpolate(r.d_dot[k], "s", x), m.interpolate(r.d_dot[k], "v", x)
        X, Y = 0.3 + x + s, v
        H.append(0.3 * Om + np.sum(1.2 * W * (X * (Om * X + vd) - Y * (-Om * Y + sd))))
    H = np.array(H)
    assert np.ptp(res.v[:, 0]) > 1e-5 * res.v[0, 0]  # momentum really moves around
    assert np.abs(H - H[0]).max() < 1e-7 * abs(H[0])


def test_bad_torques_and_controllers_are_named_and_results_kept():
    robot = fl.robots.load("planar_two_link")
    with pytest.raises(ValueError, match="torques must be 2 finite numbers"):
        fl.simulate_robot(robot, t_end=0.1, dt=1e-2, torques=np.zeros(3))
    with pytest.raises(ValueError, match="free names a joint 'wrist'"):
        fl.simulate_robot(robot, t_end=0.1, dt=1e-2, torques=np.zeros(2), free=["wrist"])

    def nan_later(t, state):
        return np.array([0.1, np.nan]) if t > 0.05 else np.array([0.1, 0.0])

    with pytest.raises(fl.SimulationError, match="not finite") as err:
        fl.simulate_robot(robot, t_end=0.2, dt=1e-2, torques=nan_later)
    part = err.value.response
    assert part.t[-1] == pytest.approx(0.05) and part.q.shape == (6, 2)

    def broken(t, state):
        if t > 0.03:
            raise KeyError("sensor")
        return np.zeros(2)

    with pytest.raises(fl.SimulationError, match="controller raised.*KeyError") as err:
        fl.simulate_robot(robot, t_end=0.2, dt=1e-2, torques=broken)
    assert err.value.response.t[-1] == pytest.approx(0.03)


def test_a_controller_reads_the_links_deformation():
    # A strain-feedback elbow torque: the controller sees the forearm's root curvature
    # (what a strain gauge reads) and the joints; its output drives the run. Oracle:
    # the controller is called with the state of the previous step (zero-order hold),
    # so its first call sees the initial state.
    robot = fl.robots.load("planar_two_link")
    seen = []

    def controller(t, state):
        kappa = state.field("forearm", "curv_v", [0.0])[0]
        seen.append((t, state.q.copy(), kappa))
        return np.array([0.5, -0.5 * kappa])

    res = fl.simulate_robot(robot, t_end=0.05, dt=1e-3, torques=controller)
    assert seen[0][0] == 0.0 and np.allclose(seen[0][1], 0.0)
    assert len(seen) == 51  # t = 0 and each of the 50 steps
    assert res.torques[-1, 0] == pytest.approx(0.5)  # a free joint's torque is the applied one
    assert abs(seen[-1][2]) > 0  # the forearm did bend
