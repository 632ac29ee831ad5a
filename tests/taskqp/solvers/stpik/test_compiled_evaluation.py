"""STPIK's compiled task evaluation (tasks.compiled, CompiledEvaluation) equals the Python Evaluator."""

import numpy as np
import pytest

import robots
import tasks
from experiments.benchmarks.stpik import problem_a, problem_b, problem_c
from experiments.kinematic.kinematics_demo import default_uvms
from taskqp import STPIK, Hierarchy
from taskqp.errors import SolverError
from taskqp.solvers.evaluation import Evaluator
from taskqp.solvers.stpik import kernels
from taskqp.solvers.stpik.compiled_evaluation import CompiledEvaluation
from taskqp.solvers.stpik.packed import pack
from tasks.distance import distance_thresholds
from tasks.shapes import Box, Plane, Sphere

#: Rows, rates and errors: the same formulas in another order of floating-point operations.
TOLERANCE = 1e-12
#: STPIK's zeta, compiled evaluation vs the Python path (docs/performance.md).
ZETA_TOLERANCE = 1e-10

UVMS = default_uvms()
FIXED = robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical())


class _Scene:
    """A perceived scene: obstacles looked up by name, one of them absent."""

    def __init__(self, shapes):
        self.shapes = {shape.name: shape for shape in shapes}

    def obstacle(self, name):
        return self.shapes.get(name)


def _states(robot, count, seed):
    rng = np.random.default_rng(seed)
    return [robot.random_state(rng, position_range=0.5) for _ in range(count)]


def _centre_thresholds(hierarchy, states):
    """Each set-based task's thresholds around its median value over ``states`` (so that about
    half the states activate it; both sides where it has two), set by assigning ``thresholds``."""
    for task in hierarchy.tasks():
        if not isinstance(task, tasks.SetBasedTask):
            continue
        values = np.array([float(task.value(s)[0]) for s in states])
        if not np.all(np.isfinite(values)):
            continue  # an absent obstacle: NaN, never active
        mid, spread = float(np.median(values)), float(np.std(values)) + 1e-3
        th = task.thresholds
        if th.upper_activation is not None and th.lower_activation is not None:
            task.thresholds = tasks.Thresholds.from_safety(
                mid - 0.6 * spread, mid + 0.6 * spread, activation_margin=0.4 * spread
            )
        else:
            task.thresholds = distance_thresholds(mid, 0.2 * spread, mid - 10.0)


def _uvms_hierarchy():
    robot = UVMS
    state = robot.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    p, R = robot.frame_pose(state)

    def moving(t):
        return np.concatenate((p + [0.1 * np.sin(t), 0.0, 0.05 * t], [1.0, 0.0, 0.0, 0.0])), np.array(
            [0.1 * np.cos(t), 0.0, 0.05, 0.0, 0.0, 0.2]
        )

    scene = _Scene(
        [Sphere("rock", p + [0.3, 0.0, 0.0], 0.1), Box("crate", p + [0.0, 0.4, 0.1], [0.1, 0.2, 0.1])]
    )
    watched = tasks.PointKinematics(
        robot, [tasks.RobotPoint("wrist", "joint6"), tasks.RobotPoint("tip", "ee", (0, 0, 0.05))]
    )
    return Hierarchy(
        [
            [tasks.JointLimit(robot, j, -1.0, 1.0) for j in range(robot.n_joints)],
            [
                tasks.ObstacleDistance(robot, Sphere("ball", p + [0.2, 0.1, 0.0], 0.1), "ee"),
                tasks.ObstacleDistance(
                    robot, Box("box", p + [0.0, -0.3, 0.2], [0.1, 0.1, 0.3]), "joint4", point=[0, 0.05, 0]
                ),
                tasks.ObstacleDistance(
                    robot, Plane("floor", p + [0, 0, 0.5], [0.0, 0.0, -1.0]), watched.watch("tip")
                ),
                tasks.ObstacleDistance(
                    robot, tasks.Obstacle(p + [0.1, 0.1, 0.1], 0.05, name="moving"), "link5"
                ),
                tasks.ObstacleDistance(robot, "rock", watched.watch("wrist"), scene=scene),
                tasks.ObstacleDistance(robot, "crate", "ee", scene=scene),
                tasks.ObstacleDistance(robot, "ghost", "ee", scene=scene, name="absent"),
                tasks.VirtualWall(robot, [0, 0, 1.0], [1.0, 0, 1.0], [0, 1.0, 1.0], "joint5"),
                tasks.SelfHit(robot, watched.watch("tip"), "joint2"),
                tasks.MinimumAltitude(robot, tasks.FlatSeabed(2.0)),
                tasks.RollLimit(robot, -0.5, 0.5),
                tasks.PitchLimit(robot, -0.5, 0.5),
                tasks.YawLimit(robot, -1.0, 1.0),
            ],
            tasks.EndEffectorPose(robot, moving, gain=[1, 2, 3, 0.5, 0.5, 1]),
            [
                tasks.FramePosition(robot, p, "joint4", point=[0.0, 0.1, 0.0]),
                tasks.FrameOrientation(robot, R, "link5"),
            ],
            [
                tasks.VehicleAttitude(robot, (0.1, -0.1)),
                tasks.VehicleHeading(robot, (0.0, 3.0)),
                tasks.VehicleDepth(robot, 1.0),
            ],
            [
                tasks.VehiclePose(robot, (np.zeros(3), [1.0, 0, 0, 0])),
                tasks.VehiclePosition(robot, [1.0, 0, 0]),
                tasks.VehicleOrientation(robot, R),
            ],
        ]
    )


def _fixed_hierarchy():
    robot = FIXED
    p, R = robot.frame_pose(robot.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0]))
    return Hierarchy(
        [
            tasks.joint_limits(robot, 0.1),
            [
                tasks.SelfHit(robot, "ee", "joint3"),
                tasks.ObstacleDistance(robot, Sphere("s", p + 0.1, 0.05), "joint6"),
            ],
            tasks.EndEffectorPosition(robot, p + 0.05),
            tasks.EndEffectorOrientation(robot, R),
            tasks.EndEffectorPose(robot, (p, R)),
        ]
    )


def _python_packed(evaluator, state, t, w):
    evaluation = evaluator.evaluate(state, t)
    equality = [None if b is None else (b[0] * w, b[1]) for b in evaluation.equality]
    from taskqp.solvers.evaluation import ActiveRow

    active = [ActiveRow(a.level, a.name, a.row * w, a.rate, a.side) for a in evaluation.active_rows]
    return pack(equality, active, w.shape[0]), evaluation


def _assert_equal_evaluations(hierarchy, states, weights=None, times=(0.0, 0.7), compiled=None):
    nv = hierarchy.robot.nv
    w = np.ones(nv) if weights is None else weights
    compiled = compiled or CompiledEvaluation(hierarchy, weights)
    assert compiled.covers
    evaluator = Evaluator(hierarchy, set_based="activated")
    sides = set()
    for state in states:
        for t in times:
            expected, evaluation = _python_packed(evaluator, state, t, w)
            got = compiled.evaluate_packed(state, t)
            assert got is not None
            for field in ("A", "r", "rows", "rates"):
                np.testing.assert_allclose(
                    getattr(got.packed, field), getattr(expected, field), atol=TOLERANCE, rtol=0
                )
            for field in ("eq_start", "levels", "sides"):
                np.testing.assert_array_equal(getattr(got.packed, field), getattr(expected, field))
            assert got.active == evaluation.active
            assert list(got.task_errors) == list(evaluation.task_errors)
            np.testing.assert_allclose(
                list(got.task_errors.values()), list(evaluation.task_errors.values()), atol=TOLERANCE, rtol=0
            )
            sides.update(side for _, side in got.active)
    return sides


def test_uvms_every_task_type_equals_python():
    """Every covered task type on the UVMS (active and inactive, both sides, moving references
    and obstacles, scene look-ups, an absent obstacle), weighted and not, equals the Evaluator."""
    hierarchy = _uvms_hierarchy()
    states = _states(UVMS, 12, 3)
    _centre_thresholds(hierarchy, states)
    assert _assert_equal_evaluations(hierarchy, states) == {"lower", "upper"}
    weights = np.r_[np.full(6, 0.3), np.linspace(0.5, 2.0, 7)]
    _assert_equal_evaluations(hierarchy, states[:4], weights)


def test_fixed_base_equals_python():
    """A fixed-base hierarchy (joint limits, self-hit, obstacle, end-effector tasks) equals the Evaluator."""
    hierarchy = _fixed_hierarchy()
    states = _states(FIXED, 12, 4)
    _centre_thresholds(hierarchy, states)
    assert _assert_equal_evaluations(hierarchy, states) == {"lower", "upper"}


def test_replaced_thresholds_gain_and_target_are_picked_up():
    """Replaced thresholds, gains and targets and a disabled task reach the compiled result as the Python one."""
    hierarchy = _fixed_hierarchy()
    states = _states(FIXED, 4, 5)
    compiled = CompiledEvaluation(hierarchy)
    compiled.evaluate_packed(states[0])
    _centre_thresholds(hierarchy, states)
    hierarchy.task("ee_pose").gain = np.full(6, 3.0)
    hierarchy.task("ee_position").set_target([0.1, 0.2, 0.3])
    hierarchy.task("ee_orientation").set_target(
        lambda t: (np.array([np.cos(t), np.sin(t), 0, 0]), np.r_[2.0, 0, 0])
    )
    hierarchy.disable("joint_limit_3")
    _assert_equal_evaluations(hierarchy, states, compiled=compiled)
    assert "joint_limit_3" not in compiled.evaluate_packed(states[0]).task_errors


def test_stpik_compiled_equals_python_on_bench_problems():
    """STPIK with the compiled evaluation gives the Python path's zeta (1e-10), branch and report."""
    cases = [problem_a(), problem_b(), *[(h, [s]) for h, s in (problem_c(j) for j in (2, 5, 8))]]
    for hierarchy, states in cases:
        compiled = STPIK(hierarchy)
        with kernels.use_compiled(False):
            python = STPIK(hierarchy)
        assert compiled._compiled.covers and python._compiled is None
        for state in states[:8]:
            a, b = compiled.solve(state), python.solve(state)
            np.testing.assert_allclose(a.zeta, b.zeta, atol=ZETA_TOLERANCE, rtol=0)
            assert (a.active, a.branch, a.admissible, a.at_limit) == (
                b.active,
                b.branch,
                b.admissible,
                b.at_limit,
            )
            assert a.task_errors == pytest.approx(b.task_errors, abs=TOLERANCE)


@pytest.mark.parametrize("search", ["fast", "exhaustive"])
def test_stpik_compiled_equals_python_on_random_states(search):
    """On a mixed UVMS hierarchy with active set-based tasks, weighted, compiled STPIK = Python STPIK."""
    hierarchy = _uvms_hierarchy()
    for name in [t.name for t in hierarchy.tasks()][8:18]:
        hierarchy.disable(name)  # keep the tree small for the exhaustive search
    states = _states(UVMS, 6, 6)
    _centre_thresholds(hierarchy, states)
    weights = np.r_[np.full(6, 4.0), np.ones(7)]
    compiled = STPIK(hierarchy, search=search, weights=weights, dt=0.01)
    with kernels.use_compiled(False):
        python = STPIK(hierarchy, search=search, weights=weights, dt=0.01)
    assert compiled._compiled.covers
    active = 0
    for state in states:
        a, b = compiled.solve(state, 0.3), python.solve(state, 0.3)
        np.testing.assert_allclose(a.zeta, b.zeta, atol=ZETA_TOLERANCE, rtol=0)
        assert (a.active, a.branch) == (b.active, b.branch)
        active += len(a.active)
    assert active > 0


def test_uncovered_task_takes_the_python_path():
    """A task the compiled path does not cover (relative frame, manipulability) leaves STPIK on the Python evaluator."""
    robot = UVMS
    state = robot.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    p, R = robot.frame_pose(state)
    for extra in (
        tasks.EndEffectorPosition(robot, [0.1, 0.0, 0.5], relative_to="vehicle"),
        tasks.ManipulabilityLimit(robot, 0.01),
    ):
        hierarchy = Hierarchy([tasks.joint_limits(robot, 0.1), extra, tasks.EndEffectorPose(robot, (p, R))])
        solver = STPIK(hierarchy)
        assert not solver._compiled.covers
        with kernels.use_compiled(False):
            python = STPIK(hierarchy)
        np.testing.assert_allclose(
            solver.solve(state).zeta, python.solve(state).zeta, atol=ZETA_TOLERANCE, rtol=0
        )


def test_non_finite_reference_names_the_task():
    """A NaN in a time-varying reference raises the Python path's SolverError naming the task."""
    robot = FIXED
    p = robot.frame_pose(robot.state())[0]
    target = lambda t: (np.r_[p + [np.nan if t > 0.5 else 0.0, 0, 0], 1.0, 0, 0, 0], np.zeros(6))  # noqa: E731
    hierarchy = Hierarchy(
        [tasks.joint_limits(robot, 0.1), tasks.EndEffectorPose(robot, target, name="tracked")]
    )
    solver = STPIK(hierarchy)
    solver.solve(robot.state(), 0.0)
    with pytest.raises(SolverError, match="tracked"):
        solver.solve(robot.state(), 1.0)


def test_euler_singularity_raises_as_python():
    """At pitch = pi/2 the attitude task raises the Python path's TaskqpError (Eq. 2.13)."""
    hierarchy = Hierarchy([tasks.VehicleAttitude(UVMS)])
    state = UVMS.state(rpy=[0.0, np.pi / 2, 0.0])
    with pytest.raises(robots.TaskqpError, match="singular"):
        STPIK(hierarchy).solve(state)


def test_compiled_off_builds_the_python_path():
    """kernels.use_compiled(False) gives a solver without the compiled evaluation."""
    hierarchy, _ = problem_b()
    with kernels.use_compiled(False):
        assert STPIK(hierarchy)._compiled is None
    assert STPIK(hierarchy)._compiled is not None


def test_environment_switch_builds_the_python_path():
    """TASKQP_COMPILED=0 in the environment gives STPIK the Python evaluator (checked in a fresh interpreter)."""
    import os
    import subprocess
    import sys

    code = (
        "from experiments.benchmarks.stpik import problem_b; from taskqp import STPIK; "
        "h, states = problem_b(); s = STPIK(h); s.solve(states[0]); print(s._compiled is None)"
    )
    env = {**os.environ, "TASKQP_COMPILED": "0"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "True"


def test_set_based_depths_equal_the_thresholds_classification():
    """tasks.compiled.set_based_depths gives every set-based task's Thresholds.classify depth (the safety check's)."""
    from tasks.compiled import set_based_depths

    hierarchy = _uvms_hierarchy()
    states = _states(UVMS, 8, 7)
    _centre_thresholds(hierarchy, states)
    compiled = CompiledEvaluation(hierarchy)
    table = compiled.table()
    table.refresh(0.0)
    depths = np.full(len(table.tasks), -1.0)
    deep = 0
    for state in states:
        count = set_based_depths(
            state.configuration,
            compiled.chain.joints,
            compiled.chain.geometry,
            table.ints,
            table.floats,
            depths,
        )
        assert count == len(table.set_based)
        for i, task in enumerate(table.tasks):
            if isinstance(task, tasks.SetBasedTask):
                expected = task.thresholds.classify(float(task.value(state)[0]))[1]
                assert depths[i] == pytest.approx(expected, abs=TOLERANCE)
                deep += expected > 0
    assert deep > 0


def test_solver_report_has_every_field_of_the_dataclass():
    """STPIKReport.trusted as the solver builds it sets exactly the dataclass' fields, as the constructor does."""
    import dataclasses

    from taskqp.solvers.report import STPIKReport

    hierarchy, states = problem_b()
    report = STPIK(hierarchy).solve(states[0])
    names = {f.name for f in dataclasses.fields(STPIKReport)}
    assert set(vars(report)) == names
    rebuilt = STPIKReport(**{name: getattr(report, name) for name in names})
    assert all(np.all(getattr(rebuilt, name) == getattr(report, name)) for name in names)
    assert not report.saturated and report.solver == "stpik-fast"
