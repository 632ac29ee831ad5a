"""The IK-check, step 2 of the global planner (thesis §5.1.3, Fig. 5.2): STPIK simulated on the
§5.2 hierarchy along a candidate r(t), failing at the first constraint past its safety
threshold, joint out of range or tracking error; it records the planned joint motion and
watched points (docs/planning.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from robots import UVMS
from taskqp.planning.scene import Scene
from taskqp.planning.suite import TaskSuite, build_suite
from taskqp.planning.trajectory import Trajectory
from taskqp.solvers.base import Solver, make_solver


@dataclass(frozen=True)
class IKCheckConfig:
    """``dt`` simulation step [s] (the thesis' 10 ms control step; 0.1 s, the default before,
    gives a different verdict on a few percent of random problems); ``settle`` time after r(t)
    ends [s]; tolerances: tracking error during the motion and at the goal [m], depth past a
    safety threshold [m or rad]."""

    dt: float = 0.01
    settle: float = 0.5
    tracking_tolerance: float = 0.04
    goal_tolerance: float = 0.01
    violation_tolerance: float = 0.005


@dataclass
class IKCheckResult:
    """``ok``; on failure the ``reason``, the time, the task, and the desired end-effector
    position there (where the next attempt steers away); the planned motion either way."""

    ok: bool
    reason: str
    failure_time: float | None = None
    failure_task: str | None = None
    failure_position: np.ndarray | None = None
    max_tracking_error: float = 0.0
    final_error: float = np.nan
    min_margins: dict = field(default_factory=dict)
    steps: int = 0
    time_s: float = 0.0
    plan_t: np.ndarray | None = None
    plan_q: np.ndarray | None = None
    plan_points: np.ndarray | None = None
    point_names: tuple[str, ...] = ()


def safety_margin(thresholds, value: float) -> float:
    """How far a value lies inside its safety thresholds.

    Args:
        thresholds: the task's :class:`tasks.Thresholds`.
        value: the task's value.

    Returns:
        The distance to the nearer safety threshold, negative past one (task units).
    """
    margins = []
    if thresholds.lower_safety is not None:
        margins.append(value - thresholds.lower_safety)
    if thresholds.upper_safety is not None:
        margins.append(thresholds.upper_safety - value)
    return min(margins)


class IKCheck:
    """``IKCheck(robot, suite, config).run(trajectory, scene, q_start)`` -> :class:`IKCheckResult`.

    ``solver``: the registered solver name (:func:`taskqp.make_solver`) simulated, the thesis'
    STPIK (fast search, "stpik-thesis") by default; it must report each task's error in ``task_errors``."""

    def __init__(
        self, robot: UVMS, suite: TaskSuite, config: IKCheckConfig | None = None, solver: str = "stpik-thesis"
    ) -> None:
        self.solver_name = solver
        self.robot = robot
        self.suite = suite
        self.config = config or IKCheckConfig()
        self._lower, self._upper = robot.arm.lower, robot.arm.upper

    def run(self, trajectory: Trajectory, scene: Scene, q_start) -> IKCheckResult:
        """Simulate STPIK along a candidate trajectory (module doc).

        Args:
            trajectory: the candidate r(t).
            scene: the scene it was planned in.
            q_start: the start joint positions (n,) [rad].

        Returns:
            The :class:`IKCheckResult`: ``ok`` or the reason and time [s] of the failure, the planned
            joint motion and watched points, the tightest safety margins and the run time [s].
        """
        cfg = self.config
        begin = time.perf_counter()
        built = build_suite(self.robot, self.suite, scene, trajectory)
        solver: Solver = make_solver(self.solver_name, built.hierarchy, dt=cfg.dt)
        safety = {task.name: task for task in built.set_based()}
        margins = {name: np.inf for name in safety}
        steps = int(np.ceil((trajectory.duration + cfg.settle) / cfg.dt)) + 1
        times = trajectory.t0 + cfg.dt * np.arange(steps)
        q_log = np.empty((steps, self.robot.n_joints))
        points_log = np.empty((steps, len(built.kinematics.points), 3))
        state = self.robot.state(q=q_start)
        max_error, failure = 0.0, None
        allowed: dict[str, float] = {}
        for k, t in enumerate(times):
            built.refresh(state)
            report = solver.solve(state, t)
            q_log[k] = state.q
            points_log[k] = built.kinematics.evaluate(state)[0]
            error = report.task_errors[built.ee.name]
            max_error = max(max_error, error if t <= trajectory.end_time else 0.0)
            failure = self._failure(
                report.task_errors, safety, margins, allowed, k == 0, state, error, t, trajectory
            )
            if failure is not None:
                q_log, points_log, times = q_log[: k + 1], points_log[: k + 1], times[: k + 1]
                break
            state = self.robot.integrate(state, report.zeta, cfg.dt)
        final_error = float(np.linalg.norm(trajectory.goal - self.robot.frame_pose(state)[0]))
        if failure is None and final_error > cfg.goal_tolerance:
            failure = (
                f"goal not reached: end-effector {final_error:.3f} m from it after {cfg.settle} s",
                times[-1],
                built.ee.name,
            )
        result = IKCheckResult(
            ok=failure is None,
            reason="ok" if failure is None else failure[0],
            max_tracking_error=max_error,
            final_error=final_error,
            min_margins=margins,
            steps=len(times),
            plan_t=times,
            plan_q=q_log,
            plan_points=points_log,
            point_names=tuple(built.kinematics.index),
        )
        if failure is not None:
            result.failure_time, result.failure_task = float(failure[1]), failure[2]
            result.failure_position = trajectory(failure[1])[0].copy()
        result.time_s = time.perf_counter() - begin
        return result

    def _failure(
        self,
        errors: dict,
        safety: dict,
        margins: dict,
        allowed: dict,
        first: bool,
        state,
        ee_error: float,
        t: float,
        trajectory: Trajectory,
    ):
        """(reason, time, task name) of the first violated constraint at this step, or None.

        A task past its safety threshold at the start (a re-plan from a state the local
        planner is holding there) is allowed its depth, but never deeper than its shallowest
        since: the trajectory must lead out of it."""
        cfg = self.config
        for name, depth in errors.items():
            task = safety.get(name)
            if task is None:
                continue
            margins[name] = min(margins[name], safety_margin(task.thresholds, float(task.value(state)[0])))
            limit = allowed.get(name, depth + cfg.violation_tolerance if first else cfg.violation_tolerance)
            allowed[name] = max(cfg.violation_tolerance, min(limit, depth + cfg.violation_tolerance))
            if depth > max(limit, cfg.violation_tolerance):
                return f"{name} past its safety threshold by {depth:.4f} at t = {t:.2f} s", t, name
        outside = np.flatnonzero((state.q < self._lower) | (state.q > self._upper))
        if outside.size:
            j = int(outside[0])
            return (
                f"joint q{j + 1} = {state.q[j]:.3f} rad beyond its mechanical limit at t = {t:.2f} s",
                t,
                f"q{j + 1}",
            )
        if t <= trajectory.end_time and ee_error > cfg.tracking_tolerance:
            return (
                f"tracking error {ee_error:.3f} m > {cfg.tracking_tolerance} m at t = {t:.2f} s",
                t,
                "tracking",
            )
        return None
