"""Adapter layer for Pinocchio (the only package that may import ``pinocchio``, lazily)."""
