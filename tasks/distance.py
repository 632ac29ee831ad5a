"""Distance tasks, set-based, m = 1: obstacles (Eq. 4.29-4.30), self-hits (§5.2), virtual walls (Eq. 4.36-4.39).

A robot point is a frame name ("ee", "jointN" for the N-th joint's axis origin, "linkN",
"base", "vehicle") and an optional offset ``point`` in that frame's coordinates, so any point
of the structure can be watched (end-effector, wrist, elbow, vehicle centre, ...).
The physical threshold defaults to 0 (contact) and the activation threshold sits
``activation_margin`` beyond the minimum; for full control assign ``task.thresholds``.

Where the distance's gradient direction is undefined (two coincident points), the unit
direction is :data:`tasks.geometry.FALLBACK_DIRECTION` (NED up): the value is still the
(zero) distance and the Jacobian that of moving the point along that direction; never NaN.
"""

from __future__ import annotations

import math

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.validation import as_vector
from tasks.base import SetBasedTask, Thresholds
from tasks.geometry import (
    INERTIAL,
    Obstacle,
    check_reference_frame,
    plane_normal,
    relative_position,
    relative_position_jacobian,
    unit_direction,
)

#: Default clearance [m] and activation margin [m] of the distance tasks.
DEFAULT_CLEARANCE = 0.1
DEFAULT_DISTANCE_ACTIVATION_MARGIN = 0.05


def _optional_point(point, name: str) -> np.ndarray | None:
    return None if point is None else as_vector(point, 3, name)


def _minimum_thresholds(minimum: float, activation_margin: float, physical: float) -> Thresholds:
    return Thresholds.from_safety(lower=minimum, activation_margin=activation_margin, lower_physical=physical)


class _Clearance(SetBasedTask):
    """sigma = ||d|| - radius for a difference vector d(state) with Jacobian J_d: J = u^T J_d,
    u = d / ||d|| (the fallback direction where d = 0)."""

    radius = 0.0

    def _difference(self, state) -> np.ndarray:
        """d: the vector whose length is measured."""
        raise NotImplementedError

    def _difference_jacobian(self, state) -> np.ndarray:
        """J_d: the 3 x nv Jacobian of d."""
        raise NotImplementedError

    def value(self, state) -> np.ndarray:
        d = self._difference(state)
        return np.array([math.sqrt(d @ d) - self.radius])

    def jacobian(self, state) -> np.ndarray:
        u, _ = unit_direction(self._difference(state))
        return (u @ self._difference_jacobian(state))[None, :]


class ObstacleDistance(_Clearance):
    """Clearance [m] between a robot point and a spherical obstacle, set-based, m = 1.

    sigma = ||p - c|| - r (Eq. 4.29 minus the radius), J = u^T J_pos with u = (p - c)/||p - c||
    (Eq. 4.30). ``obstacle`` is an :class:`tasks.Obstacle` (its centre and radius are read at
    every evaluation, so it may move) or a fixed centre (a 3-vector; radius 0). ``minimum`` is
    the safety threshold. At the centre itself u is the fallback direction (module doc).
    """

    def __init__(
        self,
        robot: UVMS,
        obstacle,
        frame: str = "ee",
        *,
        point=None,
        minimum: float = DEFAULT_CLEARANCE,
        activation_margin: float = DEFAULT_DISTANCE_ACTIVATION_MARGIN,
        physical: float = 0.0,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        robot.frame_id(frame)
        self.obstacle = obstacle if isinstance(obstacle, Obstacle) else Obstacle(obstacle)
        self.frame = frame
        self.point = _optional_point(point, "point")
        name = name or f"{frame}_{self.obstacle.name}_distance"
        super().__init__(robot, name, _minimum_thresholds(minimum, activation_margin, physical), gain)

    @property
    def radius(self) -> float:
        return self.obstacle.radius

    def _difference(self, state) -> np.ndarray:
        return self.robot.point_position(state, self.frame, self.point) - self.obstacle.centre

    def _difference_jacobian(self, state) -> np.ndarray:
        return self.robot.point_jacobian(state, self.frame, self.point)


class SelfHit(_Clearance):
    """Distance [m] between two points of the robot's own structure, set-based, m = 1 (§5.2, Fig. 5.7).

    sigma = ||p_a - p_b||, J = u^T (J_a - J_b) with u = (p_a - p_b)/||p_a - p_b||; e.g.
    ``SelfHit(robot, "ee", "joint3")``. Coincident points use the fallback direction (module doc).
    """

    def __init__(
        self,
        robot: UVMS,
        frame_a: str = "ee",
        frame_b: str = "joint3",
        *,
        point_a=None,
        point_b=None,
        minimum: float = DEFAULT_CLEARANCE,
        activation_margin: float = DEFAULT_DISTANCE_ACTIVATION_MARGIN,
        physical: float = 0.0,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        robot.frame_id(frame_a)
        robot.frame_id(frame_b)
        self.frame_a, self.frame_b = frame_a, frame_b
        self.point_a = _optional_point(point_a, "point_a")
        self.point_b = _optional_point(point_b, "point_b")
        same_offset = np.array_equal(
            np.zeros(3) if point_a is None else self.point_a, np.zeros(3) if point_b is None else self.point_b
        )
        if frame_a == frame_b and same_offset:
            raise TaskqpError(
                f"self-hit: the two points are the same point of {frame_a!r}; their distance is always 0"
            )
        name = name or f"self_hit_{frame_a}_{frame_b}"
        super().__init__(robot, name, _minimum_thresholds(minimum, activation_margin, physical), gain)

    def _difference(self, state) -> np.ndarray:
        robot = self.robot
        return robot.point_position(state, self.frame_a, self.point_a) - robot.point_position(
            state, self.frame_b, self.point_b
        )

    def _difference_jacobian(self, state) -> np.ndarray:
        robot = self.robot
        return robot.point_jacobian(state, self.frame_a, self.point_a) - robot.point_jacobian(
            state, self.frame_b, self.point_b
        )


def self_hits(
    robot: UVMS,
    frames=("ee", "joint6"),
    against=("joint2", "joint3"),
    *,
    minimum: float = DEFAULT_CLEARANCE,
    **options,
) -> list[SelfHit]:
    """One :class:`SelfHit` per pair (frame, other): Fig. 5.7's end-effector and wrist against the
    2nd and 3rd joints by default (on the Jaco2 the wrist centre is "joint6", the elbow
    "joint4"). ``options`` go to each task."""
    return [SelfHit(robot, a, b, minimum=minimum, **options) for a in frames for b in against]


class VirtualWall(SetBasedTask):
    """Signed distance [m] of a robot point from a plane, set-based, m = 1 (Eq. 4.36-4.39).

    The plane passes through ``p1``, ``p2``, ``p3``; its normal n = (p2-p1) x (p3-p1) normalised
    (Eq. 4.38) points to the allowed side: sigma = n^T (p - p1) (Eq. 4.37) >= minimum (Eq. 4.36).
    J = n^T J_pos, the derivative of Eq. (4.37) (Eq. 4.39 prints the arm part with a minus sign).
    The points are in the inertial frame, or fixed on a robot frame given by ``attached_to``
    (e.g. ``"vehicle"``: a wall protecting the vehicle's own hull, as in DexROV, where
    Eq. 4.39 uses the arm-base frame); then J is that of the point's motion relative to it.
    Collinear points raise a TaskqpError.
    """

    def __init__(
        self,
        robot: UVMS,
        p1,
        p2,
        p3,
        frame: str = "ee",
        *,
        point=None,
        attached_to: str = INERTIAL,
        minimum: float = 0.05,
        activation_margin: float = DEFAULT_DISTANCE_ACTIVATION_MARGIN,
        physical: float = 0.0,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        robot.frame_id(frame)
        name = name or f"{frame}_virtual_wall"
        self.normal, self.origin = plane_normal(p1, p2, p3, name)
        self.frame = frame
        self.point = _optional_point(point, "point")
        self.attached_to = check_reference_frame(robot, attached_to, name)
        super().__init__(robot, name, _minimum_thresholds(minimum, activation_margin, physical), gain)

    def value(self, state) -> np.ndarray:
        r = relative_position(self.robot, state, self.frame, self.point, self.attached_to)
        return np.array([self.normal @ (r - self.origin)])

    def jacobian(self, state) -> np.ndarray:
        J = relative_position_jacobian(self.robot, state, self.frame, self.point, self.attached_to)
        return (self.normal @ J)[None, :]
