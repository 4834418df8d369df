"""Layer 3, prescribed motions of the beam's root frame (no Pinocchio here).

The protocol (``kinematics(t)``, ``placement(t)``, ``in_plane()``,
``is_steady(t)``, ``params()``) is documented in :mod:`.base`, with
:func:`jsonable` and :func:`checked_kinematics`; :mod:`.motions` holds the
shipped rotations and adapters, :mod:`.tabulated` the sampled-data motion.
"""

from .base import Kinematics, Motion, checked_kinematics, jsonable, state_from_kinematics
from .motions import (
    AxisRotation,
    ConstantRotation,
    Fixed,
    FunctionMotion,
    SpinUp,
    SpinUpDown,
    as_motion,
)
from .tabulated import Tabulated

__all__ = [
    "AxisRotation",
    "ConstantRotation",
    "Fixed",
    "FunctionMotion",
    "Kinematics",
    "Motion",
    "SpinUp",
    "SpinUpDown",
    "Tabulated",
    "as_motion",
    "checked_kinematics",
    "jsonable",
    "state_from_kinematics",
]
