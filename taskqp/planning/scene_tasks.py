"""Set-based distance tasks of the planner's task list (thesis §5.2), on a shared point cache.

The §5.2 library: distances of user-defined robot points (end-effector, wrist, elbow) from the
obstacles of the scene (Eq. 4.29-4.30, here for spheres and boxes), from Cartesian virtual
walls (Eq. 4.36-4.39) and from other points of the structure (self-hit). ``tasks/`` has
per-task versions for spheres; these add boxes and read every watched point's position and
Jacobian from one :class:`PointKinematics` evaluated once per state, because the IK-check
simulates the whole hierarchy along every candidate trajectory and the tasks dominate its cost.

Obstacles are read from a :class:`SceneView` at every evaluation, so a perception update moves
them for the next control step; an obstacle absent from the view (not perceived yet) gives a
NaN value and the caller keeps its task disabled (``Hierarchy.disable``, §4.3.2).
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots import UVMS
from robots.rotations import skew
from robots.validation import as_vector
from taskqp.errors import TaskqpError
from taskqp.planning.scene import FALLBACK_GRADIENT, Plane, Scene
from tasks import SetBasedTask, Thresholds


@dataclass(frozen=True)
class RobotPoint:
    """A watched point: ``frame`` of the robot and an ``offset`` [m] in that frame."""

    name: str
    frame: str
    offset: tuple[float, float, float] | None = None


_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class PointKinematics:
    """Positions (k, 3) and linear Jacobians (k, 3, nv) of the watched points, computed once
    per state object and shared by every task built on it (Pinocchio's frame Jacobians in
    LOCAL_WORLD_ALIGNED, Eq. 2.34, after one forward-kinematics pass of the robot)."""

    def __init__(self, robot: UVMS, points: tuple[RobotPoint, ...]) -> None:
        self.robot = robot
        self.points = tuple(points)
        self.index = {p.name: i for i, p in enumerate(self.points)}
        self._frame_ids = [robot.frame_id(p.frame) for p in self.points]
        self._offsets = [
            None if p.offset is None else as_vector(p.offset, 3, f"{p.name} offset") for p in self.points
        ]
        self._state = None
        self._positions = np.zeros((len(self.points), 3))
        self._jacobians = np.zeros((len(self.points), 3, robot.nv))

    def evaluate(self, state) -> tuple[np.ndarray, np.ndarray]:
        if state is not self._state:
            robot = self.robot
            robot.frame_pose(state, self.points[0].frame)  # one forward-kinematics pass, cached by the robot
            for i, (frame_id, offset) in enumerate(zip(self._frame_ids, self._offsets)):
                placement = robot.data.oMf[frame_id]
                J = pin.getFrameJacobian(robot.model, robot.data, frame_id, _LWA)
                if offset is None:
                    self._positions[i] = placement.translation
                    self._jacobians[i] = J[:3]
                else:
                    offset_I = placement.rotation @ offset
                    self._positions[i] = placement.translation + offset_I
                    self._jacobians[i] = J[:3] - skew(offset_I) @ J[3:]
            self._state = state
        return self._positions, self._jacobians


class SceneView:
    """The scene the tasks read: a fixed snapshot (IK-check) or one the local loop replaces
    after every perception update (:meth:`update`)."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene

    def update(self, scene: Scene) -> None:
        self.scene = scene


def distance_thresholds(safety: float, activation_margin: float, physical: float) -> Thresholds:
    """Lower-bound thresholds: physical <= safety <= safety + activation_margin (Fig. 4.1)."""
    return Thresholds.from_safety(lower=safety, activation_margin=activation_margin, lower_physical=physical)


class _PointTask(SetBasedTask):
    """sigma = clearance(p), J = g^T J_p with g the clearance's unit gradient; value and
    Jacobian are computed together once per state."""

    def __init__(
        self, kinematics: PointKinematics, point: str, name: str, thresholds: Thresholds, gain: float
    ) -> None:
        if point not in kinematics.index:
            raise TaskqpError(
                f"{name}: unknown robot point {point!r}; watched points: {', '.join(kinematics.index)}"
            )
        super().__init__(kinematics.robot, name, thresholds, gain)
        self.kinematics = kinematics
        self.point = point
        self._row = kinematics.index[point]
        self._state = None
        self._value = np.zeros(1)
        self._jacobian = np.zeros((1, kinematics.robot.nv))

    @abstractmethod
    def _clearance(self, p: np.ndarray, state) -> tuple[float, np.ndarray, np.ndarray | None]:
        """(clearance, unit gradient, Jacobian of a second point to subtract, or None) at p."""

    def _evaluate(self, state) -> None:
        if state is self._state:
            return
        positions, jacobians = self.kinematics.evaluate(state)
        value, gradient, other = self._clearance(positions[self._row], state)
        J = jacobians[self._row] if other is None else jacobians[self._row] - other
        self._value = np.array([value])
        self._jacobian = (gradient @ J)[None, :]
        self._state = state

    def value(self, state) -> np.ndarray:
        self._evaluate(state)
        return self._value.copy()

    def jacobian(self, state) -> np.ndarray:
        self._evaluate(state)
        return self._jacobian


class ObstacleClearance(_PointTask):
    """Clearance [m] of a robot point from the surface of obstacle ``obstacle`` (sphere or box)
    of the viewed scene (Eq. 4.29-4.30); NaN (zero Jacobian) while it is not perceived."""

    def __init__(
        self,
        kinematics,
        point: str,
        view: SceneView,
        obstacle: str,
        thresholds: Thresholds,
        *,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        self.view = view
        self.obstacle = obstacle
        super().__init__(kinematics, point, name or f"{point}_{obstacle}", thresholds, gain)

    def _clearance(self, p, state):
        shape = self.view.scene.obstacle(self.obstacle)
        if shape is None:
            return np.nan, FALLBACK_GRADIENT * 0.0, None
        value, gradient = shape.clearance_gradient(p)
        return value, gradient, None


class WallClearance(_PointTask):
    """Signed distance [m] of a robot point from a virtual wall, n^T (p - p1) (Eq. 4.37)."""

    def __init__(
        self,
        kinematics,
        point: str,
        wall: Plane,
        thresholds: Thresholds,
        *,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        self.wall = wall
        super().__init__(kinematics, point, name or f"{point}_{wall.name}", thresholds, gain)

    def _clearance(self, p, state):
        value, gradient = self.wall.clearance_gradient(p)
        return value, gradient, None


class SelfClearance(_PointTask):
    """Self-hit (§5.2, Fig. 5.7): distance [m] between two watched points of the structure,
    ||p_a - p_b||, J = u^T (J_a - J_b)."""

    def __init__(
        self,
        kinematics,
        point: str,
        other: str,
        thresholds: Thresholds,
        *,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        if other not in kinematics.index:
            raise TaskqpError(
                f"self-hit: unknown robot point {other!r}; watched points: {', '.join(kinematics.index)}"
            )
        if other == point:
            raise TaskqpError(f"self-hit: {point!r} against itself is always 0")
        self.other = other
        self._other_row = kinematics.index[other]
        super().__init__(kinematics, point, name or f"self_hit_{point}_{other}", thresholds, gain)

    def _clearance(self, p, state):
        positions, jacobians = self.kinematics.evaluate(state)
        d = p - positions[self._other_row]
        norm = float(np.sqrt(d @ d))
        gradient = FALLBACK_GRADIENT if norm < 1e-12 else d / norm
        return norm, gradient, jacobians[self._other_row]
