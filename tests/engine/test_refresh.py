"""The held Jacobian's refresh (``CoupledKernel.refresh``) against a rebuilt Jacobian.

A two-way step keeps its Jacobian from step to step; after a step that needed more
than two residuals the next one refreshes the parts that follow the robot's
configuration (the robot's mass matrix, each root's Jacobian and kinematic derivatives,
and with them ``Z``, ``∂τ/∂u`` and the dense interface ``A``), keeping the beams' own
blocks. Oracle: ``CoupledKernel.jacobian`` rebuilt from scratch (every derivative, in
numpy) at the refreshed configuration.

At rest (``v = v̇ = 0``, the beams deformed but still), what a refresh keeps depends on
the configuration only through gravity's direction in the beams' frames (the carriers'
geometric terms in ``τ_e``, gravity's ``c_d`` part), so the refreshed interface must be
the rebuilt one up to those: the test asks that a refresh remove at least 99 % of what
the held Jacobian is off after the arm moved by up to 0.3 rad per joint (measured:
all but 1e-13 on the planar arm, 1.3e-4 on the Panda, 8.6e-4 with two links in series,
2.8e-6 on the UR5). At the configuration where the Jacobian was built, a refresh
must give it back to round-off (1e-12 of its largest entry: the same products, summed
in another order).
"""

from __future__ import annotations

import numpy as np
import pytest
from test_compiled import _kernel

pytest.importorskip("pinocchio")

CD, CV = 2.5e-7, 5e-4  # the midpoint rule's coefficients at dt = 1 ms


def _rebuild(kernel, q, ds, zero_v, zero_d):
    out = kernel.residual(q, zero_v, zero_v, ds, zero_d, zero_d, True, CD, CV)
    kernel._tau_aug = out[1]
    kernel.jacobian(ds, zero_d, zero_d, out[2], out[4], CD, CV)
    return kernel.A.copy()


def _refresh(kernel, q, ds, zero_v, zero_d):
    out = kernel.residual(q, zero_v, zero_v, ds, zero_d, zero_d, kinematic=True, cd=CD, cv=CV)
    kernel.refresh(out[2], CD)
    return kernel.A.copy()


@pytest.mark.parametrize("name", ["planar", "panda", "two_flexible", "ur5"])
def test_refresh_brings_the_held_jacobian_to_the_rebuilt_one(name):
    robot, kernel = _kernel(name)
    pin, model = kernel.pin, robot.model
    rng = np.random.default_rng(5)
    q0 = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    q1 = pin.integrate(model, q0, rng.uniform(-0.3, 0.3, model.nv))
    zero_v = np.zeros(model.nv)
    ds = {L.name: 0.01 * L.length * rng.standard_normal(L.n) for L in kernel.links}
    zero_d = {L.name: np.zeros(L.n) for L in kernel.links}

    held = _rebuild(kernel, q0, ds, zero_v, zero_d)
    read_held = _read(kernel)
    same = _refresh(kernel, q0, ds, zero_v, zero_d)
    assert np.abs(same - held).max() <= 1e-12 * np.abs(held).max()
    for name_, x, y in zip(_READ, _read(kernel), read_held, strict=True):
        assert np.abs(x - y).max() <= 1e-12 * max(np.abs(y).max(), 1e-300), name_

    fresh = _rebuild(kernel, q1, ds, zero_v, zero_d)
    read_fresh = _read(kernel)
    _rebuild(kernel, q0, ds, zero_v, zero_d)
    refreshed = _refresh(kernel, q1, ds, zero_v, zero_d)
    off_held = np.abs(held - fresh).max()
    assert off_held > 1e-3 * np.abs(fresh).max()  # the move changed the Jacobian
    assert np.abs(refreshed - fresh).max() <= 1e-2 * off_held
    # what the iterations read: the interface's inverse, the kinematics' change along u
    # and the robot rows' J_u (exact at the new configuration: the roots' Jacobians there),
    # and S⁻¹Z (from the held beam blocks: as close as the interface)
    assert np.allclose(kernel.A_inv @ refreshed, np.eye(kernel.N), atol=1e-10)
    got = dict(zip(_READ, _read(kernel), strict=True))
    ref = dict(zip(_READ, read_fresh, strict=True))
    old = dict(zip(_READ, read_held, strict=True))
    for key in ("dkin", "Ju"):
        assert np.abs(got[key] - ref[key]).max() <= 1e-12 * np.abs(ref[key]).max(), key
    assert np.abs(got["SZ"] - ref["SZ"]).max() <= 1e-2 * np.abs(old["SZ"] - ref["SZ"]).max()


#: What a Newton iterate reads of the Jacobian besides ``A_inv`` (CoupledKernel._iterate).
_READ = ("SZ", "dkin", "Ju")


def _read(kernel):
    return (np.concatenate([x.ravel() for x in kernel.it_SZ]),
            np.concatenate([x.ravel() for x in kernel.it_dkin]), kernel.it_Ju.copy())  # fmt: skip


def test_two_way_runs_refresh_and_one_way_runs_do_not():
    # The policy (CoupledKernel._age): a two-way step that needed more than two residuals
    # has the next one refresh; a refresh that helps halves the wait before the next. On
    # the Panda's computed-torque move (bench/coupled.py's case) the refresh takes the run
    # from 3.6 to 2.5 residuals per step over 0.5 s, from 3.4 to 2.2 over the 0.2 s run
    # here: asked, fewer residuals than with refreshes switched off by at least 0.5 per
    # step (half the gain: the count is deterministic, the margin is for a changed
    # predictor or tolerance). A one-way run (no free joint) never refreshes.
    import sys
    from pathlib import Path

    from flexlink.engine import coupled_kernel

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
    from coupled import panda_case

    import flexlink as fl

    robot, traj, ctrl, free = panda_case()

    def run(**kwargs):
        integ = fl.CoupledIntegrator(robot, 1e-3, t_end=0.2, trajectory=traj, **kwargs)
        seen = []
        solve = integ._kernel.solve

        def counting(*args):
            out = solve(*args)
            seen.append(integ._kernel.iterations)
            return out

        integ._kernel.solve = counting
        integ.advance(0.2)
        return integ._kernel, np.mean(seen)

    kernel, with_refresh = run(torques=ctrl, free=free)
    assert kernel.refreshes > 0
    limit = coupled_kernel.EVALUATIONS_REFRESH
    try:
        coupled_kernel.EVALUATIONS_REFRESH = 10**6
        plain, without = run(torques=ctrl, free=free)
    finally:
        coupled_kernel.EVALUATIONS_REFRESH = limit
    assert plain.refreshes == 0
    assert with_refresh <= without - 0.5, (with_refresh, without)
    one_way, _ = run()
    assert one_way.refreshes == 0
