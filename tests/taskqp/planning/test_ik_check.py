"""The IK-check (§5.1.3): STPIK simulated on the candidate r(t) with the §5.2 hierarchy."""

import numpy as np
import pytest

from experiments.planning.planner_scenes import READY_POSE, end_effector
from taskqp.planning import IKCheck, Scene, Sphere, TaskSuite, Workspace, time_parametrise

OPEN = Scene(Workspace([-1, -1, -1], [1, 1, 1.5]))
#: A point 0.13 m from the shoulder: reaching it folds the elbow past its limit (q4 = 150°).
FOLDED = np.array([0.12, 0.0, 0.30])


def test_a_reachable_straight_line_passes(arm):
    """A 20 cm move in free space passes, tracked within tolerance, and the plan is recorded."""
    start = end_effector(arm, READY_POSE)
    r = time_parametrise(np.array([start, start + [0.0, 0.2, 0.0]]))
    result = IKCheck(arm, TaskSuite()).run(r, OPEN, READY_POSE)
    assert result.ok, result.reason
    assert result.final_error < 0.01 and result.plan_q.shape == (result.steps, arm.n_joints)
    assert np.allclose(result.plan_points[0, result.point_names.index("ee")], start)


def test_a_path_driving_a_joint_past_its_limit_is_rejected_without_joint_tasks(arm):
    """With the end-effector task alone, the check catches q4 leaving its mechanical range."""
    r = time_parametrise(np.array([end_effector(arm, READY_POSE), FOLDED]))
    result = IKCheck(arm, TaskSuite.named("ee")).run(r, OPEN, READY_POSE)
    assert not result.ok and result.failure_task == "q4" and "mechanical limit" in result.reason
    assert result.failure_position is not None


def test_with_joint_limit_tasks_the_same_path_fails_on_the_end_effector(arm):
    """With the joint-limit tasks the joint stops at its safety threshold, so the end-effector
    cannot follow: the check fails and the planned q4 never passes the limit."""
    r = time_parametrise(np.array([end_effector(arm, READY_POSE), FOLDED]))
    suite = TaskSuite()
    result = IKCheck(arm, suite).run(r, OPEN, READY_POSE)
    assert not result.ok and result.failure_task in ("tracking", "ee_position")
    assert result.plan_q[:, 3].max() <= arm.arm.upper[3] - suite.joint_margin + 0.005


@pytest.mark.parametrize("direction, ok", [(-1.0, True), (1.0, False)])
def test_a_start_past_a_safety_threshold_must_lead_out_of_it(arm, direction, ok):
    """A re-plan may start with the end-effector 2 cm inside an obstacle's safety distance:
    moving away passes, moving towards the obstacle fails."""
    start = end_effector(arm, READY_POSE)
    scene = Scene(OPEN.workspace, (Sphere("near", start + [0.0, 0.08 + 0.05, 0.0], 0.05),))
    r = time_parametrise(np.array([start, start + [0.0, 0.15 * direction, 0.0]]))
    assert IKCheck(arm, TaskSuite()).run(r, scene, READY_POSE).ok is ok


@pytest.mark.parametrize("name", ["ee", "ee+joints", "ee+joints+obstacles", "full"])
def test_every_suite_builds_and_checks(arm, name):
    """Each campaign task set builds a hierarchy the check runs on."""
    start = end_effector(arm, READY_POSE)
    r = time_parametrise(np.array([start, start + [0.0, 0.1, 0.0]]))
    assert IKCheck(arm, TaskSuite.named(name)).run(r, OPEN, READY_POSE).ok
