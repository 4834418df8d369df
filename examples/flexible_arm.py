"""A planar two-link arm with a flexible forearm, moving point to point.

The shipped robot ``planar_two_link``: a rigid 0.5 m upper arm and a 0.8 m
aluminium forearm strip (4 × 20 mm, bending in the plane of motion about its
weak axis) carrying a 0.2 kg payload. Both joints move from rest to rest
along a minimum-jerk (quintic) profile in 0.8 s, then hold. Pinocchio
computes the forearm root's motion; flexlink integrates the forearm. The
figure shows what a designer reads off such a run: the in-plane tip
deflection during the move and the residual vibration after it (the
forearm's first in-plane mode, unforced once the arm stops), the root
bending stress, and the joint torques with the forearm flexible against
those with it rigid (their difference is the torque of the forearm's
elastic root wrench).

Run:  python examples/flexible_arm.py [--quick] [--out DIR] [--viz [live|html]]
Writes ``flexible_arm.png``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import flexlink as fl

Q0, Q1, MOVE = [0.0, 0.3], [1.2, -0.6], 0.8


def compute(dt: float = 5e-4, t_end: float = 2.0) -> dict:
    """Run the move; returns the result and the figures of merit."""
    robot = fl.robots.load("planar_two_link")
    traj = fl.JointTrajectory.point_to_point(robot.model, Q0, Q1, MOVE, profile="quintic")
    res = fl.simulate_robot(robot, traj, t_end=t_end, dt=dt, output_every=4)
    r = res.responses["forearm"]
    after = r.t >= MOVE
    at_rest = fl.modes(r.model, n=3)  # the forearm's first in-plane (v) mode
    in_plane = at_rest.omega[np.argmax(np.abs(at_rest.shapes[:, r.model.dofs.tip("v")]))]
    stress = r.stress(x=[0.0], r_v=0.002, r_w=0.0).bending_v[:, 0]
    return {
        "result": res,
        "peak_tip_mm": 1e3 * np.abs(r.tip("v")).max(),
        "residual_tip_mm": 1e3 * np.abs(r.tip("v")[after]).max(),
        "mode_hz": in_plane / (2 * math.pi),
        "root_stress_mpa": 1e-6 * np.abs(stress).max(),
        "stress": stress,
    }


def plot(out: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = out["result"]
    r = res.responses["forearm"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    ax = axes[0, 0]
    ax.plot(r.t, 1e3 * r.tip("v"))
    ax.axvline(MOVE, color="k", lw=0.6, ls=":")
    ax.set_title("forearm tip deflection in the plane of motion")
    ax.set_ylabel("v (mm)")
    ax = axes[0, 1]
    ax.plot(r.t, 1e-6 * out["stress"])
    ax.set_title("root bending stress (outer fibre)")
    ax.set_ylabel("σ (MPa)")
    for j, name in enumerate(("shoulder", "elbow")):
        ax = axes[1, j]
        ax.plot(res.t, res.torques[:, j], label="flexible forearm")
        ax.plot(res.t, res.torques_rigid[:, j], "--", label="rigid forearm")
        ax.set_title(f"{name} torque")
        ax.set_ylabel("τ (N·m)")
        ax.legend(fontsize=8)
    for ax in axes.ravel():
        ax.set_xlabel("t (s)")
    fig.suptitle(
        f"planar two-link arm, flexible forearm: peak {out['peak_tip_mm']:.1f} mm, "
        f"residual {out['residual_tip_mm']:.1f} mm at {out['mode_hz']:.2f} Hz"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes (CI)")
    here = Path(__file__).resolve().parent
    parser.add_argument("--out", type=Path, default=here / "output", help="PNG directory")
    parser.add_argument(
        "--viz",
        nargs="?",
        const="live",
        choices=("live", "html"),
        help="show the run in the meshcat viewer (live), or write flexible_arm.html (html)",
    )
    args = parser.parse_args()
    out = compute(dt=2e-3, t_end=1.6) if args.quick else compute()
    print("planar two-link arm, flexible forearm, point to point in 0.8 s")
    print(f"  peak in-plane tip deflection   {out['peak_tip_mm']:8.2f} mm")
    print(f"  residual vibration after 0.8 s {out['residual_tip_mm']:8.2f} mm "
          f"(first in-plane mode {out['mode_hz']:.2f} Hz)")  # fmt: skip
    print(f"  peak root bending stress       {out['root_stress_mpa']:8.2f} MPa")
    res = out["result"]
    for j, name in enumerate(("shoulder", "elbow")):
        print(
            f"  {name:8s} torque: peak {np.abs(res.torques[:, j]).max():7.3f} N·m flexible, "
            f"{np.abs(res.torques_rigid[:, j]).max():7.3f} N·m rigid"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    png = args.out / "flexible_arm.png"
    plot(out, png)
    print(f"wrote {png}")
    if args.viz:
        from flexlink.viewer import present

        present(out["result"], args.viz, args.out / "flexible_arm.html", scale=3.0)


if __name__ == "__main__":
    main()
