"""Adapter layer for meshcat (the only package that may import ``meshcat``, lazily)."""
