"""Joint-limit tasks (:class:`tasks.JointLimit`, Eq. 4.31-4.32) of a solver as arrays.

A joint limit's value is a joint coordinate q_i and its Jacobian the constant e_i^T, so a
group of them is evaluated in one gather: values and depths past safety (bitwise the numbers
of :meth:`tasks.Thresholds.classify`).
"""

from __future__ import annotations

import numpy as np

from tasks import JointLimit


def _threshold(value: float | None, absent: float) -> float:
    return absent if value is None else float(value)


def is_joint_limit(task) -> bool:
    """True for a :class:`tasks.JointLimit` itself (a subclass may redefine its value)."""
    return type(task) is JointLimit


def one_coordinate_joints(robot) -> bool:
    """True when every joint of the arm has one coordinate (nq = nv on the arm; robots.arm makes
    continuous joints so): the exact integration then moves q_i by exactly zeta_i dt."""
    return robot.model.nq - robot.model.nv == (1 if robot.floating else 0)


class JointLimitArrays:
    """``JointLimitArrays(tasks, robot)``: the tasks' joints, velocity columns, Jacobian rows
    and thresholds (absent sides +-inf); thresholds are re-read by :meth:`refresh` when a task's
    Thresholds object was replaced."""

    def __init__(self, tasks, robot) -> None:
        self.tasks = tuple(tasks)
        self.names = tuple(task.name for task in self.tasks)
        self.joints = np.array([task.joint for task in self.tasks], dtype=np.intp)
        self.columns = self.joints + (robot.nv - robot.n_joints)
        self.rows = np.zeros((len(self.tasks), robot.nv))
        self.rows[np.arange(len(self.tasks)), self.columns] = 1.0  # Eq. (4.32): J = e_i^T
        self._read_thresholds()

    def _read_thresholds(self) -> None:
        self.thresholds = tuple(task.thresholds for task in self.tasks)
        th = self.thresholds
        self.lower_safety = np.array([_threshold(t.lower_safety, -np.inf) for t in th])
        self.upper_safety = np.array([_threshold(t.upper_safety, np.inf) for t in th])
        self.lower_activation = np.array([_threshold(t.lower_activation, -np.inf) for t in th])
        self.upper_activation = np.array([_threshold(t.upper_activation, np.inf) for t in th])

    def refresh(self) -> None:
        """Re-read the thresholds if a task's Thresholds object was replaced."""
        for task, seen in zip(self.tasks, self.thresholds):
            if task.thresholds is not seen:
                self._read_thresholds()
                return

    def values(self, state) -> np.ndarray:
        """sigma = q_i of each task (a copy)."""
        return state.q[self.joints]

    def depths(self, value: np.ndarray) -> np.ndarray:
        """Each depth past safety, max(v - upper, lower - v, 0): Thresholds.classify's depth,
        which is 0 wherever no activation threshold is crossed (they lie inside the safety ones)."""
        return np.maximum(np.maximum(value - self.upper_safety, self.lower_safety - value), 0.0)


__all__ = ["JointLimitArrays", "is_joint_limit", "one_coordinate_joints"]
