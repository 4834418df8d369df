"""Adapter layer for Pinocchio (the only package that may import ``pinocchio``, lazily).

Nothing here imports Pinocchio at import time: :mod:`._pin` does it on first use
and says how to install the ``engine`` extra when it is missing.
"""
