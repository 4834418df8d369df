"""Layer 3, prescribed motions of the beam's root frame (no Pinocchio here).

See :mod:`.motions` for the protocol (``kinematics(t)``, ``placement(t)``,
``in_plane()``, ``is_steady(t)``, ``params()``) and the shipped motions.
"""

from .motions import (
    AxisRotation,
    ConstantRotation,
    Fixed,
    FunctionMotion,
    Kinematics,
    Motion,
    SpinUp,
    SpinUpDown,
    Tabulated,
    as_motion,
    state_from_kinematics,
)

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
    "state_from_kinematics",
]
