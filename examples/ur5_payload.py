"""A UR5 swinging a long flexible tube with a payload at its tool flange.

The shipped robot ``ur5_flexible``: a UR5 arm (from the ``example-robot-data``
package) with a 1 m aluminium tube (50 mm, 3 mm wall, Timoshenko) on its tool
flange and a 0.5 kg payload at the tube's far end. The arm swings its base
and shoulder through a quintic point-to-point move in 1 s and holds. The
tube starts in its static sag and is driven by the flange's full 3D motion
(Pinocchio's frame velocity and classical acceleration, gravity turning with
the flange). The figure shows the tip deflection in the tube's two bending
planes, the payload's path in the world against the rigid tube's, and the
shoulder and elbow torques flexible vs rigid.

Run:  python examples/ur5_payload.py [--quick] [--out DIR] [--viz [live|html]]
Writes ``ur5_payload.png``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import flexlink as fl

Q0 = np.array([0.0, -1.2, 1.4, -0.2, 1.57, 0.0])
Q1 = np.array([1.6, -0.5, 0.6, -0.2, 1.57, 0.0])
MOVE = 1.0


def compute(dt: float = 1e-3, t_end: float = 2.5, n_elements: int | None = None) -> dict:
    robot = fl.robots.load("ur5_flexible")
    traj = fl.JointTrajectory.point_to_point(robot.model, Q0, Q1, MOVE, profile="quintic")
    res = fl.simulate_robot(robot, traj, t_end=t_end, dt=dt, output_every=5)
    r = res.responses["tube"]
    oMb = res.root_placements("tube")
    L = robot.link("tube").length
    rigid_tip = oMb[:, :3, 3] + oMb[:, :3, 0] * L
    tip = oMb[:, :3, 3] + np.einsum(
        "kij,kj->ki", oMb[:, :3, :3], np.column_stack([L + r.tip("s"), r.tip("v"), r.tip("w")])
    )
    gap = np.linalg.norm(tip - rigid_tip, axis=1)
    return {"result": res, "tip": tip, "rigid_tip": rigid_tip, "gap": gap}


def plot(out: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = out["result"]
    r = res.responses["tube"]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    axes[0].plot(r.t, 1e3 * r.tip("v"), label="v (tube y)")
    axes[0].plot(r.t, 1e3 * r.tip("w"), label="w (tube z)")
    axes[0].axvline(MOVE, color="k", lw=0.6, ls=":")
    axes[0].set_title("tube tip deflection")
    axes[0].set_ylabel("mm")
    axes[0].set_xlabel("t (s)")
    axes[0].legend(fontsize=8)
    axes[1].plot(out["rigid_tip"][:, 0], out["rigid_tip"][:, 1], "--", label="rigid tube")
    axes[1].plot(out["tip"][:, 0], out["tip"][:, 1], label="flexible tube")
    axes[1].set_aspect("equal")
    axes[1].set_title("payload path, top view (m)")
    axes[1].legend(fontsize=8)
    for j, name in ((1, "shoulder lift"), (2, "elbow")):
        axes[2].plot(res.t, res.torques[:, j], label=f"{name}, flexible")
        axes[2].plot(res.t, res.torques_rigid[:, j], "--", label=f"{name}, rigid")
    axes[2].set_title("joint torques")
    axes[2].set_ylabel("N·m")
    axes[2].set_xlabel("t (s)")
    axes[2].legend(fontsize=7)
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
        help="show the run in the meshcat viewer (live), or write ur5_payload.html (html)",
    )
    args = parser.parse_args()
    out = compute(dt=4e-3, t_end=2.0) if args.quick else compute()
    res = out["result"]
    r = res.responses["tube"]
    after = r.t >= MOVE
    print("UR5 with a 1 m flexible tube and a 0.5 kg payload, quintic swing in 1.0 s")
    sag = 1e3 * np.hypot(r.tip("v")[0], r.tip("w")[0])
    print(f"  static sag of the tip at rest   {sag:7.2f} mm")
    print(f"  payload off the rigid path, max {1e3 * out['gap'].max():7.2f} mm")
    print(f"  residual after the move, max    {1e3 * out['gap'][after].max():7.2f} mm")
    for j, name in ((1, "shoulder lift"), (2, "elbow")):
        print(
            f"  {name:13s} torque peak {np.abs(res.torques[:, j]).max():7.2f} N·m flexible, "
            f"{np.abs(res.torques_rigid[:, j]).max():7.2f} N·m rigid"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    png = args.out / "ur5_payload.png"
    plot(out, png)
    print(f"wrote {png}")
    if args.viz:
        from flexlink.viewer import present

        present(out["result"], args.viz, args.out / "ur5_payload.html", scale=20.0)


if __name__ == "__main__":
    main()
