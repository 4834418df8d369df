"""flexlink: flexible links for rigid multibody engines."""

from .beam import Beam, Material, Section, SpanProperties
from .elements import EulerBernoulli, Theory, Timoshenko
from .modal import Modes, modes
from .model import BeamModel, System
from .state import SupportState
from .stress import Stresses, stresses

__all__ = [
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
