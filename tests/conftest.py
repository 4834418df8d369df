"""Shared fixtures and helpers of the test suite (the shared cases are flexlink.cases).

The test files live in folders by package (fe/, engine/, ...) and import this file's
helpers and ``oracles.py`` by module name: tests/ goes on the path here.
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import flexlink as fl  # noqa: E402
from flexlink import cases  # noqa: E402


@pytest.fixture
def paper_material():
    """The paper's spatial beams' aluminium (Sec. 5): ``cases.paper_material()``."""
    return cases.paper_material()


@pytest.fixture
def paper_section():
    """The paper's spatial beams' section (Sec. 5, A = 4e-4 m²): ``cases.paper_section()``."""
    return cases.paper_section()


def strip_model(**kw):
    """A 2 m aluminium strip (40 x 10 mm, E = 70 GPa, ρ = 2700 kg/m³, ν = 0.33);
    ``kw`` goes to ``Beam.uniform`` (``n_elements=``, ``theory=``)."""
    return fl.BeamModel(
        fl.Beam.uniform(
            2.0, fl.Material(E=70e9, rho=2700.0, nu=0.33), fl.Section.rectangle(0.04, 0.01), **kw
        )
    )


# ------------------------------------------------------------------ Pinocchio layer
@pytest.fixture(scope="module")
def ur5():
    """The UR5 of example-robot-data 6.0.0 (pinocchio imported only when asked for)."""
    pin = pytest.importorskip("pinocchio")
    from flexlink.engine import example_robot_urdf

    return pin.buildModelFromUrdf(str(example_robot_urdf("ur5")))


@pytest.fixture(scope="module")
def ur5_ff():
    """The UR5 on a free-flyer base: nq = 13, nv = 12 (a quaternion)."""
    pin = pytest.importorskip("pinocchio")
    from flexlink.engine import example_robot_urdf

    return pin.buildModelFromUrdf(str(example_robot_urdf("ur5")), pin.JointModelFreeFlyer())


@pytest.fixture(scope="module")
def arm():
    """The Pinocchio model of the shipped planar two-link arm (``planar_two_link``)."""
    pytest.importorskip("pinocchio")
    return fl.robots.load("planar_two_link").model


def residual_vibration(robot, traj, t_after=1.0):
    """The planar arm's forearm: its largest tip deflection ``|v|`` (m) in the ``t_after``
    seconds after the move ``traj`` ends (one-way run at 1 ms)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = fl.simulate_robot(robot, traj, t_end=traj.t1 + t_after, dt=1e-3)
    v = res.responses["forearm"].tip("v")
    return float(np.abs(v[res.t >= traj.t1]).max())


def planar_arm(E=70e9, n_elements=8, **extra):
    """The shipped planar two-link URDF with a table-defined forearm of modulus ``E``
    (a 20 x 4 mm aluminium strip at 70 GPa) and an offset payload."""
    urdf = fl.robots.directory() / "planar_two_link.urdf"
    spec = dict(
        name="forearm", frame="forearm", replaces="forearm", theory="euler-bernoulli",
        n_elements=n_elements,
        table=dict(station=[0.0, 0.8], EA=E * 8e-5, EI_y=E * 2.667e-9, EI_z=E * 1.067e-10,
                   rhoA=0.216, rhoI_y=0.0, rhoI_z=0.0),
        payload=dict(mass=0.2, offset=[0.01, 0.005, 0.0],
                     inertia=[[2e-5, 0, 0], [0, 3e-5, 0], [0, 0, 4e-5]]),
        **extra,
    )  # fmt: skip
    return fl.FlexibleRobot.from_urdf(urdf, [spec])
