"""Cost of the Pinocchio adapter: µs per trajectory evaluation, per kinematics call, per step.

In one process, best of several repeats (``timeit``), a UR5 (example-robot-data)
with a quintic point-to-point trajectory over 2 s and the beam mounted on the
flange frame ``tool0`` with a tilted root placement:

* ``JointTrajectory.evaluate`` of the point-to-point, of a cubic spline and of
  a quintic Hermite through its samples every 0.1 s (target ≤ 5 µs);
* ``PinocchioMotion.kinematics`` (target ≤ 15 µs, half a 20-element 3D step);
* steps of ``fl.simulate`` of a 20-element 3D Timoshenko tube driven by the
  PinocchioMotion and by a ``fl.Tabulated`` sampled from it every 1 ms (ω and
  V_O samples, orientation samples from the placements, the model's gravity),
  and the ratio (target: PinocchioMotion adds at most 50 % to the step).

Run:  PYTHONPATH=$PWD python bench/pinocchio_motion.py
"""

from __future__ import annotations

import time
import timeit

import numpy as np
import pinocchio as pin

import flexlink as fl
from flexlink.engine import example_robot_urdf

REPEATS, SWEEP, T_END, DT = 15, 2000, 2.0, 1e-3


def best_us(fn, times) -> float:
    def run():
        for t in times:
            fn(t)

    return 1e6 * min(timeit.repeat(run, number=1, repeat=REPEATS)) / len(times)


def _timed(f) -> float:
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def main() -> None:
    model = pin.buildModelFromUrdf(str(example_robot_urdf("ur5")))
    q0 = np.zeros(6)
    q1 = np.array([0.8, -1.2, 1.5, -0.6, 0.9, 1.1])
    traj = fl.JointTrajectory.point_to_point(model, q0, q1, T_END)
    ts = np.linspace(0.0, T_END, 21)
    Q, V, A = traj.sample(ts)
    cubic = fl.JointTrajectory.from_samples(model, ts, Q)
    quintic = fl.JointTrajectory.from_samples(model, ts, Q, V, A, kind="quintic")
    root = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.2, 0.0), np.array([0.0, 0.0, 0.05]))
    motion = fl.PinocchioMotion(model, "tool0", traj, root)
    times = np.linspace(0.013, T_END - 0.013, SWEEP).tolist()
    rows = [
        ("JointTrajectory.evaluate (point_to_point)", best_us(traj.evaluate, times)),
        ("JointTrajectory.evaluate (cubic, 20 intervals)", best_us(cubic.evaluate, times)),
        ("JointTrajectory.evaluate (quintic, 20 intervals)", best_us(quintic.evaluate, times)),
        ("PinocchioMotion.kinematics", best_us(motion.kinematics, times)),
    ]
    for name, us in rows:
        print(f"{name:50s} {us:8.2f} µs/call")

    tk = np.arange(0.0, T_END + 0.5 * DT, DT)
    kin = [motion.kinematics(t) for t in tk.tolist()]
    tab = fl.Tabulated(
        tk,
        np.array([k[1] for k in kin]),
        velocity=np.array([k[0] for k in kin]),
        orientation=motion.placements(tk)[:, :3, :3],
        gravity=model.gravity.linear,
    )
    print(
        f"{'Tabulated.kinematics (1 ms samples)':50s} {best_us(tab.kinematics, times):8.2f} µs/call"
    )
    beam = fl.Beam.uniform(
        1.0, fl.Material(E=70e9, rho=2700.0, G=26e9), fl.Section.tube(0.05, 0.003),
        n_elements=20, theory="timoshenko",
    )  # fmt: skip
    bm = fl.BeamModel(beam)
    steps = {}
    for name, m in (("Tabulated", tab), ("PinocchioMotion", motion)):
        fl.simulate(bm, m, 0.05, DT)  # warm-up
        best = min(_timed(lambda m=m: fl.simulate(bm, m, T_END, DT)) for _ in range(5))
        steps[name] = best / round(T_END / DT) * 1e6
        print(f"{'step, 20-element 3D Timoshenko, ' + name:50s} {steps[name]:8.2f} µs/step "
              f"({1e6 / steps[name]:,.0f} steps/s)")  # fmt: skip
    ratio = steps["PinocchioMotion"] / steps["Tabulated"]
    print(f"{'ratio step PinocchioMotion / Tabulated':50s} {ratio:8.2f}  (target <= 1.5)")
    d = np.abs(fl.simulate(bm, motion, T_END, DT).d - fl.simulate(bm, tab, T_END, DT).d).max()
    print(f"{'agreement: max |d(Pinocchio) - d(Tabulated)|':50s} {d:8.2e} m or rad")


if __name__ == "__main__":
    main()
