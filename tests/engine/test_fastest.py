"""The fastest rest-to-rest move that leaves a mode still (``fl.fastest_move``).

Oracles: one-way runs of the planar two-link arm (its flexible forearm's residual tip
vibration after the move, as for the shapers), the rigid model's ``rnea`` along the
returned trajectory against the limits, and the residual ratio's closed form.
"""

import numpy as np
import pytest
from conftest import residual_vibration

import flexlink as fl

pin = pytest.importorskip("pinocchio", reason="the engine extra (pin) is not installed")

Q0, Q1 = [0.0, 0.3], [0.3, 0.1]
MODE = "forearm bend 1 (y)"


def test_the_fastest_move_beats_the_shaped_quintic_at_the_same_limits():
    # With efforts of 5 and 2 N·m the torque limit sets the duration: measured 0.738 s
    # against 0.796 s for the ZVD-shaped quintic whose shaped move keeps the same limits
    # (asserted shorter by >= 5 %). A one-way run of the flexible arm along it leaves 62
    # times less residual tip vibration than the quintic of the same duration (asserted
    # >= 20, the shapers' target), within 2 times of the shaped move's (the mode's
    # frequency along the path differs from the start's, which both designs use).
    from flexlink.engine.rigid import rigid_model

    robot = fl.robots.load("planar_two_link")
    modes = fl.robot_modes(robot, Q0, locked=["shoulder", "elbow"], n=2)
    effort = np.array([5.0, 2.0])
    fast = fl.fastest_move(robot, Q0, Q1, modes=modes, mode=MODE, effort=effort)
    assert fast.design == "bumps" and fast.binding == "effort"
    assert fast.duration < 0.95 * fast.shaped_duration
    traj = fast.trajectory
    assert traj.t1 == pytest.approx(fast.duration, rel=1e-12)
    np.testing.assert_allclose(traj(traj.t1)[0], Q1, rtol=0, atol=1e-12)
    # the residual and its frequency derivative vanish, from the trajectory's own ṡ on
    # a fine trapezoid grid (independent of the design's quadrature): 1e-6 of a step's
    zvd = fl.shaper("ZVD", modes=modes, mode=MODE)
    omega = 2 * np.pi * zvd.frequencies[0]
    t = np.linspace(0.0, traj.t1, 20001)
    sdot = np.array([traj(x)[1][0] for x in t]) / (Q1[0] - Q0[0])
    for k in (0, 1):
        V = np.trapezoid(sdot * (1j * t) ** k * np.exp(1j * omega * t), t) * omega**k
        assert abs(V) < 1e-6, (k, V)
    # the limits hold along the returned trajectory, and the effort limit binds
    rigid = rigid_model(robot)
    data = rigid.createData()
    torques = np.array([np.abs(pin.rnea(rigid, data, *traj(t))) for t in
                        np.linspace(0.0, traj.t1, 301)])  # fmt: skip
    share = torques.max(axis=0) / effort
    assert share.max() <= 1 + 1e-3 and share.max() > 0.99
    shaped = fl.JointTrajectory.point_to_point(
        robot.model, Q0, Q1, fast.shaped_duration - zvd.duration, shaper=zvd
    )
    quintic = fl.JointTrajectory.point_to_point(robot.model, Q0, Q1, fast.duration)
    r_fast = residual_vibration(robot, traj)
    assert residual_vibration(robot, quintic) / r_fast >= 20.0
    assert r_fast <= 2.0 * residual_vibration(robot, shaped)


def test_with_loose_limits_the_shaped_quintic_is_the_move():
    # Without limits the bumps' duration is set by the path going one way (0.637 s) and
    # the ZVD-shaped quintic (the shaper's own 0.467 s) is the faster design: it is
    # returned, its duration the shaper's to 1e-3 of a period.
    robot = fl.robots.load("planar_two_link")
    modes = fl.robot_modes(robot, Q0, locked=["shoulder", "elbow"], n=2)
    free = [np.inf, np.inf]
    fast = fl.fastest_move(robot, Q0, Q1, modes=modes, mode=MODE, effort=free, velocity=free)
    zvd = fl.shaper("ZVD", modes=modes, mode=MODE)
    assert fast.design == "ZVD-shaped quintic" and fast.binding == "none"
    assert fast.duration == pytest.approx(zvd.duration, abs=2e-3 / zvd.frequencies[0])
    assert fast.trajectory.t1 == pytest.approx(fast.duration, rel=1e-9)


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_the_residual_ratio_and_its_frequency_derivative(zeta):
    # Oracle: a fine trapezoid sum of e^{−ζωT}∫₀¹ s′ e^{λTτ} dτ for the quintic (1e-10),
    # and the derivative branch against a central difference in ω (1e-6 relative:
    # O(δ²) with δ = 1e-4 of ω).
    from flexlink.engine.fastest import residual_ratio

    x, w = np.polynomial.legendre.leggauss(201)
    tau, w = 0.5 * (x + 1), 0.5 * w
    s1 = (30 * tau**2 * (1 - tau) ** 2)[:, None]
    T, omega = 0.7, 2 * np.pi * 2.144
    lam = zeta * omega + 1j * omega * np.sqrt(1 - zeta**2)
    fine = np.linspace(0.0, 1.0, 200001)
    ref = np.trapezoid(30 * fine**2 * (1 - fine) ** 2 * np.exp((lam * fine - zeta * omega) * T),
                       fine)  # fmt: skip
    assert abs(residual_ratio(s1, tau, w, T, omega, zeta)[0] - ref) < 1e-10
    h = 1e-4 * omega
    fd = (residual_ratio(s1, tau, w, T, omega + h, zeta)[0]
          - residual_ratio(s1, tau, w, T, omega - h, zeta)[0]) / (2 * h)  # fmt: skip
    got = residual_ratio(s1, tau, w, T, omega, zeta, derivative=True)[0]
    assert abs(got - fd) < 1e-6 * abs(fd)


def test_bad_limits_and_moves_are_named():
    robot = fl.robots.load("planar_two_link")
    modes = fl.robot_modes(robot, Q0, locked=["shoulder", "elbow"], n=2)
    with pytest.raises(ValueError, match="effort must be 2 limits > 0"):
        fl.fastest_move(robot, Q0, Q1, modes=modes, effort=[1.0])
    with pytest.raises(ValueError, match="there is no move"):
        fl.fastest_move(robot, Q0, Q0, modes=modes)
    with pytest.raises(ValueError, match="robust must be"):
        fl.fastest_move(robot, Q0, Q1, modes=modes, robust="yes")
    with pytest.raises(ValueError, match="limits are too tight"):
        fl.fastest_move(robot, Q0, Q1, modes=modes, effort=[1e-3, 1e-3])
