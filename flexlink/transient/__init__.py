"""Layer 5, time integration: schemes, damping, the step-wise integrator, the response.

Imports the layers below only.
"""
