"""Adapter layer for rotor-blade studies (blade sections, Campbell diagrams, sweeps)."""
