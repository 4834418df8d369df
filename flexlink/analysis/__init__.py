"""Layer 4, analyses of a model in a support state: modes, stresses, root wrench, energies.

Imports the base, FE and motion layers only.
"""
