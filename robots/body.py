"""Rigid-body inertial parameters of the vehicle hull (mass, inertia, centre of gravity)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from robots.errors import TaskqpError


@dataclass(frozen=True)
class RigidBody:
    """Mass [kg], inertia about the centre of gravity [kg m^2] and r_G in the body frame [m].

    The default is the BlueROV2 Heavy of von Benzon et al. 2022, Table A1.
    Any object with ``mass``, ``inertia`` (3x3) and ``r_g`` (3,) works where a vehicle is asked.
    """

    mass: float = 13.5
    inertia: np.ndarray = field(default_factory=lambda: np.diag([0.26, 0.23, 0.37]))
    r_g: np.ndarray = field(default_factory=lambda: np.zeros(3))


def vehicle_inertia(vehicle) -> pin.Inertia:
    """Pinocchio inertia of a vehicle-like object (see :class:`RigidBody`).

    Args:
        vehicle: anything with ``mass`` [kg], ``inertia`` [kg m^2] (3x3, or its diagonal) and
            ``r_g`` (3,) [m], the centre of gravity in the body frame.

    Returns:
        The ``pinocchio.Inertia``.
    """
    try:
        mass = float(vehicle.mass)
        inertia = np.asarray(vehicle.inertia, dtype=float)
        r_g = np.asarray(vehicle.r_g, dtype=float)
    except AttributeError as err:
        raise TaskqpError(f"vehicle must have mass, inertia (3x3) and r_g (3,), got {vehicle!r}") from err
    if inertia.shape == (3,):
        inertia = np.diag(inertia)
    if not mass > 0 or inertia.shape != (3, 3) or r_g.shape != (3,):
        raise TaskqpError(f"vehicle needs mass > 0, a 3x3 inertia and a 3-vector r_g, got {vehicle!r}")
    return pin.Inertia(mass, r_g, inertia)
