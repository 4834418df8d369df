"""Bad input to the viewer, the command line, the rotor tools and the robot trajectories.

Each case must end in a clear error naming the parameter (never a traceback from
inside numpy, LAPACK or Pinocchio, never a silently wrong answer): the error's
type and the words of its message are the oracle.
"""

import numpy as np
import pytest

import flexlink as fl


def _model(n=4):
    beam = fl.Beam.uniform(
        length=1.0,
        material=fl.Material(E=70e9, rho=2700.0, G=26e9),
        section=fl.Section.rectangle(0.02, 0.01),
        n_elements=n,
    )
    return fl.BeamModel(beam)


@pytest.fixture(scope="module")
def spin():
    motion = fl.SpinUp(axis=[0, 0, 1], omega_final=3.0, ramp_time=0.2)
    return fl.simulate(_model(), motion, t_end=0.2, dt=1e-2)


# ---------------------------------------------------------------- viewer / export_html
VIEWER_CASES = [
    (dict(scale="big"), "scale"),
    (dict(scale=None), "scale"),
    (dict(scale=1e300), "scale"),
    (dict(speed="fast"), "speed"),
    (dict(fps=0), "fps"),
    (dict(segments_per_element=10**6), "segments_per_element"),
    (dict(segments_per_element=2.5), "segments_per_element"),
    (dict(loop="yes"), "loop"),
    (dict(section=(0.1,)), "section"),
    (dict(section="thick"), "section"),
    (dict(color_by=None), "color_by"),
    (dict(color_by="Stress"), "color_by"),
]


@pytest.mark.parametrize("kwargs, name", VIEWER_CASES, ids=[str(c[0]) for c in VIEWER_CASES])
def test_export_html_bad_options_name_the_option(spin, tmp_path, kwargs, name):
    pytest.importorskip("meshcat")
    from flexlink.viewer import export_html

    with pytest.raises(ValueError, match=name):
        export_html(spin, tmp_path / "x.html", **kwargs)
    assert list(tmp_path.iterdir()) == []  # nothing written, no temporary left


def test_export_html_bad_paths_modes_and_data(spin, tmp_path):
    pytest.importorskip("meshcat")
    from flexlink.viewer import export_html

    with pytest.raises(ValueError, match="is a directory"):
        export_html(spin, tmp_path)
    with pytest.raises(ValueError, match="path"):
        export_html(spin, None)
    assert list(tmp_path.iterdir()) == []
    model = spin.model
    modes = fl.modes(model, fl.SupportState(omega=[0, 0, 3.0]), n=3)
    for mode in (5, -1, "1", 1.0, True):
        with pytest.raises(ValueError, match=r"mode .*0\.\.2"):
            export_html(modes, tmp_path / "m.html", model=model, mode=mode)
    with pytest.raises(ValueError, match="amplitude"):
        export_html(modes, tmp_path / "m.html", model=model, amplitude=np.nan)
    broken = fl.Response.load(spin.save(tmp_path / "r.npz"))
    broken.d[-1, 3] = np.nan
    with pytest.raises(ValueError, match=r"not finite at t = 0\.2 s"):
        export_html(broken, tmp_path / "nan.html")
    assert not (tmp_path / "nan.html").exists()


# ---------------------------------------------------------------- JointTrajectory
@pytest.fixture(scope="module")
def arm():
    pytest.importorskip("pinocchio")
    return fl.robots.load("planar_two_link").model


def test_joint_trajectory_bad_input_names_the_argument(arm):
    JT = fl.JointTrajectory
    m = arm
    z = [0.0, 0.0]
    tr = JT.point_to_point(m, z, [1.0, 1.0], 1.0)
    cases = [
        (lambda: tr.sample("x"), TypeError, "times"),
        (lambda: JT.from_function(m, lambda t: (["a", "b"], z, z), 0, 1), TypeError, r"f\(0\): q"),
        (lambda: JT.from_function(m, lambda: (z, z, z), 0, 1), TypeError, r"f\(t\) -> \(q, v, a\)"),
        (lambda: JT.from_torques(m, z, z, lambda t, q, v: "x", 0.1), TypeError, r"torques\(0\)"),
        (lambda: JT.from_torques(m, z, z, lambda t, q: z, 0.1), TypeError, r"tau\(t, q, v\)"),
        (lambda: JT.from_torques(m, z, z, lambda t: None, 0.1), TypeError, "returned None"),
        (lambda: JT.point_to_point(m, z, [1, 1], 1e-300), ValueError, "duration"),
        (lambda: JT.from_torques(m, z, z, z, 1e6, 1e-3), ValueError, "dt = 0.001 s .* t_end"),
        (lambda: JT.from_torques(m, z, z, z, 1.0, 1e-300), ValueError, "dt = 1e-300"),
        (lambda: JT.from_samples(m, [0, 1e-300, 2e-300], np.eye(3, 2)), ValueError, "t is too"),
        (lambda: JT.from_samples(m, [0, 1e300, 2e300], np.eye(3, 2)), ValueError, "^t runs"),
        (
            lambda: JT.point_to_point(m, z, [1, 1], 1.0, accel_fraction=0.1),
            ValueError,
            "accel_fraction",
        ),
    ]
    for call, error, words in cases:
        with pytest.raises(error, match=words):
            call()
    # the trapezoidal profile still takes it
    JT.point_to_point(m, z, [1, 1], 1.0, profile="trapezoidal", accel_fraction=0.1)


def test_joint_trajectory_limits_warn_naming_joint_and_limit(arm):
    JT = fl.JointTrajectory
    z = [0.0, 0.0]
    with pytest.warns(UserWarning, match=r"q1: joint 'shoulder' at 100 .* upper position limit"):
        JT.point_to_point(arm, z, [100.0, 0.0], 1.0)
    with pytest.warns(UserWarning, match=r"'elbow' exceeds its effort limit 200"):
        JT.from_torques(arm, z, z, [0.0, 1000.0], 0.01)


# ---------------------------------------------------------------- PinocchioMotion
def test_pinocchio_motion_refuses_bad_times_and_placements(arm):
    tr = fl.JointTrajectory.point_to_point(arm, [0, 0], [1, 1], 1.0)
    pm = fl.PinocchioMotion(arm, "forearm", tr)
    for t in ("a", np.nan, float("inf"), None):
        with pytest.raises(ValueError, match="^t must be"):
            pm.kinematics(t)
    with pytest.raises(ValueError, match="^t must be finite"):
        pm.placement(np.nan)
    np.testing.assert_allclose(pm.kinematics(np.float64(0.5)), pm.kinematics(0.5))
    with pytest.raises(ValueError, match="root_placement must be finite"):
        fl.PinocchioMotion(arm, "forearm", tr, root_placement=np.full((4, 4), np.nan))
