"""Coupled vehicle-arm dynamics (thesis Eq. 2.22-2.27) on Pinocchio, with hydrodynamics per body.

- :mod:`robots.dynamics.links` — buoyancy and a simple drag per arm link (documented, switchable).
- :mod:`robots.dynamics.model` — mass matrix (CRBA + added mass), bias forces (RNEA + hydrodynamic
  terms), forward dynamics, kinetic energy.
- :mod:`robots.dynamics.plant` — the RK4 plant on SE(3) x R^n with thrusters and joint motors.
"""

from robots.dynamics.links import LinkHydrodynamics, default_link_hydrodynamics
from robots.dynamics.model import HydrodynamicSwitches, UVMSDynamics
from robots.dynamics.plant import UVMSPlant

__all__ = [
    "HydrodynamicSwitches",
    "LinkHydrodynamics",
    "UVMSDynamics",
    "UVMSPlant",
    "default_link_hydrodynamics",
]
