"""The §4.3.3 survey scene: a Girona 500 (vehicle only) over a non-uniform seabed, a panel, obstacles.

Inertial frame NED [m] (z down). The seabed is a :class:`tasks.HeightMap`: a gentle slope with
ripples and a mound that rises above the auto-depth set-point's safe altitude, so the
auto-depth -> auto-altitude switch of Fig. 4.14 happens on the way to the panel.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

import robots
from robots.arm import Arm
from taskqp.errors import TaskqpError
from tasks import HeightMap, Obstacle


def vehicle_only(vehicle: robots.VehicleParameters | None = None) -> robots.UVMS:
    """A floating UVMS with no arm (nv = 6): the ROV of §4.3 (Jacobians m x 6).

    The arm is an empty Pinocchio model carrying only the ``ee`` frame at the body origin;
    ``vehicle`` (default the Girona 500 preset) gives the hull's mass for the rigid body.
    """
    vehicle = robots.girona500() if vehicle is None else vehicle
    model = pin.Model()
    model.name = "no arm"
    model.addFrame(pin.Frame("ee", 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    arm = Arm("no arm", model, np.zeros(0), np.zeros(0), np.zeros(0), ())
    body = robots.RigidBody(mass=vehicle.mass, inertia=np.asarray(vehicle.inertia, float), r_g=vehicle.r_g)
    return robots.UVMS(arm, vehicle=body)


@dataclass(frozen=True)
class Box:
    """An axis-aligned box (the panel) [m]: centre and half extents, inertial frame."""

    name: str
    centre: np.ndarray
    half_extents: np.ndarray

    @property
    def lower(self) -> np.ndarray:
        return self.centre - self.half_extents

    @property
    def upper(self) -> np.ndarray:
        return self.centre + self.half_extents


@dataclass
class Scenario:
    """What the sensors see and the operator flies in: seabed, panel, spherical obstacles, start pose."""

    seabed: HeightMap
    panel: Box
    obstacles: list[Obstacle]
    start_position: np.ndarray
    start_rpy: np.ndarray
    vehicle: robots.VehicleParameters = field(default_factory=robots.girona500)

    def targets(self) -> dict[str, np.ndarray]:
        """Points a field-of-view task may look at, by name: the panel's centre and each obstacle's."""
        points = {self.panel.name: self.panel.centre}
        points.update({o.name: o.centre for o in self.obstacles})
        return points

    def target(self, name: str) -> np.ndarray:
        points = self.targets()
        if name not in points:
            raise TaskqpError(f"unknown target {name!r}; targets: {', '.join(points)}")
        return points[name]


def survey_seabed() -> HeightMap:
    """Depth d(x, y) [m] on a 1 m grid, x in [-30, 70], y in [-40, 40]: ~106.5 m deep at the start,
    deepening northwards (+x) by 5 cm/m, with 0.4 m ripples and a mound at (20, 0) rising 6 m."""
    x = np.arange(-30.0, 70.0 + 1e-9, 1.0)
    y = np.arange(-40.0, 40.0 + 1e-9, 1.0)
    X, Y = np.meshgrid(x, y, indexing="ij")
    mound = 6.0 * np.exp(-((X - 20.0) ** 2 + Y**2) / (2.0 * 4.0**2))
    depths = 106.5 + 0.05 * X + 0.4 * np.sin(0.35 * X) * np.cos(0.3 * Y) - mound
    return HeightMap(x, y, depths, outside="clamp")


def default_scenario() -> Scenario:
    """The survey scene: start at (0, 0, 100) heading north (+x), a 4 m tall panel 38 m ahead on the
    seabed (its top ~104.3 m deep: flying over it at 100 m passes the 5 m minimum altitude)."""
    seabed = survey_seabed()
    px, py = 38.0, 3.0
    panel_half = np.array([0.2, 1.2, 2.0])
    panel = Box("panel", np.array([px, py, seabed.depth(px, py) - panel_half[2]]), panel_half)
    rocks = [("rock", 12.0, -5.0, 1.6), ("boulder", 30.0, -8.0, 2.2), ("buoy", 10.0, 0.8, 0.8)]
    obstacles = []
    for name, x, y, radius in rocks:
        z = seabed.depth(x, y) - radius * 0.8 if name != "buoy" else 100.3
        obstacles.append(Obstacle(np.array([x, y, z]), radius, name=name))
    return Scenario(seabed, panel, obstacles, np.array([0.0, 0.0, 100.0]), np.zeros(3))
