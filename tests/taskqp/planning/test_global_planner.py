"""The global planner and the combined planner against STPIK alone (§5.1)."""

import numpy as np
from planning_geometry import dense, min_distance

from experiments.planning.planner_scenes import WORKSPACE, end_effector, jaco2_scene, start_pose, trap_problem
from taskqp.planning import (
    GlobalPlanner,
    Scene,
    ScriptedPerception,
    Sphere,
    TaskSuite,
    run_combined,
    run_stpik_alone,
)
from taskqp.planning.margins import clearance_history, reached
from taskqp.planning.suite import JACO2_POINTS

GOAL_TOLERANCE = 0.02
CONTACT = TaskSuite().obstacle_limits.physical
WATCHED = tuple(p for p in JACO2_POINTS if p.name in ("ee", "wrist", "elbow"))


def test_a_trap_defeats_stpik_alone_and_the_combined_planner_solves_it(arm):
    """A bowl open towards the start, between start and goal: STPIK alone stays in front of it
    (safe but stuck); the combined planner goes around and reaches the goal, never touching it."""
    q0, goal, scene = trap_problem(arm)
    perception = ScriptedPerception(scene)
    suite = TaskSuite()
    alone, _ = run_stpik_alone(arm, suite, perception, q0, goal, 16.0)
    assert reached(alone, goal, GOAL_TOLERANCE) is None
    assert np.linalg.norm(alone.values["ee_position"][-1] - goal) > 0.2
    combined = run_combined(arm, suite, perception, q0, goal, background=False, seed=1)
    assert combined.initial.ok, combined.initial.report
    assert reached(combined.log, goal, GOAL_TOLERANCE) is not None
    for log in (alone, combined.log):
        obstacles, walls = clearance_history(arm, log, perception, WATCHED)
        assert np.nanmin(obstacles) > CONTACT and np.nanmin(walls) > 0.0


def test_an_unreachable_goal_gives_a_bounded_clear_failure_report(arm):
    """A goal inside an obstacle: every attempt fails and the report says why, per attempt."""
    q0 = start_pose(0.5)
    goal = end_effector(arm, start_pose(-0.5))
    scene = Scene(WORKSPACE, (Sphere("on_goal", goal, 0.08),))
    planner = GlobalPlanner(arm, TaskSuite())
    result = planner.plan(q0, goal, scene)
    assert not result.ok and result.trajectory is None
    assert len(result.attempts) == planner.config.max_attempts
    assert "attempt 1" in result.report and "closer than" in result.report


def test_the_planned_trajectory_carries_the_checked_motion(arm):
    """A plan's r(t) starts at the end-effector and carries the IK-check's joint motion."""
    q0 = start_pose(0.4)
    goal = end_effector(arm, start_pose(-0.4))
    result = GlobalPlanner(arm, TaskSuite()).plan(q0, goal, Scene(WORKSPACE), seed=3)
    assert result.ok, result.report
    r = result.trajectory
    assert np.allclose(r.positions[0], end_effector(arm, q0)) and np.allclose(r.goal, goal)
    assert np.allclose(r.planned_q(0.0), q0) and r.plan_t[-1] >= r.end_time
    assert {"rrt_connect_s", "shortcut_s", "smoothing_s", "time_law_s", "ik_check_s"} <= set(
        result.stage_times
    )


def test_the_global_planners_trajectory_never_intersects_an_obstacle(arm):
    """r(t) of the §5.2 scene, sampled every 10 ms and resampled at 1 mm, keeps the end-effector
    out of every obstacle and above the table, and so does its planned wrist and elbow motion."""
    q0, goal, scene = jaco2_scene(arm)
    scene = Scene(scene.workspace, scene.obstacles + (Sphere("extra", [0.3, 0.25, 0.45], 0.06),), scene.walls)
    result = GlobalPlanner(arm, TaskSuite()).plan(q0, goal, scene, seed=4)
    assert result.ok, result.report
    r = result.trajectory
    obstacle, table = min_distance(dense(r.positions), scene)
    assert obstacle > TaskSuite().obstacle_limits.safety and table > 0.0
    for point in ("wrist", "elbow"):
        obstacle, table = min_distance(r.plan_points[:, r.point_names.index(point)], scene)
        assert obstacle > TaskSuite().obstacle_limits.physical and table > 0.0
