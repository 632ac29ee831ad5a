"""HQP's lexicographic rule (thesis §2.4.6) pinned on hand-made cases with a known answer.

Level 1 holds two set-based tasks on q4 that cannot both be met: "above" wants q4 at least
0.01 higher after one step (rate >= 1 with dt = 0.01), "below" at least 0.03 lower (rate <= -3).
Their least-squares compromise is rate -1, slacks -2 (lower side) and +2 (upper side). A second
level pulling q4 either way must leave that unchanged: it may not trade the first level's
violation for its own objective.
"""

import numpy as np
import pytest
from linear_tasks import LinearSetTask, LinearTask

from taskqp import HQP, Hierarchy
from taskqp.solvers.evaluation import LevelRows
from taskqp.solvers.hqp.problem import (
    INHERITED_TOLERANCE,
    Constraints,
    LevelQP,
    QPResult,
    assemble,
    kkt_residuals,
    slack_of,
    strictly_active,
)
from tasks import Thresholds

DT = 0.01
Q = np.array([0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
E4 = np.eye(7)[3]
E2 = np.eye(7)[1]
#: The cascade's answers are exact up to the QP tolerances and the inherited widening.
TOL = 1e-6


def _conflict(robot):
    above = LinearSetTask(
        robot,
        E4,
        Thresholds.from_safety(lower=Q[3] + 0.01, activation_margin=0.1, physical_margin=0.1),
        name="above",
    )
    below = LinearSetTask(
        robot,
        E4,
        Thresholds.from_safety(upper=Q[3] - 0.03, activation_margin=0.1, physical_margin=0.1),
        name="below",
    )
    return [above, below]


def _hqp(levels):
    """The cascade alone: the one-step safety check (on by default) would shrink these deliberately
    conflicting steps, and it is tested on its own in tests/taskqp/solvers/test_safety.py."""
    return HQP(Hierarchy(levels), "proxqp", dt=DT, velocity_limits=np.inf, safety_check=False)


def test_infeasible_first_level_gets_its_least_squares_compromise(jaco2):
    """Alone, the conflicting level settles at rate -1 with slacks -2 and +2 (not admissible)."""
    report = _hqp([_conflict(jaco2)]).solve(jaco2.state(q=Q))
    assert report.zeta[3] == pytest.approx(-1.0, abs=TOL)
    assert report.slacks == pytest.approx({"above": -2.0, "below": 2.0}, abs=TOL)
    assert not report.admissible and report.scale == 1.0
    assert set(report.branch) == {"above", "below"}  # both relaxed, hence binding


@pytest.mark.parametrize("pull", [5.0, -5.0, 0.5, -0.5])
def test_second_level_cannot_recover_or_worsen_the_first_levels_violation(jaco2, pull):
    """A second level driving q4 at ``pull`` (towards either task's side) leaves q4's rate and both
    slacks of the first level exactly as without it."""
    drive = LinearTask(jaco2, E4[None, :], [Q[3] + pull], name="drive")
    report = _hqp([_conflict(jaco2), drive]).solve(jaco2.state(q=Q))
    assert report.zeta[3] == pytest.approx(-1.0, abs=TOL)
    assert report.slacks == pytest.approx({"above": -2.0, "below": 2.0}, abs=TOL)


def test_second_level_still_uses_the_freedom_left(jaco2):
    """The second level gets what does not touch q4: its q2 rate 0.2 exactly, q4 stays at -1."""
    drive = LinearTask(jaco2, np.vstack((E2, E4)), [Q[1] + 0.2, Q[3] + 5.0], name="drive")
    report = _hqp([_conflict(jaco2), drive]).solve(jaco2.state(q=Q))
    assert report.zeta[1] == pytest.approx(0.2, abs=TOL)
    assert report.zeta[3] == pytest.approx(-1.0, abs=TOL)
    others = np.delete(report.zeta, [1, 3])
    np.testing.assert_allclose(others, 0.0, atol=TOL)


def test_inherited_bounds_are_shifted_by_the_optimal_slacks_on_both_sides():
    """The rows passed down keep lower + v* and upper + v* (widened by INHERITED_TOLERANCE): the
    violated lower bound 1 becomes -1, the violated upper bound -3 becomes -1, never the original."""
    C = np.vstack((E4, E4))
    lower, upper = np.array([1.0, -np.inf]), np.array([np.inf, -3.0])
    zeta = -1.0 * E4
    slack = slack_of(C, lower, upper, zeta)
    np.testing.assert_allclose(slack, [-2.0, 2.0])
    above = Constraints(7)
    above.add_inequality(C, lower, upper, slack)
    np.testing.assert_allclose(above.l, [-1.0 - INHERITED_TOLERANCE, -np.inf])
    np.testing.assert_allclose(above.u, [np.inf, -1.0 + INHERITED_TOLERANCE])
    assert above.l[0] < -1.0 < above.u[1]  # widened outwards, never narrowed past the compromise


def test_the_next_levels_qp_keeps_the_inherited_rows_at_the_compromise():
    """Assembled below the conflicting level, the next QP bounds q4's rate to [-1, -1] (up to the
    widening) through the inherited rows, whatever its own objective asks (q4 rate 5)."""
    C = np.vstack((E4, E4))
    lower, upper = np.array([1.0, -np.inf]), np.array([np.inf, -3.0])
    zeta = -1.0 * E4
    above = Constraints(7)
    above.add_inequality(C, lower, upper, slack_of(C, lower, upper, zeta))
    empty = np.zeros((0, 7))
    drive = LevelRows(1, ("drive",), E4[None, :], np.array([5.0]), (), empty, np.zeros(0), np.zeros(0))
    qp = assemble(drive, above, zeta, np.full(7, 1e-9), np.full(7, np.inf))
    np.testing.assert_allclose(qp.C[:, :7], C)
    assert np.max(qp.l) == pytest.approx(-1.0, abs=2 * INHERITED_TOLERANCE)
    assert np.min(qp.u) == pytest.approx(-1.0, abs=2 * INHERITED_TOLERANCE)
    np.testing.assert_allclose(qp.g[:7], -5.0 * E4)


def test_strictly_active_rows_need_both_the_bound_and_a_multiplier():
    """Rows x0 >= 1 (at its lower bound, multiplier -1), x1 <= 2 (at its upper bound, multiplier 1),
    x2 >= 0 (at its bound, multiplier 0) and x3 <= 5 (away from it): the first two are frozen."""
    n = 4
    qp = LevelQP(
        H=np.eye(n),
        g=np.zeros(n),
        A=np.zeros((0, n)),
        b=np.zeros(0),
        C=np.eye(n),
        l=np.array([1.0, -np.inf, 0.0, -np.inf]),
        u=np.array([np.inf, 2.0, np.inf, 5.0]),
        lb=np.full(n, -10.0),
        ub=np.full(n, 10.0),
    )
    x = np.array([1.0, 2.0, 0.0, 1.0])
    result = QPResult(x, np.zeros(0), np.array([-1.0, 1.0, 0.0, 0.0]), np.zeros(n), "ok", True)
    rows, variables = strictly_active(qp, result, n)
    assert rows.tolist() == [0, 1] and variables.size == 0


def test_an_equality_violation_is_a_primal_residual():
    """min 1/2 ||x||^2 s.t. x0 + x1 = 1 answered with x = (0.25, 0.25) (no inequality violated):
    the primal residual is the equality's 0.5, so the cascade's check rejects the answer."""
    n = 2
    qp = LevelQP(
        H=np.eye(n),
        g=np.zeros(n),
        A=np.array([[1.0, 1.0]]),
        b=np.array([1.0]),
        C=np.zeros((0, n)),
        l=np.zeros(0),
        u=np.zeros(0),
        lb=np.full(n, -np.inf),
        ub=np.full(n, np.inf),
    )
    result = QPResult(np.array([0.25, 0.25]), np.array([-0.25]), np.zeros(0), np.zeros(n), "ok", True)
    primal, dual = kkt_residuals(qp, result)
    assert primal == pytest.approx(0.5) and dual == pytest.approx(0.0)
