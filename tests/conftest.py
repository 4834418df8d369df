import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent))

import flexlink as fl  # noqa: E402

#: The paper's spatial beam (Sec. 5): aluminium, ρ = 3000 kg/m³, E = 70 GPa.
PAPER_MATERIAL = fl.Material(E=70e9, rho=3000.0, G=27e9)
PAPER_SECTION = fl.Section(A=4e-4, Iy=2e-7, Iz=4e-7, shear_factor=5 / 6)


@pytest.fixture
def paper_material():
    return PAPER_MATERIAL


@pytest.fixture
def paper_section():
    return PAPER_SECTION


def axis_45(speed):
    """The paper's rotation axis at 45° in the x–y plane (Sec. 5.2)."""
    return np.array([speed * np.cos(np.pi / 4), speed * np.sin(np.pi / 4), 0.0])
