"""STPIK: strict priority, null-space property, set-based activation, limits, errors."""

import numpy as np
import pytest
import scipy.linalg
from linear_tasks import LinearSetTask, LinearTask

import taskqp
import tasks
from taskqp import STPIK, Hierarchy, SolverError
from taskqp.solvers.damping.base import NoDamping
from tasks import Thresholds

TOL = 1e-9


def _random_linear(robot, rng, dims, names=None):
    return [
        LinearTask(robot, rng.normal(size=(m, robot.nv)), rng.normal(size=m), name=f"l{i}")
        for i, m in enumerate(dims)
    ]


def test_compatible_levels_are_all_met(jaco2):
    """With compatible tasks (total rank <= nv) every level's reference rate is achieved."""
    rng = np.random.default_rng(0)
    state = jaco2.state(q=rng.uniform(-1, 1, 7))
    for _ in range(20):
        levels = _random_linear(jaco2, rng, [2, 3, 2])
        report = STPIK(Hierarchy(levels), damping=NoDamping(), velocity_limits=np.inf).solve(state)
        for task in levels:
            np.testing.assert_allclose(
                task.jacobian(state) @ report.zeta, task.reference_rate(state), atol=TOL
            )


def test_conflicting_lower_level_gets_the_least_squares_residual(jaco2):
    """Level 1 is met exactly; level 2 gets min ||J2 zeta - r2|| over level 1's solution set."""
    rng = np.random.default_rng(1)
    state = jaco2.state(q=rng.uniform(-1, 1, 7))
    for _ in range(20):
        high, low = _random_linear(jaco2, rng, [3, 6])
        zeta = STPIK(Hierarchy([high, low]), damping=NoDamping(), velocity_limits=np.inf).solve(state).zeta
        J1, r1 = high.jacobian(state), high.reference_rate(state)
        J2, r2 = low.jacobian(state), low.reference_rate(state)
        np.testing.assert_allclose(J1 @ zeta, r1, atol=TOL)
        zeta1 = np.linalg.pinv(J1) @ r1
        Z = scipy.linalg.null_space(J1)
        w = np.linalg.lstsq(J2 @ Z, r2 - J2 @ zeta1, rcond=None)[0]
        best = zeta1 + Z @ w
        np.testing.assert_allclose(J2 @ zeta, J2 @ best, atol=1e-8)


@pytest.mark.parametrize("damping", [NoDamping(), taskqp.solvers.damping.base.ConstantDamping(0.05)])
def test_lower_level_never_changes_higher_task_rates(uvms, damping):
    """Adding a lower level leaves every higher level's task rate unchanged (null-space property)."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        state = uvms.random_state(rng)
        p, R = uvms.frame_pose(state)
        pose = tasks.EndEffectorPose(uvms, (p + rng.normal(size=3) * 0.1, R))
        attitude = tasks.VehicleAttitude(uvms)
        extra = LinearTask(uvms, rng.normal(size=(4, uvms.nv)), rng.normal(size=4), name="extra")
        top = STPIK(Hierarchy([pose, attitude]), damping=damping, velocity_limits=np.inf).solve(state).zeta
        full = (
            STPIK(Hierarchy([pose, attitude, extra]), damping=damping, velocity_limits=np.inf)
            .solve(state)
            .zeta
        )
        J_top = np.vstack([pose.jacobian(state), attitude.jacobian(state)])
        np.testing.assert_allclose(J_top @ full, J_top @ top, atol=TOL)


def test_inactive_set_based_task_changes_nothing(jaco2):
    """A set-based task far from its thresholds leaves the solution as without it."""
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    target = jaco2.frame_pose(state)[0] + [0.05, 0.0, 0.0]
    ee = tasks.EndEffectorPosition(jaco2, target)
    limit = tasks.JointLimit(jaco2, 3, -2.5, 2.5)
    with_limit = STPIK(Hierarchy([limit, ee])).solve(state)
    without = STPIK(Hierarchy([tasks.EndEffectorPosition(jaco2, target)])).solve(state)
    assert with_limit.active == ()
    np.testing.assert_allclose(with_limit.zeta, without.zeta, atol=1e-14)


def test_task_beyond_safety_is_driven_back(jaco2):
    """A joint past its safety threshold (the thesis' joint 3) gets a rate back towards it."""
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    limit = tasks.JointLimit(jaco2, 3, None, 1.5, gain=2.0)
    away = jaco2.frame_pose(state)[0] + [0.0, 0.0, 0.3]
    report = STPIK(Hierarchy([limit, tasks.EndEffectorPosition(jaco2, away)]), search="exhaustive").solve(
        state
    )
    assert report.active == (("joint_limit_3", "upper"),)
    assert report.zeta[3] < 0.0
    assert report.admissible


def test_no_admissible_branch_falls_back_to_all_active(jaco2):
    """Between activation and safety, pushed outward by the task below: the all-active branch holds it."""
    q = np.array([0.0, 0.8, 0.0, 1.47, 0.0, 0.8, 0.0])
    state = jaco2.state(q=q)
    limit = LinearSetTask(
        jaco2,
        np.eye(7)[3],
        Thresholds.from_safety(None, 1.5, activation_margin=0.05, physical_margin=0.05),
        name="q4",
    )
    push = LinearTask(jaco2, np.eye(7)[3:4], [3.0], name="push_q4")
    # the thesis rule (Eq. 4.2/4.3) has no admissible branch here; the barrier rule admits keeping q4 on
    report = STPIK(
        Hierarchy([limit, push]), search="exhaustive", damping=NoDamping(), admissibility="thesis"
    ).solve(state)
    assert not report.admissible and report.branch == ("q4",)
    assert report.zeta[3] == pytest.approx(1.0 * (1.5 - 1.47))


def test_closed_loop_keeps_joint_within_safety(jaco2):
    """In closed loop a target that pulls a joint outward leaves it at its safety threshold."""
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.3, 0.0, 0.8, 0.0])
    limit = tasks.JointLimit(jaco2, 3, None, 1.5)
    pull = LinearTask(jaco2, np.eye(7)[3:4], [2.5], name="pull_q4")
    log = taskqp.simulate(STPIK(Hierarchy([limit, pull])), state, 5.0)
    assert log.values["joint_limit_3"].max() <= 1.5 + 1e-3
    assert log.values["joint_limit_3"][-1, 0] == pytest.approx(1.5, abs=1e-3)


def test_weights_move_the_work_to_the_arm(uvms):
    """A heavier vehicle weight (Eq. 2.41) reduces the vehicle's share of the motion."""
    state = uvms.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    task = tasks.EndEffectorPosition(uvms, uvms.frame_pose(state)[0] + [0.1, 0.05, 0.0])
    plain = STPIK(Hierarchy([task]), velocity_limits=np.inf).solve(state).zeta
    heavy = (
        STPIK(Hierarchy([task]), weights=np.r_[np.full(6, 100.0), np.ones(7)], velocity_limits=np.inf)
        .solve(state)
        .zeta
    )
    assert np.linalg.norm(heavy[:6]) < 0.2 * np.linalg.norm(plain[:6])
    J = task.jacobian(state)
    np.testing.assert_allclose(J @ heavy, J @ plain, atol=1e-6)


def test_velocity_limits_scale_the_solution_keeping_direction(jaco2):
    """A solution over a joint's velocity limit is scaled to it, direction kept, and reported."""
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    task = tasks.EndEffectorPosition(jaco2, jaco2.frame_pose(state)[0] + [0.5, 0.0, 0.0], gain=5.0)
    free = STPIK(Hierarchy([task]), velocity_limits=np.inf).solve(state)
    limited = STPIK(Hierarchy([task]), saturation="scale").solve(state)  # the thesis' uniform scaling
    assert limited.saturated and limited.scale < 1.0
    assert np.all(np.abs(limited.zeta) <= jaco2.arm.velocity_limits + 1e-12)
    np.testing.assert_allclose(
        limited.zeta / np.linalg.norm(limited.zeta), free.zeta / np.linalg.norm(free.zeta), atol=1e-12
    )


def test_nan_jacobian_raises_naming_the_task(jaco2):
    """A NaN in a task's Jacobian raises SolverError naming that task."""
    bad = LinearTask(jaco2, np.full((1, 7), np.nan), [0.0], name="broken")
    with pytest.raises(SolverError, match="'broken'"):
        STPIK(Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0, 0.5]), bad])).solve(jaco2.state())


def test_report_fields(jaco2):
    """The report gives zeta of shape (nv,), per-task errors, damping per level and a time."""
    report = STPIK(Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0.1, 0.6])])).solve(
        jaco2.state(q=np.full(7, 0.3))
    )
    assert report.zeta.shape == (7,) and set(report.task_errors) == {"ee_position"}
    assert len(report.damping) == 1 and report.time_s > 0 and report.solver == "stpik-fast"


def test_bad_configuration_raises(jaco2):
    """Unknown search names and non-positive weights raise TaskqpError."""
    h = Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0, 0.5])])
    with pytest.raises(taskqp.TaskqpError, match="search must be one of"):
        STPIK(h, search="greedy")
    with pytest.raises(taskqp.TaskqpError, match="weights must be > 0"):
        STPIK(h, weights=np.zeros(7))


def test_damping_by_name_and_per_level(jaco2):
    """Damping strategies can be named (taskqp.solvers.damping.strategies registry) and given one per level."""
    h = Hierarchy(
        [tasks.EndEffectorPosition(jaco2, [0.3, 0.1, 0.6]), tasks.EndEffectorOrientation(jaco2, np.eye(3))]
    )
    state = jaco2.state(q=np.full(7, 0.3))
    by_name = STPIK(h, damping="none").solve(state).zeta
    np.testing.assert_allclose(by_name, STPIK(h, damping=NoDamping()).solve(state).zeta, atol=1e-15)
    per_level = STPIK(h, damping=["none", taskqp.solvers.damping.base.ConstantDamping(0.1)]).solve(state)
    assert per_level.damping == (0.0, 0.1)
    with pytest.raises(taskqp.TaskqpError, match="unknown damping strategy 'magic'"):
        STPIK(h, damping="magic")


def test_null_space_saturation_respects_limits_and_tracks_better(jaco2):
    """saturation="null-space" keeps every joint within its velocity limit and, with redundancy
    left, achieves the task rate more closely than uniform scaling."""
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    task = tasks.EndEffectorPosition(jaco2, jaco2.frame_pose(state)[0] + [0.3, 0.0, 0.0], gain=3.0)
    h = Hierarchy([task])
    scaled = STPIK(h, damping="none", saturation="scale").solve(state)  # scale: the default when written
    sns = STPIK(h, damping="none", saturation="null-space").solve(state)
    limits = jaco2.arm.velocity_limits
    assert scaled.saturated and np.all(np.abs(sns.zeta) <= limits + 1e-12)
    J, r = task.jacobian(state), task.reference_rate(state)
    assert np.linalg.norm(J @ sns.zeta - r) < 0.8 * np.linalg.norm(J @ scaled.zeta - r)
    assert sns.held_at_limit


def test_null_space_saturation_keeps_set_based_tasks_admissible(jaco2):
    """With an active joint limit, the saturated solution still moves it away from its bound."""
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.52, 0.0, 0.8, 0.0])
    limit = tasks.JointLimit(jaco2, 3, None, 1.5)
    far = tasks.EndEffectorPosition(jaco2, jaco2.frame_pose(state)[0] + [0.4, 0.2, 0.0], gain=2.0)
    report = STPIK(Hierarchy([limit, far]), saturation="null-space").solve(state)
    assert report.zeta[3] <= 0.0 and np.all(np.abs(report.zeta) <= jaco2.arm.velocity_limits + 1e-12)


def test_unknown_saturation_raises(jaco2):
    """An unknown saturation mode names the valid ones."""
    with pytest.raises(taskqp.TaskqpError, match="saturation must be one of"):
        STPIK(Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0, 0.5])]), saturation="clip")
