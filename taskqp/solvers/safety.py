"""The one-step safety check shared by the solvers (a project addition; the thesis has none).

A solver's zeta is applied for one control period dt; the state it leads to is the exact
integration on SE(3) x R^n (:meth:`robots.UVMS.integrate`), not the first-order prediction
sigma + J zeta dt the solver reasoned with. When the arm saturates the vehicle may move fast
and the two differ (e.g. a vehicle sinking past its minimum altitude while J zeta dt said it
would not). The check: no set-based task of the hierarchy may end the step deeper past its
safety threshold (depth d(sigma) >= 0, :meth:`tasks.Thresholds.classify`) than its limit

    limit = DEPTH_TOLERANCE          if d at the start <= DEPTH_TOLERANCE,
            d at the start + ROUND_OFF otherwise:

a task may cross into a DEPTH_TOLERANCE band past the threshold (the QP backends meet a bound
only to their primal accuracy) but a task that starts a step within the band ends it within
the band, and one already beyond it (a start outside its limits) goes no deeper than it was
but for round-off; when it would, zeta is shrunk by the largest factor
s in [0, 1] found by bisection (:data:`BISECTIONS` halvings) for which it does not (s = 0
always passes: the state, and so every depth, stays).

Before, the limit was max(d + ROUND_OFF, DEPTH_TOLERANCE) for every task: a task resting at
the band's edge (a vehicle pressed against its minimum altitude) was let deeper by up to
ROUND_OFF each step, 1.00003e-6 after 30 steps, which compare-solvers' "deepened past safety"
(> 1e-6) counts.

Joint limits (:class:`tasks.JointLimit`) are checked as arrays: on a robot whose joints have
one coordinate each (robots.arm makes continuous joints so), the integration moves q_i by
exactly zeta_i dt, so their end values need no integration; the other tasks are evaluated on
the integrated state (the integration is skipped when there are none).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taskqp.errors import TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.joint_limits import JointLimitArrays, is_joint_limit, one_coordinate_joints
from tasks import SetBasedTask

#: The band past a safety threshold a step may end in [task units: m or rad]. The QP backends
#: meet a bound to their primal tolerance (1e-9..1e-7, interior-point ones looser): a tighter
#: band shrinks their at-the-bound steps to a crawl for nothing. 1e-6 is also the depth
#: compare-solvers counts as a violation.
DEPTH_TOLERANCE = 1e-6
#: Depth a step may add to a task already beyond that band (round-off) [task units].
ROUND_OFF = 1e-12
#: Halvings of the bisection on the step factor (resolution 2^-BISECTIONS of the step).
BISECTIONS = 16


@dataclass(frozen=True)
class SafetyOutcome:
    """The checked step: ``zeta`` (nv,) [m/s, rad/s], ``factor`` applied (1: passed as is) and
    the tasks that would have gone deeper (empty when it passed)."""

    zeta: np.ndarray
    factor: float
    deepened: tuple[str, ...]


class OneStepSafety:
    """``OneStepSafety(hierarchy).check(state, zeta, dt) -> SafetyOutcome`` (module doc)."""

    def __init__(self, hierarchy: Hierarchy) -> None:
        if not isinstance(hierarchy, Hierarchy):
            raise TaskqpError(f"OneStepSafety needs a taskqp.Hierarchy, got {type(hierarchy).__name__}")
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        self._version = -1
        self._tasks: list[SetBasedTask] = []
        self._joint_positions = np.zeros(0, dtype=np.intp)
        self._joints: JointLimitArrays | None = None
        self._others: list[tuple[int, SetBasedTask]] = []

    def _set_based(self) -> list[SetBasedTask]:
        if self._version != self.hierarchy.version:
            self._tasks = [
                task
                for level in self.hierarchy.enabled_levels()
                for task in level
                if isinstance(task, SetBasedTask)
            ]
            robot = self.robot
            simple = one_coordinate_joints(robot)  # the step moves q_i by exactly zeta_i dt
            joint = [k for k, t in enumerate(self._tasks) if simple and is_joint_limit(t)]
            self._joint_positions = np.array(joint, dtype=np.intp)
            self._joints = JointLimitArrays([self._tasks[k] for k in joint], robot) if joint else None
            self._others = [(k, t) for k, t in enumerate(self._tasks) if k not in joint]
            self._version = self.hierarchy.version
        return self._tasks

    def _depths(self, state, zeta: np.ndarray | None = None, dt: float = 0.0) -> np.ndarray:
        """Each task's depth past safety at ``state``, or after the step ``zeta`` (nv,) for
        ``dt``: the joint limits' values q_i + zeta_i dt are Pinocchio's integration of a
        1-coordinate joint (bitwise), the other tasks' from the integrated state."""
        depths = np.empty(len(self._tasks))
        joints = self._joints
        if joints is not None:
            joints.refresh()
            values = joints.values(state)
            if zeta is not None:
                values = values + zeta[joints.columns] * dt
            depths[self._joint_positions] = joints.depths(values)
        if self._others:
            at = state if zeta is None else self.robot.integrate(state, zeta, dt)
            for k, task in self._others:
                depths[k] = task.thresholds.classify(float(task.value(at)[0]))[1]
        return depths

    def check(self, state, zeta: np.ndarray, dt: float) -> SafetyOutcome:
        """Shrink zeta until the exactly integrated step deepens no task past safety.

        Args:
            state: the state the step starts from.
            zeta: the solver's velocity (nv,) [m/s, rad/s].
            dt: the control period the step is applied for [s] (> 0).

        Returns:
            The :class:`SafetyOutcome`.

        Raises:
            TaskqpError: dt is not > 0.
        """
        if not dt > 0:
            raise TaskqpError(f"the one-step safety check needs dt > 0 [s], got {dt!r}")
        tasks = self._set_based()
        if not tasks:
            return SafetyOutcome(zeta, 1.0, ())
        limit = depth_limits(self._depths(state))

        def excess(factor: float) -> np.ndarray:
            return self._depths(state, factor * zeta, dt) - limit

        first = excess(1.0)
        if np.all(first <= 0.0):
            return SafetyOutcome(zeta, 1.0, ())
        deepened = tuple(t.name for t, e in zip(tasks, first) if e > 0.0)
        low, high = 0.0, 1.0
        for _ in range(BISECTIONS):
            middle = 0.5 * (low + high)
            if np.all(excess(middle) <= 0.0):
                low = middle
            else:
                high = middle
        return SafetyOutcome(zeta * low, low, deepened)


def depth_limits(start: np.ndarray) -> np.ndarray:
    """The deepest each task may end a step past its safety threshold (module doc): the band
    DEPTH_TOLERANCE for a task starting within it, else its start depth + ROUND_OFF.

    Args:
        start: the tasks' depths past safety at the start of the step [task units], >= 0.

    Returns:
        The limits, same shape [task units].
    """
    return np.where(start <= DEPTH_TOLERANCE, DEPTH_TOLERANCE, start + ROUND_OFF)


__all__ = ["BISECTIONS", "DEPTH_TOLERANCE", "ROUND_OFF", "OneStepSafety", "SafetyOutcome", "depth_limits"]
