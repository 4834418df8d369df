"""The Kane and 3D benches (or, with ``--cases coupled``, the two-way arm runs), this work
tree against another git revision, back to back.

Each revision is checked out into a temporary git worktree; its cases run
in a fresh interpreter per revision and repetition, alternating between the
two, and the best of the repetitions is kept (the machine is shared, so the
minimum is the figure that repeats). Only API both revisions have is used.

Run:  python bench/compare_revisions.py [--base REV] [--repeat 5] [--cases beam|coupled]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASES = r"""
import json, math, sys, time
import flexlink as fl

class Wobble(fl.Motion):
    def kinematics(self, t):
        s1, c1 = math.sin(1.1 * t), math.cos(1.1 * t)
        s2, c2 = math.sin(0.7 * t), math.cos(0.7 * t)
        w = (0.4 * s1, 0.3 * c2, 1.0 + 0.2 * s2)
        al = (0.44 * c1, -0.21 * s2, 0.14 * c2)
        acc = (0.5 * s2 - 0.2, 0.3 * c1, -9.81 + 0.1 * s1)
        return ((0.0, 0.0, 0.0), w, acc, al, (0.0, 0.0, 0.0))

def kane(n):
    beam = fl.Beam.from_table([0.0, 10.0], EA=2.8e7, EI_y=1.4e4, EI_z=1.4e4, rhoA=1.2,
                              rhoI_y=0.0, rhoI_z=0.0, n_elements=n)
    return fl.BeamModel(beam)

def timo(n, L=2.0):
    mat = fl.Material(E=70e9, rho=3000.0, G=27e9)
    sec = fl.Section(A=4e-4, Iy=2e-7, Iz=4e-7, shear_factor=5 / 6)
    return fl.BeamModel(fl.Beam.uniform(L, mat, sec, n_elements=n, theory="timoshenko"))

spin = fl.SpinUp(axis=[0, 0, 1], omega_final=6.0, ramp_time=15.0)
cases = {
    "Kane spin-up, 16 el, dt 1e-3, 20 s": (kane(16), spin, 20.0, 1e-3, {}),
    "Kane spin-up, 16 el, dt 1e-2, 20 s": (kane(16), spin, 20.0, 1e-2, {}),
    "3D Timoshenko, 20 el, general motion": (timo(20), Wobble(), 2.0, 1e-4, {"output_every": 100}),
    "3D Timoshenko, 100 el, general motion": (
        timo(100), Wobble(), 0.5, 1e-4, {"output_every": 100}
    ),
    "README quick start (20 el, 20 s)": (timo(20, 10.0), spin, 20.0, 1e-3, {}),
}
out = {}
for name, (model, motion, t_end, dt, kw) in cases.items():
    fl.simulate(model, motion, 10 * dt, dt, **kw)  # warm the caches
    t0 = time.perf_counter()
    r = fl.simulate(model, motion, t_end, dt, **kw)
    wall = time.perf_counter() - t0
    out[name] = (r.info["steps"] / wall, float(r.d[-1, -2]))
print(json.dumps(out))
"""


COUPLED = r"""
import json, sys, time
sys.path.insert(0, BENCH)  # this tree's bench/coupled.py, on the revision's flexlink
import flexlink as fl
from coupled import _arm, _tau, panda_case

panda, traj, ctrl, free = panda_case()
arm = _arm(10)
tau = _tau
cases = {
    "planar arm two-way, 10 el, dt 1 ms, 1 s": (
        lambda: fl.simulate_robot(arm, t_end=1.0, dt=1e-3, torques=tau), 1000, "forearm"),
    "Panda two-way, computed torque, 0.5 s": (
        lambda: fl.simulate_robot(panda, traj, t_end=0.5, dt=1e-3, torques=ctrl, free=free),
        500, "link4"),
    "Panda one-way, the same move, 0.5 s": (
        lambda: fl.simulate_robot(panda, traj, t_end=0.5, dt=1e-3), 500, "link4"),
}
out = {}
for name, (run, steps, link) in cases.items():
    run()  # warm the caches (and compile)
    t0 = time.perf_counter()
    r = run()
    wall = time.perf_counter() - t0
    out[name] = (steps / wall, float(r.responses[link].d[-1, -2]))
print(json.dumps(out))
"""


def _run(tree: Path, cases: str = CASES) -> dict:
    cases = cases.replace("BENCH", repr(str(ROOT / "bench")), 1)
    env = {"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"}  # default threading: no OMP_*
    done = subprocess.run(
        [sys.executable, "-c", cases], capture_output=True, text=True, env=env, cwd=tree
    )
    if done.returncode != 0:
        raise SystemExit(f"bench failed in {tree}:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="HEAD", help="git revision to compare against")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--cases", choices=("beam", "coupled"), default="beam")
    args = parser.parse_args()
    cases = COUPLED if args.cases == "coupled" else CASES
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(
            ["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(base), args.base],
            check=True,
        )
        try:
            best: dict[str, dict[str, tuple]] = {"before": {}, "after": {}}
            for _ in range(args.repeat):
                for label, tree in (("before", base), ("after", ROOT)):
                    for name, (rate, tip) in _run(tree, cases).items():
                        old = best[label].get(name)
                        if old is None or rate > old[0]:
                            best[label][name] = (rate, tip)
        finally:
            subprocess.run(
                ["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], check=True
            )
    print(f"steps/s, best of {args.repeat}, before = {args.base}, after = this work tree")
    print(f"{'case':40s} {'before':>10s} {'after':>10s} {'after/before':>13s} {'tip diff':>9s}")
    for name, (rate_b, tip_b) in best["before"].items():
        rate_a, tip_a = best["after"][name]
        diff = abs(tip_a - tip_b) / max(abs(tip_b), 1e-300)  # relative, the last output's
        print(f"{name:40s} {rate_b:10,.0f} {rate_a:10,.0f} {rate_a / rate_b:13.3f} {diff:9.1e}")


if __name__ == "__main__":
    main()
