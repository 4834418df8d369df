"""flexlink: flexible links for rigid multibody engines."""

from .beam import Beam, Material, Section, SpanProperties
from .elements import EulerBernoulli, Theory, Timoshenko
from .model import BeamModel, System
from .modal import Modes, modes
from .state import SupportState

__all__ = [
    "Beam", "BeamModel", "Modes", "modes", "EulerBernoulli", "Material", "Section", "SpanProperties",
    "SupportState", "System", "Theory", "Timoshenko",
]
__version__ = "0.1.0"
