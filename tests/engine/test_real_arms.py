"""Real arms: the chain after a flexible link rides its deformed tip, counted once.

Oracles: Pinocchio's rnea and aba of the same robot with its flexible links made
rigid bodies (very stiff links), the conservation of a free chain's angular
momentum and energy, and the rotary inertia a spinning tube carries.
"""

from pathlib import Path

import numpy as np
import pytest

import flexlink as fl

pin = pytest.importorskip("pinocchio", reason="the engine extra (pin) is not installed")

DATA = Path(__file__).resolve().parents[1] / "data"
STIFF = 1e6  # links this many times stiffer follow their support quasi-statically


def _stiff(robot_file, **extra):
    """A robot from its file with every flexible link ``STIFF`` times stiffer."""
    import tomllib

    path = Path(robot_file)
    doc = tomllib.loads(path.read_text())
    urdf = doc["urdf"]
    if not urdf.startswith("example-robot-data:"):
        urdf = str(path.parent / urdf)
    specs = []
    for spec in doc["links"]:
        spec = {**doc.get("defaults", {}), **spec, **extra}
        if "table" in spec:
            table = dict(spec["table"])
            for key in ("EA", "EI_y", "EI_z", "GA_y", "GA_z", "GJ"):
                if key in table:
                    table[key] = np.asarray(table[key], dtype=float) * STIFF
            spec["table"] = table
        else:
            mat = dict(spec["material"])
            mat["E"] = mat["E"] * STIFF
            if "G" in mat:
                mat["G"] = mat["G"] * STIFF
            spec["material"] = mat
        specs.append(spec)
    return fl.FlexibleRobot.from_urdf(urdf, specs)


def _ur5_forearm(theory="euler-bernoulli"):
    """The UR5 with its forearm a flexible aluminium tube between the elbow and wrist 1,
    the real wrist and its bodies downstream."""
    spec = dict(
        name="forearm", between=["elbow_joint", "wrist_1_joint"], theory=theory,
        n_elements=8, material=dict(E=70e9 * STIFF, rho=2700.0, G=26e9 * STIFF),
        section=dict(tube=[0.06, 0.003]),
    )  # fmt: skip
    return fl.FlexibleRobot.from_urdf("example-robot-data:ur_description/urdf/ur5_robot.urdf",
                                      [spec])  # fmt: skip


def _rest_torques(robot, q):
    """The torques holding ``robot`` at rest at ``q`` (one way, the links at their static
    deflection), and the rigid model's."""
    traj = fl.JointTrajectory.point_to_point(robot.model, q, q, 1.0)
    res = fl.simulate_robot(robot, traj, t_end=2e-3, dt=1e-3)
    return res.torques[0], res.torques_rigid[0], res


def test_at_rest_stiff_links_carry_the_rigid_models_torques():
    # Oracle: Pinocchio's rnea of the rigid model (every flexible link a rigid body on its
    # parent joint, the replaced URDF inertia left out, the downstream chain on the
    # rigid tip): the gravity torques. With links 1e6 times stiffer their static sag
    # changes the levers by that much less: the planar strip's 5 cm sag becomes 5e-8 m on
    # its 0.6 m (measured 1.1e-7 of a joint's torque), the UR5's and the Panda's tubes sag
    # less still (measured 1e-10). Each joint's scale is its own torque (or 1e-3 of the
    # largest, for a joint gravity does not load). Before the chain rode the tip, the
    # Panda's joints 2 and 4 came out at about twice these values.
    rng = np.random.default_rng(7)
    planar = _stiff(DATA / "robots" / "mid_chain.toml")
    planar.model.gravity = pin.Motion(np.array([0.0, -9.81, 0.0]), np.zeros(3))
    cases = [
        (planar, np.array([0.4, -0.9])),
        (_ur5_forearm(), rng.uniform(-1.5, 1.5, 6)),
        (_stiff(fl.robots.path("panda_flexible")), rng.uniform(-1.0, 1.0, 9) * 0.8),
    ]
    for robot, q in cases:
        q = np.clip(q, robot.model.lowerPositionLimit, robot.model.upperPositionLimit)
        tau, tau_rigid, res = _rest_torques(robot, q)
        assert any("ride its deformed tip" in n for n in res.notes), robot.name
        scale = np.maximum(np.abs(tau_rigid), 1e-3 * np.abs(tau_rigid).max())
        np.testing.assert_array_less(np.abs(tau - tau_rigid), 1e-6 * scale)


def _mid_chain_torques(t):
    """The Exudyn mid-chain case's torques (tests/data/exudyn/README.md), N·m."""
    return np.array([1.5 * np.sin(2 * np.pi * t) if t < 1.0 else 0.0,
                     -0.4 * np.sin(4 * np.pi * t) if t < 0.5 else 0.0])  # fmt: skip


def _midpoint_aba(model, q, v, tau, t_end, h):
    """The rigid model's forward dynamics (Pinocchio's aba) by the implicit midpoint rule,
    the scheme of the two-way runs: ``y = aba(q ⊕ (h v/2 + h² y/4), v + h y/2, τ(t + h/2))``,
    then ``q ← q ⊕ (h v + h² y/2)``, ``v ← v + h y``."""
    data = model.createData()
    Q, y = [q.copy()], np.zeros(model.nv)
    for k in range(round(t_end / h)):
        tau_k = tau((k + 0.5) * h)
        for _ in range(50):  # a fixed point: contracts like (h ω)² for the rigid chain
            qs = pin.integrate(model, q, 0.5 * h * v + 0.25 * h * h * y)
            y_new = pin.aba(model, data, qs, v + 0.5 * h * y, tau_k)
            done = np.abs(y_new - y).max() <= 1e-14 * (1.0 + np.abs(y_new).max())
            y = y_new
            if done:
                break
        q = pin.integrate(model, q, h * v + 0.5 * h * h * y)
        v = v + h * y
        Q.append(q.copy())
    return np.array(Q)


def test_a_stiff_mid_chain_arm_follows_the_rigid_chains_forward_dynamics():
    # Oracle: Pinocchio's aba of the same robot with the upper arm a rigid body (the
    # rigid model), integrated by the same implicit midpoint rule, so that what differs
    # is the link's flexibility alone. A 0.6 m strip 1e6 times stiffer than aluminium
    # (its first mode at 6e4 rad/s) follows its support quasi-statically: its deflection,
    # and the joint angles' departure from the rigid chain, fall as 1/stiffness (measured
    # 2e-8 of the angles' amplitudes over 4 s, the elbow turning 1.9 times; 2e-6 at 1e4,
    # 2e-2 for the aluminium strip itself); 1e-6. Before the chain rode the tip, q1 was
    # off by 73 % and q2 by 103 % of their amplitudes.
    from flexlink.engine.rigid import rigid_model

    robot = _stiff(DATA / "robots" / "mid_chain.toml")
    robot.model.gravity = pin.Motion.Zero()
    h, t_end = 1e-3, 4.0
    rest = {"q": np.zeros(2), "v": np.zeros(2), "links": "rest"}
    res = fl.simulate_robot(robot, t_end=t_end, dt=h, torques=_mid_chain_torques, initial=rest)
    Q = _midpoint_aba(rigid_model(robot), np.zeros(2), np.zeros(2), _mid_chain_torques, t_end, h)
    amp = np.abs(Q).max(axis=0)
    assert amp[1] > 6.0  # the elbow turns more than once
    np.testing.assert_array_less(np.abs(res.q - Q).max(axis=0), 1e-6 * amp)


_XG, _WG = np.polynomial.legendre.leggauss(8)
_XG, _WG = 0.5 * (_XG + 1.0), 0.5 * _WG


def _field(m):
    """``f(q, name, at)``: a field of DOF vector ``q`` at positions of any shape."""
    return lambda q, name, at: m.interpolate(q, name, at.ravel()).reshape(at.shape)


def _nested(f, nodes, full, sub, x, x0, a, b):
    """``∫₀ˣ (a'b')`` in v and w at the points ``x``: the whole elements before, then the
    one holding ``x`` from its start ``x0``, each by its own 8-point Gauss rule (``full``
    and ``sub`` points), exact for the polynomial slopes of each element."""

    def pr(at):
        return f(a, "dv", at) * f(b, "dv", at) + f(a, "dw", at) * f(b, "dw", at)

    el = (pr(full) @ _WG) * np.diff(nodes)
    before = np.concatenate([[0.0], np.cumsum(el)])
    return before[np.searchsorted(nodes, x0, side="left")] + (x - x0) * (pr(sub) @ _WG)


def _chain_momentum_energy(robot, res):
    """Angular momentum about the world z axis through the origin and energy of a planar
    chain at each output, from Pinocchio's rigid bodies (on the deformed tips) and each
    beam's material points (the axis at ``(x + s − ½∫₀ˣ(v'² + w'²), v, w)`` in ``b``)."""
    from flexlink.engine.augmented import AugmentedModel, TipMap

    aug = AugmentedModel(robot, frames=False)
    data = aug.model.createData()
    xg, wg = np.polynomial.legendre.leggauss(8)
    xg, wg = 0.5 * (xg + 1.0), 0.5 * wg
    H, E = np.zeros(res.t.size), np.zeros(res.t.size)
    for k in range(res.t.size):
        e, ed = {}, {}
        for lk in robot.links:
            if lk.name in aug.carriers:
                r = res.responses[lk.name]
                tm = TipMap(lk.model)
                e[lk.name], ed[lk.name], _, _ = tm.evaluate(r.d[k], r.d_dot[k], r.d_dot[k] * 0)
        qa, va = aug.configuration(res.q[k], e), aug.velocity(res.v[k], ed)
        E[k] = pin.computeKineticEnergy(aug.model, data, qa, va)
        pin.computeCentroidalMomentum(aug.model, data, qa, va)
        hg, c = data.hg, data.com[0]
        H[k] = hg.angular[2] + np.cross(c, hg.linear)[2]
        for lk in robot.links:
            r, m = res.responses[lk.name], lk.model
            nodes = lk.beam.nodes
            # Gauss points of every element, and each one's foreshortening by a Gauss rule
            # on [0, x] (exact for the polynomial slopes)
            h_el = np.diff(nodes)
            full = nodes[:-1, None] + h_el[:, None] * xg  # (n_el, 8)
            x, W = full.ravel(), (h_el[:, None] * wg).ravel()
            x0 = np.repeat(nodes[:-1], xg.size)  # each point's element start
            mass = W * lk.beam.properties.at("rhoA", x)
            if lk.beam.tip_body is not None:  # a point payload at the tip (no offset here)
                x, W = np.append(x, lk.length), np.append(W, 0.0)
                x0 = np.append(x0, lk.length)
                mass = np.append(mass, lk.beam.tip_body.mass)
            sub = x0[:, None] + (x - x0)[:, None] * xg[None, :]  # [element start, x]
            d, dd = r.d[k], r.d_dot[k]
            f = _field(m)
            h = 0.5 * _nested(f, nodes, full, sub, x, x0, d, d)
            hd = _nested(f, nodes, full, sub, x, x0, d, dd)
            R = np.stack([x + f(d, "s", x) - h, f(d, "v", x), f(d, "w", x)])
            Rd = np.stack([f(dd, "s", x) - hd, f(dd, "v", x), f(dd, "w", x)])
            V, w = r.kinematics[k, 0], r.kinematics[k, 1]
            vel = V[:, None] + np.cross(w, R.T).T + Rd  # in b
            M = r.placements[k]
            P, Vw = M[:3, :3] @ R + M[:3, 3:4], M[:3, :3] @ vel
            E[k] += 0.5 * np.sum(mass * (Vw * Vw).sum(axis=0))
            H[k] += np.sum(mass * (P[0] * Vw[1] - P[1] * Vw[0]))
            # elastic: ½ dᵀK_e d and the exact curvature's quartic term
            E[k] += 0.5 * d @ fl.fe.banded.matvec(m.stiffness_stack[0], d)
            EI = lk.beam.properties.at("EI_z", x)
            E[k] += 0.5 * np.sum(W * EI * (f(d, "dv", x) * f(d, "curv_v", x)) ** 2)
    return H, E


def test_a_free_chain_keeps_its_angular_momentum_and_energy():
    # Oracle: conservation. No gravity, no torque, every joint free, the chain released
    # spinning with the elbow turning back (the links at their static deflection under
    # that motion): the total angular momentum about the axis and the energy (computed
    # here from the rigid bodies, by Pinocchio, and each beam's material points) stay
    # constant while the links bend and trade them with the joints. The two-way
    # equations are the Lagrange equations of this energy, so what is left is the
    # implicit midpoint rule's error, O(h²): measured over 0.1 s at h = 50 µs 7.6e-9
    # (mid chain) and 3.4e-9 (two links) of the energy, 8e-10 and 5e-10 of the
    # momentum, 4 times less than at h = 100 µs (asserted > 3.5: second order).
    for name in ("mid_chain", "two_flexible"):
        robot = fl.FlexibleRobot.from_toml(DATA / "robots" / f"{name}.toml")
        robot.model.gravity = pin.Motion.Zero()
        errors = []
        for h in (1e-4, 5e-5):
            start = {"q": np.zeros(2), "v": np.array([3.0, -6.0]), "links": "static"}
            res = fl.simulate_robot(robot, t_end=0.1, dt=h, torques=np.zeros(2), initial=start,
                                    output_every=round(0.01 / h))  # fmt: skip
            H, E = _chain_momentum_energy(robot, res)
            errors.append((np.abs(H - H[0]).max() / abs(H[0]), np.abs(E - E[0]).max() / E[0]))
        bend = np.abs(res.responses[robot.links[0].name].tip("v")).max()
        assert bend > 1e-3 * robot.links[0].length, name  # the link really bends
        (H1, E1), (H2, E2) = errors
        assert H2 < 1e-8 and E2 < 1e-8, (name, errors)
        assert H1 > 3.5 * H2 and E1 > 3.5 * E2, (name, errors)


def test_a_hinge_damper_on_a_link_carrying_the_chain_balances_the_energy():
    # Oracle: the energy balance and the conservation of angular momentum. The mid-chain
    # arm's upper link on a lag hinge (spring 20 N·m/rad, damper 1 N·m·s/rad) at its root,
    # the elbow and forearm riding its deformed tip; no gravity, no torque, every joint
    # free, released spinning as in the free chain's test. The damper is internal: the
    # angular momentum stays constant, and the energy lost is what the damper took,
    # E(0) − E(t) = ∫ c β̇² dt (β the hinge angle; the integral by the trapezoid rule
    # on every step). Measured over 0.1 s: the damper takes 2.5e-3 of the energy; at
    # h = 50 µs the balance holds to 7.2e-9 of the energy (3e-6 of what the damper took:
    # a damper 1 % off would leave 2.5e-5) and the momentum to 8e-10, 4 times less than
    # at h = 100 µs (asserted > 3.5: the midpoint rule's second order).
    import dataclasses
    from types import SimpleNamespace

    base = fl.FlexibleRobot.from_toml(DATA / "robots" / "mid_chain.toml")
    link = base.links[0]
    c = 1.0
    hinge = fl.RootHinge(flap=False, lag=True, lag_spring=20.0, lag_damper=c)
    link = dataclasses.replace(link, model=fl.BeamModel(link.beam, root=hinge))
    robot = fl.FlexibleRobot(base.model, [link, *base.links[1:]], name="hinged_mid_chain")
    robot.model.gravity = pin.Motion.Zero()
    beta = link.model.dofs.index("theta_v", 0)  # the hinge angle's DOF
    errors = []
    for h in (1e-4, 5e-5):
        start = {"q": np.zeros(2), "v": np.array([3.0, -6.0]), "links": "static"}
        res = fl.simulate_robot(robot, t_end=0.1, dt=h, torques=np.zeros(2), initial=start)
        rate = res.responses[link.name].d_dot[:, beta]
        power = c * rate**2
        lost = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(res.t))])
        at = np.linspace(0, res.t.size - 1, 11).round().astype(int)  # 11 outputs, 0.01 s apart
        sample = SimpleNamespace(t=res.t[at], q=res.q[at], v=res.v[at], responses={
            nm: SimpleNamespace(d=r.d[at], d_dot=r.d_dot[at], kinematics=r.kinematics[at],
                                placements=r.placements[at])
            for nm, r in res.responses.items()})  # fmt: skip
        H, E = _chain_momentum_energy(robot, sample)
        assert lost[-1] > 1e-3 * E[0]  # the damper really works
        errors.append((np.abs(H - H[0]).max() / abs(H[0]),
                       np.abs(E + lost[at] - E[0]).max() / E[0]))  # fmt: skip
    assert np.abs(res.responses[link.name].d[:, beta]).max() > 1e-3  # the hinge turns
    (H1, E1), (H2, E2) = errors
    assert H2 < 1e-8 and E2 < 1e-8, errors
    assert H1 > 3.5 * H2 and E1 > 3.5 * E2, errors


@pytest.mark.parametrize("theory", ["euler-bernoulli", "timoshenko"])
def test_a_stiff_spinning_tube_carries_its_rotary_inertia(theory):
    # Oracle: rnea of the rigid model, where the UR5's 1 m tube and its payload are one
    # rigid body with the sections' rotary inertia (ρ(I_y + I_z) about the tube's axis,
    # 6.6e-4 kg·m², and the bending one) and the payload's full inertia. Every joint
    # moves, wrist 3 spinning the tube about its own axis by 3 rad in 1 s. A tube 1e6
    # times stiffer follows quasi-statically: the torques agree to 1e-9 of each joint's
    # own torque scale measured (wrist 3's is the tube's and the payload's spin inertia
    # times its acceleration: before the wrench carried rotary inertia it was 4.4e-2 off
    # on that scale); 1e-6. The stiff modes (ωh ≫ 1) would keep their start-up ringing
    # under the average-acceleration rule, so generalised-α with ρ∞ = 0 removes it.
    robot = _stiff(fl.robots.path("ur5_flexible"), theory=theory)
    q0 = np.array([0.0, -1.2, 1.0, -0.5, 0.4, 0.0])
    q1 = q0 + np.array([0.8, 0.5, -0.6, 0.7, -0.5, 3.0])
    traj = fl.JointTrajectory.point_to_point(robot.model, q0, q1, 1.0)
    res = fl.simulate_robot(robot, traj, t_end=1.0, dt=1e-3, output_every=20,
                            scheme=fl.GeneralizedAlpha(0.0))  # fmt: skip
    scale = np.abs(res.torques_rigid).max(axis=0)
    assert scale[5] > 1e-4  # wrist 3 carries the spin inertia
    np.testing.assert_array_less(np.abs(res.torques - res.torques_rigid).max(axis=0), 1e-6 * scale)


SPIN_URDF = """<?xml version="1.0"?>
<robot name="spin_shaft">
  <link name="base"/>
  <joint name="spin" type="revolute">
    <parent link="base"/><child link="hub"/>
    <axis xyz="1 0 0"/><limit effort="1e6" velocity="1e3" lower="-1e9" upper="1e9"/>
  </joint>
  <link name="hub">
    <inertial><mass value="1.0"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0"
      izz="0.02"/></inertial>
  </link>
  <joint name="mount" type="fixed"><parent link="hub"/><child link="shaft"/></joint>
  <link name="shaft"/>
</robot>
"""


def _two_inertia_frequencies(J1, J2, GJ, rhoJ, L, n=2):
    """The torsional natural frequencies (rad/s) of a uniform shaft between two end
    inertias (hub ``J1``, disc ``J2``), from the wave equation ``GJ θ'' = ρJ θ̈``:
    ``θ = A cos βx + B sin βx`` with ``J1 θ̈(0) = GJ θ'(0)`` and ``J2 θ̈(L) = −GJ θ'(L)``."""
    from scipy.optimize import brentq

    c = np.sqrt(GJ / rhoJ)

    def det(w):
        b = w / c
        M = np.array([[w * w * J1, GJ * b],
                      [w * w * J2 * np.cos(b * L) + GJ * b * np.sin(b * L),
                       w * w * J2 * np.sin(b * L) - GJ * b * np.cos(b * L)]])  # fmt: skip
        return np.linalg.det(M)

    grid = np.linspace(1e-3, 50 * c / L, 200_000)
    g = grid[::50]
    vals = np.array([det(w) for w in g])
    change = np.flatnonzero(vals[:-1] * vals[1:] < 0)
    return np.array([brentq(det, g[i], g[i + 1]) for i in change[:n]])


def test_the_torsion_of_a_flexible_link_reaches_its_parent_joint():
    # Oracle: the two-inertia torsional system: a free spin joint about the link's axis
    # (hub, 0.02 kg·m²), a 0.5 m aluminium shaft (GJ = 1.2e3 N·m², ρJ = 4.3e-5 kg·m) and
    # a 0.05 kg·m² disc at its tip: its first torsional frequency from the wave equation
    # (_two_inertia_frequencies, independent of flexlink), 409.84 rad/s (lumped:
    # √(GJ/L (1/J1 + 1/J2)) = 409.9). A 10 ms torque pulse on the joint sets it
    # ringing; the tip's twist oscillates at that frequency, measured 1.4e-4 low: the
    # midpoint rule's lag (ωh)²/12 = 1.4e-4 at h = 0.1 ms (16 linear torsion elements
    # add (βh)²/12 ≈ 3e-6); asserted 3e-4. The hub's own angle (the joint the shaft's
    # moment reaches) rings with it: its zero crossings, less regular (the shaft's
    # higher modes ride on a small swing), give the frequency to 3.2e-4; asserted 1e-3.
    GJ, rhoJ, L, J1, J2 = 1.2e3, 4.3e-5, 0.5, 0.02, 0.05
    link = dict(name="shaft", frame="shaft", replaces="shaft", n_elements=16,
                table=dict(station=[0.0, L], EA=2e8, EI_y=4e3, EI_z=4e3, rhoA=0.8,
                           rhoI_y=2.15e-5, rhoI_z=2.15e-5, GJ=GJ, rhoJ=rhoJ),
                payload=dict(mass=0.5, inertia=np.diag([J2, 0.03, 0.03]).tolist()))  # fmt: skip
    robot = fl.FlexibleRobot.from_urdf(SPIN_URDF, [link])
    robot.model.gravity = pin.Motion.Zero()
    w_ref = _two_inertia_frequencies(J1, J2, GJ, rhoJ, L)[0]  # the rigid spin (0) has none
    res = fl.simulate_robot(robot, t_end=0.3, dt=1e-4, initial={"q": [0.0], "v": [0.0]},
                            torques=lambda t: np.array([5.0 if t < 0.01 else 0.0]))  # fmt: skip
    t = res.t
    after = t > 0.02
    twist = res.responses["shaft"].tip("phi")[after]
    hub = res.q[after, 0] - np.polyval(np.polyfit(t[after], res.q[after, 0], 1), t[after])
    for name, sig, tol in (("tip twist", twist - twist.mean(), 3e-4), ("hub", hub, 1e-3)):
        # the frequency from the zero crossings (linear interpolation between samples)
        s = np.sign(sig)
        i = np.flatnonzero(s[:-1] * s[1:] < 0)
        tz = t[after][i] - sig[i] * (t[after][i + 1] - t[after][i]) / (sig[i + 1] - sig[i])
        w = np.pi * (len(tz) - 1) / (tz[-1] - tz[0])
        assert w == pytest.approx(w_ref, rel=tol), (name, w, w_ref)


def _planar_variant(edit):
    """The shipped planar arm with its URDF text edited by ``edit(xml) -> xml``."""
    shipped = fl.robots.load("planar_two_link")
    xml = (fl.robots.directory() / "planar_two_link.urdf").read_text()
    spec = dict(shipped.link("forearm").info["spec"])
    return fl.FlexibleRobot.from_urdf(edit(xml), [spec])


FOREARM_INERTIAL = """<link name="forearm">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="0.967"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="0.0516" iyz="0" izz="0.0516"/>
    </inertial>"""


def test_replaces_means_replaces():
    # A URDF written the usual way, with the forearm's real 0.967 kg on the link the beam
    # replaces, and the shipped one with an inertia-free stand-in give the same torques
    # (the same model: round-off, 1e-12 of the torques), and the notes say what was left
    # out. Before, the first carried the forearm twice (shoulder −33.5 against −21.7 N·m).
    real = _planar_variant(lambda x: x.replace('<link name="forearm">', FOREARM_INERTIAL))
    free = fl.robots.load("planar_two_link")
    traj = fl.JointTrajectory.point_to_point(free.model, [0.0, 0.2], [1.0, -0.8], 0.5)
    a = fl.simulate_robot(real, traj, t_end=0.5, dt=1e-3, output_every=50)
    b = fl.simulate_robot(free, traj, t_end=0.5, dt=1e-3, output_every=50)
    assert real.removed == ["forearm"] and free.removed == []
    assert any("left out" in n and "forearm" in n for n in a.notes)
    np.testing.assert_allclose(a.torques, b.torques, rtol=0, atol=1e-12 * np.abs(b.torques).max())


def _no_clamp(xml: str) -> str:
    """The planar arm's URDF with the elbow clamp's inertia taken out: the elbow's only
    body is then the beam."""
    return xml.replace(
        '<mass value="0.3"/>\n      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" '
        'iyz="0" izz="0.002"/>',
        '<mass value="0.0"/>\n      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>',
    )


def _smooth_pd(t, state):
    """Joint PD along a cosine move of the shoulder by 0.5 rad and the elbow by −0.3 rad
    in 1 s (the reference starts where the arm does)."""
    s = min(t, 1.0)
    q_ref = np.array([0.5, -0.3]) * 0.5 * (1.0 - np.cos(np.pi * s))
    v_ref = np.array([0.5, -0.3]) * 0.5 * np.pi * np.sin(np.pi * s)
    return np.array([20.0, 2.0]) * (q_ref - state.q) + np.array([4.0, 0.01]) * (v_ref - state.v)


def test_an_inertia_free_stand_in_runs_two_way():
    # The elbow's only body is the beam (the clamp's inertia taken out of the URDF): the
    # elbow's inertia is the beam's (0.165 kg·m² held rigid), so a torque-driven run at
    # 1 ms goes through with zero torque (before: non-finite at the first step). Over a
    # step only the strip's near-root share answers a torque (5e-5 kg·m² at 1 ms): the
    # run says so, once. Under a held joint PD the mesh's stiff near-root modes, which
    # the midpoint rule keeps undamped, are driven through that small inertia; the run
    # goes through with them damped (ρ∞ = 0.5) or with a motor's armature of 1e-5 kg·m²
    # (1e-4 of the beam's), and the two agree to 1e-3 of the move (measured 5e-4 of it,
    # nearly all from the damping: with the armature, ρ∞ = 0.5 against 1 differs as
    # much).
    robot = _planar_variant(_no_clamp)
    assert robot.model.inertias[2].mass == 0.0
    with pytest.warns(RuntimeWarning, match="'elbow'.*almost no inertia.*armature"):
        rest = fl.simulate_robot(robot, t_end=0.3, dt=1e-3, torques=np.zeros(2))
    assert rest.status == "completed" and np.all(np.isfinite(rest.q))
    assert any("almost no inertia" in n for n in rest.notes)
    with pytest.warns(RuntimeWarning, match="almost no inertia"):
        damped = fl.simulate_robot(robot, t_end=1.5, dt=1e-3, torques=_smooth_pd, rho_inf=0.5)
    robot.model.armature = np.array([0.0, 1e-5])
    motor = fl.simulate_robot(robot, t_end=1.5, dt=1e-3, torques=_smooth_pd)
    assert damped.status == motor.status == "completed"
    np.testing.assert_allclose(damped.q, motor.q, rtol=0, atol=1e-3 * 0.5)


def test_a_joint_that_carries_no_inertia_is_named():
    # A wrist joint after the beam's tip whose body has no mass: the system is singular
    # (no inertia can resist its torque); the error names the joint and the fix.
    wrist = (
        '<joint name="wrist" type="revolute"><axis xyz="0 0 1"/>'
        '<limit effort="10" velocity="10" lower="-3" upper="3"/>'
    )
    robot = _planar_variant(lambda x: x.replace('<joint name="tool_mount" type="fixed">', wrist))
    assert robot.model.nv == 3
    with pytest.raises(fl.SimulationError, match=r"wrist.*carry no inertia.*armature"):
        fl.simulate_robot(robot, t_end=0.01, dt=1e-3, torques=np.zeros(3))
