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
    norm among admissible branches, a tie to fewer tasks on)."""
    return STPIK(
        hierarchy,
        search=search,
        damping="none",
        velocity_limits=np.inf,
        saturation="scale",
        admissibility="thesis",
    )


def _upper_limit(robot, name, safety):
    """sigma = q4 <= safety, activated 0.05 before it (gain 1)."""
    th = Thresholds.from_safety(None, safety, activation_margin=0.05, physical_margin=0.2)
    return LinearSetTask(robot, E4, th, name=name)


def _drive(robot, rate, row=E4, name="drive"):
    """An equality task on row . q whose CLIK reference (gain 1) is exactly ``rate``."""
    return LinearTask(robot, row[None, :], [row @ Q + rate], name=name)


@pytest.mark.parametrize("search", SEARCHES)
def test_higher_norm_branch_wins_when_letting_go(jaco2, search):
    """Of two admissible branches the higher-norm one wins, here the one letting the task go."""
    # let go: norm 0.3; kept on: norm 0.1
    limit = _upper_limit(jaco2, "limit", 1.5)  # q4 = 1.6 past safety: kept on, q4_dot = 1.5 - 1.6 = -0.1
    report = _stpik(Hierarchy([limit, _drive(jaco2, -0.3)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.active == (("limit", "upper"),)
    assert report.branch == ()
    np.testing.assert_allclose(report.zeta, -0.3 * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_higher_norm_branch_wins_when_keeping_on(jaco2, search):
    """Of two admissible branches the higher-norm one wins, here the one keeping the task on."""
    # kept on: norm 0.1; let go: norm 0.05
    limit = _upper_limit(jaco2, "limit", 1.5)
    report = _stpik(Hierarchy([limit, _drive(jaco2, -0.05)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, (1.5 - 1.6) * E4, atol=1e-12)
    assert report.damping == (0.0, 0.0)  # one entry per level, the drive's level left no freedom
    assert report.scale == 1.0


@pytest.mark.parametrize("search", SEARCHES)
def test_norms_a_thousandth_apart_are_not_a_tie(jaco2, search):
    """Norms 1e-3 apart (relative) are no tie: the higher norm wins even with more tasks on."""
    # kept on: norm 0.1; let go: 0.0999
    limit = _upper_limit(jaco2, "limit", 1.5)
    on_rate = limit.activated_rate(1.6, Side.UPPER)
    report = _stpik(Hierarchy([limit, _drive(jaco2, on_rate * 0.999)]), search).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",)


@pytest.mark.parametrize("search", SEARCHES)
def test_the_tie_tolerance_is_relative_to_the_norms(jaco2, search):
    """The tie tolerance is relative: small norms 1e-8 apart (relative) are no tie."""
    # kept on: norm 1e-3; let go: 1e-3 (1 - 1e-8), 1e-11 apart
    limit = _upper_limit(jaco2, "limit", 1.6 - 1e-3)
    on_rate = limit.activated_rate(1.6, Side.UPPER)
    report = _stpik(Hierarchy([limit, _drive(jaco2, on_rate * (1 - 1e-8))]), search).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",)


@pytest.mark.parametrize("search", SEARCHES)
def test_norms_within_the_tie_tolerance_go_to_fewer_tasks_on(jaco2, search):
    """Norms within the tie tolerance are a tie, won by the branch with fewer tasks on."""
    # kept on: norm 0.1; let go: 0.1 (1 - 1e-12)
    limit = _upper_limit(jaco2, "limit", 1.5)
    on_rate = limit.activated_rate(1.6, Side.UPPER)
    report = _stpik(Hierarchy([limit, _drive(jaco2, on_rate * (1 - 1e-12))]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ()


@pytest.mark.parametrize("search", SEARCHES)
def test_equal_norm_branches_go_to_fewer_tasks_on(jaco2, search):
    """Among equal-norm admissible branches, one task kept on beats two."""
    # {first}, {second}, {both}: all q4_dot = -0.1; none on pushes q4 out
    first, second = _upper_limit(jaco2, "first", 1.5), _upper_limit(jaco2, "second", 1.5)
    report = _stpik(Hierarchy([first, second, _drive(jaco2, 0.5)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and len(report.branch) == 1
    np.testing.assert_allclose(report.zeta, (1.5 - 1.6) * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_a_branch_pushing_a_let_go_task_outward_is_not_admissible(jaco2, search):
    """A branch moving a let-go task towards its crossed bound is inadmissible, whatever its norm."""
    # let go: q4_dot = +0.5 (norm 0.5, outward); kept on: norm 0.1
    limit = _upper_limit(jaco2, "limit", 1.5)
    report = _stpik(Hierarchy([limit, _drive(jaco2, 0.5)]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, (1.5 - 1.6) * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_lower_side_mirrors_the_upper_side(jaco2, search):
    """On the lower side admissibility is mirrored: a let-go task may not move down."""
    # q4 = 1.6 past lower safety 1.7; kept on: q4_dot = +0.1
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
    """A let-go task left at exactly zero rate counts as admissible (Eq. 4.2)."""
    # q4 between activation 1.45 and safety 1.5: kept on it moves outward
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
    """A level below a kept-on task acts only in its null space."""
    # kept on: q4_dot = -0.1; the drive asks q2 0.2 and q4 0.8
    limit = _upper_limit(jaco2, "limit", 1.5)
    drive = LinearTask(jaco2, np.vstack((E2, E4)), [Q[1] + 0.2, Q[3] + 0.8])
    report = _stpik(Hierarchy([limit, drive]), search).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, 0.2 * E2 - 0.1 * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_a_kept_on_task_is_stacked_with_the_equality_tasks_of_its_level(jaco2, search):
    """A kept-on task is stacked with the equality tasks of its own level."""
    # kept on: norm sqrt(0.2^2 + 0.1^2); let go: norm 0.2 with q4_dot = 0
    limit = _upper_limit(jaco2, "limit", 1.5)
    drive = LinearTask(jaco2, E2[None, :], [Q[1] + 0.2], name="drive")
    report = _stpik(Hierarchy([[limit, drive]]), search).solve(jaco2.state(q=Q))
    assert report.admissible and report.branch == ("limit",)
    np.testing.assert_allclose(report.zeta, 0.2 * E2 - 0.1 * E4, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_two_limits_both_kept_on_when_each_alone_is_pushed_out(jaco2, search):
    """When only keeping every task on is admissible, that branch wins and each level reports its damping."""
    # limits on q4 and q2, both 0.1 past safety; the drive pushes both out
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
    """With no admissible branch every active task is kept on and the report says not admissible."""
    # kept on: q4_dot = +0.03 (outward); let go: +3
    q = Q.copy()
    q[3] = 1.47
    limit = _upper_limit(jaco2, "limit", 1.5)
    report = _stpik(Hierarchy([limit, _drive(jaco2, 3.0)]), search).solve(jaco2.state(q=q))
    assert not report.admissible and report.branch == ("limit",)
    assert report.zeta[3] == pytest.approx(1.5 - 1.47, abs=1e-12)


def test_the_exhaustive_search_visits_every_branch(jaco2):
    """The exhaustive search evaluates all 2^j branches, the fast one fewer, with the same winner."""
    # q2 between activation 0.75 and safety 0.8: ineligible for the fast search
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
    """With weights, the per-joint damping sees the velocity limits in weighted coordinates."""
    # y1 = 2 zeta1, |y1| <= 2; y-row 4 e1 asked 12: lambda^2 = 4 (6 - 4) = 8 (Eq. 4.18, s_c = 6),
    # y1 = 12 * 4 / (16 + 8) = 2, i.e. zeta1 = 1 exactly, no uniform scaling
    task = LinearTask(jaco2, 8.0 * np.eye(7)[:1], [12.0], name="fast_q1")
    weights = np.r_[4.0, np.ones(6)]
    solver = STPIK(Hierarchy([task]), damping="per-joint", weights=weights, velocity_limits=np.ones(7))
    report = solver.solve(jaco2.state(q=np.zeros(7)))
    assert report.zeta[0] == pytest.approx(1.0, abs=1e-12)
    assert report.scale == 1.0 and report.damping[0] == pytest.approx(np.sqrt(8.0))
    np.testing.assert_allclose(report.zeta[1:], 0.0, atol=1e-12)


@pytest.mark.parametrize("search", SEARCHES)
def test_equality_tasks_sharing_a_level_are_solved_together(jaco2, search):
    """Two equality tasks sharing a level are stacked and both met."""
    level = [_drive(jaco2, 0.2, row=E2, name="a"), _drive(jaco2, -0.3, name="b")]
    report = _stpik(Hierarchy([level]), search).solve(jaco2.state(q=Q))
    np.testing.assert_allclose(report.zeta, 0.2 * E2 - 0.3 * E4, atol=1e-12)


def test_nan_jacobian_of_an_active_set_based_task_raises_naming_it(jaco2):
    """A NaN Jacobian row of an activated set-based task raises SolverError naming it."""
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
    """Null-space saturation holds the joint furthest over its limit and gives its share to the others."""
    # 3 q1 + q2 + q3 at rate 4: pinv (12, 4, 4)/11; q1 held at 1, q2 = q3 = 0.5, rate 4 met
    task = LinearTask(jaco2, np.r_[3.0, 1.0, 1.0, np.zeros(4)][None, :], [4.0], name="drive")
    report = _null_space_stpik([task]).solve(jaco2.state(q=np.zeros(7)))
    np.testing.assert_allclose(report.zeta, [1.0, 0.5, 0.5, 0, 0, 0, 0], atol=1e-12)
    assert report.held_at_limit == (0,) and report.scale == 1.0


def test_null_space_saturation_keeps_the_kept_on_task_above_the_level_below(jaco2):
    """Null-space saturation re-solves the chosen branch in priority order."""
    # the kept-on limit (q4_dot = -0.1) stays above the drive that wants q4 at +0.5
    limit = _upper_limit(jaco2, "limit", 1.5)
    row = np.r_[3.0, 1.0, 1.0, np.zeros(4)]
    drive = LinearTask(jaco2, np.vstack((row, E4)), [row @ Q + 4.0, Q[3] + 0.5], name="drive")
    report = _null_space_stpik([limit, drive]).solve(jaco2.state(q=Q))
    assert report.branch == ("limit",) and report.held_at_limit == (0,)
    np.testing.assert_allclose(report.zeta, [1.0, 0.5, 0.5, -0.1, 0, 0, 0], atol=1e-12)
