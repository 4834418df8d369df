"""A robot's flexible link with a hinged root (RootHinge), run one way by simulate_robot.

Oracle: the rigid blade on a flap hinge at ``e`` from a hub spinning at ``Ω``, with a
spring ``k``: ``I β̈ + (k + Ω²(I + e S)) β = 0``, ``I = mL³/3``, ``S = mL²/2``, so
``ω² = k/I + Ω²(1 + 3e/(2L))`` (the classical ``ν_β² = 1 + 3e/(2(1 − e))`` per rev with
``e`` a fraction of the radius, here with a spring).
"""

import dataclasses
import math
import warnings

import numpy as np
import pytest

import flexlink as fl

pin = pytest.importorskip("pinocchio")


def hinged_hub(k: float, c: float = 0.0):
    """The shipped hub (beam root 0.3 m from the axis) with a stiff 10 m beam on a flap
    hinge with spring ``k`` and damper ``c``, no gravity: a FlexibleRobot built in code
    from the file's."""
    robot = fl.robots.load("hub_beam")
    spec = dict(robot.link("beam").info["spec"])
    spec["table"] = dict(spec["table"], EI_y=1.4e9, EI_z=1.4e9, EA=2.8e11)  # rigid
    spec["n_elements"] = 6
    stiff = fl.FlexibleRobot.from_urdf(fl.robots.directory() / "hub_beam.urdf", [spec])
    link = stiff.link("beam")
    hinge = fl.RootHinge(flap=True, flap_spring=k, flap_damper=c)
    link = dataclasses.replace(link, model=fl.BeamModel(link.beam, root=hinge))
    robot = fl.FlexibleRobot(stiff.model, [link], name="hinged_hub")
    robot.model.gravity = pin.Motion.Zero()
    return robot, link


def test_a_hinged_link_runs_one_way_at_the_hinge_rigid_body_frequency(tmp_path):
    # The hub spins at Ω = 2 rad/s from t = 0; the beam starts turned by β₀ about its
    # hinge (the rigid rotation, w = β₀ x), at rest in the rotating frame. Its hinge
    # angle rings at ω² = k/I + Ω²(1 + 3e/(2L)): measured from the zero crossings over
    # ~6 periods, to 1e-4 (Newmark's period error (ωh)²/12 = 1e-6 at h = 1 ms, the beam's
    # flexibility (ω/ω₁)² ~ 1e-6, the crossings' interpolation 1e-5). fl.modes at the
    # link's support state gives the same frequency, to 1e-6.
    k, Omega, e, L, m = 2000.0, 2.0, 0.3, 10.0, 1.2
    robot, link = hinged_hub(k)
    inertia = m * L**3 / 3
    w = math.sqrt(k / inertia + Omega**2 * (1 + 1.5 * e / L))
    d = link.model.dofs
    beta0 = 1e-3
    nodal = np.zeros((link.beam.nodes.size, d.per_node))
    nodal[:, d.local("w")] = beta0 * link.beam.nodes
    nodal[:, d.local("theta_w")] = beta0
    d0 = d.free(nodal)

    def spin(t):
        return np.array([Omega * t]), np.array([Omega]), np.array([0.0])

    t_end = 6 * 2 * math.pi / w
    result = fl.simulate_robot(robot, spin, t_end, 1e-3, initial={"beam": (d0, np.zeros_like(d0))})
    resp = result.responses["beam"]
    assert resp.status == "completed" and resp.model.root == link.model.root
    beta = resp.d[:, d.index("theta_w", 0)]
    s = np.flatnonzero(np.sign(beta[:-1]) != np.sign(beta[1:]))
    t0 = resp.t[s] - beta[s] * (resp.t[s + 1] - resp.t[s]) / (beta[s + 1] - beta[s])
    period = 2 * (t0[-1] - t0[0]) / (t0.size - 1)
    assert 2 * math.pi / period == pytest.approx(w, rel=1e-4)
    assert np.abs(beta).max() == pytest.approx(beta0, rel=1e-3)  # undamped, rigid
    state = fl.SupportState.rotation(omega=[0.0, 0.0, Omega], hub_radius=e)
    assert fl.modes(link.model, state, n=1).omega[0] == pytest.approx(w, rel=1e-6)
    # the saved robot result keeps the link's hinge (its response's model)
    with pytest.warns(UserWarning, match="was built in code"):  # saving says the robot...
        saved = result.save(tmp_path / "hinged")
    with pytest.warns(UserWarning, match="the robot cannot be rebuilt"):  # ...loading too
        back = fl.RobotResult.load(saved)
    assert back.responses["beam"].model.root == link.model.root
    np.testing.assert_array_equal(back.responses["beam"].d, resp.d)


def test_a_hinge_damper_decays_one_way_and_two_way():
    # One way (fl.simulate) and two way (the coupled solver, the hub free with zero
    # torque): the damper c gives ζ = c/(2 I ω), the hinge's peaks follow
    # β₀ e^(−ζωt) (to 1e-2 of β₀: the peaks are sampled every 1 ms, ζ² ~ 4e-4). Two way
    # the flap barely moves the hub (the hub's speed changes by O(β₀²) = 1e-6), so the
    # same envelope holds there.
    k, c, Omega, e, L, m = 2000.0, 50.0, 2.0, 0.3, 10.0, 1.2
    robot, link = hinged_hub(k, c)
    inertia = m * L**3 / 3
    w = math.sqrt(k / inertia + Omega**2 * (1 + 1.5 * e / L))
    zeta = c / (2 * inertia * w)
    d = link.model.dofs
    beta0 = 1e-3
    nodal = np.zeros((link.beam.nodes.size, d.per_node))
    nodal[:, d.local("w")] = beta0 * link.beam.nodes
    nodal[:, d.local("theta_w")] = beta0
    d0 = d.free(nodal)
    start = {"beam": (d0, np.zeros_like(d0))}

    def spin(t):
        return np.array([Omega * t]), np.array([Omega]), np.array([0.0])

    def envelope_error(resp):
        beta = resp.d[:, d.index("theta_w", 0)]
        peaks = np.flatnonzero((beta[1:-1] > beta[:-2]) & (beta[1:-1] >= beta[2:])) + 1
        assert peaks.size >= 2  # the test sees the decay over at least two periods
        envelope = beta0 * np.exp(-zeta * w * resp.t[peaks]) / math.sqrt(1 - zeta**2)
        return np.abs(beta[peaks] - envelope).max()

    t_end = 4 * 2 * math.pi / w
    resp = fl.simulate_robot(robot, spin, t_end, 1e-3, initial=start).responses["beam"]
    assert envelope_error(resp) < 1e-2 * beta0
    two_way = {"q": np.zeros(1), "v": np.array([Omega]), "links": start}
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)  # no warning that dampers are left out
        res = fl.simulate_robot(robot, torques=np.zeros(1), t_end=2.5 * 2 * math.pi / w,
                                dt=1e-3, initial=two_way)  # fmt: skip
    assert envelope_error(res.responses["beam"]) < 1e-2 * beta0


def test_robot_modes_at_rest_carry_the_hinge_damper():
    # Oracle: the rigid blade on a damped flap hinge, hub still: ζ = c/(2√(kI)) (the beam
    # stiff: its own flexibility shifts ω by (ω/ω₁)² ~ 1e-6). The linear model's C at
    # rest is the dampers' alone; before, it was left out there (ζ = 0).
    k, c, L, m = 2000.0, 50.0, 10.0, 1.2
    robot, link = hinged_hub(k, c)
    inertia = m * L**3 / 3
    modes = fl.robot_modes(robot, [0.0], locked=[robot.model.names[1]], n=2)
    zeta = c / (2 * math.sqrt(k * inertia))
    k_flap = int(np.argmin(np.abs(modes.frequency_hz - math.sqrt(k / inertia) / (2 * math.pi))))
    assert modes.damping_ratio[k_flap] == pytest.approx(zeta, rel=1e-4)
