"""The fast activation-tree search against the exhaustive tree on 1000 seeded situations."""

import numpy as np
import pytest
from linear_tasks import LinearSetTask

import tasks
from taskqp import STPIK, Hierarchy
from tasks import Thresholds

SITUATIONS = 1000
#: The fast search must pick the exhaustive tree's branch in at least this share of situations.
MIN_SAME_BRANCH = 0.99


def random_situation(robot, rng, min_tasks: int = 1, max_tasks: int = 7):
    """j = min_tasks..max_tasks active set-based tasks (random directions, each in its activation zone or past
    its safety threshold, on either side) above an end-effector position task."""
    state = robot.random_state(rng)
    j = int(rng.integers(min_tasks, max_tasks + 1))
    levels = []
    for k in range(j):
        c = np.zeros(robot.nv)
        c[robot.arm_slice] = rng.normal(size=robot.n_joints)
        c /= np.linalg.norm(c)
        value = float(c[robot.arm_slice] @ state.q)
        margin = 0.05
        beyond = rng.uniform(-0.049, 0.04)  # < 0: inside the activation zone, > 0: past safety
        if rng.random() < 0.5:
            upper = value - beyond
            thresholds = Thresholds.from_safety(
                upper - 1.0, upper, activation_margin=margin, physical_margin=margin
            )
        else:
            lower = value + beyond
            thresholds = Thresholds.from_safety(
                lower, lower + 1.0, activation_margin=margin, physical_margin=margin
            )
        levels.append(LinearSetTask(robot, c, thresholds, gain=float(rng.uniform(0.5, 2.0)), name=f"set{k}"))
    target = robot.frame_pose(state)[0] + rng.normal(size=3) * 0.2
    levels.append(tasks.EndEffectorPosition(robot, target))
    if rng.random() < 0.3 and j >= 2:  # two set-based tasks sharing a level
        levels = [[levels[0], levels[1]]] + levels[2:]
    return Hierarchy(levels), state


@pytest.mark.parametrize("admissibility", ["thesis", "barrier"])
def test_fast_search_agrees_with_exhaustive_tree(jaco2, uvms, admissibility):
    """The fast search is admissible whenever the tree is, and picks the same branch in >= 99%
    (under each admissibility rule; the thesis rule was the only one when this was written)."""
    rng = np.random.default_rng(2024)
    same = admissible_missed = 0
    for i in range(SITUATIONS):
        robot = jaco2 if i % 2 == 0 else uvms
        hierarchy, state = random_situation(robot, rng)
        options = {"velocity_limits": np.inf, "admissibility": admissibility}
        exhaustive = STPIK(hierarchy, search="exhaustive", **options).solve(state)
        fast = STPIK(hierarchy, search="fast", **options).solve(state)
        assert len(exhaustive.active) == len(fast.active) >= 1
        if exhaustive.admissible and not fast.admissible:
            admissible_missed += 1
        if fast.branch == exhaustive.branch:
            same += 1
    rate = same / SITUATIONS
    print(
        f"fast search: same branch as the exhaustive tree in {same}/{SITUATIONS} situations ({rate:.1%}); "
        f"admissible missed: {admissible_missed}"
    )
    assert admissible_missed == 0
    assert rate >= MIN_SAME_BRANCH
