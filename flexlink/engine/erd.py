"""Where the installed ``example-robot-data`` package keeps its robot descriptions.

Version 6.0.0 of the PyPI package ships the URDF files under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots`` and no
Python loader; :func:`example_robot_urdf` finds a robot's URDF there. This
module imports neither Pinocchio nor the package (it reads its metadata).
"""

from __future__ import annotations

from pathlib import Path

#: Short names of a few robots and their URDF path under the ``robots`` directory.
KNOWN = {
    "ur3": "ur_description/urdf/ur3_robot.urdf",
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "ur10": "ur_description/urdf/ur10_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "double_pendulum": "double_pendulum_description/urdf/double_pendulum.urdf",
}


def example_robots_dir() -> Path:
    """The ``robots`` directory of the installed ``example-robot-data`` (the meshes' root too)."""
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        raise ImportError(
            "the example-robot-data package is not installed: pip install example-robot-data"
        ) from None
    path = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    if not path.is_dir():
        raise FileNotFoundError(f"example-robot-data is installed but {path} does not exist")
    return path


def example_robot_urdf(name: str) -> Path:
    """Path of the URDF of robot ``name`` in the installed ``example-robot-data``.

    ``name`` is a short name of :data:`KNOWN` (``"ur5"``), a path relative to
    the ``robots`` directory (``"ur_description/urdf/ur5_robot.urdf"``), or a
    file stem searched as ``*/urdf/<name>.urdf`` then ``*/urdf/<name>_robot.urdf``.
    """
    if not isinstance(name, str) or not name:
        raise TypeError(f"name must be a robot name (str), got {name!r}")
    root = example_robots_dir()
    if name in KNOWN:
        path = root / KNOWN[name]
    elif name.endswith(".urdf") or "/" in name:
        path = root / name
    else:
        found = sorted(root.glob(f"*/urdf/{name}.urdf")) or sorted(
            root.glob(f"*/urdf/{name}_robot.urdf")
        )
        if not found:
            stems = sorted({p.stem for p in root.glob("*/urdf/*.urdf")})
            raise FileNotFoundError(f"no URDF named {name!r} in {root}; known: {', '.join(stems)}")
        path = found[0]
    if not path.is_file():
        raise FileNotFoundError(f"no URDF for {name!r}: {path} does not exist")
    return path
