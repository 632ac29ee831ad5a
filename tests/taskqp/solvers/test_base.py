"""The solver interface: the registry behind taskqp.make_solver, the Solver protocol, the shared
evaluation, and the mink adapter following the hierarchy."""

import numpy as np
import pytest

import taskqp
import tasks
from taskqp import Hierarchy
from taskqp.solvers.base import Solver, velocity_bounds
from taskqp.solvers.evaluation import Evaluator
from taskqp.solvers.mink.adapter import MinkIK

BUILT_IN = {
    # the defaults became null-space saturation and the barrier rule (issue 16); the thesis' STPIK
    # is "stpik-thesis" (it was "stpik-fast" with saturation "scale")
    "stpik-fast": (
        taskqp.STPIK,
        {"search": "fast", "saturation": "null-space", "admissibility": "barrier-residual"},
    ),
    "stpik-exhaustive": (taskqp.STPIK, {"search": "exhaustive", "saturation": "null-space"}),
    "stpik-thesis": (taskqp.STPIK, {"search": "fast", "saturation": "scale", "admissibility": "thesis"}),
    "stpik-sns": (taskqp.STPIK, {"search": "fast", "saturation": "null-space"}),
    "stpik-barrier": (taskqp.STPIK, {"search": "fast", "admissibility": "barrier"}),
    "hqp-proxqp": (taskqp.HQP, {"backend": "proxqp"}),
    "hqp-osqp": (taskqp.HQP, {"backend": "osqp"}),
    "hqp-clarabel": (taskqp.HQP, {"backend": "clarabel"}),
    "hqp-daqp": (taskqp.HQP, {"backend": "daqp"}),
    "hqp-daqp-hierarchical": (taskqp.HQP, {"backend": "daqp-hierarchical"}),
    "mink": (MinkIK, {"qp_solver": "daqp"}),
}
NOMINAL_Q = [0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0]


def _pose_hierarchy(robot, q3_target=2.2, limit=1.7):
    q = np.array(NOMINAL_Q)
    q[3] = q3_target
    return Hierarchy(
        [
            tasks.JointLimit(robot, 3, None, limit),
            tasks.EndEffectorPose(robot, robot.frame_pose(robot.state(q=q))),
        ]
    )


def test_every_built_in_name_makes_its_solver(jaco2):
    """Each registered built-in name gives the solver class with the options it stands for, and
    every one satisfies the Solver protocol and solves a step."""
    assert set(BUILT_IN) <= set(taskqp.solver_names())
    state = jaco2.state(q=NOMINAL_Q)
    for name, (cls, attributes) in BUILT_IN.items():
        hierarchy = _pose_hierarchy(jaco2)
        solver = taskqp.make_solver(name, hierarchy, dt=0.02)
        assert type(solver) is cls and isinstance(solver, Solver), name
        assert solver.hierarchy is hierarchy and solver.robot is jaco2
        for attribute, value in attributes.items():
            assert getattr(solver, attribute) == value, (name, attribute)
        if cls is not taskqp.STPIK:
            assert solver.dt == 0.02
        report = solver.solve(state, 0.0)
        assert report.zeta.shape == (jaco2.nv,) and np.all(np.isfinite(report.zeta))


def test_unknown_name_lists_the_valid_ones(jaco2):
    with pytest.raises(
        taskqp.TaskqpError, match="unknown solver 'magic'; valid solvers: .*hqp-proxqp.*stpik-fast"
    ):
        taskqp.make_solver("magic", _pose_hierarchy(jaco2))


def test_options_reach_the_constructor(jaco2):
    """make_solver passes options through: STPIK weights, HQP regularization."""
    solver = taskqp.make_solver("stpik-fast", _pose_hierarchy(jaco2), weights=np.full(jaco2.nv, 2.0))
    assert solver._weighted
    hqp = taskqp.make_solver("hqp-proxqp", _pose_hierarchy(jaco2), regularization=1e-6)
    np.testing.assert_allclose(hqp.regularization, 1e-6)


def test_typed_reports(jaco2):
    """STPIK and HQP return their typed reports; the fields the old `extra` dict held are typed."""
    state = jaco2.state(q=NOMINAL_Q)
    # saturation="scale" (the default before null-space saturation became it): nothing held
    stpik = taskqp.make_solver("stpik-fast", _pose_hierarchy(jaco2), saturation="scale").solve(state)
    hqp = taskqp.make_solver("hqp-proxqp", _pose_hierarchy(jaco2)).solve(state)
    assert isinstance(stpik, taskqp.STPIKReport) and stpik.held_at_limit == ()
    assert isinstance(hqp, taskqp.HQPReport) and set(hqp.slacks) == {"joint_limit_3"}
    assert hqp.qps == len(hqp.status) == len(hqp.iterations) >= 1


def test_velocity_bounds_default_and_validation(jaco2):
    np.testing.assert_array_equal(velocity_bounds(jaco2), jaco2.arm.velocity_limits)
    np.testing.assert_array_equal(velocity_bounds(jaco2, 2.0), np.full(jaco2.nv, 2.0))
    with pytest.raises(taskqp.TaskqpError, match="velocity_limits must be > 0"):
        velocity_bounds(jaco2, -1.0)
    with pytest.raises(taskqp.TaskqpError, match="velocity_limits must be a scalar or shape"):
        velocity_bounds(jaco2, [1.0, 2.0])


def test_evaluation_modes_agree_and_follow_the_hierarchy(jaco2):
    """Both set-based modes give the same equality rows, errors and activations; the rows are
    J and the CLIK rate of Eq. (2.43) (task.reference_rate); a disable() takes effect next step."""
    hierarchy = _pose_hierarchy(jaco2)
    q = np.array(NOMINAL_Q)
    q[3] = 1.65  # inside the joint limit's activation zone
    state = jaco2.state(q=q)
    bounds = Evaluator(hierarchy, set_based="bounds", dt=0.01).evaluate(state, 0.0)
    activated_evaluator = Evaluator(hierarchy, set_based="activated")
    activated = activated_evaluator.evaluate(state, 0.0)
    pose = hierarchy.task("ee_pose")
    for ev in (bounds, activated):
        np.testing.assert_array_equal(ev.levels[1].A, pose.jacobian(state))
        np.testing.assert_allclose(ev.levels[1].r, pose.reference_rate(state, 0.0), rtol=1e-14)
        assert ev.active == (("joint_limit_3", "upper"),)
    assert bounds.task_errors == activated.task_errors
    limit = hierarchy.task("joint_limit_3")
    assert bounds.levels[0].set_names == ("joint_limit_3",)
    assert bounds.levels[0].upper[0] == pytest.approx((1.7 - 1.65) / 0.01)
    (row,) = activated.active_rows
    np.testing.assert_array_equal(row.row, limit.jacobian(state)[0])
    assert row.rate == limit.activated_rate(1.65, row.side)
    hierarchy.disable("joint_limit_3")
    after = activated_evaluator.evaluate(state, 0.0)
    assert (
        after.levels[0].m == after.levels[0].k == 0
        and after.active == ()
        and "joint_limit_3" not in after.task_errors
    )


def test_mink_adapter_rereads_the_hierarchy(jaco2):
    """A joint limit disabled after construction stops binding: the step equals that of an
    adapter built on the changed hierarchy, and differs from the step with the limit."""
    q = np.array(NOMINAL_Q)
    q[3] = 1.6999
    state = jaco2.state(q=q)
    hierarchy = _pose_hierarchy(jaco2)
    solver = MinkIK(hierarchy)
    held = solver.solve(state).zeta
    assert held[3] <= (1.7 - 1.6999) / solver.dt + 1e-6
    hierarchy.disable("joint_limit_3")
    released = solver.solve(state).zeta
    fresh_hierarchy = _pose_hierarchy(jaco2)
    fresh_hierarchy.disable("joint_limit_3")
    np.testing.assert_allclose(released, MinkIK(fresh_hierarchy).solve(state).zeta, atol=1e-10)
    assert released[3] > held[3] + 0.05
