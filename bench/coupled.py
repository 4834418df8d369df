"""Two-way coupling: steps/s of a torque-driven planar arm and a 3D arm with flexible links.

The shipped ``planar_two_link`` robot with its forearm at 10 elements, driven by
joint torques (every joint free, two-way coupled), beside the one-way run of the
same arm along the trajectory the coupled run produced (prescribed motion), in
one process. The issue's target is at least 5,000 steps/s for the coupled run.
Then the 3D arm: the shipped Panda whose link 4 is a flexible tube carrying the
wrist and hand, under computed-torque control, beside its one-way run (targets:
3,000 steps/s, and at least 0.3 of the one-way rate).
Each run is timed three times and the best kept (the machine's other load
shows as spread); the coupled step's residual evaluations per step are
printed beside it. When Exudyn is installed the same arm (without gravity,
which Exudyn's 2D model cannot sag out of plane) runs in both codes against a
converged flexlink reference (40 elements, 0.1 ms), with each run's rate
and its errors in the elbow angle and the tip deflection at t = 1 s.

Run:  python bench/coupled.py
"""

from __future__ import annotations

import math
import time

import numpy as np

import flexlink as fl


def _arm(n_el: int):
    """The shipped planar arm with its forearm at ``n_el`` elements."""
    robot = fl.robots.load("planar_two_link")
    spec = dict(robot.link("forearm").info["spec"])
    spec["n_elements"] = n_el
    return fl.FlexibleRobot.from_urdf(
        fl.robots.directory() / "planar_two_link.urdf", [spec], name="planar_two_link"
    )


def _tau(t):
    return np.array([0.6 * math.sin(2.0 * t), 0.15 * math.cos(3.0 * t)])


def _counted(run):
    """``(wall, result, (residuals, jacobians, refreshes))``: one timed ``run()`` of a
    coupled simulation, with its Newton work per step (the residuals' mean leaves out
    the first step, the set-up's)."""
    from flexlink.engine import coupled_kernel as coupled

    solve, seen = coupled.CoupledKernel.solve, []

    def counting(self, *args, **kwargs):
        out = solve(self, *args, **kwargs)
        seen.append((self.iterations, self.jacobians, self.refreshes))
        return out

    coupled.CoupledKernel.solve = counting
    try:
        t0 = time.perf_counter()
        result = run()
        wall = time.perf_counter() - t0
    finally:
        coupled.CoupledKernel.solve = solve
    n = len(seen)
    return wall, result, (np.mean([s[0] for s in seen[1:]]), seen[-1][1] / n, seen[-1][2] / n)


def main() -> None:
    robot, tau = _arm(10), _tau
    t_end, dt = 1.0, 1e-3
    fl.simulate_robot(robot, t_end=0.02, dt=dt, torques=tau)  # warm the caches
    wall = math.inf
    for _ in range(3):
        w, res, (residuals, jacobians, refreshes) = _counted(
            lambda: fl.simulate_robot(robot, t_end=t_end, dt=dt, torques=tau)
        )
        wall = min(wall, w)
    steps = round(t_end / dt)
    traj = fl.JointTrajectory.from_samples(robot.model, res.t, res.q, kind="cubic")
    wall_1 = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        fl.simulate_robot(robot, traj, t_end=t_end, dt=dt)
        wall_1 = min(wall_1, time.perf_counter() - t0)
    print("planar two-link arm, 10-element flexible forearm, dt = 1 ms, 1 s")
    print(f"  two-way coupled, torque-driven  {steps / wall:10,.0f} steps/s  (target >= 5,000; "
          f"{residuals:.2f} residuals, {jacobians:.3f} Jacobians and {refreshes:.3f} "
          "refreshes per step)")  # fmt: skip
    print(f"  one-way, prescribed motion      {steps / wall_1:10,.0f} steps/s  "
          f"(coupled / one-way = {wall_1 / wall:.2f})")  # fmt: skip
    arm_3d()
    try:
        import exudyn  # noqa: F401
    except ImportError:
        print("  Exudyn not installed (pip install '.[bench]') : no comparison printed")
        return
    exudyn_comparison()


def panda_case():
    """``(robot, traj, ctrl, free)``: the shipped Panda with its flexible link 4, a quintic
    move of 0.8 s and a computed-torque controller of its seven arm joints (the fingers
    follow the trajectory). Also what ``compare_revisions.py --cases coupled`` runs."""
    import pinocchio as pin

    from flexlink.engine.rigid import rigid_model

    robot = fl.robots.load("panda_flexible")
    q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.8, 0.02, 0.02])
    q1 = np.array([0.8, 0.2, 0.0, -1.4, 0.0, 1.9, 0.8, 0.02, 0.02])
    traj = fl.JointTrajectory.point_to_point(robot.model, q0, q1, 0.8, profile="quintic")
    rigid = rigid_model(robot)
    data = rigid.createData()
    kp = np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0, 0.0, 0.0])
    kd = np.array([50.0, 50.0, 50.0, 20.0, 20.0, 20.0, 10.0, 0.0, 0.0])

    def ctrl(t, state):
        qd, vd, ad = traj(t)
        feedforward = np.array(pin.rnea(rigid, data, qd, vd, ad))
        return feedforward + kp * (qd - state.q) + kd * (vd - state.v)

    free = [f"panda_joint{k}" for k in range(1, 8)]
    return robot, traj, ctrl, free


def arm_3d(t_end: float = 0.5, dt: float = 1e-3) -> None:
    """The 3D arm (:func:`panda_case`) two way under computed-torque control, and the
    one-way run of the same move, in this process; best of three each."""
    robot, traj, ctrl, free = panda_case()
    wall_2 = wall_1 = math.inf
    for _ in range(3):
        w, _, (residuals, jacobians, refreshes) = _counted(
            lambda: fl.simulate_robot(robot, traj, t_end=t_end, dt=dt, torques=ctrl, free=free)
        )
        wall_2 = min(wall_2, w)
        t0 = time.perf_counter()
        fl.simulate_robot(robot, traj, t_end=t_end, dt=dt)
        wall_1 = min(wall_1, time.perf_counter() - t0)
    steps = round(t_end / dt)
    n_el = robot.link("link4").beam.n_elements
    print(f"Panda, flexible link 4 ({n_el} Timoshenko elements) carrying its wrist and hand, "
          f"dt = 1 ms, {t_end:g} s")  # fmt: skip
    print(f"  two-way, computed-torque control {steps / wall_2:9,.0f} steps/s  (target >= 3,000; "
          f"{residuals:.2f} residuals, {jacobians:.3f} Jacobians and {refreshes:.3f} "
          "refreshes per step)")  # fmt: skip
    print(f"  one-way, the same move           {steps / wall_1:9,.0f} steps/s  "
          f"(two-way / one-way = {wall_1 / wall_2:.2f}; target >= 0.3)")  # fmt: skip


# ---------------------------------------------------------------- Exudyn
ARM = dict(L1=0.5, L2=0.8, E=70e9, b=0.004, h=0.02, rho=2700.0, G=26e9)


def exudyn_arm(n_el: int, dt: float, t_end: float = 1.0):
    """The arm in Exudyn: rigid upper arm, the forearm as ObjectBeamGeometricallyExact2D
    elements whose root node carries the elbow clamp (0.3 kg, 0.002 kg m²) and whose tip
    node the payload (0.2 kg, 2e-5 kg m²); no gravity. Returns (wall s, q1, q2, tip v)."""
    import exudyn as exu
    from exudyn.itemInterface import (
        LoadCoordinate,
        MarkerBodyPosition,
        MarkerNodeCoordinate,
        NodeRigidBody2D,
        ObjectBeamGeometricallyExact2D,
        ObjectGround,
        ObjectJointRevolute2D,
        ObjectRigidBody2D,
    )

    a = ARM
    area, Iz = a["b"] * a["h"], a["h"] * a["b"] ** 3 / 12
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddObject(ObjectGround(referencePosition=[0, 0, 0]))
    m_g = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0, 0, 0]))
    n_ua = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0.25, 0, 0]))
    b_ua = mbs.AddObject(ObjectRigidBody2D(nodeNumber=n_ua, mass=4.0, inertia=0.085))
    m_sh = mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_ua, localPosition=[-0.25, 0, 0]))
    m_el = mbs.AddMarker(MarkerBodyPosition(bodyNumber=b_ua, localPosition=[0.25, 0, 0]))
    mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[m_g, m_sh]))
    xs = a["L1"] + np.linspace(0.0, a["L2"], n_el + 1)
    nodes = [mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[x, 0, 0])) for x in xs]
    root = mbs.AddObject(ObjectRigidBody2D(nodeNumber=nodes[0], mass=0.3, inertia=0.002))
    mbs.AddObject(ObjectRigidBody2D(nodeNumber=nodes[-1], mass=0.2, inertia=2e-5))
    for i in range(n_el):
        mbs.AddObject(ObjectBeamGeometricallyExact2D(
            nodeNumbers=[nodes[i], nodes[i + 1]], length=a["L2"] / n_el,
            massPerLength=a["rho"] * area, crossSectionInertia=a["rho"] * Iz,
            bendingStiffness=a["E"] * Iz, axialStiffness=a["E"] * area,
            shearStiffness=a["G"] * area * 5 / 6,
        ))  # fmt: skip
    m_root = mbs.AddMarker(MarkerBodyPosition(bodyNumber=root, localPosition=[0, 0, 0]))
    mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[m_el, m_root]))
    c_ua = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ua, coordinate=2))
    c_rt = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=2))
    mbs.AddLoad(
        LoadCoordinate(
            markerNumber=c_ua, load=0, loadUserFunction=lambda m, t, load: _tau(t)[0] - _tau(t)[1]
        )
    )
    mbs.AddLoad(LoadCoordinate(markerNumber=c_rt, load=0,
                               loadUserFunction=lambda m, t, load: _tau(t)[1]))  # fmt: skip
    mbs.Assemble()
    ss = exu.SimulationSettings()
    ss.timeIntegration.numberOfSteps = round(t_end / dt)
    ss.timeIntegration.endTime = t_end
    ss.timeIntegration.generalizedAlpha.spectralRadius = 1.0
    ss.timeIntegration.verboseMode = 0
    ss.solutionSettings.writeSolutionToFile = False
    t0 = time.perf_counter()
    mbs.SolveDynamic(ss)
    wall = time.perf_counter() - t0
    out = exu.OutputVariableType
    q1 = mbs.GetNodeOutput(n_ua, out.Coordinates)[2]
    qr = mbs.GetNodeOutput(nodes[0], out.Coordinates)[2]
    rel = np.array(mbs.GetNodeOutput(nodes[-1], out.Position)[:2]) - np.array(
        mbs.GetNodeOutput(nodes[0], out.Position)[:2]
    )
    v_tip = -math.sin(qr) * rel[0] + math.cos(qr) * rel[1]  # along b's y
    return wall, q1, qr - q1, v_tip


def flexlink_arm(n_el: int, dt: float, t_end: float = 1.0):
    """The same arm in flexlink without gravity: (wall s, q1, q2, tip v)."""
    robot = _arm(n_el)
    robot.model.gravity.linear[:] = 0.0
    t0 = time.perf_counter()
    res = fl.simulate_robot(robot, t_end=t_end, dt=dt, torques=_tau)
    wall = time.perf_counter() - t0
    r = res.responses["forearm"]
    return wall, res.q[-1, 0], res.q[-1, 1], r.d[-1][r.model.dofs.tip("v")]


def exudyn_comparison() -> None:
    import exudyn

    print(
        "  the same arm without gravity, 1 s, against a converged reference (flexlink, 40 "
        "elements, dt = 0.1 ms);"
    )
    print(f"  Exudyn {exudyn.__version__}: ObjectBeamGeometricallyExact2D elements")
    ref = flexlink_arm(40, 1e-4)
    print(f"    reference: elbow {ref[2]:.6f} rad, tip deflection {1e3 * ref[3]:.4f} mm")
    rows = [("flexlink", flexlink_arm, 10, 1e-3), ("flexlink", flexlink_arm, 10, 2.5e-4),
            ("Exudyn", exudyn_arm, 10, 1e-3), ("Exudyn", exudyn_arm, 10, 2.5e-4),
            ("Exudyn", exudyn_arm, 20, 1e-3)]  # fmt: skip
    for name, run, n, dt in rows:
        try:
            wall, _, q2, v = run(n, dt)
        except Exception as exc:  # Exudyn's Newton may not converge
            print(f"    {name:8} {n} el., dt = {dt * 1e3:g} ms: failed ({type(exc).__name__})")
            continue
        rate = round(1.0 / dt) / wall
        print(
            f"    {name:8} {n} el., dt = {dt * 1e3:g} ms: {rate:9,.0f} steps/s, "
            f"elbow error {abs(q2 / ref[2] - 1):.1e}, tip error {abs(v / ref[3] - 1):.1e}"
        )
    print(
        "  Exudyn's 2D beam element is linear (its clamped forearm's lag 2 is 2.1 % high at 10\n"
        "  elements, 0.12 % at 40, against flexlink's cubic elements' 2e-5), so at flexlink's\n"
        "  tip accuracy it needs about twice the elements, where its Newton iterations converge\n"
        "  slowly on this slender strip (EA L²/EI = 5e5) or not at all (40 elements)."
    )


if __name__ == "__main__":
    main()
