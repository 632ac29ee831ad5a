"""Distance tasks, set-based, m = 1: obstacles of any shape (Eq. 4.29-4.30), self-hits (§5.2),
virtual walls (Eq. 4.36-4.39).

A robot point is a frame name ("ee", "jointN" for the N-th joint's axis origin, "linkN",
"base", "vehicle") and an optional offset ``point`` in that frame's coordinates, or a
:class:`tasks.points.WatchedPoint` whose kinematics many tasks share (the planner's §5.2 suite).
The physical threshold defaults to 0 (contact) and the activation threshold sits
``activation_margin`` beyond the minimum; for full control assign ``task.thresholds``.

Where the distance's gradient direction is undefined (two coincident points), the unit
direction is :data:`tasks.geometry.FALLBACK_DIRECTION` (NED up): the value is still the
(zero) distance and the Jacobian that of moving the point along that direction; never NaN.
"""

from __future__ import annotations

from abc import abstractmethod
from collections.abc import Callable

import numpy as np

from robots import UVMS, State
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
from tasks.points import WatchedPoint, single_point
from tasks.shapes import Box, Plane, Shape, ShapeLookup, Sphere

#: Default clearance [m] and activation margin [m] of the distance tasks.
DEFAULT_CLEARANCE = 0.1
DEFAULT_DISTANCE_ACTIVATION_MARGIN = 0.05

#: Shapes that are immutable snapshots: a task may reuse its evaluation for the same state.
_SNAPSHOTS = (Sphere, Box, Plane)


def distance_thresholds(minimum: float, activation_margin: float, physical: float) -> Thresholds:
    """Lower-bound thresholds of a distance: physical <= minimum <= minimum + activation_margin.

    Args:
        minimum: the safety threshold [m].
        activation_margin: activation threshold beyond the safety one [m].
        physical: the physical (contact) threshold [m].

    Returns:
        The :class:`tasks.Thresholds` (Fig. 4.1).
    """
    return Thresholds.from_safety(lower=minimum, activation_margin=activation_margin, lower_physical=physical)


def _watched(robot: UVMS, frame: str | WatchedPoint, point, argument: str) -> WatchedPoint:
    if isinstance(frame, WatchedPoint):
        if point is not None:
            raise TaskqpError(f"{argument}: a watched point carries its own offset; give no point")
        if frame.kinematics.robot is not robot:
            raise TaskqpError(f"{argument}: the watched point belongs to another robot")
        return frame
    return single_point(robot, frame, point)


class _DistanceRow(SetBasedTask):
    """A distance task whose value and Jacobian row are computed together by ``_evaluate``."""

    _value: np.ndarray
    _jacobian: np.ndarray

    @abstractmethod
    def _evaluate(self, state: State) -> None:
        """Set ``_value`` (1,) and ``_jacobian`` (1, nv) for ``state`` (or keep them if current)."""

    def value(self, state) -> np.ndarray:
        self._evaluate(state)
        return self._value.copy()

    def jacobian(self, state) -> np.ndarray:
        self._evaluate(state)
        return self._jacobian


class ObstacleDistance(_DistanceRow):
    """Clearance [m] between a robot point and an obstacle of any shape, set-based, m = 1.

    sigma = the shape's signed clearance at p (for a sphere ||p - c|| - r, Eq. 4.29 minus the
    radius), J = g^T J_pos with g its unit gradient (Eq. 4.30; for a plane n, Eq. 4.39).
    ``obstacle`` is a :class:`tasks.Obstacle` (a sphere whose centre and radius are read at every
    evaluation, so it may move), a fixed centre (a 3-vector; radius 0), a
    :class:`tasks.shapes.Sphere`, :class:`~tasks.shapes.Box` or :class:`~tasks.shapes.Plane`, or,
    with ``scene``, the name of an obstacle looked up in ``scene.obstacle(name)`` at every
    evaluation (NaN value and zero Jacobian while it is absent: not perceived yet).
    ``minimum`` is the safety threshold. At a sphere's centre g is the fallback direction.
    """

    def __init__(
        self,
        robot: UVMS,
        obstacle,
        frame: str | WatchedPoint = "ee",
        *,
        point=None,
        scene: ShapeLookup | None = None,
        minimum: float = DEFAULT_CLEARANCE,
        activation_margin: float = DEFAULT_DISTANCE_ACTIVATION_MARGIN,
        physical: float = 0.0,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        self.watched = _watched(robot, frame, point, "obstacle distance")
        self.frame = self.watched.frame
        self.point = self.watched.offset
        self._source: Callable[[], Shape | None]
        #: the scene the obstacle is looked up in at every evaluation (None: a fixed shape)
        self.scene = scene
        if scene is not None:
            if not isinstance(obstacle, str):
                raise TaskqpError(f"with a scene, obstacle must be an obstacle's name, got {obstacle!r}")
            label, lookup = obstacle, scene.obstacle
            self._source = lambda: lookup(label)
            self._cacheable = True
        else:
            shape: Shape = obstacle if isinstance(obstacle, (Obstacle, *_SNAPSHOTS)) else Obstacle(obstacle)
            label = shape.name
            self._source = lambda: shape
            self._cacheable = isinstance(shape, _SNAPSHOTS)
        self._state: State | None = None
        self._shape: Shape | None = None
        self._value = np.zeros(1)
        self._jacobian = np.zeros((1, robot.nv))
        name = name or f"{self.watched.name}_{label}_distance"
        super().__init__(robot, name, distance_thresholds(minimum, activation_margin, physical), gain)

    @property
    def obstacle(self):
        """The obstacle's current shape (None while a scene does not hold it)."""
        return self._source()

    @property
    def radius(self) -> float:
        """The radius [m] of a spherical obstacle (0 for other shapes)."""
        return float(getattr(self.obstacle, "radius", 0.0))

    def _evaluate(self, state: State) -> None:
        shape = self._source()
        if self._cacheable and state is self._state and shape is self._shape:
            return
        p, J = self.watched.evaluate(state)
        if shape is None:
            self._value = np.array([np.nan])
            self._jacobian = np.zeros((1, self.robot.nv))
        else:
            value, gradient = shape.clearance_gradient(p)
            self._value = np.array([value])
            self._jacobian = (gradient @ J)[None, :]
        self._state, self._shape = state, shape


class SelfHit(_DistanceRow):
    """Distance [m] between two points of the robot's own structure, set-based, m = 1 (§5.2, Fig. 5.7).

    sigma = ||p_a - p_b||, J = u^T (J_a - J_b) with u = (p_a - p_b)/||p_a - p_b||; e.g.
    ``SelfHit(robot, "ee", "joint3")``, or two watched points of one
    :class:`tasks.points.PointKinematics`. Coincident points use the fallback direction.
    """

    def __init__(
        self,
        robot: UVMS,
        frame_a: str | WatchedPoint = "ee",
        frame_b: str | WatchedPoint = "joint3",
        *,
        point_a=None,
        point_b=None,
        minimum: float = DEFAULT_CLEARANCE,
        activation_margin: float = DEFAULT_DISTANCE_ACTIVATION_MARGIN,
        physical: float = 0.0,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        self.a = _watched(robot, frame_a, point_a, "self-hit")
        self.b = _watched(robot, frame_b, point_b, "self-hit")
        self.frame_a, self.frame_b = self.a.frame, self.b.frame
        self.point_a, self.point_b = self.a.offset, self.b.offset
        same_offset = np.array_equal(
            np.zeros(3) if self.point_a is None else self.point_a,
            np.zeros(3) if self.point_b is None else self.point_b,
        )
        if self.frame_a == self.frame_b and same_offset:
            raise TaskqpError(
                f"self-hit: the two points are the same point of {self.frame_a!r}; their distance is always 0"
            )
        self._state: State | None = None
        self._value = np.zeros(1)
        self._jacobian = np.zeros((1, robot.nv))
        name = name or f"self_hit_{self.a.name}_{self.b.name}"
        super().__init__(robot, name, distance_thresholds(minimum, activation_margin, physical), gain)

    def _evaluate(self, state: State) -> None:
        if state is self._state:
            return
        p_a, J_a = self.a.evaluate(state)
        p_b, J_b = self.b.evaluate(state)
        u, norm = unit_direction(p_a - p_b)
        self._value = np.array([norm])
        self._jacobian = (u @ (J_a - J_b))[None, :]
        self._state = state


def self_hits(
    robot: UVMS,
    frames=("ee", "joint6"),
    against=("joint2", "joint3"),
    *,
    minimum: float = DEFAULT_CLEARANCE,
    **options,
) -> list[SelfHit]:
    """One :class:`SelfHit` per pair (frame, other) (Fig. 5.7).

    By default the end-effector and the wrist against the 2nd and 3rd joints (on the Jaco2 the
    wrist centre is "joint6", the elbow "joint4").

    Args:
        robot: the robot model.
        frames: the frames whose points are watched.
        against: the frames they must keep away from.
        minimum: the safety distance [m].
        **options: further keyword arguments of each :class:`SelfHit`.

    Returns:
        The tasks, len(frames) * len(against) of them.
    """
    return [SelfHit(robot, a, b, minimum=minimum, **options) for a in frames for b in against]


class VirtualWall(SetBasedTask):
    """Signed distance [m] of a robot point from a plane, set-based, m = 1 (Eq. 4.36-4.39).

    The plane passes through ``p1``, ``p2``, ``p3``; its normal n = (p2-p1) x (p3-p1) normalised
    (Eq. 4.38) points to the allowed side: sigma = n^T (p - p1) (Eq. 4.37) >= minimum (Eq. 4.36).
    J = n^T J_pos, the derivative of Eq. (4.37) (Eq. 4.39 prints the arm part with a minus sign).
    The points are in the inertial frame, or fixed on a robot frame given by ``attached_to``
    (e.g. ``"vehicle"``: a wall protecting the vehicle's own hull, as in DexROV, where
    Eq. 4.39 uses the arm-base frame); then J is that of the point's motion relative to it.
    Collinear points raise a TaskqpError. An inertial wall is also an :class:`ObstacleDistance`
    from a :class:`tasks.shapes.Plane`; this task adds the attached walls.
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
        self.point = None if point is None else as_vector(point, 3, "point")
        self.attached_to = check_reference_frame(robot, attached_to, name)
        super().__init__(robot, name, distance_thresholds(minimum, activation_margin, physical), gain)

    def value(self, state) -> np.ndarray:
        r = relative_position(self.robot, state, self.frame, self.point, self.attached_to)
        return np.array([self.normal @ (r - self.origin)])

    def jacobian(self, state) -> np.ndarray:
        J = relative_position_jacobian(self.robot, state, self.frame, self.point, self.attached_to)
        return (self.normal @ J)[None, :]
