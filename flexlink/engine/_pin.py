"""The one place that imports Pinocchio, on first use."""

from __future__ import annotations

_INSTALL = (
    "flexlink's Pinocchio layer needs the engine extra: pip install 'flexlink[engine]' (pin==4.1.0)"
)


class PinocchioMissingError(ImportError):
    """Pinocchio is not installed (install the ``engine`` extra)."""


def pinocchio():
    """The ``pinocchio`` module, or :class:`PinocchioMissingError` saying how to install it."""
    try:
        import pinocchio as pin
    except ImportError as err:
        raise PinocchioMissingError(f"{_INSTALL} ({err})") from None
    return pin
