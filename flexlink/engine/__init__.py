"""Adapter layer for Pinocchio (the only package that may import ``pinocchio``, lazily).

* :class:`~.trajectory.JointTrajectory`: joint-space trajectories ``t -> (q, v, a)``;
* :class:`~.motion.PinocchioMotion`: the motion of a model's frame as a flexlink support motion;
* :func:`~.erd.example_robot_urdf`: URDF files of the installed ``example-robot-data``.

Importing this package does not import Pinocchio; using the classes does.
"""

from ._pin import INSTALL_HINT, PinocchioMissingError
from .erd import example_robot_urdf, example_robots_dir
from .motion import PinocchioMotion
from .trajectory import JointTrajectory

__all__ = [
    "INSTALL_HINT",
    "JointTrajectory",
    "PinocchioMissingError",
    "PinocchioMotion",
    "example_robot_urdf",
    "example_robots_dir",
]
