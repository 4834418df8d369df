"""The lazy import of Pinocchio, the one place the engine layer gets it from.

``import flexlink`` (and ``import flexlink.engine``) never imports Pinocchio;
the engine's classes call :func:`pinocchio` when they are used. Without it
installed that raises :class:`PinocchioMissingError`, an ``ImportError`` that
names the extra to install.
"""

from __future__ import annotations

import importlib

#: What to do when Pinocchio is not importable.
INSTALL_HINT = (
    'flexlink.engine needs Pinocchio: install the engine extra, pip install "flexlink[engine]" '
    "(pin==4.1.0)"
)

_module = None


class PinocchioMissingError(ImportError):
    """Pinocchio is not importable; the message names the extra that installs it."""


def pinocchio():
    """The ``pinocchio`` module, imported on first use (then cached)."""
    global _module
    if _module is None:
        try:
            _module = importlib.import_module("pinocchio")
        except ImportError as exc:
            raise PinocchioMissingError(f"{INSTALL_HINT} ({exc})") from exc
    return _module
