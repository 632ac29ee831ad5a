"""Re-planning in the background process (Algorithm 2) while the 100 Hz loop runs in
simulated time."""

import numpy as np
import pytest

from experiments.planning.planner_scenes import TABLE, WORKSPACE, end_effector, jaco2, moved_onto, start_pose
from taskqp.errors import TaskqpError
from taskqp.planning import (
    BackgroundPlanner,
    GlobalPlanner,
    LoopConfig,
    ReplanConfig,
    Scene,
    ScriptedPerception,
    TaskSuite,
    run_combined,
)
from taskqp.planning.margins import clearance_history
from taskqp.planning.suite import JACO2_POINTS

WATCHED = tuple(p for p in JACO2_POINTS if p.name in ("ee", "wrist", "elbow"))


@pytest.fixture(scope="module")
def intrusion(arm):
    """A 0.55 m motion, and an obstacle, unknown until t = 0.5 s, moved onto its path."""
    q0 = start_pose(0.45)
    goal = end_effector(arm, start_pose(-0.45))
    base = Scene(WORKSPACE, (), (TABLE,))
    initial = GlobalPlanner(arm, TaskSuite()).plan(q0, goal, base, seed=1).trajectory
    track = moved_onto(initial, "intruder", 0.6, appears_at=0.5, lead=2.5)
    return q0, goal, ScriptedPerception(base, (track,)), initial


def test_the_background_planner_hands_over_a_replan_without_the_loop_missing_a_deadline(arm, intrusion):
    """The obstacle lands on r(t): the planner process answers with a re-plan that the loop
    switches in exactly at its t_B, before the robot gets there. In simulated time the loop
    never waited: every 10 ms step ran at k Ts, and every hand-over happened at its own t_B
    (none later). Nothing came within contact distance. (The loop's CPU time per step is
    measured and reported by the experiments, not asserted here.)"""
    q0, goal, perception, initial = intrusion
    loop = LoopConfig(clock="simulated", duration=initial.duration + 4.0)
    result = run_combined(
        arm,
        TaskSuite(),
        perception,
        q0,
        goal,
        robot_factory=jaco2,
        loop_config=loop,
        replan_config=ReplanConfig(optimise=False),
        seed=1,
    )
    replans = [h for h in result.handovers if h.kind == "replan"]
    assert replans, [r.kind for r in result.replies]
    caused = [r for r in result.replies if r.kind == "replan"]
    assert caused[0].violation.obstacle == "intruder"
    first = replans[0]
    assert first.t == pytest.approx(first.switch_time, abs=loop.dt) and first.t < caused[0].violation.time
    steps = int(round(loop.duration / loop.dt))
    assert result.log.t.shape == (steps,) and np.allclose(result.log.t, loop.dt * np.arange(steps))
    assert all(abs(h.t - h.switch_time) < loop.dt for h in result.handovers)
    obstacles, walls = clearance_history(arm, result.log, perception, WATCHED)
    assert np.nanmin(obstacles) > TaskSuite().obstacle_limits.physical and np.nanmin(walls) > 0.0
    assert result.goal_reached_at is not None


def test_the_planner_process_is_gone_after_close(arm, intrusion):
    """close() stops the child process (terminating it if it lingers)."""
    _, goal, _, initial = intrusion
    planner = BackgroundPlanner(jaco2, TaskSuite(), goal, initial)
    try:
        planner.start()
        assert planner.alive and planner.poll() is None
    finally:
        planner.close()
    assert not planner.alive


def test_an_unknown_start_method_is_a_clear_error():
    """A context that is not a multiprocessing start method raises a TaskqpError naming the valid ones."""
    with pytest.raises(TaskqpError, match="start method.*spawn"):
        BackgroundPlanner(lambda: None, TaskSuite(), [0.0, 0.0, 0.0], None, context="threads")
