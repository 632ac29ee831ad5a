"""Watched points of the robot and their kinematics, computed once per state for many tasks.

A :class:`RobotPoint` is a frame of the robot and an optional offset in that frame; a
:class:`PointKinematics` evaluates the positions and linear Jacobians of all its points with one
call of :meth:`robots.UVMS.points_kinematics` per state object, and the distance tasks built on
its :meth:`~PointKinematics.watch` handles share that evaluation (the planner's IK-check runs
the whole §5.2 hierarchy along every candidate trajectory: the point kinematics dominate).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robots import UVMS, State
from robots.errors import TaskqpError
from robots.validation import as_vector


@dataclass(frozen=True)
class RobotPoint:
    """A watched point called ``name``: robot ``frame`` and an ``offset`` [m] in that frame."""

    name: str
    frame: str
    offset: tuple[float, float, float] | None = None


class PointKinematics:
    """Positions (k, 3) [m] and linear Jacobians (k, 3, nv) of the watched points, computed once
    per state object and shared by every task built on it (Eq. 2.33-2.35)."""

    def __init__(self, robot: UVMS, points: Sequence[RobotPoint]) -> None:
        self.robot = robot
        self.points = tuple(points)
        self.index = {p.name: i for i, p in enumerate(self.points)}
        if len(self.index) != len(self.points):
            raise TaskqpError(f"watched point names must be unique, got {[p.name for p in self.points]}")
        self._frame_ids = [robot.frame_id(p.frame) for p in self.points]
        self._offsets: list[np.ndarray | None] = [
            None if p.offset is None else as_vector(p.offset, 3, f"{p.name} offset") for p in self.points
        ]
        self._state: State | None = None
        self._positions = np.zeros((len(self.points), 3))
        self._jacobians = np.zeros((len(self.points), 3, robot.nv))

    def evaluate(self, state: State) -> tuple[np.ndarray, np.ndarray]:
        """The watched points' kinematics at ``state``.

        Args:
            state: the robot state (recomputed only when it is a new state object).

        Returns:
            (positions, jacobians): (k, 3) [m] and (k, 3, nv); overwritten at the next state.
        """
        if state is not self._state:
            self.robot.fill_points_kinematics(
                state, self._frame_ids, self._offsets, self._positions, self._jacobians
            )
            self._state = state
        return self._positions, self._jacobians

    def watch(self, name: str) -> WatchedPoint:
        """A handle on the watched point ``name``, for a task.

        Args:
            name: one of the points' names.

        Returns:
            The :class:`WatchedPoint`; an unknown name raises a TaskqpError.
        """
        if name not in self.index:
            raise TaskqpError(f"unknown robot point {name!r}; watched points: {', '.join(self.index)}")
        row = self.index[name]
        return WatchedPoint(self, row, self.points[row], self._offsets[row])


@dataclass(frozen=True)
class WatchedPoint:
    """One point of a :class:`PointKinematics` (its row), as a task reads it."""

    kinematics: PointKinematics
    row: int
    point: RobotPoint
    offset: np.ndarray | None

    @property
    def name(self) -> str:
        return self.point.name

    @property
    def frame(self) -> str:
        return self.point.frame

    def evaluate(self, state: State) -> tuple[np.ndarray, np.ndarray]:
        """The point's kinematics.

        Args:
            state: the robot state.

        Returns:
            (position (3,) [m], linear Jacobian (3, nv)); views overwritten at the next state.
        """
        positions, jacobians = self.kinematics.evaluate(state)
        return positions[self.row], jacobians[self.row]


def single_point(robot: UVMS, frame: str, offset=None, name: str | None = None) -> WatchedPoint:
    """A watched point of its own: ``frame`` and ``offset`` [m] (None: the frame origin).

    Args:
        robot: the robot model.
        frame: a frame name of ``robot``.
        offset: the point in the frame's coordinates [m], or None.
        name: the point's name (default: the frame's).

    Returns:
        The :class:`WatchedPoint`.
    """
    point = RobotPoint(name or frame, frame, None if offset is None else tuple(as_vector(offset, 3, "point")))
    return PointKinematics(robot, (point,)).watch(point.name)
