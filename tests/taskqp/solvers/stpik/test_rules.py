"""STPIK's branch rules (thesis §4.1, Algorithm 1) pinned on hand-made cases with a known answer.

Each case is one joint coordinate q4 (index 3) with set-based tasks sigma = q4 past a threshold
and an equality task below them, no damping, no velocity limits: every branch's solution is a
multiple of e4 (or of e2 and e4) that can be written down by hand, so the winner is known
without comparing the fast search with the exhaustive one (which share the branch comparison).
"""

import numpy as np
import pytest
from linear_tasks import LinearSetTask, LinearTask

from taskqp import STPIK, Hierarchy, SolverError
from tasks import Side, Thresholds

SEARCHES = ("fast", "exhaustive")
Q = np.array([0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
E4 = np.eye(7)[3]
E2 = np.eye(7)[1]


def _stpik(hierarchy, search):
    """The solver with every option the pinned rule depends on stated (the thesis' rule: highest
    norm among admissible branches, a tie to fewer tasks on; when STPIK gains an admissibility
    option, pass the thesis' one, admissibility="thesis", here)."""
    return STPIK(hierarchy, search=search, damping="none", velocity_limits=np.inf, saturation="scale")


def _upper_limit(robot, name, safety):
    """sigma = q4 <= safety, activated 0.05 before it (gain 1)."""
    th = Thresholds.from_safety(None, safety, activation_margin=0.05, physical_margin=0.2)
    return LinearSetTask(robot, E4, th, name=name)


def _drive(robot, rate, row=E4, name="drive"):
    """An equality task on row . q whose CLIK reference (gain 1) is exactly ``rate``."""
    return LinearTask(robot, row[None, :], [row @ Q + rate], name=name)


@pytest.mark.parametrize("search", SEARCHES)
def test_higher_norm_branch_wins_when_letting_go(jaco2, search):
    """Both branches admissible: letting the limit go (norm 0.3) beats keeping it on (norm 0.1)."""
    limit = _upper_limit(jaco2, "limit", 1.5)  # q4 = 1.6 past safety: kept on, q4_dot = 1.5 - 1.6 = -0.1
    report = _stpik(Hierarchy([limit, _drive(jaco2, -0.3)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.active == (("limit", "upper"),)
    assert report.branch == ()
    np.testing.assert_allclose(report.zeta, -0.3 * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_higher_norm_branch_wins_when_keeping_on(jaco2, search):
    """Both branches admissible: keeping the limit on (norm 0.1) beats letting it go (norm 0.05)."""
    limit = _upper_limit(jaco2, "limit", 1.5)
    report = _stpik(Hierarchy([limit, _drive(jaco2, -0.05)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, (1.5 - 1.6) * E4, atol=1e-12)
    assert report.damping == (0.0, 0.0)  # one entry per level, the drive's level left no freedom
    assert report.scale == 1.0


@pytest.mark.parametrize("search", SEARCHES)
def test_norms_a_thousandth_apart_are_not_a_tie(jaco2, search):
    """Norms 0.1 (kept on) and 0.0999 (let go) differ by 1e-3 relative, far above the tie
    tolerance: the higher one, with more tasks on, still wins."""
    limit = _upper_limit(jaco2, "limit", 1.5)
    on_rate = limit.activated_rate(1.6, Side.UPPER)
    report = _stpik(Hierarchy([limit, _drive(jaco2, on_rate * 0.999)]), search).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",)


@pytest.mark.parametrize("search", SEARCHES)
def test_the_tie_tolerance_is_relative_to_the_norms(jaco2, search):
    """Small norms 1e-3 (kept on) and 1e-3 (1 - 1e-8) (let go): 1e-8 relative is no tie, however
    small the absolute difference (1e-11); the higher norm wins."""
    limit = _upper_limit(jaco2, "limit", 1.6 - 1e-3)
    on_rate = limit.activated_rate(1.6, Side.UPPER)
    report = _stpik(Hierarchy([limit, _drive(jaco2, on_rate * (1 - 1e-8))]), search).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",)


@pytest.mark.parametrize("search", SEARCHES)
def test_norms_within_the_tie_tolerance_go_to_fewer_tasks_on(jaco2, search):
    """Norms 0.1 (kept on) and 0.1 (1 - 1e-12) (let go) are a tie: the branch with fewer tasks on wins."""
    limit = _upper_limit(jaco2, "limit", 1.5)
    on_rate = limit.activated_rate(1.6, Side.UPPER)
    report = _stpik(Hierarchy([limit, _drive(jaco2, on_rate * (1 - 1e-12))]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ()


@pytest.mark.parametrize("search", SEARCHES)
def test_equal_norm_branches_go_to_fewer_tasks_on(jaco2, search):
    """Two limits on q4 at two levels, pushed outward below: {first}, {second} and {both} all give
    q4_dot = -0.1 (equal norms); one task kept on beats two."""
    first, second = _upper_limit(jaco2, "first", 1.5), _upper_limit(jaco2, "second", 1.5)
    report = _stpik(Hierarchy([first, second, _drive(jaco2, 0.5)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and len(report.branch) == 1
    np.testing.assert_allclose(report.zeta, (1.5 - 1.6) * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_a_branch_pushing_a_let_go_task_outward_is_not_admissible(jaco2, search):
    """Letting the upper limit go would move q4 up at 0.5 (norm 0.5, inadmissible): the admissible
    kept-on branch (norm 0.1) wins despite its lower norm."""
    limit = _upper_limit(jaco2, "limit", 1.5)
    report = _stpik(Hierarchy([limit, _drive(jaco2, 0.5)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, (1.5 - 1.6) * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_lower_side_mirrors_the_upper_side(jaco2, search):
    """q4 = 1.6 past a lower safety threshold 1.7: letting go would move q4 down (inadmissible on
    the lower side), keeping on moves it up at 0.1; with a drive upwards at 0.3 letting go wins."""
    th = Thresholds.from_safety(1.7, None, activation_margin=0.05, physical_margin=0.2)
    down = _stpik(Hierarchy([LinearSetTask(jaco2, E4, th, name="low"), _drive(jaco2, -0.5)]), search)
    report = down.solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("low",)
    np.testing.assert_allclose(report.zeta, (1.7 - 1.6) * E4, atol=1e-12)
    up = _stpik(Hierarchy([LinearSetTask(jaco2, E4, th, name="low"), _drive(jaco2, 0.3)]), search)
    report = up.solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ()
    np.testing.assert_allclose(report.zeta, 0.3 * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_a_zero_rate_on_a_let_go_task_is_admissible(jaco2, search):
    """q4 between activation (1.45) and safety (1.5): kept on it would move outward (inadmissible);
    let go, the drive on q2 leaves q4_dot exactly 0, which counts as admissible (Eq. 4.2)."""
    q = Q.copy()
    q[3] = 1.47
    limit = _upper_limit(jaco2, "limit", 1.5)
    report = _stpik(Hierarchy([limit, LinearTask(jaco2, E2[None, :], [q[1] + 0.2])]), search).solve(
        jaco2.state(q=q)
    )
    assert report.active == (("limit", "upper"),)
    assert report.admissible and report.branch == ()
    np.testing.assert_allclose(report.zeta, 0.2 * E2, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_lower_level_works_in_the_kept_on_tasks_null_space(jaco2, search):
    """Limit kept on (q4_dot = -0.1) and a drive on q2 and q4 below: q2 gets its rate, q4 keeps the limit's."""
    limit = _upper_limit(jaco2, "limit", 1.5)
    drive = LinearTask(jaco2, np.vstack((E2, E4)), [Q[1] + 0.2, Q[3] + 0.8])
    report = _stpik(Hierarchy([limit, drive]), search).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, 0.2 * E2 - 0.1 * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_a_kept_on_task_is_stacked_with_the_equality_tasks_of_its_level(jaco2, search):
    """The limit and a drive on q2 share level 1: kept on (norm sqrt(0.2^2 + 0.1^2)) beats let go
    (norm 0.2, q4_dot = 0), and the level meets both rows at once."""
    limit = _upper_limit(jaco2, "limit", 1.5)
    drive = LinearTask(jaco2, E2[None, :], [Q[1] + 0.2], name="drive")
    report = _stpik(Hierarchy([[limit, drive]]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, 0.2 * E2 - 0.1 * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_two_limits_both_kept_on_when_each_alone_is_pushed_out(jaco2, search):
    """Limits on q4 and q2 (both 0.1 past safety) at two levels, a drive pushing both outward:
    only the branch keeping both on is admissible; each level reports its damping."""
    q4 = _upper_limit(jaco2, "q4", 1.5)
    q2 = LinearSetTask(
        jaco2,
        E2,
        Thresholds.from_safety(None, Q[1] - 0.1, activation_margin=0.05, physical_margin=0.2),
        name="q2",
    )
    drive = LinearTask(jaco2, np.vstack((E2, E4)), [Q[1] + 0.5, Q[3] + 0.5], name="drive")
    report = _stpik(Hierarchy([q4, q2, drive]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("q4", "q2")
    np.testing.assert_allclose(report.zeta, -0.1 * E2 - 0.1 * E4, atol=1e-12)
    assert len(report.damping) == 3


@pytest.mark.parametrize("search", SEARCHES)
def test_no_admissible_branch_keeps_every_task_on(jaco2, search):
    """q4 between activation and safety (kept on it moves outward at 0.03), a drive pushing it out
    at 3 (let go): neither branch is admissible, so all tasks are kept on and the report says so."""
    q = Q.copy()
    q[3] = 1.47
    limit = _upper_limit(jaco2, "limit", 1.5)
    report = _stpik(Hierarchy([limit, _drive(jaco2, 3.0)]), search).solve(jaco2.state(q=q))
    assert not report.admissible and report.branch == ("limit",)
    assert report.zeta[3] == pytest.approx(1.5 - 1.47, abs=1e-12)


def test_the_exhaustive_search_visits_every_branch(jaco2):
    """Two active tasks: the exhaustive tree evaluates all 2^2 branches, the fast search fewer
    (the ineligible task, whose activated rate points outward, is never kept on); same winner."""
    q = Q.copy()
    q[1] = 0.78  # q2 between its activation (0.75) and safety (0.8) thresholds: ineligible
    eligible = _upper_limit(jaco2, "q4", 1.5)
    ineligible = LinearSetTask(
        jaco2, E2, Thresholds.from_safety(None, 0.8, activation_margin=0.05, physical_margin=0.2), name="q2"
    )
    drive = LinearTask(jaco2, np.eye(7)[5:6], [q[5] + 0.2], name="drive")
    hierarchy = Hierarchy([eligible, ineligible, drive])
    exhaustive = _stpik(hierarchy, "exhaustive").solve(jaco2.state(q=q))
    fast = _stpik(hierarchy, "fast").solve(jaco2.state(q=q))
    assert exhaustive.branches_evaluated == 4
    assert fast.branches_evaluated < 4
    assert exhaustive.branch == fast.branch == ("q4",)


def test_weighted_velocity_limits_hold_in_the_damping_strategy(jaco2):
    """Weight 4 on joint 1 (y1 = 2 zeta1, so |zeta1| <= 1 is |y1| <= 2) and a task 8 zeta1 = 12
    (y-row 4 e1): per-joint damping, lambda^2 = 4 (6 - 4) = 8 (Eq. 4.18 with s_c = 12 / 2), stops
    y1 = 12 * 4 / (16 + 8) = 2 at its weighted limit: zeta1 exactly 1, no uniform scaling."""
    task = LinearTask(jaco2, 8.0 * np.eye(7)[:1], [12.0], name="fast_q1")
    weights = np.r_[4.0, np.ones(6)]
    solver = STPIK(Hierarchy([task]), damping="per-joint", weights=weights, velocity_limits=np.ones(7))
    report = solver.solve(jaco2.state(q=np.zeros(7)))
    assert report.zeta[0] == pytest.approx(1.0, abs=1e-12)
    assert report.scale == 1.0 and report.damping[0] == pytest.approx(np.sqrt(8.0))
    np.testing.assert_allclose(report.zeta[1:], 0.0, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_equality_tasks_sharing_a_level_are_solved_together(jaco2, search):
    """Two drives at one level (q2 at 0.2, q4 at -0.3) are stacked: both rates are met."""
    level = [_drive(jaco2, 0.2, row=E2, name="a"), _drive(jaco2, -0.3, name="b")]
    report = _stpik(Hierarchy([level]), search).solve(jaco2.state(q=Q))
    np.testing.assert_allclose(report.zeta, 0.2 * E2 - 0.3 * E4, atol=1e-12)


def test_nan_jacobian_of_an_active_set_based_task_raises_naming_it(jaco2):
    """An activated set-based task with a NaN Jacobian row raises SolverError naming the task."""
    row = E4.copy()
    row[0] = np.nan
    bad = LinearSetTask(jaco2, row, Thresholds.from_safety(None, 1.5, activation_margin=0.05), name="broken")
    bad.value = lambda state: np.array([1.6])  # past its threshold whatever the NaN
    with pytest.raises(SolverError, match="'broken'"):
        _stpik(Hierarchy([bad, _drive(jaco2, 0.1)]), "fast").solve(jaco2.state(q=Q))


def _null_space_stpik(levels):
    """Velocity limits 1 on every joint, saturation by null-space holding (beyond the thesis)."""
    return STPIK(
        Hierarchy(levels), search="fast", damping="none", velocity_limits=np.ones(7), saturation="null-space"
    )


def test_null_space_saturation_holds_the_worst_joint_and_redistributes(jaco2):
    """Task 3 q1 + q2 + q3 at rate 4: the pseudo-inverse (12, 4, 4)/11 is over q1's limit by 1/11;
    q1 held at 1, q2 and q3 take 0.5 each and the task rate 4 is still met (scaling would give 3.67)."""
    task = LinearTask(jaco2, np.r_[3.0, 1.0, 1.0, np.zeros(4)][None, :], [4.0], name="drive")
    report = _null_space_stpik([task]).solve(jaco2.state(q=np.zeros(7)))
    np.testing.assert_allclose(report.zeta, [1.0, 0.5, 0.5, 0, 0, 0, 0], atol=1e-12)
    assert report.held_at_limit == (0,) and report.scale == 1.0


def test_null_space_saturation_keeps_the_kept_on_task_above_the_level_below(jaco2):
    """With the q4 limit kept on (q4 rate -0.1) above a drive that also wants q4 at +0.5, holding q1
    re-solves the branch in priority order: q4 stays at -0.1, q1..q3 as in the case without it."""
    limit = _upper_limit(jaco2, "limit", 1.5)
    row = np.r_[3.0, 1.0, 1.0, np.zeros(4)]
    drive = LinearTask(jaco2, np.vstack((row, E4)), [row @ Q + 4.0, Q[3] + 0.5], name="drive")
    report = _null_space_stpik([limit, drive]).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",) and report.held_at_limit == (0,)
    np.testing.assert_allclose(report.zeta, [1.0, 0.5, 0.5, -0.1, 0, 0, 0], atol=1e-12)
