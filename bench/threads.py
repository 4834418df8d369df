"""BLAS threads: flexlink's hot loops at their single-thread speed, whatever the environment.

Times a 100-element ``modes()`` (6 modes, rotating) and a 100-element
``simulate()`` (the README's beam, 2000 steps) three ways, each in a fresh
interpreter, best of several repeats:

* ``default``: the environment as a user has it (no ``OMP_NUM_THREADS``),
  flexlink pinning BLAS to one thread inside its loops (what ships);
* ``pinned``: ``OMP_NUM_THREADS=1`` set by hand (the reference);
* ``unpinned``: default threading with flexlink's pinning switched off (what
  it was before), to show what the pinning saves.

and once more with a busy process on every core (other work sharing the
machine). The issue's target: default within 1.5x of pinned.

Run:  python bench/threads.py
"""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CASE = r"""
import json, sys, time
import flexlink as fl
from flexlink import _threads
if sys.argv[1] == "unpinned":
    _threads._libraries = []  # switch flexlink's BLAS pinning off
mat = fl.Material(E=70e9, rho=3000.0, G=26.3e9)
sec = fl.Section(A=4e-4, Iy=2e-7, Iz=4e-7, shear_factor=5 / 6)
model = fl.BeamModel(fl.Beam.uniform(10.0, mat, sec, n_elements=100, theory="timoshenko"))
state = fl.SupportState(omega=[0.0, 0.0, 3.0])
motion = fl.ConstantRotation([0.3, 0.2, 1.0], 3.0)
fl.modes(model, state)
fl.simulate(model, motion, 0.01, 1e-3)
best = {"modes": 1e9, "simulate": 1e9}
spin = fl.SpinUp([0, 0.6, 0.8], 3.0, 1.0)
for _ in range(5):
    t = time.perf_counter()
    fl.modes(model, state)
    best["modes"] = min(best["modes"], time.perf_counter() - t)
    t = time.perf_counter()
    fl.simulate(model, spin, 2.0, 1e-3, output_every=100)
    best["simulate"] = min(best["simulate"], time.perf_counter() - t)
print(json.dumps(best))
"""


def _busy(stop):
    while not stop.is_set():
        sum(i * i for i in range(10_000))


def _run(mode: str) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    env["PYTHONPATH"] = str(ROOT)
    if mode == "pinned":
        env["OMP_NUM_THREADS"] = env["OPENBLAS_NUM_THREADS"] = "1"
    done = subprocess.run(
        [sys.executable, "-c", CASE, mode], capture_output=True, text=True, env=env, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def _table(title: str) -> None:
    rows = {mode: _run(mode) for mode in ("default", "pinned", "unpinned")}
    print(title)
    print(f"  {'':10s} {'modes (ms)':>11s} {'simulate (s)':>13s}")
    for mode, r in rows.items():
        print(f"  {mode:10s} {1e3 * r['modes']:11.2f} {r['simulate']:13.3f}")
    for what in ("modes", "simulate"):
        ratio = rows["default"][what] / rows["pinned"][what]
        saved = rows["unpinned"][what] / rows["default"][what]
        print(
            f"  {what}: default / pinned = {ratio:.2f} (target <= 1.5); "
            f"unpinned / default = {saved:.1f}"
        )


def main() -> None:
    print(f"{os.cpu_count()} cores; BLAS as numpy and scipy ship it")
    _table("idle machine")
    stop = multiprocessing.Event()
    workers = [multiprocessing.Process(target=_busy, args=(stop,)) for _ in range(os.cpu_count())]
    for w in workers:
        w.start()
    try:
        time.sleep(0.5)
        _table(f"every core busy with another process ({len(workers)} workers)")
    finally:
        stop.set()
        for w in workers:
            w.join()


if __name__ == "__main__":
    main()
