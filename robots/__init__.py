"""The robots shipped with flexlink: URDF models with primitive geometry, and a TOML file
each that declares which links are flexible (installed as ``flexlink.robots``).

Load one with ``fl.robots.load(name)``; ``fl.robots.names()`` lists them.
"""


def __getattr__(name):  # load, names, ... from the engine layer, on first use
    from flexlink.engine import robots

    return getattr(robots, name)
