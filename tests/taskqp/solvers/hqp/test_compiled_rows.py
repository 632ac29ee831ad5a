"""HQP's compiled path (taskqp.solvers.hqp.compiled_rows, compiled_step, compiled_outcome) gives
the Python path's zeta and report; it declines to the Python path where it must."""

import dataclasses

import numpy as np
import pytest

import tasks
from experiments.benchmarks.problems import bench_problems, seven_joint_limits
from experiments.kinematic.solver_scenes import build_hierarchy, make_robot, make_scene, start_state
from taskqp import HQP, Hierarchy, simulate
from taskqp.errors import SolverError
from taskqp.solvers.base import velocity_bounds
from taskqp.solvers.hqp import compiled_step as compiled_step_module
from taskqp.solvers.hqp import daqp_native
from taskqp.solvers.hqp.compiled_outcome import finish
from taskqp.solvers.hqp.compiled_rows import evaluate_and_fill
from taskqp.solvers.hqp.rows import BindingRowsEvaluator
from taskqp.solvers.report import HQPReport
from taskqp.solvers.safety import DEPTH_TOLERANCE, ROUND_OFF, OneStepSafety
from tasks.compiled import evaluate_bounds
from tests.taskqp.solvers.hqp.test_rows import _cases
from tests.taskqp.solvers.stpik.test_compiled_evaluation import (
    UVMS,
    _centre_thresholds,
    _states,
    _uvms_hierarchy,
)

DT = 0.01
#: zeta, slacks and task errors, compiled vs Python path (the compiled evaluation's round-off,
#: ~1e-15, through DAQP's solve).
TOLERANCE = 1e-10
#: Rows and rates of the compiled evaluation vs the Python one (other order of operations).
ROW_TOLERANCE = 1e-12
#: Where DAQP's problem is ill-conditioned (a soft level, weak directions left to the 1e-9
#: regularisation) zeta moves by more than 1e-10 under ~1e-16 changes of its rows: the
#: tolerance is then this many times the spread of the Python path's zeta under random
#: relative perturbations of ROUNDOFF_PERTURBATION (a few ulps) of its rows and bounds.
ROUNDOFF_PERTURBATION = 1e-15
ROUNDOFF_FACTOR = 10.0


def _pair(hierarchy, backend="daqp-hierarchical", **options):
    """(compiled, Python) HQPs of one hierarchy."""
    return HQP(hierarchy, backend, dt=DT, **options), HQP(
        hierarchy, backend, dt=DT, compiled=False, **options
    )


def _roundoff_scale(solver: HQP, state, t: float = 0.0, trials: int = 3) -> float:
    """How far DAQP's zeta moves when the Python path's rows and bounds are perturbed by a few
    ulps (relative ROUNDOFF_PERTURBATION, seeded): the problem's own round-off, which the
    compiled evaluation's ~1e-16 differences meet where the problem is ill-conditioned."""
    rng = np.random.default_rng(0)
    levels = HQP(solver.hierarchy, "daqp-hierarchical", dt=DT, compiled=False).evaluate(state, t).levels
    native, w, b = solver._native, solver.weights, solver.velocity_limits
    base = native.solve(levels, w, b)[0]
    worst = 0.0
    for _ in range(trials):
        moved = tuple(
            dataclasses.replace(
                rows,
                **{
                    f: getattr(rows, f)
                    * (1.0 + ROUNDOFF_PERTURBATION * rng.standard_normal(getattr(rows, f).shape))
                    for f in ("A", "r", "C", "lower", "upper")
                },
            )
            for rows in levels
        )
        worst = max(worst, float(np.max(np.abs(native.solve(moved, w, b)[0] - base))))
    return worst


def _assert_same_report(got: HQPReport, want: HQPReport, tolerance: float = TOLERANCE) -> None:
    every = {f.name for f in dataclasses.fields(HQPReport)}
    assert set(vars(got)) == every and set(vars(want)) == every
    np.testing.assert_allclose(got.zeta, want.zeta, atol=tolerance, rtol=0)
    assert list(got.slacks) == list(want.slacks)
    np.testing.assert_allclose(list(got.slacks.values()), list(want.slacks.values()), atol=tolerance, rtol=0)
    assert list(got.task_errors) == list(want.task_errors)
    np.testing.assert_allclose(
        list(got.task_errors.values()), list(want.task_errors.values()), atol=TOLERANCE, rtol=0
    )
    # not iterations: on degenerate problems DAQP's pivoting follows the round-off (bench (a):
    # 5 and 24 iterations for rows ~1e-16 apart, the same zeta to 1e-11)
    for field in ("active", "branch", "admissible", "status", "qps", "fallbacks", "damping"):
        assert getattr(got, field) == getattr(want, field), field
    assert len(got.iterations) == len(want.iterations)
    assert got.safety_deepened == want.safety_deepened
    assert got.safety_factor == pytest.approx(want.safety_factor, abs=1e-12)
    assert (got.solver, got.scale, got.branches_evaluated) == (
        want.solver,
        want.scale,
        want.branches_evaluated,
    )


def _assert_same_step(compiled: HQP, python: HQP, state, t: float = 0.0) -> float:
    """The two solvers' reports at (state, t) agree to 1e-10, or to ROUNDOFF_FACTOR times the
    problem's own round-off (:func:`_roundoff_scale`) where that is larger; returns the
    tolerance used."""
    got, want = compiled.solve(state, t), python.solve(state, t)
    tolerance = TOLERANCE
    if np.max(np.abs(got.zeta - want.zeta)) > TOLERANCE:
        tolerance = max(TOLERANCE, ROUNDOFF_FACTOR * _roundoff_scale(python, state, t))
    _assert_same_report(got, want, tolerance)
    return tolerance


def _counting(monkeypatch):
    """Count the steps the compiled path answered (not declined)."""
    answered = [0]
    original = compiled_step_module.CompiledStep.__call__

    def counted(self, *args):
        report = original(self, *args)
        answered[0] += report is not None
        return report

    monkeypatch.setattr(compiled_step_module.CompiledStep, "__call__", counted)
    return answered


def test_bench_and_near_limit_states_equal_the_python_path(jaco2, uvms, monkeypatch):
    """daqp-hierarchical compiled vs Python on the bench problems and on random states near the
    joint limits and the minimum altitude (rows kept and dropped, the safety check at work):
    zeta, slacks and errors to 1e-10, every other report field equal."""
    answered = _counting(monkeypatch)
    rng = np.random.default_rng(11)
    cases = _cases(jaco2, uvms, rng, count=16) + [
        (p.hierarchy, p.states[::8]) for p in bench_problems(steps=64)
    ]
    steps = kept = 0
    for hierarchy, states in cases:
        compiled, python = _pair(hierarchy)
        for state in states:
            _assert_same_step(compiled, python, state)
            steps += 1
            kept += bool(python.solve(state).branch)
    assert answered[0] == steps and kept > 0


def test_mixed_uvms_hierarchy_equals_the_python_path(monkeypatch):
    """Every covered task type (obstacles of each shape, scene look-ups, a moving reference,
    self-hit, altitude, Euler limits, vehicle tasks) on random states with thresholds centred
    so half of them are active: the same report on daqp-hierarchical, and the same on proxqp,
    whose cascade takes the compiled evaluation's levels; an absent obstacle (NaN value)
    raises on both paths, naming it."""
    answered = _counting(monkeypatch)
    hierarchy = _uvms_hierarchy()
    states = _states(UVMS, 10, 21)
    _centre_thresholds(hierarchy, states)
    compiled, python = _pair(hierarchy)
    for solver in (compiled, python):  # HQP has no row for a NaN value: both paths raise
        with pytest.raises(SolverError, match="absent"):
            solver.solve(states[0])
    hierarchy.disable("absent")
    for state in states:
        for t in (0.0, 0.4):
            _assert_same_step(compiled, python, state, t)
    assert answered[0] > 0
    compiled, python = _pair(hierarchy, "proxqp")
    assert compiled._evaluator.compiled.covers
    for state in states[:4]:
        got, want = compiled.solve(state, 0.2), python.solve(state, 0.2)
        np.testing.assert_allclose(got.zeta, want.zeta, atol=1e-8, rtol=0)  # proxqp's own tolerance
        assert (got.active, got.task_errors.keys()) == (want.active, want.task_errors.keys())


@pytest.mark.parametrize("index", [0, 1, 2, 3])
def test_compare_solvers_scenes_equal_the_python_path(index, monkeypatch):
    """compare-solvers' scenes (fixed-base and floating, obstacles, altitude): along the Python
    path's own closed-loop run, each step of the compiled path gives the Python path's report."""
    answered = _counting(monkeypatch)
    scene = make_scene(index, 0)
    robot = make_robot(scene.robot, scene.arm)
    hierarchy = build_hierarchy(scene, robot)
    compiled, python = _pair(hierarchy)
    visited: list = []
    runner = HQP(hierarchy, "daqp-hierarchical", dt=DT, compiled=False)
    simulate(runner, start_state(scene, robot), 0.6, dt=DT, on_step=lambda t, s: visited.append((t, s)))
    for t, state in visited[::3]:
        _assert_same_step(compiled, python, state, t)
    assert answered[0] > 0


def test_compiled_evaluation_rows_equal_the_python_rows(jaco2, uvms):
    """BindingRowsEvaluator compiled vs Python: the same kept rows (names, order), rows and bounds
    to 1e-12, the same errors, activity and ``clear``."""
    rng = np.random.default_rng(4)
    for hierarchy, states in _cases(jaco2, uvms, rng, count=12):
        b = velocity_bounds(hierarchy.robot)
        compiled = BindingRowsEvaluator(hierarchy, DT)
        python = BindingRowsEvaluator(hierarchy, DT, compiled=False)
        assert compiled.compiled is not None and compiled.compiled.covers
        for state in states:
            (got, got_clear), (want, want_clear) = (
                compiled.evaluate_rows(state, 0.0, b),
                python.evaluate_rows(state, 0.0, b),
            )
            assert got_clear == want_clear and got.active == want.active
            assert list(got.task_errors) == list(want.task_errors)
            for g, w in zip(got.levels, want.levels, strict=True):
                assert (g.index, g.equality_names, g.set_names) == (w.index, w.equality_names, w.set_names)
                for field in ("A", "r", "C", "lower", "upper"):
                    np.testing.assert_allclose(
                        getattr(g, field), getattr(w, field), atol=ROW_TOLERANCE, rtol=0
                    )


def test_the_joint_limit_check_decides_as_the_python_check(jaco2):
    """compiled_outcome.finish's safety verdict equals OneStepSafety's "passes as is" on random
    steps from states near and past the joint limits (steps that deepen a limit and ones that
    do not), and its zeta is np.clip's."""
    hierarchy = Hierarchy([seven_joint_limits(jaco2)])
    compiled = BindingRowsEvaluator(hierarchy, DT).compiled
    table = compiled.table()
    check = OneStepSafety(hierarchy)
    b = velocity_bounds(jaco2)
    rng = np.random.default_rng(8)
    verdicts = set()
    n = len(table.set_based)
    for _ in range(300):
        task = hierarchy.levels[0][rng.integers(7)]
        q = jaco2.random_state(rng).q.copy()
        th = task.thresholds
        side = th.upper_safety if rng.random() < 0.5 else th.lower_safety
        q[task.joint] = side + rng.choice([-1.0, 1.0]) * rng.uniform(0.0, 2.0) * b[task.joint] * DT
        state = jaco2.state(q=q)
        x = rng.uniform(-1.5 * b, 1.5 * b)
        zeta = np.empty(jaco2.nv)
        _, _, passes = finish(
            x, b, table.C, table.lower, table.upper, 0, 1e-7, True, state.configuration, DT, table.ints,
            table.floats, ROUND_OFF, DEPTH_TOLERANCE, zeta, np.zeros(n), np.zeros(n, dtype=np.int64),
        )  # fmt: skip
        np.testing.assert_array_equal(zeta, np.clip(x, -b, b))
        expected = check.check(state, zeta, DT).factor == 1.0
        assert passes == expected
        verdicts.add(passes)
    assert verdicts == {True, False}


def test_uncovered_task_runs_the_python_path(uvms):
    """A hierarchy with a task the compiled path does not cover is solved on the Python path
    (the same report as compiled=False)."""
    state = uvms.state(position=[0.0, 0.0, 3.0], q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    p, R = uvms.frame_pose(state)
    hierarchy = Hierarchy(
        [
            tasks.joint_limits(uvms, 0.1),
            tasks.ManipulabilityLimit(uvms, 0.01),
            tasks.EndEffectorPose(uvms, (p, R)),
        ]
    )
    compiled, python = _pair(hierarchy)
    assert not compiled._evaluator.compiled.covers
    _assert_same_report(compiled.solve(state), python.solve(state))


def test_non_finite_reference_raises_naming_the_task(jaco2):
    """A NaN in a time-varying reference: the compiled path declines and the Python path raises
    its SolverError naming the task."""
    p = jaco2.frame_pose(jaco2.state())[0]
    target = lambda t: (np.r_[p + [np.nan if t > 0.5 else 0.0, 0, 0], 1.0, 0, 0, 0], np.zeros(6))  # noqa: E731
    hierarchy = Hierarchy(
        [tasks.joint_limits(jaco2, 0.1), tasks.EndEffectorPose(jaco2, target, name="tracked")]
    )
    solver = HQP(hierarchy, "daqp-hierarchical", dt=DT)
    solver.solve(jaco2.state(), 0.0)
    with pytest.raises(SolverError, match="tracked"):
        solver.solve(jaco2.state(), 1.0)


def test_daqp_failure_falls_back_to_the_cascade(jaco2, monkeypatch):
    """When DAQP fails on the compiled path the step is the cascade on the fallback backend, as
    on the Python path (reported in ``fallbacks``); without a fallback it raises."""
    problem = bench_problems(steps=4)[0]
    state = problem.states[0]

    def failing(self, template):
        return np.zeros(template.nv + template.n_y), 0.0, -4, {"iterations": 0}

    def failing_levels(self, levels, weights, limits):
        return np.zeros(weights.size), "failed (exitflag -4)", False, 0

    monkeypatch.setattr("taskqp.solvers.hqp.daqp_native.DAQPHierarchy.solve_template", failing)
    monkeypatch.setattr("taskqp.solvers.hqp.daqp_native.DAQPHierarchy.solve", failing_levels)
    compiled, python = _pair(problem.hierarchy)
    got, want = compiled.solve(state), python.solve(state)
    assert got.fallbacks and got.fallbacks[0].startswith("hierarchy: cascade on proxqp")
    np.testing.assert_allclose(got.zeta, want.zeta, atol=1e-8, rtol=0)
    with pytest.raises(SolverError, match="daqp-hierarchical"):
        HQP(problem.hierarchy, "daqp-hierarchical", dt=DT, fallback=None).solve(state)


def test_hierarchy_changes_rebuild_the_table(jaco2):
    """A disabled task and replaced thresholds between steps reach the compiled path's report."""
    problem = bench_problems(steps=4)[0]
    hierarchy = problem.hierarchy
    compiled, python = _pair(hierarchy)
    state = problem.states[1]
    _assert_same_report(compiled.solve(state), python.solve(state))
    hierarchy.disable("joint_limit_2")
    task = hierarchy.task("joint_limit_3")
    q3 = float(state.q[3])
    task.thresholds = tasks.Thresholds.from_safety(q3 - 0.5, q3 + 0.001, activation_margin=0.01)
    got, want = compiled.solve(state), python.solve(state)
    _assert_same_report(got, want)
    assert "joint_limit_2" not in got.slacks and "joint_limit_3" in got.branch + tuple(
        n for n, _ in got.active
    )


def test_trusted_report_has_every_field():
    """HQPReport.trusted with every field equals the dataclass constructor's report."""
    fields = {f.name: object() for f in dataclasses.fields(HQPReport)}
    assert HQPReport.trusted(dict(fields)) == HQPReport(**fields)


def _counting_fills(monkeypatch):
    """Count the steps whose rows were written by DAQPHierarchy.fill_kept (not by the
    evaluation call into the kept template)."""
    fills = [0]
    original = daqp_native.DAQPHierarchy.fill_kept

    def counted(self, template, table):
        fills[0] += 1
        return original(self, template, table)

    monkeypatch.setattr(daqp_native.DAQPHierarchy, "fill_kept", counted)
    return fills


def test_the_kept_template_is_filled_by_the_evaluation_call(jaco2, uvms, monkeypatch):
    """States near the joint limits (layouts with and without kept rows), each solved twice in
    a row: a step with the last step's layout is written into the kept template by the
    evaluation call, any other by fill_kept; every report is the Python path's."""
    fills = _counting_fills(monkeypatch)
    rng = np.random.default_rng(5)
    for hierarchy, states in _cases(jaco2, uvms, rng, count=10):
        compiled, python = _pair(hierarchy)
        fills[0] = 0
        layouts = []
        for state in states:
            for _ in range(2):
                _assert_same_step(compiled, python, state)
                layouts.append(compiled._compiled_step._expected)
        changes = 1 + sum(a != b for a, b in zip(layouts, layouts[1:]))
        assert len(set(layouts)) > 2 and changes < len(layouts) // 2 + 1
        assert fills[0] == changes  # one fill_kept per change of layout, none within a run


def test_changed_limits_and_weights_are_never_solved_on_a_stale_template(monkeypatch):
    """The weights changed in place, then the velocity limits changed in place and replaced,
    between steps of one layout: each change reaches DAQP's problem (zeta moves, the
    template solved is the one built for the new W and b), as on the Python path."""
    fills = _counting_fills(monkeypatch)
    problem = bench_problems(steps=4)[0]
    state = problem.states[1]
    compiled, python = _pair(problem.hierarchy)
    before = compiled.solve(state).zeta
    _assert_same_step(compiled, python, state)
    assert fills[0] == 1  # the second step: the kept template, filled in the evaluation call

    def changes(solver: HQP):
        solver.weights[: solver.weights.size // 2] *= 4.0  # in place (the redundant direction)
        yield
        solver.velocity_limits *= 0.05  # in place: the same array
        yield
        solver.velocity_limits = solver.velocity_limits * 2.0  # another array
        yield

    for _ in zip(changes(compiled), changes(python)):
        count = fills[0]
        _assert_same_step(compiled, python, state)
        assert fills[0] == count + 1  # the kept template refused: the layout's template looked up
        kept = compiled._compiled_step._template
        np.testing.assert_array_equal(kept.key, np.r_[compiled.weights, compiled.velocity_limits])
        zeta = compiled.solve(state).zeta
        assert np.max(np.abs(zeta - before)) > 1e-6
        before = zeta
        assert fills[0] == count + 1  # the same W, b again: the kept template


def test_evaluate_and_fill_fills_only_the_template_of_its_key_weights_and_limits():
    """evaluate_and_fill writes the template only for its layout's key and the (W, b) it was
    built with, bit for bit (-0.0 is not 0.0); otherwise the template is left as it was."""
    problem = bench_problems(steps=4)[0]
    solver = HQP(problem.hierarchy, "daqp-hierarchical", dt=DT)
    state = problem.states[1]
    compiled = solver._evaluator.compiled
    table = compiled.prepare(state)
    w, b = solver.weights.copy(), solver.velocity_limits.copy()
    n_active, n_kept, key, status = evaluate_bounds(
        state.configuration, DT, b, compiled.margin, *table.arguments
    )
    assert status == 0
    template = solver._native.template_for(table.layout(n_kept, table.key(n_kept, key)), w, b)
    b_zero = b.copy()
    b_zero[0] = 0.0
    for weights, limits, expected, fills in (
        (w, b, key + 1, False),
        (w * 2.0, b, key, False),
        (w, b * 0.5, key, False),
        (w, b, key, True),
    ):
        template.A[:] = np.nan
        got = evaluate_and_fill(
            state.configuration, DT, limits, compiled.margin, *table.arguments, weights, expected,
            *template.fill_arguments,
        )  # fmt: skip
        assert got == (n_active, n_kept, key, status, fills)
        assert np.isnan(template.A).all() != fills
    zero = solver._native.template_for(template.layout, w, b_zero)
    args = (state.configuration, DT, b_zero, compiled.margin, *table.arguments, w, key)
    assert evaluate_and_fill(*args, *zero.fill_arguments)[-1]
    b_negative_zero = b_zero.copy()
    b_negative_zero[0] = -0.0
    args = (state.configuration, DT, b_negative_zero, compiled.margin, *table.arguments, w, key)
    assert not evaluate_and_fill(*args, *zero.fill_arguments)[-1]
