"""Null-space saturation's acceptance rule on random situations: the saturated solution is
within the velocity limits and pushes no active set-based task further out than the
unsaturated branch did (beyond the barrier rule's allowance)."""

import numpy as np
from linear_tasks import LinearSetTask

import tasks
from taskqp import STPIK, Hierarchy
from tasks import Side, Thresholds

SITUATIONS = 150


def _situation(robot, rng):
    """1-4 linear set-based tasks in their activation bands or past safety, above a far
    end-effector target (so the limits saturate)."""
    state = robot.random_state(rng)
    levels = []
    for k in range(int(rng.integers(1, 5))):
        c = np.zeros(robot.nv)
        c[robot.arm_slice] = rng.normal(size=robot.n_joints)
        c /= np.linalg.norm(c)
        value = float(c[robot.arm_slice] @ state.q)
        beyond = rng.uniform(-0.049, 0.03)  # < 0: in the activation band, > 0: past safety
        if rng.random() < 0.5:
            th = Thresholds.from_safety(value - beyond - 1.0, value - beyond, activation_margin=0.05)
        else:
            th = Thresholds.from_safety(value + beyond, value + beyond + 1.0, activation_margin=0.05)
        levels.append(LinearSetTask(robot, c, th, gain=float(rng.uniform(0.5, 2.0)), name=f"set{k}"))
    target = robot.frame_pose(state)[0] + rng.normal(size=3) * 0.5
    levels.append(tasks.EndEffectorPosition(robot, target, gain=3.0))
    return Hierarchy(levels), state


def test_null_space_saturation_never_pushes_a_task_further_out(jaco2, uvms):
    rng = np.random.default_rng(16)
    held = not_admissible_but_accepted = 0
    for i in range(SITUATIONS):
        robot = jaco2 if i % 2 == 0 else uvms
        hierarchy, state = _situation(robot, rng)
        limits = np.full(robot.nv, 0.2)
        limits[robot.arm_slice] = robot.arm.velocity_limits * rng.uniform(0.1, 0.5)
        free = STPIK(hierarchy, damping="none", velocity_limits=np.inf).solve(state)
        saturated = STPIK(hierarchy, damping="none", velocity_limits=limits).solve(state)
        assert saturated.branch == free.branch  # the search does not read the limits without damping
        assert np.all(np.abs(saturated.zeta) <= limits * (1 + 1e-9))
        held += bool(saturated.held_at_limit)
        all_inward = True
        for task in hierarchy.tasks():
            if not isinstance(task, tasks.SetBasedTask):
                continue
            value = float(task.value(state)[0])
            side, _ = task.thresholds.classify(value)
            if side is None:
                continue
            outward = 1.0 if side is Side.UPPER else -1.0
            row = task.jacobian(state)[0]
            allowance = max(outward * task.activated_rate(value, side), 0.0)
            before, after = outward * row @ free.zeta, outward * row @ saturated.zeta
            bound = max(before, allowance)
            assert after <= bound + 1e-9 * (1.0 + np.linalg.norm(row) * np.linalg.norm(saturated.zeta)), (
                i,
                task.name,
                before,
                after,
                allowance,
            )
            all_inward &= after <= allowance + 1e-12
        not_admissible_but_accepted += bool(saturated.held_at_limit) and not all_inward
    assert held >= SITUATIONS // 3  # the null-space path ran in many situations
    print(f"held in {held}/{SITUATIONS}; accepted though pushing a task out: {not_admissible_but_accepted}")
