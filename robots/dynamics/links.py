"""Hydrostatics and drag of one arm link, in its Pinocchio joint frame.

Per link i (thesis §2.3: each body of the chain has its own restoring and damping terms,
Eq. 3.38): the weight m_i g at the centre of mass, the buoyancy rho g V_i at the centre of
buoyancy, and a simple drag model — the link's centre of buoyancy moving through the water with
relative linear velocity v_r (link axes) feels f = -(d_lin + d_quad |v_r|) * v_r per axis, and the
link's rotation feels m = -(a_lin + a_quad |omega|) * omega per axis. Added mass of the links is
neglected (small, slender links; documented deviation from a full strip-theory model).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_scalar, as_vector

#: Drag coefficient of a cylinder in cross-flow, used by :func:`default_link_hydrodynamics`.
DEFAULT_DRAG_COEFFICIENT = 1.0


@dataclass(frozen=True, eq=False)
class LinkHydrodynamics:
    """Volume V [m^3], centre of buoyancy [m] (joint frame), drag diagonals (joint frame axes):
    ``linear_drag`` [N s/m], ``quadratic_drag`` [N s^2/m^2], ``angular_drag`` [N m s] (linear in omega),
    ``quadratic_angular_drag`` [N m s^2]."""

    volume: float
    cob: np.ndarray
    linear_drag: np.ndarray = field(default_factory=lambda: np.zeros(3))
    quadratic_drag: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_drag: np.ndarray = field(default_factory=lambda: np.zeros(3))
    quadratic_angular_drag: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "volume", as_scalar(self.volume, "link volume", nonnegative=True))
        set_(self, "cob", as_vector(self.cob, 3, "link centre of buoyancy"))
        for name in ("linear_drag", "quadratic_drag", "angular_drag", "quadratic_angular_drag"):
            values = as_vector(getattr(self, name), 3, f"link {name}")
            if np.any(values < 0.0):
                raise TaskqpError(f"link {name} must be >= 0 (drag opposes motion), got {values}")
            set_(self, name, values)


def default_link_hydrodynamics(inertia, density: float = 2000.0, rho: float = 1000.0) -> LinkHydrodynamics:
    """Hydrodynamics of a link from its Pinocchio inertia (an estimate, documented):
    uniform ``density`` [kg/m^3] so V = m / density and the centre of buoyancy is the centre of
    mass; the link treated as a cylinder of length L = 2 |c| (its centre at the segment's middle;
    L >= 5 cm) and of volume V, i.e. radius r = sqrt(V / (pi L)); quadratic drag
    1/2 rho C_d A per axis with the frontal areas (2 r L across, pi r^2 along the c axis),
    rotational drag from the same strips (1/2 rho C_d 2 r L^4 / 32 about the transverse axes).
    A massless link gets no volume and no drag."""
    mass = float(inertia.mass)
    com = np.array(inertia.lever, dtype=float)
    density = as_scalar(density, "link density", positive=True)
    if mass <= 0.0:
        return LinkHydrodynamics(0.0, com)
    volume = mass / density
    length = max(2.0 * float(np.linalg.norm(com)), 0.05)
    radius = np.sqrt(volume / (np.pi * length))
    axis = com / np.linalg.norm(com) if np.linalg.norm(com) > 1e-9 else np.array([0.0, 0.0, 1.0])
    across = 0.5 * rho * DEFAULT_DRAG_COEFFICIENT * 2.0 * radius * length
    along = 0.5 * rho * DEFAULT_DRAG_COEFFICIENT * np.pi * radius**2
    weights = np.abs(axis)
    quadratic = across * (1.0 - weights) + along * weights
    rotational = 0.5 * rho * DEFAULT_DRAG_COEFFICIENT * 2.0 * radius * length**4 / 32.0
    angular = rotational * (1.0 - weights) + 1e-3 * rotational * weights
    return LinkHydrodynamics(volume, com, quadratic_drag=quadratic, quadratic_angular_drag=angular)
