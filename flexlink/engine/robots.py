"""The shipped robots (``robots/`` in the source tree, ``flexlink.robots`` when installed).

``fl.robots.names()`` lists them and ``fl.robots.load(name)`` builds one as a
:class:`~flexlink.engine.robot.FlexibleRobot`; ``fl.robots.path(name)`` is its
TOML file, a starting point for a robot of one's own.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from .robot import FlexibleRobot


def directory() -> Path:
    """Where the robot files are: the installed ``flexlink/robots``, else the checkout's."""
    try:
        installed = Path(str(resources.files("flexlink") / "robots"))
        if (installed / "hub_beam.toml").is_file():
            return installed
    except (ModuleNotFoundError, TypeError):  # pragma: no cover - odd installs
        pass
    checkout = Path(__file__).resolve().parents[2] / "robots"
    if (checkout / "hub_beam.toml").is_file():
        return checkout
    raise FileNotFoundError(  # pragma: no cover - a broken install
        "the robot files were not found beside flexlink: reinstall flexlink"
    )


def names() -> list[str]:
    """Names of the shipped robots."""
    return sorted(p.stem for p in directory().glob("*.toml"))


def path(name: str) -> Path:
    """The TOML file of robot ``name``."""
    p = directory() / f"{name}.toml"
    if not p.is_file():
        raise ValueError(f"there is no robot {name!r}; the shipped robots are {names()}")
    return p


def load(name: str) -> FlexibleRobot:
    """Build the shipped robot ``name`` (see :func:`names`)."""
    return FlexibleRobot.from_toml(path(name))
