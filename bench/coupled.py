"""Two-way coupling: steps/s of a torque-driven two-link arm with a flexible forearm.

The shipped ``planar_two_link`` robot with its forearm at 10 elements, driven by
joint torques (every joint free, two-way coupled), beside the one-way run of the
same arm along the trajectory the coupled run produced (prescribed motion), in
one process. The issue's target is at least 5,000 steps/s for the coupled run.
Each run is timed three times and the best kept (the machine's other load
shows as spread); the coupled step's residual evaluations per step are
printed beside it.

Run:  python bench/coupled.py
"""

from __future__ import annotations

import math
import time

import numpy as np

import flexlink as fl


def main() -> None:
    robot = fl.robots.load("planar_two_link")
    spec = dict(robot.link("forearm").info["spec"])
    spec["n_elements"] = 10
    robot = fl.FlexibleRobot.from_urdf(
        fl.robots.directory() / "planar_two_link.urdf", [spec], name="planar_two_link"
    )

    def tau(t):
        return np.array([0.6 * np.sin(2.0 * t), 0.15 * np.cos(3.0 * t)])

    t_end, dt = 1.0, 1e-3
    fl.simulate_robot(robot, t_end=0.02, dt=dt, torques=tau)  # warm the caches
    from flexlink.engine import coupled

    counts, jacobians = [], []
    solve = coupled._Stepper.solve

    def counting(self, *args, **kwargs):
        out = solve(self, *args, **kwargs)
        counts.append(self.iterations)
        jacobians.append(self.jacobians)
        return out

    wall = math.inf
    for _ in range(3):
        counts.clear()
        jacobians.clear()
        coupled._Stepper.solve = counting
        try:
            t0 = time.perf_counter()
            res = fl.simulate_robot(robot, t_end=t_end, dt=dt, torques=tau)
            wall = min(wall, time.perf_counter() - t0)
        finally:
            coupled._Stepper.solve = solve
    steps = round(t_end / dt)
    traj = fl.JointTrajectory.from_samples(robot.model, res.t, res.q, kind="cubic")
    wall_1 = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        fl.simulate_robot(robot, traj, t_end=t_end, dt=dt)
        wall_1 = min(wall_1, time.perf_counter() - t0)
    print("planar two-link arm, 10-element flexible forearm, dt = 1 ms, 1 s")
    print(f"  two-way coupled, torque-driven  {steps / wall:10,.0f} steps/s  (target >= 5,000; "
          f"{np.mean(counts[1:]):.2f} residuals and {jacobians[-1] / len(jacobians):.2f} "
          "Jacobians per step)")  # fmt: skip
    print(f"  one-way, prescribed motion      {steps / wall_1:10,.0f} steps/s  "
          f"(coupled / one-way = {wall_1 / wall:.2f})")  # fmt: skip
    try:
        import exudyn

        print(
            f"  Exudyn {exudyn.__version__} is installed; no comparison is printed: the same arm "
            "in Exudyn (rigid bodies + an ANCFCable2D forearm) does not run yet, its cable's "
            "clamp to the turning elbow body (ObjectJointGeneric, or Revolute2D + Prismatic2D, "
            "on the cable's rigid marker) does not solve"
        )
    except ImportError:
        print("  Exudyn not installed (pip install '.[bench]') : no comparison printed")


if __name__ == "__main__":
    main()
