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
    same = _refresh(kernel, q0, ds, zero_v, zero_d)
    assert np.abs(same - held).max() <= 1e-12 * np.abs(held).max()

    fresh = _rebuild(kernel, q1, ds, zero_v, zero_d)
    _rebuild(kernel, q0, ds, zero_v, zero_d)
    refreshed = _refresh(kernel, q1, ds, zero_v, zero_d)
    off_held = np.abs(held - fresh).max()
    assert off_held > 1e-3 * np.abs(fresh).max()  # the move changed the Jacobian
    assert np.abs(refreshed - fresh).max() <= 1e-2 * off_held
    # the iterations read the refreshed interface: its inverse and the beams' S⁻¹Z
    assert np.allclose(kernel.A_inv @ refreshed, np.eye(kernel.N), atol=1e-10)
