"""flexlink: flexible links for rigid multibody engines."""

from .beam import Beam, Material, Section, SpanProperties
from .damping import ModalDamping, RayleighDamping
from .elements import EulerBernoulli, Theory, Timoshenko
from .integrator import InstabilityWarning, simulate
from .modal import Modes, modes
from .model import BeamModel, System
from .motion import (
    AxisRotation,
    ConstantRotation,
    Fixed,
    FunctionMotion,
    Motion,
    SpinUp,
    SpinUpDown,
    Tabulated,
)
from .response import Energies, Response, SimulationError
from .schemes import HHT, GeneralizedAlpha, Newmark, Scheme
from .state import SupportState
from .stress import Stresses, stresses

__all__ = [
    "AxisRotation",
    "ConstantRotation",
    "Energies",
    "Fixed",
    "FunctionMotion",
    "GeneralizedAlpha",
    "HHT",
    "InstabilityWarning",
    "ModalDamping",
    "Motion",
    "Newmark",
    "RayleighDamping",
    "Response",
    "Scheme",
    "SimulationError",
    "SpinUp",
    "SpinUpDown",
    "Tabulated",
    "simulate",
    "Beam",
    "BeamModel",
    "Modes",
    "modes",
    "EulerBernoulli",
    "Material",
    "Section",
    "SpanProperties",
    "Stresses",
    "SupportState",
    "System",
    "Theory",
    "Timoshenko",
    "stresses",
]
__version__ = "0.1.0"
