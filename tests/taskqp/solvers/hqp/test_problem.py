"""The HQP problem pieces: equality rows passed down, KKT residuals, strictly active sets."""

import numpy as np
import pytest

import tasks
from taskqp import HQP, Hierarchy
from taskqp.solvers.hqp.backends import BACKENDS
from taskqp.solvers.hqp.problem import Constraints, LevelQP, QPResult, kkt_residuals, strictly_active


def _box_qp(n=2):
    """min 1/2 ||x - (2, 0)||^2 s.t. x_0 + x_1 <= 1, -1 <= x <= 1."""
    return LevelQP(
        H=np.eye(n),
        g=-np.array([2.0, 0.0]),
        A=np.zeros((0, n)),
        b=np.zeros(0),
        C=np.array([[1.0, 1.0]]),
        l=np.array([-np.inf]),
        u=np.array([1.0]),
        lb=-np.ones(n),
        ub=np.ones(n),
    )


def test_dependent_equality_rows_are_dropped():
    """Rows in the span of those kept are dropped; independent rows are kept raw, in order."""
    rng = np.random.default_rng(0)
    above = Constraints(5)
    A = rng.normal(size=(2, 5))
    above.add_equality(A)
    np.testing.assert_array_equal(above.E, A)
    above.add_equality(np.vstack((A[0] + 2 * A[1], rng.normal(size=5))))
    assert above.rank == 3 and np.linalg.matrix_rank(above.E) == 3


def test_kkt_residuals_see_a_multiplier_on_an_inactive_constraint():
    """The optimum passes; the same point with a multiplier moved onto the slack row fails."""
    qp = _box_qp()
    optimum = QPResult(np.array([1.0, 0.0]), np.zeros(0), np.array([0.0]), np.array([1.0, 0.0]), "ok", True)
    assert max(kkt_residuals(qp, optimum)) < 1e-12
    interior = QPResult(
        np.array([0.5, -0.5]), np.zeros(0), np.array([1.5]), np.array([0.0, -1.5]), "stale", True
    )
    assert kkt_residuals(qp, interior)[0] == 0.0  # feasible...
    assert kkt_residuals(qp, interior)[1] > 0.1  # ...stationary, but not complementary


def test_strictly_active_names_binding_constraints_with_multipliers():
    """The bound x_0 <= 1 binds with multiplier 1; x_0 + x_1 <= 1 binds with multiplier 0."""
    qp = _box_qp()
    result = QPResult(np.array([1.0, 0.0]), np.zeros(0), np.array([0.0]), np.array([1.0, 0.0]), "ok", True)
    rows, variables = strictly_active(qp, result, 2)
    assert rows.size == 0 and variables.tolist() == [0]


@pytest.mark.parametrize("backend", BACKENDS)
def test_saturating_level_leaves_a_solvable_cascade(uvms, backend):
    """A target below the seabed saturates the altitude limit and the joint rates at the pose
    level; the attitude level below still solves (strictly active constraints are frozen)."""
    state = uvms.state(position=[0, 0, 5.0], rpy=[0.05, -0.05, 0.3], q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    p, R = uvms.frame_pose(state)
    seabed = tasks.FlatSeabed(6.2)
    altitude = tasks.MinimumAltitude(uvms, seabed, 1.0)
    hierarchy = Hierarchy(
        [
            altitude,
            tasks.EndEffectorPose(uvms, (p + [0.3, 0.0, 3.0], R), gain=2.0),
            tasks.VehicleAttitude(uvms),
        ]
    )
    solver = HQP(hierarchy, backend, velocity_limits="arm")  # vehicle unbounded (the test's premise)
    for k in range(40):
        report = solver.solve(state, k * 0.01)
        state = uvms.integrate(state, report.zeta, 0.01)
    assert altitude.value(state)[0] >= 1.0 - 1e-3  # first-order next-step bound, rotation second order
    assert "vehicle_minimum_altitude" in report.branch
