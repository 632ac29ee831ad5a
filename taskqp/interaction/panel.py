"""The DexROV mock-up panel (thesis Fig. 4.24): a plane carrying a flat valve handle on a revolute axis.

Geometry (inertial frame, SI): the panel is the plane through ``centre`` with unit normal
``normal`` pointing out of the panel (towards the robot). The valve axis is that normal through
``centre``; the handle is a box sticking out of the panel by ``height``, ``length`` long along
its own axis u(theta) and ``width`` wide: at angle theta = 0 the handle lies along
``handle_direction`` (projected on the panel plane), and theta is the rotation about ``normal``
(right-handed: positive is anticlockwise as seen from the robot).

Dynamics of the valve stem, Eq. J theta'' = tau - b theta' - tau_c sgn(theta'), with a stop:
inertia J [kg m^2], viscous friction b [N m s/rad], Coulomb friction tau_c [N m] (which also
holds the valve still while |tau| <= tau_c: stiction), and hard stops at ``stops`` [rad] (the
angle is clamped there and the speed set to zero). Integrated with an implicit friction step
(the velocity update solves the friction law exactly, so stiction holds at any step length).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.rotations import cross3, rpy_to_rotation
from robots.validation import as_scalar, as_vector
from taskqp.errors import TaskqpError


@dataclass(frozen=True)
class ValveParameters:
    """Valve stem parameters; defaults sized for a lubricated ISO flat (paddle) valve on a mock-up panel.

    Attributes:
        inertia: J [kg m^2] of stem and handle.
        viscous: b [N m s/rad].
        coulomb: tau_c [N m], breakaway and sliding friction torque.
        stops: (lower, upper) angle limits [rad].
    """

    inertia: float = 0.02
    viscous: float = 0.5
    coulomb: float = 0.8
    stops: tuple[float, float] = (np.deg2rad(-100.0), np.deg2rad(10.0))

    def __post_init__(self) -> None:
        as_scalar(self.inertia, "inertia", positive=True)
        as_scalar(self.viscous, "viscous", nonnegative=True)
        as_scalar(self.coulomb, "coulomb", nonnegative=True)
        lower, upper = as_vector(self.stops, 2, "stops")
        if not lower < 0.0 < upper:
            raise TaskqpError(
                f"stops must satisfy lower < 0 < upper [rad] (0 is the start), got {self.stops}"
            )


@dataclass
class Valve:
    """The valve stem's state (angle [rad], rate [rad/s]) and its friction/stop dynamics."""

    parameters: ValveParameters = field(default_factory=ValveParameters)
    angle: float = 0.0
    rate: float = 0.0

    def step(self, torque: float, dt: float) -> None:
        """Advance by ``dt`` [s] under the applied ``torque`` [N m] about the axis."""
        p = self.parameters
        impulse = p.inertia * self.rate + dt * float(torque)
        if abs(impulse) <= dt * p.coulomb:
            self.rate = 0.0  # stiction: friction cancels the applied impulse
        else:
            self.rate = (impulse - np.sign(impulse) * dt * p.coulomb) / (p.inertia + dt * p.viscous)
        angle = self.angle + dt * self.rate
        lower, upper = p.stops
        if angle <= lower or angle >= upper:
            angle = min(max(angle, lower), upper)
            self.rate = 0.0
        self.angle = angle


def _unit(vector, name: str) -> np.ndarray:
    v = as_vector(vector, 3, name)
    norm = float(np.linalg.norm(v))
    if norm < 1e-9:
        raise TaskqpError(f"{name} must be a non-zero 3-vector")
    return v / norm


class Panel:
    """A plane with one flat valve handle (module doc for the frames and the dynamics).

    Args:
        centre: valve axis point on the panel surface [m], inertial frame.
        normal: outward normal of the panel (towards the robot).
        handle_direction: the handle's long axis at theta = 0 (any vector not along ``normal``).
        length, width, height: handle box size [m].
        valve: the valve stem parameters.
    """

    def __init__(
        self,
        centre,
        normal,
        handle_direction,
        *,
        length: float = 0.12,
        width: float = 0.025,
        height: float = 0.04,
        valve: ValveParameters | None = None,
    ) -> None:
        self.centre = as_vector(centre, 3, "centre")
        self.normal = _unit(normal, "normal")
        direction = as_vector(handle_direction, 3, "handle_direction")
        direction = direction - (direction @ self.normal) * self.normal
        self.u0 = _unit(direction, "handle_direction (projected on the panel plane)")
        self.v0 = cross3(self.normal, self.u0)
        self.half_extents = np.array(
            [
                0.5 * as_scalar(length, "length", positive=True),
                0.5 * as_scalar(width, "width", positive=True),
                0.5 * as_scalar(height, "height", positive=True),
            ]
        )
        self.valve = Valve(valve or ValveParameters())

    def handle_axes(self, angle: float | None = None) -> np.ndarray:
        """R = [u, v, n] (columns) of the handle at ``angle`` [rad] (default: the current one)."""
        theta = self.valve.angle if angle is None else float(angle)
        c, s = np.cos(theta), np.sin(theta)
        u = c * self.u0 + s * self.v0
        v = -s * self.u0 + c * self.v0
        return np.column_stack((u, v, self.normal))

    def handle_centre(self) -> np.ndarray:
        """Centre of the handle box [m]: on the axis, half its height out of the panel."""
        return self.centre + self.half_extents[2] * self.normal

    def grasp_pose(self, angle: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The gripper pose that holds the handle at ``angle``: origin at the handle centre, z into
        the panel (-normal), x along the handle, y = z x x. Returns (position, R_I_ee)."""
        axes = self.handle_axes(angle)
        x, z = axes[:, 0], -self.normal
        return self.handle_centre(), np.column_stack((x, cross3(z, x), z))

    def offset(self, translation, rotation_about_normal: float = 0.0, tilt=(0.0, 0.0)) -> Panel:
        """A copy displaced by ``translation`` [m] and rotated by ``rotation_about_normal`` [rad]
        (the handle's zero direction) and ``tilt`` [rad] about u0 and v0: a mis-estimated panel."""
        translation = as_vector(translation, 3, "translation")
        tilt = as_vector(tilt, 2, "tilt")
        R_tilt = np.column_stack((self.u0, self.v0, self.normal))
        rotation = R_tilt @ rpy_to_rotation([tilt[0], tilt[1], rotation_about_normal]) @ R_tilt.T
        return Panel(
            self.centre + translation,
            rotation @ self.normal,
            rotation @ self.u0,
            length=2 * self.half_extents[0],
            width=2 * self.half_extents[1],
            height=2 * self.half_extents[2],
            valve=self.valve.parameters,
        )
