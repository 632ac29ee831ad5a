"""The barrier admissibility rule against the thesis' (Eq. 4.2/4.3) and the band lock."""

import numpy as np
import pytest

import taskqp
import tasks
from taskqp import STPIK, Hierarchy
from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik import kernels
from taskqp.solvers.stpik.tree import RATE_TOLERANCE, admissibility_check, better
from tasks import Side

NOMINAL_Q = np.array([0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
GAIN = 1.0  # the joint limits' K [1/s]


def _limit(robot, joint: int, margin: float, side: float):
    """A joint limit whose safety threshold is ``margin`` [rad] beyond NOMINAL_Q on ``side``
    (+1 upper, -1 lower), so the joint starts in its activation band (0.1 rad wide)."""
    value = NOMINAL_Q[joint] + side * margin
    lower, upper = (None, value) if side > 0 else (value, None)
    return tasks.JointLimit(robot, joint, lower, upper, activation_margin=0.1, name=f"q{joint}", gain=GAIN)


def _band_lock_scene(robot):
    """Two joints in their activation bands: the end-effector motion alone drives joint ``a``
    outward (faster than its activated reference allows); with ``a`` kept on it drives ``b``
    inward. Returns (hierarchy factory, state, a, b, margin of b)."""
    state = robot.state(q=NOMINAL_Q)
    p, R = robot.frame_pose(state)
    ee = lambda: tasks.EndEffectorPose(robot, (p + np.array([0.1, 0.0, 0.0]), R), gain=2.0)  # noqa: E731
    alone = STPIK(Hierarchy([ee()]), velocity_limits=np.inf).solve(state).zeta
    a = int(np.argmax(np.abs(alone)))
    side_a = float(np.sign(alone[a]))
    assert abs(alone[a]) > 2 * GAIN * 0.02  # faster than a's allowance K * 0.02: a must be kept on
    with_a = (
        STPIK(Hierarchy([[_limit(robot, a, 0.02, side_a)], ee()]), velocity_limits=np.inf).solve(state).zeta
    )
    b = max((j for j in range(robot.n_joints) if j != a), key=lambda j: abs(with_a[j]))
    side_b = -float(np.sign(with_a[b]))  # b's bound on the side it moves away from

    def hierarchy():
        return Hierarchy([[_limit(robot, a, 0.02, side_a), _limit(robot, b, 0.05, side_b)], ee()])

    return hierarchy, state, a, b, side_b


def test_band_lock_gone_with_the_barrier_rule_and_reproduced_by_the_thesis_rule(jaco2):
    """Thesis rule: no branch is admissible (keeping a on moves it outward at K(sigma_s - sigma),
    letting it go moves it faster), so the all-on fallback also drives b, which the motion would
    move inward, to its threshold and holds it there. Barrier rule: keeping a on is admissible,
    b is let go, and the end-effector reaches its target."""
    hierarchy, state, a, b, side_b = _band_lock_scene(jaco2)
    thesis = STPIK(hierarchy(), search="exhaustive", admissibility="thesis", velocity_limits=np.inf)
    barrier = STPIK(hierarchy(), search="exhaustive", velocity_limits=np.inf)
    t_report, b_report = thesis.solve(state), barrier.solve(state)
    assert not t_report.admissible and set(t_report.branch) == {f"q{a}", f"q{b}"}
    assert b_report.admissible and b_report.branch == (f"q{a}",)
    # the lock drives b outward at its reference K (sigma_s - sigma); let go, b moves inward
    assert side_b * t_report.zeta[b] == pytest.approx(GAIN * 0.05, abs=1e-9)
    assert side_b * b_report.zeta[b] < 0.0
    logs = {name: taskqp.simulate(s, state, 2.0) for name, s in (("thesis", thesis), ("barrier", barrier))}
    errors = {name: float(log.errors["ee_pose"][-1]) for name, log in logs.items()}
    assert errors["barrier"] < 0.01 < 0.05 < errors["thesis"], errors
    for name, log in logs.items():  # neither goes past a safety threshold
        for task in hierarchy().tasks():
            if isinstance(task, tasks.SetBasedTask):
                depth = [task.thresholds.classify(v)[1] for v in log.values[task.name][:, 0]]
                assert max(depth) <= 1e-6, (name, task.name)


def _row(side: Side, rate: float, row) -> ActiveRow:
    return ActiveRow(0, "t", np.asarray(row, dtype=float), rate, side)


def test_barrier_rule_bounds_the_outward_rate_by_the_activated_reference():
    """Upper side, sigma_s - sigma = 0.1, K = 1: an outward rate up to 0.1 is admissible in the
    band, not beyond; past the threshold (reference inward) only a non-outward rate is; the
    thesis rule accepts no outward rate at all."""
    in_band, past = _row(Side.UPPER, 0.1, [1.0, 0.0]), _row(Side.UPPER, -0.1, [1.0, 0.0])
    barrier_band, barrier_past = (
        admissibility_check([in_band], "barrier"),
        admissibility_check([past], "barrier"),
    )
    thesis_band = admissibility_check([in_band], "thesis")
    assert barrier_band(np.array([0.1, 0.0]))[0] and not barrier_band(np.array([0.1 + 1e-6, 0.0]))[0]
    assert barrier_past(np.array([-0.2, 0.0]))[0] and not barrier_past(np.array([1e-6, 0.0]))[0]
    assert not thesis_band(np.array([1e-6, 0.0]))[0] and thesis_band(np.array([-1e-6, 0.0]))[0]
    lower = admissibility_check([_row(Side.LOWER, -0.1, [0.0, 2.0])], "barrier")  # lower side: outward = -J y
    assert lower(np.array([0.0, -0.05]))[0] and not lower(np.array([0.0, -0.051]))[0]


def test_zero_rate_is_judged_with_a_tolerance():
    """Past its threshold a task may not move outward; a rate of round-off size (1e-16) either
    way gets the same verdict as zero under the barrier rule (the thesis rule flips)."""
    past = [_row(Side.UPPER, -0.1, [1.0, 1.0])]
    barrier, thesis = admissibility_check(past, "barrier"), admissibility_check(past, "thesis")
    y = np.array([1.0, -1.0])
    for eps in (0.0, 1e-16, -1e-16):
        assert barrier(y + [eps, 0.0])[0]
    assert thesis(y)[0] and not thesis(y + [2e-16, 0.0])[0]
    assert RATE_TOLERANCE < 1e-6


@pytest.mark.parametrize(
    ("candidate", "best", "expected"),
    [
        ((1.0, 1), (2.0, 2), True),
        ((1.0, 2), (2.0, 1), False),
        ((2.0, 1), (1.0, 1), True),
        ((1.0, 1), (1.0, 1), False),
    ],
)
def test_barrier_tie_break_fewest_on_then_highest_norm(candidate, best, expected):
    """Barrier: fewer tasks kept on wins, then the higher norm; thesis: the higher norm wins."""
    assert better(candidate, best, "barrier") is expected
    assert better((1.0, 1), (2.0, 2), "thesis") is False


def test_unknown_admissibility_is_rejected(jaco2):
    with pytest.raises(taskqp.TaskqpError, match="admissibility"):
        STPIK(Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0.0, 0.5])]), admissibility="loose")


def _two_band_tasks_tree(rule: str):
    """y-space (nv = 3) problem: tasks a (level 0) and b (level 1) in their bands (lower side,
    allowances 0.23 and 0.06), a 2-row equality task below. Without either, b goes out; a kept
    on costs the equality task all of its rate (residual 0.45) with the larger ||y||; b kept on
    meets it."""
    from taskqp.solvers.damping.base import NoDamping
    from taskqp.solvers.stpik.levels import LevelRecursion
    from taskqp.solvers.stpik.tree import ActivationTree

    active = [
        ActiveRow(0, "a", np.array([0.8, 0.0, -0.9]), -0.23, Side.LOWER),
        ActiveRow(1, "b", np.array([0.3, -1.7, 0.3]), -0.06, Side.LOWER),
    ]
    equality = (np.array([[0.3, 0.0, 0.2], [1.4, 0.0, -0.8]]), np.array([-0.13, 0.33]))
    recursion = LevelRecursion(NoDamping(), 3, np.inf, np.full(3, np.inf))
    return ActivationTree(recursion, [None, None, equality], active, rule), equality


@pytest.mark.parametrize("search", ["exhaustive", "fast"])
def test_residual_preference_picks_the_branch_meeting_the_equality_task(search):
    """Two count-1 branches admissible: "barrier" takes the higher norm (a on, the equality
    task missed by 0.45), "barrier-residual" the one meeting the equality task (b on)."""
    from taskqp.solvers.stpik.tree import search_exhaustive, search_fast

    run = search_exhaustive if search == "exhaustive" else search_fast
    tree, (A, r) = _two_band_tasks_tree("barrier")
    check = admissibility_check(tree.active, "barrier")
    assert not check(tree.leaf((False, False)).y)[0]
    assert check(tree.leaf((True, False)).y)[0] and check(tree.leaf((False, True)).y)[0]
    flags, node, _, admissible = run(tree)
    assert flags == (True, False) and admissible
    assert np.linalg.norm(A @ node.y - r) > 0.4
    tree, _ = _two_band_tasks_tree("barrier-residual")
    flags, node, _, admissible = run(tree)
    assert flags == (False, True) and admissible
    assert np.linalg.norm(A @ node.y - r) < 1e-12


@pytest.mark.parametrize(
    ("candidate", "best", "expected"),
    [
        ((1.0, 1, (5.0,)), (2.0, 2, (0.0,)), True),  # fewer on first
        ((2.0, 1, (5.0,)), (1.0, 1, (3.0,)), False),  # then the smaller residual
        ((1.0, 1, (3.0, 9.0)), (2.0, 1, (5.0, 0.0)), True),  # the first level that differs decides
        ((2.0, 1, (3.5,)), (1.0, 1, (3.0,)), True),  # within a tie (1): the higher norm
        ((1.0, 1, (3.0,)), (1.0, 1, (3.0,)), False),
    ],
)
def test_residual_preference_order(candidate, best, expected):
    """The "barrier-residual" order: fewer kept on, then lexicographically smaller scaled residuals (a
    difference <= 1 is a tie), then the higher norm."""
    assert better(candidate, best, "barrier-residual") is expected


@pytest.mark.skipif(not kernels.available(), reason="numba is not installed")
@pytest.mark.parametrize("search", ["exhaustive", "fast"])
def test_compiled_residual_rule_picks_the_branch_meeting_the_equality_task(search):
    """The compiled search under "barrier-residual" takes the branch the Python search takes on
    the two-band-tasks tree (b on, the equality task met), under "barrier" the other one."""
    from taskqp.solvers.stpik import tree_kernel
    from taskqp.solvers.stpik.packed import pack

    tree, _ = _two_band_tasks_tree("barrier")
    limits = np.full(3, np.inf)
    chosen = {}
    for rule in ("barrier", "barrier-residual"):
        config = tree_kernel.make_config(
            [(kernels.MODE_NONE, 0.0, 0.0)] * 3, limits, np.zeros(3), np.ones(3), False, rule, search, "scale"
        )
        result = tree_kernel.solve_packed(pack(list(tree.equality), list(tree.active), 3), config)
        chosen[rule] = result.flags
        assert result.admissible
    assert chosen == {"barrier": (True, False), "barrier-residual": (False, True)}
