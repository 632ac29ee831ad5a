"""The vehicle's body for drawing and clearance checks: a box hull in the body frame.

A hull is geometry only (the inertial parameters live in :class:`VehicleParameters`). Body frame
x forward, y starboard, z down (NED, thesis §2.2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_vector


@dataclass(frozen=True)
class Hull:
    """A box of ``size`` = (length, width, height) [m] centred at ``centre`` in the body frame [m]."""

    size: np.ndarray
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))
    source: str = ""

    def __post_init__(self) -> None:
        size = as_vector(self.size, 3, "hull.size")
        if np.any(size <= 0.0):
            raise TaskqpError(f"hull.size must be three positive lengths [m], got {size}")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "centre", as_vector(self.centre, 3, "hull.centre"))


#: BlueROV2 Heavy: 457 x 575 x 254 mm (Blue Robotics' specification of the Heavy configuration).
BLUEROV2_HEAVY_HULL = Hull(
    np.array([0.457, 0.575, 0.254]), source="Blue Robotics, BlueROV2 Heavy specification"
)
#: RexROV (SF 30k class work-class ROV), approximately 2.6 x 1.5 x 1.6 m (the uuv_simulator mesh's extent).
REXROV_HULL = Hull(np.array([2.6, 1.5, 1.6]), source="approximate extent of the uuv_simulator RexROV mesh")
#: Girona 500: 1.5 m long, 1.0 m wide, 1.0 m high (Ribas et al., IEEE/ASME Trans. Mechatronics 2012).
GIRONA500_HULL = Hull(np.array([1.5, 1.0, 1.0]), source="Ribas et al. 2012")
