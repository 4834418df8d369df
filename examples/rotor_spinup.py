"""A three-blade rotor spinning up: the blades' flap and lag response on a coned hub.

The shipped robot ``rotor3``: three 8 m blades (Timoshenko) at 120° on a
horizontal-axis hub of radius 0.6 m, coned 2.5° and pitched 5°. The hub
joint follows the Kane–Yoo spin-up profile to 30 rpm in 20 s and holds,
under gravity. Each
blade is driven by its own root motion (Pinocchio: the hub's rotation seen
at a coned, pitched root). Gravity makes the blades' loads depend on where
they are in their turn, so the three blades respond alike but out of
phase; the centrifugal stiffening shows in the flap deflection settling as
the speed rises. The figure shows flap (w) and lag (v) at each blade's tip
and the root flap moment of blade 1.

Run:  python examples/rotor_spinup.py [--quick] [--out DIR] [--viz [live|html]]
Writes ``rotor_spinup.png``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np

import flexlink as fl

RPM, RAMP = 30.0, 20.0


def compute(dt: float = 2e-3, t_end: float = 30.0, step: float = 1e-2) -> dict:
    robot = fl.robots.load("rotor3")
    spin = fl.SpinUp([0, 0, 1], omega_final=RPM * math.pi / 30.0, ramp_time=RAMP)
    t = np.arange(0.0, t_end + 1e-9, step)
    angle = np.array([spin.speed(x)[2] for x in t])[:, None]
    traj = fl.JointTrajectory.from_samples(robot.model, t, angle)
    res = fl.simulate_robot(robot, traj, t_end=t_end, dt=dt, output_every=10)
    return {"result": res}


def plot(out: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = out["result"]
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for name, r in res.responses.items():
        axes[0].plot(r.t, 1e3 * r.tip("w"), label=name)
        axes[1].plot(r.t, 1e3 * r.tip("v"), label=name)
    axes[0].set_title("flap (w) at the tip")
    axes[1].set_title("lag (v) at the tip")
    for ax in axes[:2]:
        ax.set_ylabel("mm")
        ax.set_xlabel("t (s)")
        ax.legend(fontsize=8)
    m = res.wrenches["blade1"]
    axes[2].plot(res.t, m[:, 4] * 1e-3, label="flap moment (about b-y)")
    axes[2].plot(res.t, m[:, 5] * 1e-3, label="lag moment (about b-z)")
    axes[2].set_title("blade 1 root moments")
    axes[2].set_ylabel("kN·m")
    axes[2].set_xlabel("t (s)")
    axes[2].legend(fontsize=8)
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
        help="show the run in the meshcat viewer (live), or write rotor_spinup.html (html)",
    )
    args = parser.parse_args()
    out = compute(dt=1e-2, t_end=25.0, step=5e-2) if args.quick else compute()
    res = out["result"]
    print(f"three-blade rotor spinning up to {RPM:g} rpm in {RAMP:g} s (coned 2.5°, pitch 5°)")
    for name, r in res.responses.items():
        print(
            f"  {name}: flap at the tip {1e3 * r.tip('w')[0]:7.2f} mm at rest, "
            f"{1e3 * r.tip('w')[-1]:7.2f} mm at speed; lag {1e3 * r.tip('v')[-1]:7.2f} mm"
        )
    args.out.mkdir(parents=True, exist_ok=True)
    png = args.out / "rotor_spinup.png"
    plot(out, png)
    print(f"wrote {png}")
    if args.viz:
        from flexlink.viewer import present

        present(out["result"], args.viz, args.out / "rotor_spinup.html", scale=5.0)


if __name__ == "__main__":
    main()
