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
from robots.validation import as_vector
from taskqp.planning.ik_kernel import (
    FAILED,
    JOINT_LIMIT,
    NOT_FINITE,
    PAST_SAFETY,
    CompiledCheck,
    compile_check,
    run_loop,
)
from taskqp.planning.scene import Scene, Workspace
from taskqp.planning.suite import TaskSuite, build_suite
from taskqp.planning.trajectory import Trajectory, time_parametrise
from taskqp.solvers.base import Solver, make_solver
from taskqp.solvers.stpik import kernels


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
    STPIK (fast search, "stpik-thesis") by default; it must report each task's error in ``task_errors``.
    ``compiled_loop``: run the whole loop in one numba call where :mod:`taskqp.planning.ik_kernel`
    covers it (False: the Python loop, calling the solver step by step); ``loops`` counts the
    checks run each way ("compiled", "python")."""

    def __init__(
        self,
        robot: UVMS,
        suite: TaskSuite,
        config: IKCheckConfig | None = None,
        solver: str = "stpik-thesis",
        *,
        compiled_loop: bool = True,
    ) -> None:
        self.solver_name = solver
        self.compiled_loop = compiled_loop
        self.loops = {"compiled": 0, "python": 0}
        self.robot = robot
        self.suite = suite
        self.config = config or IKCheckConfig()
        self._lower, self._upper = robot.arm.lower, robot.arm.upper
        self._tables: tuple[tuple, CompiledCheck | None] | None = None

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
        q_start = as_vector(q_start, self.robot.n_joints, "q_start")  # the compiled loop does not check
        steps = int(np.ceil((trajectory.duration + cfg.settle) / cfg.dt)) + 1
        times = trajectory.t0 + cfg.dt * np.arange(steps)
        n_points = len(self.suite.points)
        q_log = np.empty((steps, self.robot.n_joints))
        points_log = np.empty((steps, n_points, 3))
        compiled = self._compiled(trajectory, scene)
        outcome = (
            self._run_compiled(compiled, trajectory, q_start, times, q_log, points_log)
            if compiled is not None
            else None
        )
        ee_name = compiled.names[compiled.ee_index] if compiled is not None else ""
        if outcome is None:
            built = build_suite(self.robot, self.suite, scene, trajectory)
            ee_name = built.ee.name
            solver: Solver = make_solver(self.solver_name, built.hierarchy, dt=cfg.dt)
            safety = {task.name: task for task in built.set_based()}
            outcome = self._run_python(built, solver, safety, trajectory, q_start, times, q_log, points_log)
            self.loops["python"] += 1
        else:
            self.loops["compiled"] += 1
        failure, k, max_error, margins, state = outcome
        if failure is not None:
            q_log, points_log, times = q_log[: k + 1], points_log[: k + 1], times[: k + 1]
        final_error = float(np.linalg.norm(trajectory.goal - self.robot.frame_pose(state)[0]))
        if failure is None and final_error > cfg.goal_tolerance:
            failure = (
                f"goal not reached: end-effector {final_error:.3f} m from it after {cfg.settle} s",
                times[-1],
                ee_name,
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
            point_names=self.suite.point_names(),
        )
        if failure is not None:
            result.failure_time, result.failure_task = float(failure[1]), failure[2]
            result.failure_position = trajectory(failure[1])[0].copy()
        result.time_s = time.perf_counter() - begin
        return result

    def _compiled(self, trajectory: Trajectory, scene: Scene) -> CompiledCheck | None:
        """The compiled loop's tables for this scene, or None (the Python loop runs).

        They depend on the robot, suite, scene, solver and step only (r(t) is written at every
        step), so they are kept for the next check of the same scene object (the attempts of a
        plan, the plans of a benchmark)."""
        if not (self.compiled_loop and kernels.enabled()):
            return None
        key = (scene, self.suite, self.config, self.solver_name)
        cached = self._tables
        if cached is not None and all(a is b for a, b in zip(cached[0], key)):
            return cached[1]
        built = build_suite(self.robot, self.suite, scene, trajectory)
        solver = make_solver(self.solver_name, built.hierarchy, dt=self.config.dt)
        compiled = compile_check(self.robot, built, solver)
        self._tables = (key, compiled)
        return compiled

    def warm_up(self) -> None:
        """Load the compiled loop (numba's cache; compiled on its first use) with a short check
        in free space, so that the first real check's time does not include it."""
        q = np.clip(np.zeros(self.robot.n_joints), self._lower, self._upper)
        start = self.robot.frame_pose(self.robot.state(q=q))[0]
        trajectory = time_parametrise(np.array([start, start + [0.0, 0.0, 1e-3]]))
        self.run(trajectory, Scene(Workspace(start - 10.0, start + 10.0)), q)

    def _run_python(self, built, solver, safety, trajectory, q_start, times, q_log, points_log):
        """The loop in Python, the reference: (failure or None, its step, max tracking error,
        margins, last state)."""
        cfg = self.config
        margins = {name: np.inf for name in safety}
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
                return failure, k, max_error, margins, state
            state = self.robot.integrate(state, report.zeta, cfg.dt)
        return None, len(times) - 1, max_error, margins, state

    def _run_compiled(self, compiled: CompiledCheck, trajectory, q_start, times, q_log, points_log):
        """The loop in one numba call (:mod:`taskqp.planning.ik_kernel`), the outcome as
        :meth:`_run_python` gives it; None when a step needs the Python loop."""
        cfg = self.config
        desired, rates = trajectory.sample(times)
        outcome, kind, index, value, logged, max_error, q = run_loop(
            compiled,
            np.asarray(q_start, dtype=float),
            times,
            desired,
            rates,
            trajectory.end_time,
            self._lower,
            self._upper,
            cfg.dt,
            cfg.tracking_tolerance,
            cfg.violation_tolerance,
            q_log,
            points_log,
        )
        if outcome == NOT_FINITE:
            return None
        margins = {name: float(compiled.margins[i]) for name, i in compiled.safety_index.items()}
        state = self.robot.state(q=q)
        failure = None
        if outcome == FAILED:
            t = times[logged - 1]
            if kind == PAST_SAFETY:
                name = compiled.names[index]
                failure = (f"{name} past its safety threshold by {value:.4f} at t = {t:.2f} s", t, name)
            elif kind == JOINT_LIMIT:
                failure = self._beyond_limit(index, value, t)
            else:
                failure = self._tracking(value, t)
        return failure, logged - 1, float(max_error), margins, state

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
            return self._beyond_limit(j, state.q[j], t)
        if t <= trajectory.end_time and ee_error > cfg.tracking_tolerance:
            return self._tracking(ee_error, t)
        return None

    @staticmethod
    def _beyond_limit(j: int, q: float, t: float) -> tuple[str, float, str]:
        return f"joint q{j + 1} = {q:.3f} rad beyond its mechanical limit at t = {t:.2f} s", t, f"q{j + 1}"

    def _tracking(self, error: float, t: float) -> tuple[str, float, str]:
        tolerance = self.config.tracking_tolerance
        return f"tracking error {error:.3f} m > {tolerance} m at t = {t:.2f} s", t, "tracking"
