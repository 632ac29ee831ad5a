"""HQP's lean evaluation (taskqp.solvers.hqp.rows): a dropped set-based row cannot bind, the kept
rows are the full evaluation's, and the solution is the same with and without dropping."""

import numpy as np
import pytest

import tasks
from experiments.benchmarks.problems import bench_problems, seven_joint_limits
from taskqp import HQP, Hierarchy
from taskqp.solvers.base import velocity_bounds
from taskqp.solvers.evaluation import Evaluator
from taskqp.solvers.hqp.rows import PRUNE_MARGIN, BindingRowsEvaluator

DT = 0.01
#: Solutions with and without the dropped rows agree to the backends' tolerance: their KKT
#: residuals are 1e-9 (osqp 1e-8), and a residual r moves zeta by up to r / s_min^2 along the
#: weakly determined directions; the warm-started ones (proxqp) also start from different
#: histories (the QP shapes differ).
SOLUTION_TOL = {"osqp": 1e-6, "clarabel": 1e-7, "proxqp": 1e-7}
DEFAULT_SOLUTION_TOL = 1e-8


def _uvms_hierarchy(uvms):
    """Joint limits (some with a threshold near the start), the minimum altitude (a set-based
    task with a state-dependent Jacobian), the end-effector pose and the attitude."""
    seabed = tasks.FlatSeabed(6.0)
    start = uvms.state(position=[0.0, 0.0, 4.0], rpy=[0.1, -0.05, 0.3], q=[0.0, 0.8, 0.0, 2.5, 0.0, 0.8, 0.0])
    p, R = uvms.frame_pose(start)
    return Hierarchy(
        [
            seven_joint_limits(uvms) + [tasks.MinimumAltitude(uvms, seabed, 1.0, activation_margin=0.2)],
            tasks.EndEffectorPose(uvms, (p + [0.3, -0.2, 0.1], R)),
            tasks.VehicleAttitude(uvms),
        ]
    )


def _near_limit_states(robot, hierarchy, rng, count):
    """Random states with a few joints moved within a step's reach of their safety thresholds
    (and the vehicle within reach of its minimum altitude), so rows are kept and dropped."""
    limits = [t for t in hierarchy.levels[0] if isinstance(t, tasks.JointLimit)]
    b = velocity_bounds(robot)
    states = []
    for _ in range(count):
        state = robot.random_state(rng, position_range=0.5)
        q = state.q.copy()
        for task in rng.choice(limits, size=3, replace=False):
            th = task.thresholds
            reach = b[robot.nv - robot.n_joints + task.joint] * DT
            if rng.random() < 0.5:
                q[task.joint] = th.upper_safety - rng.uniform(-0.5, 1.5) * reach
            else:
                q[task.joint] = th.lower_safety + rng.uniform(-0.5, 1.5) * reach
        if robot.floating:
            position = state.position.copy()
            position[2] = 6.0 - 1.0 - rng.uniform(-0.01, 0.2)  # NED depth: altitude near 1 m
            state = robot.state(position=position, quaternion=state.quaternion, q=q)
        else:
            state = robot.state(q=q)
        states.append(state)
    return states


def _cases(jaco2, uvms, rng, count=12):
    jaco2_hierarchy = Hierarchy(
        [seven_joint_limits(jaco2), tasks.EndEffectorPose(jaco2, jaco2.frame_pose(jaco2.neutral_state()))]
    )
    uvms_hierarchy = _uvms_hierarchy(uvms)
    return [
        (jaco2_hierarchy, _near_limit_states(jaco2, jaco2_hierarchy, rng, count)),
        (uvms_hierarchy, _near_limit_states(uvms, uvms_hierarchy, rng, count)),
    ]


def test_dropped_rows_hold_with_margin_and_kept_rows_are_the_full_evaluations(jaco2, uvms):
    """Per state: errors, active tasks and equality rows equal the full Evaluator's; each kept
    row is bitwise the full row; each dropped row holds with PRUNE_MARGIN to spare at the
    corners of the velocity box (the extremes of c zeta) and at random velocities within it."""
    rng = np.random.default_rng(3)
    dropped_total = kept_total = 0
    for hierarchy, states in _cases(jaco2, uvms, rng):
        robot = hierarchy.robot
        b = velocity_bounds(robot)
        # the Python path, bitwise the Evaluator's rows (the compiled one: test_compiled_rows.py)
        lean = BindingRowsEvaluator(hierarchy, DT, compiled=False)
        full = Evaluator(hierarchy, set_based="bounds", dt=DT)
        for state in states:
            got, want = lean.evaluate(state, 0.0, b), full.evaluate(state, 0.0)
            assert got.task_errors == want.task_errors and list(got.task_errors) == list(want.task_errors)
            assert got.active == want.active
            for g, w in zip(got.levels, want.levels, strict=True):
                np.testing.assert_array_equal(g.A, w.A)
                np.testing.assert_array_equal(g.r, w.r)
                index = {name: k for k, name in enumerate(w.set_names)}
                assert list(g.set_names) == sorted(g.set_names, key=index.get)  # order kept
                for k, name in enumerate(g.set_names):
                    np.testing.assert_array_equal(g.C[k], w.C[index[name]])
                    assert (g.lower[k], g.upper[k]) == (w.lower[index[name]], w.upper[index[name]])
                dropped = [index[n] for n in w.set_names if n not in g.set_names]
                dropped_total += len(dropped)
                kept_total += g.k
                for k in dropped:
                    c = w.C[k]
                    corner = np.abs(c) @ b  # max of c zeta over |zeta| <= b
                    assert w.lower[k] + PRUNE_MARGIN <= -corner and corner <= w.upper[k] - PRUNE_MARGIN
                    rates = rng.uniform(-b, b, size=(50, robot.nv)) @ c
                    assert np.all(rates >= w.lower[k] + PRUNE_MARGIN) and np.all(
                        rates <= w.upper[k] - PRUNE_MARGIN
                    )
    assert dropped_total > 0 and kept_total > 0  # both cases occurred


def test_a_row_within_reach_is_kept_and_infinite_limits_keep_every_row(uvms):
    """A joint exactly one step's reach from its threshold keeps its row; with no velocity
    limits no row can be proved non-binding."""
    hierarchy = _uvms_hierarchy(uvms)
    joint = hierarchy.levels[0][3]
    b = velocity_bounds(uvms)
    q = np.array([0.0, 0.8, 0.0, 0.0, 0.0, 0.8, 0.0])
    q[3] = joint.thresholds.upper_safety - 0.999 * b[6 + 3] * DT
    state = uvms.state(position=[0.0, 0.0, 3.0], q=q)
    lean = BindingRowsEvaluator(hierarchy, DT)
    assert lean.evaluate(state, 0.0, b).levels[0].set_names == (joint.name,)
    unbounded = lean.evaluate(state, 0.0, np.full(uvms.nv, np.inf)).levels[0].set_names
    assert unbounded == tuple(t.name for t in hierarchy.levels[0])


def test_replaced_thresholds_are_read_again(jaco2):
    """A joint limit's Thresholds replaced between steps (as the console does) is honoured."""
    hierarchy = Hierarchy([seven_joint_limits(jaco2)])
    lean = BindingRowsEvaluator(hierarchy, DT)
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    b = velocity_bounds(jaco2)
    assert lean.evaluate(state, 0.0, b).levels[0].k == 0
    task = hierarchy.levels[0][1]
    task.thresholds = tasks.Thresholds.from_safety(-1.0, 0.8 + 0.5 * b[1] * DT, activation_margin=0.01)
    got = lean.evaluate(state, 0.0, b)
    assert got.levels[0].set_names == (task.name,) and got.active == ((task.name, "upper"),)


@pytest.mark.parametrize("backend", ["proxqp", "daqp", "daqp-hierarchical", "clarabel", "osqp"])
def test_solution_is_unchanged_by_dropping_rows(jaco2, uvms, backend):
    """HQP with the dropped rows and with every row (``prune_rows=False``) on random states near
    the limits and on the bench problems: the same zeta to the backend's tolerance, the same
    report fields (slacks of every set-based task, binding tasks, activity, errors)."""
    rng = np.random.default_rng(7)
    count = 4 if backend in ("osqp", "clarabel") else 10
    cases = _cases(jaco2, uvms, rng, count)
    cases += [(p.hierarchy, p.states[:: 64 // count]) for p in bench_problems(steps=64)]
    tol = SOLUTION_TOL.get(backend, DEFAULT_SOLUTION_TOL)
    for hierarchy, states in cases:
        lean = HQP(hierarchy, backend, dt=DT)
        full = HQP(hierarchy, backend, dt=DT, prune_rows=False)
        for state in states:
            got, want = lean.solve(state), full.solve(state)
            np.testing.assert_allclose(got.zeta, want.zeta, rtol=0.0, atol=tol)
            assert list(got.slacks) == list(want.slacks)
            np.testing.assert_allclose(list(got.slacks.values()), list(want.slacks.values()), atol=tol)
            assert got.branch == want.branch and got.active == want.active
            assert list(got.task_errors) == list(want.task_errors) and got.admissible == want.admissible
            # the compiled evaluation's errors: the same formulas in another order (round-off)
            assert got.task_errors == pytest.approx(want.task_errors, abs=1e-12)


def test_clear_means_the_one_step_check_passes_for_every_velocity_within_the_limits(jaco2, uvms):
    """When every set-based task is a joint limit with its row dropped (``clear``), HQP skips the
    one-step safety check: on random states near and far from the limits, the check passes
    as is (factor 1) for the velocity box's corners and random velocities within it; a
    hierarchy with another set-based task (the altitude) is never clear."""
    from taskqp.solvers.safety import OneStepSafety

    rng = np.random.default_rng(5)
    cleared = 0
    cases = _cases(jaco2, uvms, rng, count=10) + [
        (p.hierarchy, p.states[::4]) for p in bench_problems(steps=32)
    ]
    for hierarchy, states in cases:
        robot = hierarchy.robot
        b = velocity_bounds(robot)
        lean = BindingRowsEvaluator(hierarchy, DT)
        generic = any(not isinstance(t, tasks.JointLimit) for t in hierarchy.levels[0])
        check = OneStepSafety(hierarchy)
        for state in states:
            _, clear = lean.evaluate_rows(state, 0.0, b)
            assert not (clear and generic)
            if not clear:
                continue
            cleared += 1
            corners = rng.choice([-1.0, 1.0], size=(8, robot.nv)) * b
            for zeta in np.vstack((corners, rng.uniform(-b, b, size=(8, robot.nv)))):
                assert check.check(state, zeta, DT).factor == 1.0
    assert cleared > 0
