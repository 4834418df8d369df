"""Input shapers from the arm's modes (``fl.shaper``, ``JointTrajectory.shaped``).

Oracles: the shapers' closed-form residual (zero at the design frequency for ZV and
ZVD, with a zero derivative for ZVD, ``V_tol`` for EI: Singer and Seering 1990,
Singhose et al. 1994); one-way runs of the planar two-link arm along shaped and
unshaped moves (its forearm's residual tip vibration after the move).
"""

import numpy as np
import pytest
from conftest import residual_vibration

import flexlink as fl

pin = pytest.importorskip("pinocchio", reason="the engine extra (pin) is not installed")

LOCKED = ["shoulder", "elbow"]


@pytest.mark.parametrize("zeta", [0.0, 0.05])
def test_shapers_cancel_their_mode(zeta):
    # Oracle: the residual formula V(ω) = e^{−ζωt_N}|Σ Aᵢ e^{ζωtᵢ} e^{iω_d tᵢ}|, zero at the
    # design frequency for ZV and ZVD to round-off (1e-12); ZVD's slope there zero too
    # (a central difference over ±1e-4 of the frequency: O(δ²) = 1e-8 left); EI at V_tol
    # undamped; the amplitudes sum to 1.
    f = 2.0
    for kind in ("ZV", "ZVD"):
        s = fl.shaper(kind, frequencies=f, damping=zeta)
        assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-15)
        assert s.residual(f) < 1e-12
    zvd = fl.shaper("ZVD", frequencies=f, damping=zeta)
    assert zvd.duration == pytest.approx(1.0 / f)
    slope = (zvd.residual(f * (1 + 1e-4)) - zvd.residual(f * (1 - 1e-4))) / 2e-4
    assert abs(slope) < 1e-6
    ei = fl.shaper("EI", frequencies=f)
    assert ei.residual(f) == pytest.approx(0.05, rel=1e-12)
    errors, V = ei.robustness()
    assert V.max() <= 1.0 + 1e-12 and errors.size == V.size
    multi = fl.shaper("multi", frequencies=[f, 3.3 * f], damping=zeta)
    assert multi.residual(f) < 1e-12 and multi.residual(3.3 * f) < 1e-12
    assert multi.duration == pytest.approx(1.0 / f + 1.0 / (3.3 * f))
    with pytest.raises(ValueError, match="one frequency"):
        fl.shaper("ZVD", frequencies=[1.0, 2.0])


def test_zvd_on_a_small_move_cuts_the_residual_vibration():
    # Oracle: one-way runs of the planar arm (its joints prescribed: the forearm clamped
    # at the elbow, 2.144 Hz, fl.robot_modes with the joints locked), 0.3 and -0.2 rad
    # in 0.8 s, where the forearm's mode barely changes along the path. The ZVD-shaped
    # move leaves >= 20 times less residual tip vibration than the quintic (measured
    # 87), and >= 5 times with the shaper's frequency 10 % off (measured 32).
    robot = fl.robots.load("planar_two_link")
    q0 = [0.0, 0.3]
    modes = fl.robot_modes(robot, q0, locked=LOCKED, n=2)
    k = modes.index("forearm bend 1 (y)")
    traj = fl.JointTrajectory.point_to_point(robot.model, q0, [0.3, 0.1], 0.8)
    zvd = fl.shaper("ZVD", modes=modes, mode="forearm bend 1 (y)")
    assert zvd.frequencies[0] == modes.frequency_hz[k]
    shaped = fl.JointTrajectory.point_to_point(robot.model, q0, [0.3, 0.1], 0.8, shaper=zvd)
    assert shaped.t1 == pytest.approx(0.8 + zvd.duration, abs=1e-3)
    np.testing.assert_allclose(shaped(0.5)[0], traj.shaped(zvd)(0.5)[0], rtol=0, atol=1e-12)
    unshaped = residual_vibration(robot, traj)
    assert unshaped / residual_vibration(robot, shaped) >= 20.0
    off = fl.shaper("ZVD", frequencies=1.1 * modes.frequency_hz[k])
    assert unshaped / residual_vibration(robot, traj.shaped(off)) >= 5.0


def test_configuration_dependent_shaping_beats_the_fixed_shaper_on_the_full_move():
    # Oracle: one-way runs along the README's move (0 → 1.2 rad, 0.3 → −0.6 rad in
    # 0.8 s). A fixed joint-space ZVD cuts the residual only ~10 times (measured 10.2):
    # the elbow turning changes how the shoulder's acceleration drives the forearm's
    # mode (its participation, 0.673 → 0.627). The shaper from the mode map along the
    # path shapes the mode's own coordinate (the path re-timed): measured 121 times;
    # asserted >= 50 and >= 4 times the fixed shaper's.
    robot = fl.robots.load("planar_two_link")
    traj = fl.JointTrajectory.point_to_point(robot.model, [0.0, 0.3], [1.2, -0.6], 0.8)
    mm = fl.mode_map(robot, traj, n=2, samples=21, locked=LOCKED)
    assert mm.participation.shape == (21, 2, 2)
    k = mm.labels.index("forearm bend 1 (y)")
    fixed = fl.shaper("ZVD", modes=mm.modes[0], mode=k)
    following = fl.shaper("ZVD", modes=mm, mode=k)
    assert "following" in repr(following)
    unshaped = residual_vibration(robot, traj)
    ratio_fixed = unshaped / residual_vibration(robot, traj.shaped(fixed))
    ratio_following = unshaped / residual_vibration(robot, traj.shaped(following))
    assert 5.0 < ratio_fixed < 20.0
    assert ratio_following >= 50.0 and ratio_following >= 4.0 * ratio_fixed
    assert following.added_time(traj.t0, traj.t1) == pytest.approx(fixed.duration, rel=1e-3)
