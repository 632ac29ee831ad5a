"""The fused step (one compiled call: evaluation, search, saturation) is bitwise the separate
compiled calls' step, and hands every case it does not cover to them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import tasks
from experiments.benchmarks.stpik import problem_a, problem_b, problem_c
from taskqp import STPIK, Hierarchy
from taskqp.errors import SolverError
from taskqp.solvers.report import STPIKReport
from taskqp.solvers.stpik import kernels
from tests.taskqp.solvers.stpik.test_compiled_evaluation import (
    UVMS,
    _centre_thresholds,
    _states,
    _uvms_hierarchy,
)

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba is not installed")

#: Every report field but the wall-clock time.
FIELDS = [f.name for f in dataclasses.fields(STPIKReport) if f.name != "time_s"]


def _pair(hierarchy, **options) -> tuple[STPIK, STPIK]:
    fused, separate = STPIK(hierarchy, **options), STPIK(hierarchy, **options)
    separate.fused = False
    return fused, separate


def _assert_same(a: STPIKReport, b: STPIKReport) -> None:
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            assert np.array_equal(x, y), name
        else:
            assert x == y, (name, x, y)


def test_fused_step_runs_on_the_bench_problems():
    """The fused path is the one taken on covered hierarchies (not a silent fallback)."""
    for hierarchy, states in (problem_a(), problem_b()):
        solver = STPIK(hierarchy)
        solver.solve(states[0])
        assert solver._fused_step is not None
        assert solver._solve_fused(states[1], 0.0) is not None


@pytest.mark.parametrize(
    "options",
    [
        {},
        {"search": "exhaustive"},
        {"admissibility": "thesis", "saturation": "scale", "velocity_limits": "arm"},
        {"saturation": "scale"},
        {"weights": np.r_[np.full(6, 4.0), np.ones(7)], "dt": 0.01},
    ],
    ids=["default", "exhaustive", "thesis", "scale", "weighted"],
)
def test_fused_equals_separate_calls_on_random_states(options):
    """A mixed UVMS hierarchy (every compiled task type, moving references, scene look-ups) on
    random states with set-based tasks active: every report field bitwise equal."""
    hierarchy = _uvms_hierarchy()
    for name in [t.name for t in hierarchy.tasks()][8:18]:
        hierarchy.disable(name)  # a tree the exhaustive search enumerates quickly
    states = _states(UVMS, 12, 21)
    _centre_thresholds(hierarchy, states)
    fused, separate = _pair(hierarchy, **options)
    active = held = 0
    for k, state in enumerate(states):
        a, b = fused.solve(state, 0.1 * k), separate.solve(state, 0.1 * k)
        _assert_same(a, b)
        active += len(a.active)
        held += len(a.held_at_limit)
    assert active > 0


def test_fused_equals_separate_calls_with_active_tasks_and_saturation():
    """Bench problem (c) (j active set-based tasks) with tight velocity limits: the search and
    the null-space saturation both run inside the fused call."""
    for j in (1, 4, 7, 10):
        hierarchy, state = problem_c(j)
        fused, separate = _pair(hierarchy, velocity_limits=np.full(13, 0.02))
        a, b = fused.solve(state), separate.solve(state)
        _assert_same(a, b)
        assert len(a.active) == j and (a.held_at_limit or a.scale < 1.0)  # the limits bound


def test_fused_step_follows_hierarchy_changes():
    """Disabling a task rebuilds the table; the fused step is rebuilt with it."""
    hierarchy, states = problem_b()
    fused, separate = _pair(hierarchy)
    _assert_same(fused.solve(states[0]), separate.solve(states[0]))
    first = fused._fused_step
    hierarchy.disable("vehicle_attitude")
    a, b = fused.solve(states[1]), separate.solve(states[1])
    _assert_same(a, b)
    assert fused._fused_step is not first and "vehicle_attitude" not in a.task_errors


def test_fault_falls_back_to_the_python_evaluator():
    """A NaN reference: the fused call declines and the Python evaluator names the task."""
    robot = UVMS
    p = robot.frame_pose(robot.state())[0]
    target = lambda t: (np.r_[p + [np.nan if t > 0.5 else 0.0, 0, 0], 1.0, 0, 0, 0], np.zeros(6))  # noqa: E731
    hierarchy = Hierarchy(
        [tasks.joint_limits(robot, 0.1), tasks.EndEffectorPose(robot, target, name="tracked")]
    )
    solver = STPIK(hierarchy)
    solver.solve(robot.state(), 0.0)
    assert solver._fused_step is not None
    with pytest.raises(SolverError, match="tracked"):
        solver.solve(robot.state(), 1.0)
