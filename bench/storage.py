"""Size and speed of saved results: the README quick-start run.

Runs the quick start (20 s at dt = 1e-3, 20-element 3D Timoshenko beam,
20001 outputs x 100 DOFs), then saves and loads it with ``Response.save`` /
``Response.load`` (format ``flexlink.Response/2``) and, as the baseline, in
format 1 (``np.savez_compressed`` of the plain arrays, what ``save`` wrote
before). Prints size, save s, load s, run s and the ratio round-trip/run
(target < 1), and checks the round trip is bit-identical.

Run:  python bench/storage.py
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import flexlink as fl


def best_of(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def save_format1(resp, path):
    """The format-1 writer as it was: np.savez_compressed of every array plus the meta."""
    beam = resp.model.beam
    arrays = dict(t=resp.t, d=resp.d, d_dot=resp.d_dot, d_ddot=resp.d_ddot)
    arrays.update(kinematics=resp.kinematics, beam_nodes=beam.nodes)
    for name in ("station", "EA", "EI_y", "EI_z", "rhoA", "rhoI_y", "rhoI_z", "GA_y", "GA_z", "E"):
        value = getattr(beam.properties, name)
        if value is not None:
            arrays[f"beam_{name}"] = np.asarray(value)
    meta = {
        "format": "flexlink.Response/1",
        "theory": beam.theory,
        "tip_mass": beam.tip_mass,
        "motion_induced_stiffness": resp.model.motion_induced_stiffness,
        "status": resp.status,
        "message": resp.message,
        "warnings": list(resp.warnings),
        "info": resp.info,
    }
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)
    return path


def main():
    beam = fl.Beam.uniform(
        length=10.0,
        material=fl.Material(E=70e9, rho=3000.0, G=26.3e9),
        section=fl.Section(A=4e-4, Iy=2e-7, Iz=4e-7, shear_factor=5 / 6),
        n_elements=20,
        theory="timoshenko",
    )
    model = fl.BeamModel(beam)
    motion = fl.SpinUp(axis=[0, 0, 1], omega_final=6.0, ramp_time=15.0)
    run_s, resp = best_of(lambda: fl.simulate(model, motion, t_end=20.0, dt=1e-3), repeat=2)
    print(f"run: {resp.t.size} outputs x {model.n_dof} DOFs in {run_s:.3f} s")
    with tempfile.TemporaryDirectory() as tmp:
        rows = []
        p1 = Path(tmp) / "run_v1.npz"
        save1, _ = best_of(lambda: save_format1(resp, p1))
        load1, back1 = best_of(lambda: fl.Response.load(p1))
        rows.append(("format 1 (savez_compressed)", p1, save1, load1, back1))
        p2 = Path(tmp) / "run.npz"
        save2, _ = best_of(lambda: resp.save(p2))
        load2, back2 = best_of(lambda: fl.Response.load(p2))
        rows.append(("format 2 (Response.save)", p2, save2, load2, back2))
        p3 = Path(tmp) / "run_d.npz"
        save3, _ = best_of(lambda: resp.save(p3, fields=("d", "d_dot")))
        load3, back3 = best_of(lambda: fl.Response.load(p3))
        rows.append(('format 2, fields=("d", "d_dot")', p3, save3, load3, back3))
        print(f"{'':34s} {'size MB':>8s} {'save s':>7s} {'load s':>7s} {'(save+load)/run':>16s}")
        for label, p, s, ld, back in rows:
            size = os.path.getsize(p) / 1e6
            print(f"{label:34s} {size:8.2f} {s:7.3f} {ld:7.3f} {(s + ld) / run_s:16.2f}")
            for name in ("t", "d", "d_dot", "d_ddot", "kinematics"):
                a = getattr(back, name)
                if a is not None and not np.array_equal(
                    a.view(np.uint64), getattr(resp, name).view(np.uint64)
                ):
                    raise SystemExit(f"{label}: {name} not bit-identical after the round trip")
        print("round trips bit-identical")


if __name__ == "__main__":
    main()
