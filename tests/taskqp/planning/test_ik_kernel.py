"""The IK-check's compiled loop (taskqp/planning/ik_kernel.py) against the Python loop.

The compiled loop and the Python loop calling the same STPIK step by step must give the same
IKCheckResult (verdict, reason, failure, margins, plan to 1e-10). Against the pure Python
reference (``kernels.use_compiled(False)``: Python evaluation and search) the verdicts and
reasons are compared; the plans there only to the thesis rule's own round-off: at a start
inside an activation band with r(t) at rest, the end-effector rate is 0 in Pinocchio's
arithmetic and ~1e-16 in the compiled kinematics, and Eq. 4.2's admissibility of a zero rate
chooses another branch (docs/performance.md).
"""

import numpy as np
import pytest

from experiments.planning.planner_scenes import READY_POSE, end_effector, jaco2_scene, random_problem
from taskqp.planning import (
    IKCheck,
    IKCheckConfig,
    Plane,
    Scene,
    Sphere,
    TaskSuite,
    Workspace,
    time_parametrise,
)
from taskqp.planning import ik_check as ik_check_module
from taskqp.planning.suite import Limits
from taskqp.solvers.stpik import kernels

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba is not installed")

OPEN = Scene(Workspace([-1, -1, -1], [1, 1, 1.5]))
FOLDED = np.array([0.12, 0.0, 0.30])


def _run_both(arm, suite, trajectory, scene, q0, config=None):
    compiled = IKCheck(arm, suite, config).run(trajectory, scene, q0)
    python = IKCheck(arm, suite, config, compiled_loop=False).run(trajectory, scene, q0)
    return compiled, python


def _assert_same(a, b, tolerance=1e-10):
    assert (a.ok, a.reason, a.failure_task, a.steps) == (b.ok, b.reason, b.failure_task, b.steps)
    assert a.point_names == b.point_names
    for name in (
        "failure_time",
        "failure_position",
        "max_tracking_error",
        "final_error",
        "plan_t",
        "plan_q",
        "plan_points",
    ):
        x, y = getattr(a, name), getattr(b, name)
        assert (x is None) == (y is None), name
        if x is not None:
            np.testing.assert_allclose(x, y, rtol=0, atol=tolerance, err_msg=name)
    assert list(a.min_margins) == list(b.min_margins)
    for name, margin in a.min_margins.items():
        other = b.min_margins[name]
        assert (margin == np.inf) == (other == np.inf), name
        if np.isfinite(margin):
            assert abs(margin - other) <= tolerance, name


def _line(start, end, **options):
    return time_parametrise(np.array([start, end]), **options)


def test_the_compiled_loop_runs_and_equals_the_python_loop_on_the_planner_scene(arm, monkeypatch):
    """planner-jaco2 (§5.2): a planned r(t) checked by the compiled loop (it does run: the
    Python loop is not called) equals the Python loop's result; the pure Python reference gives
    the same verdict."""
    from taskqp.planning import GlobalPlanner, PlannerConfig

    q0, goal, scene = jaco2_scene(arm)
    planner = GlobalPlanner(arm, TaskSuite(), PlannerConfig())
    path = planner.motion_planner.plan(end_effector(arm, q0), goal, scene, seed=1)
    assert path.ok, path.status
    trajectory = time_parametrise(path.smoothed)
    python = IKCheck(arm, TaskSuite(), compiled_loop=False).run(trajectory, scene, q0)
    with monkeypatch.context() as patch:
        patch.setattr(ik_check_module.IKCheck, "_run_python", _refuse)
        compiled = IKCheck(arm, TaskSuite()).run(trajectory, scene, q0)
    _assert_same(compiled, python)
    assert compiled.ok and compiled.steps > 1000
    with kernels.use_compiled(False):
        reference = IKCheck(arm, TaskSuite()).run(trajectory, scene, q0)
    assert (reference.ok, reference.reason) == (compiled.ok, compiled.reason)


def _refuse(*args, **kwargs):
    raise AssertionError("the Python loop ran")


@pytest.mark.parametrize("k", range(4))
def test_random_problems_compiled_equals_python(arm, k):
    """Random campaign scenes (spheres, boxes, a bowl, the table): straight r(t) from the start
    towards the goal through the obstacles, whatever the verdict; same result both ways, and
    the pure Python reference's verdict."""
    rng = np.random.default_rng([7, k])
    q0, goal, scene, _ = random_problem(arm, rng)
    start = end_effector(arm, q0)
    trajectory = _line(start, start + 0.6 * (goal - start))
    compiled, python = _run_both(arm, TaskSuite(), trajectory, scene, q0)
    _assert_same(compiled, python)
    with kernels.use_compiled(False):
        reference = IKCheck(arm, TaskSuite()).run(trajectory, scene, q0)
    assert (reference.ok, reference.failure_task) == (compiled.ok, compiled.failure_task)


def test_a_joint_beyond_its_mechanical_limit(arm):
    """The end-effector task alone folds q4 past its limit: failure task q4, both loops."""
    r = _line(end_effector(arm, READY_POSE), FOLDED)
    compiled, python = _run_both(arm, TaskSuite.named("ee"), r, OPEN, READY_POSE)
    _assert_same(compiled, python)
    assert not compiled.ok and compiled.failure_task == "q4" and "mechanical limit" in compiled.reason


def test_a_tracking_error(arm):
    """r(t) at 1 m/s against a 2 mm tracking tolerance (the CLIK lag exceeds it)."""
    start = end_effector(arm, READY_POSE)
    r = _line(start, start + [0.0, 0.3, 0.0], cruise_speed=1.0, acceleration=4.0)
    config = IKCheckConfig(tracking_tolerance=0.002)
    compiled, python = _run_both(arm, TaskSuite(), r, OPEN, READY_POSE, config)
    _assert_same(compiled, python)
    assert not compiled.ok and compiled.failure_task == "tracking"


def test_an_obstacle_hit(arm):
    """An obstacle on the path, its task with no activation band and no tolerance: a step
    ends past its safety distance."""
    start = end_effector(arm, READY_POSE)
    scene = Scene(OPEN.workspace, (Sphere("near", start + [0.0, 0.25, 0.0], 0.05),))
    suite = TaskSuite(obstacle_limits=Limits(0.10, 1e-6, 0.04, 5.0))
    config = IKCheckConfig(violation_tolerance=1e-6)
    r = _line(start, start + [0.0, 0.15, 0.0])
    compiled, python = _run_both(arm, suite, r, scene, READY_POSE, config)
    _assert_same(compiled, python)
    assert not compiled.ok and compiled.failure_task == "ee_near" and "safety threshold" in compiled.reason


def test_a_wall_crossed(arm):
    """A wall with no activation band (its task acts only past the safety distance) and no
    tolerance: the end-effector driven at it ends a step past the threshold."""
    start = end_effector(arm, READY_POSE)
    wall = Plane("wall", start + [0.0, 0.0, -0.1], [0.0, 0.0, 1.0])
    scene = Scene(OPEN.workspace, (), (wall,))
    suite = TaskSuite(wall_limits=Limits(0.05, 1e-6, 0.0, 2.0))
    config = IKCheckConfig(violation_tolerance=1e-6)
    compiled, python = _run_both(
        arm, suite, _line(start, start + [0.0, 0.0, -0.12]), scene, READY_POSE, config
    )
    _assert_same(compiled, python)
    assert not compiled.ok and compiled.failure_task == "ee_wall"


def test_the_goal_not_reached(arm):
    """A goal tolerance tighter than the tracking after a short settle."""
    start = end_effector(arm, READY_POSE)
    config = IKCheckConfig(settle=0.0, goal_tolerance=1e-9)
    compiled, python = _run_both(
        arm, TaskSuite(), _line(start, start + [0.0, 0.1, 0.0]), OPEN, READY_POSE, config
    )
    _assert_same(compiled, python)
    assert not compiled.ok and compiled.reason.startswith("goal not reached")


def test_the_python_loop_is_the_fallback(arm, monkeypatch):
    """Compiled paths off, another solver, or a step the kernel cannot finish: the Python loop."""
    start = end_effector(arm, READY_POSE)
    r = _line(start, start + [0.0, 0.1, 0.0])
    calls = []
    original = ik_check_module.IKCheck._run_python

    def counting(self, *args):
        calls.append(1)
        return original(self, *args)

    monkeypatch.setattr(ik_check_module.IKCheck, "_run_python", counting)
    IKCheck(arm, TaskSuite()).run(r, OPEN, READY_POSE)
    assert not calls
    with kernels.use_compiled(False):
        assert IKCheck(arm, TaskSuite()).run(r, OPEN, READY_POSE).ok
    assert len(calls) == 1
    assert IKCheck(arm, TaskSuite(), solver="stpik-fast").run(r, OPEN, READY_POSE).ok  # one-step check
    assert len(calls) == 2
    monkeypatch.setattr(ik_check_module, "run_loop", lambda *a, **k: (ik_check_module.NOT_FINITE,) * 7)
    assert IKCheck(arm, TaskSuite()).run(r, OPEN, READY_POSE).ok
    assert len(calls) == 3


def test_trajectory_sample_equals_its_call(arm):
    """The vectorised r(t) the compiled loop reads is __call__'s, bit for bit (before, inside,
    at and after the samples)."""
    start = end_effector(arm, READY_POSE)
    r = time_parametrise(np.array([start, start + [0.0, 0.2, 0.0], start + [0.1, 0.2, 0.0]]), t0=1.5)
    times = np.concatenate(([0.0, 1.5], 1.5 + 0.01 * np.arange(500) + 0.003, [r.end_time, r.end_time + 1]))
    desired, rates = r.sample(times)
    for k, t in enumerate(times):
        p, v = r(t)
        assert np.array_equal(desired[k], p) and np.array_equal(rates[k], v)


def test_tables_kept_per_scene_give_fresh_results(arm):
    """One IKCheck over two scenes and trajectories in turn (its tables kept for the last
    scene, rebuilt for a new one) gives what the Python loop gives each time."""
    start = end_effector(arm, READY_POSE)
    near = Scene(OPEN.workspace, (Sphere("near", start + [0.0, 0.25, 0.0], 0.05),))
    check = IKCheck(arm, TaskSuite())
    python = IKCheck(arm, TaskSuite(), compiled_loop=False)
    for scene, end in ((near, [0.0, 0.2, 0.0]), (near, [0.0, -0.1, 0.05]), (OPEN, [0.0, 0.2, 0.0])):
        r = _line(start, start + end)
        _assert_same(check.run(r, scene, READY_POSE), python.run(r, scene, READY_POSE))
    assert check.loops == {"compiled": 3, "python": 0}


def test_a_wrong_start_is_refused_before_the_loop(arm):
    """q_start of the wrong length raises TaskqpError naming it (the compiled loop does not
    check its arrays)."""
    from taskqp.errors import TaskqpError

    start = end_effector(arm, READY_POSE)
    with pytest.raises(TaskqpError, match="q_start"):
        IKCheck(arm, TaskSuite()).run(_line(start, start + [0.0, 0.1, 0.0]), OPEN, READY_POSE[:5])
