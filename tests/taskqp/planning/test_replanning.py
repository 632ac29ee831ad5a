"""Algorithm 2's loop body, without a process: violations, t_B, optimisation, Delta_T."""

import numpy as np
import pytest

from experiments.planning.planner_scenes import WORKSPACE, end_effector, start_pose
from taskqp.planning import (
    DeltaTEstimator,
    GlobalPlanner,
    Observation,
    ReplanConfig,
    Replanner,
    Scene,
    Sphere,
    TaskSuite,
    find_violation,
)


@pytest.fixture(scope="module")
def setting(arm):
    q0 = start_pose(0.4)
    goal = end_effector(arm, start_pose(-0.4))
    planner = GlobalPlanner(arm, TaskSuite())
    initial = planner.plan(q0, goal, Scene(WORKSPACE), seed=2)
    assert initial.ok, initial.report
    return planner, goal, initial.trajectory


def _observation(r, scene, t, delta_t=0.3, request=0):
    return Observation(request, t, delta_t, scene, r.ident, r.planned_q(t), r(t)[0].copy())


def test_an_obstacle_moved_onto_the_path_triggers_a_replan_from_t_b(setting):
    """With an obstacle put on r(t) ahead, the reply is a re-plan starting at t_B = t_A + Delta_T
    from the planned state there, and the new trajectory keeps clear of the obstacle."""
    planner, goal, r = setting
    t_A = 1.0
    ahead = r(0.6 * r.duration)[0]
    scene = Scene(WORKSPACE, (Sphere("intruder", ahead, 0.05),))
    violation = find_violation(r, scene, t_A, {"ee": 0.095})
    assert violation is not None and violation.obstacle == "intruder" and violation.time > t_A
    reply = Replanner(planner, goal, r, ReplanConfig(optimise=False)).handle(_observation(r, scene, t_A))
    assert reply.kind == "replan" and reply.switch_time == pytest.approx(t_A + 0.3)
    new = reply.trajectory
    assert new.t0 == pytest.approx(reply.switch_time) and np.allclose(
        new.positions[0], r(reply.switch_time)[0]
    )
    assert new.ident == r.ident + 1
    assert find_violation(new, scene, new.t0, {"ee": 0.095, "wrist": 0.095, "elbow": 0.095}) is None


def test_nothing_violated_and_no_optimisation_keeps_the_trajectory(setting):
    """An unchanged scene with optimisation off gives "keep" and no planning."""
    planner, goal, r = setting
    reply = Replanner(planner, goal, r, ReplanConfig(optimise=False)).handle(
        _observation(r, Scene(WORKSPACE), 1.0)
    )
    assert reply.kind == "keep" and reply.trajectory is None and reply.planning_time_s == 0.0


def test_a_robot_left_behind_is_replanned_from_where_it_is(setting):
    """An end-effector 10 cm off r(t_A) is re-planned from its actual position."""
    planner, goal, r = setting
    obs = _observation(r, Scene(WORKSPACE), 2.0)
    obs = Observation(
        obs.request, obs.t, obs.delta_t, obs.scene, obs.trajectory, r.planned_q(0.0), r(0.0)[0].copy()
    )
    reply = Replanner(planner, goal, r, ReplanConfig(optimise=False)).handle(obs)
    assert reply.kind == "replan" and reply.violation.obstacle == "r(t)"
    assert np.allclose(reply.trajectory.positions[0], r(0.0)[0])


def test_a_reached_goal_idles(setting):
    """Once the goal is reached the planner only answers "idle"."""
    planner, goal, r = setting
    obs = _observation(r, Scene(WORKSPACE), 1.0)
    done = Observation(
        obs.request, obs.t, obs.delta_t, obs.scene, obs.trajectory, obs.q, obs.ee, goal_reached=True
    )
    assert Replanner(planner, goal, r).handle(done).kind == "idle"


def test_delta_t_is_twice_the_median_planning_time_on_a_grid_above_a_floor():
    """Delta_T stays at its floor for fast plans and follows 2 x median when planning is slow."""
    estimator = DeltaTEstimator(floor=0.3)
    assert estimator.value == pytest.approx(0.3)
    for t in (0.05, 0.04, 0.06):
        estimator.add(t)
    assert estimator.value == pytest.approx(0.3)
    for t in (0.4, 0.5, 0.45, 0.5):
        estimator.add(t)
    assert estimator.value == pytest.approx(0.8)  # 2 x median 0.4, on the 0.05 s grid
