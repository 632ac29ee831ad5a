"""Checks of a run that do not trust the planner: constraint margins from the logged task
values, and clearances recomputed from the logged joint positions by forward kinematics
against the perceived scene at each instant (the figures of Fig. 5.5-5.7 and the summaries).
"""

from __future__ import annotations

import numpy as np

from robots import UVMS
from taskqp.planning.perception import ScriptedPerception
from taskqp.planning.suite import SuiteTasks
from taskqp.simulation import SimulationLog
from tasks.points import PointKinematics, RobotPoint

#: Depth past a safety threshold still counted as "at" it [m or rad] (first-order tracking).
SAFETY_TOLERANCE = 0.005


def constraint_report(log: SimulationLog, tasks: SuiteTasks, tolerance: float = SAFETY_TOLERANCE) -> dict:
    """Constraint margins of a run from its logged task values.

    Args:
        log: the simulation log.
        tasks: the suite the run used.
        tolerance: depth past a safety threshold still counted as at it [m or rad].

    Returns:
        ``minimum`` per set-based task (its minimum, or [min, max] for two-sided tasks),
        ``violations`` (samples past a physical threshold), ``safety_intrusions`` (samples past
        a safety threshold by more than ``tolerance``) and ``deepest_past_safety``.
    """
    minimum, deepest = {}, 0.0
    physical_any = np.zeros(log.t.shape[0], dtype=bool)
    safety_any = np.zeros(log.t.shape[0], dtype=bool)
    for task in tasks.set_based():
        values = log.values[task.name][:, 0]
        th = task.thresholds
        seen = np.isfinite(values)
        if not seen.any():
            continue
        past_physical = np.zeros_like(seen)
        past_safety = np.zeros(values.shape)
        if th.lower_safety is not None:
            past_physical |= seen & (values < th.lower_physical)
            past_safety = np.maximum(past_safety, np.where(seen, th.lower_safety - values, 0.0))
        if th.upper_safety is not None:
            past_physical |= seen & (values > th.upper_physical)
            past_safety = np.maximum(past_safety, np.where(seen, values - th.upper_safety, 0.0))
        minimum[task.name] = (
            float(np.nanmin(values))
            if th.upper_safety is None
            else [float(np.nanmin(values)), float(np.nanmax(values))]
        )
        physical_any |= past_physical
        safety_any |= past_safety > tolerance
        deepest = max(deepest, float(past_safety.max()))
    return {
        "minimum": minimum,
        "violations": int(physical_any.sum()),
        "safety_intrusions": int(safety_any.sum()),
        "deepest_past_safety": deepest,
    }


def clearance_history(
    robot: UVMS, log: SimulationLog, perception: ScriptedPerception, points: tuple[RobotPoint, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """Clearances recomputed from the logged joint positions against the perceived scene.

    Args:
        robot: the robot model.
        log: the simulation log.
        perception: the perception stream the run saw.
        points: the watched points.

    Returns:
        (obstacles, walls): (T, k) clearances [m] of each point from the nearest perceived
        obstacle and from the nearest wall at each logged time (NaN where there is none).
    """
    kinematics = PointKinematics(robot, points)
    obstacles = np.full((log.t.shape[0], len(points)), np.nan)
    walls = np.full_like(obstacles, np.nan)
    for i, (t, q) in enumerate(zip(log.t, log.q)):
        scene = perception.scene_at(float(t))
        positions = kinematics.evaluate(robot.state(q=q))[0]
        if scene.obstacles:
            obstacles[i] = scene.obstacle_clearances(positions).min(axis=1)
        if scene.walls:
            walls[i] = scene.wall_clearances(positions).min(axis=1)
    return obstacles, walls


def joint_range_ok(robot: UVMS, log: SimulationLog) -> bool:
    """Whether every logged joint position stayed within the arm's mechanical limits.

    Args:
        robot: the robot model.
        log: the simulation log.

    Returns:
        True when no joint left its range.
    """
    return bool(np.all((log.q >= robot.arm.lower) & (log.q <= robot.arm.upper)))


def reached(log: SimulationLog, goal, tolerance: float) -> float | None:
    """When the end-effector reached the goal for good.

    Args:
        log: the simulation log (with an ``ee_position`` task).
        goal: the goal position (3,) [m].
        tolerance: the radius counted as reached [m].

    Returns:
        The first logged time [s] from which it stays within ``tolerance``, or None.
    """
    error = np.linalg.norm(log.values["ee_position"] - np.asarray(goal, float), axis=1)
    inside = error < tolerance
    if not inside[-1]:
        return None
    outside = np.flatnonzero(~inside)
    return float(log.t[0] if outside.size == 0 else log.t[min(outside[-1] + 1, len(log.t) - 1)])
