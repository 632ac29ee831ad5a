"""HQP: agreement with STPIK, inequalities on the next-step value, least violation, errors."""

import numpy as np
import pytest
from linear_tasks import LinearSetTask, LinearTask

import taskqp
import tasks
from taskqp import HQP, STPIK, Hierarchy, SolverError
from taskqp.solvers.damping.base import NoDamping
from taskqp.solvers.hqp.backends import BACKENDS, QPBackend
from taskqp.solvers.hqp.problem import QPResult
from tasks import Thresholds

#: HQP and STPIK (undamped) agree to this on compatible equality hierarchies (the issue's bar).
AGREEMENT_TOL = 1e-6
#: Backends agree with each other to this on the reference problem.
BACKEND_TOL = 1e-6
#: Next-step values may exceed a bound by this (the QP tolerances times dt).
BOUND_TOL = 1e-9
NOMINAL_Q = [0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0]


def _linear_levels(robot, rng, dims):
    return [
        LinearTask(robot, rng.normal(size=(m, robot.nv)), rng.normal(size=m), name=f"l{i}")
        for i, m in enumerate(dims)
    ]


@pytest.mark.parametrize("backend", BACKENDS)
def test_equality_hierarchy_matches_stpik(jaco2, backend):
    """Compatible equality-only levels, no damping: HQP's zeta equals STPIK's to 1e-6."""
    rng = np.random.default_rng(0)
    state = jaco2.state(q=rng.uniform(-1, 1, 7))
    for _ in range(5):
        hierarchy = Hierarchy(_linear_levels(jaco2, rng, [2, 3, 1]))
        expected = STPIK(hierarchy, damping=NoDamping(), velocity_limits=np.inf).solve(state).zeta
        got = HQP(hierarchy, backend, velocity_limits=np.inf).solve(state).zeta
        np.testing.assert_allclose(got, expected, atol=AGREEMENT_TOL)


def test_uvms_pose_and_attitude_match_stpik(uvms):
    """On the 13-DOF UVMS, end-effector pose then vehicle attitude: HQP equals undamped STPIK."""
    rng = np.random.default_rng(1)
    for _ in range(5):
        state = uvms.random_state(rng)
        p, R = uvms.frame_pose(state)
        hierarchy = Hierarchy(
            [tasks.EndEffectorPose(uvms, (p + rng.normal(size=3) * 0.1, R)), tasks.VehicleAttitude(uvms)]
        )
        expected = STPIK(hierarchy, damping=NoDamping(), velocity_limits=np.inf).solve(state).zeta
        np.testing.assert_allclose(
            HQP(hierarchy, velocity_limits=np.inf).solve(state).zeta, expected, atol=AGREEMENT_TOL
        )


def test_lower_level_keeps_higher_task_rates(uvms):
    """Adding a lower level leaves the task rates of the levels above unchanged (strict priority)."""
    rng = np.random.default_rng(2)
    for _ in range(5):
        state = uvms.random_state(rng)
        p, R = uvms.frame_pose(state)
        pose = tasks.EndEffectorPose(uvms, (p + rng.normal(size=3) * 0.1, R))
        extra = LinearTask(uvms, rng.normal(size=(9, uvms.nv)), rng.normal(size=9), name="extra")
        top = HQP(Hierarchy([pose])).solve(state).zeta
        full = HQP(Hierarchy([pose, extra])).solve(state).zeta
        J = pose.jacobian(state)
        np.testing.assert_allclose(J @ full, J @ top, atol=1e-7)


def _pushing_into_limit(jaco2):
    """Joint 4 one step below its upper safety threshold 1.65, a target that needs it well past."""
    state = jaco2.state(q=[0.0, 0.8, 0.0, 1.645, 0.0, 0.8, 0.0])
    q = np.array(NOMINAL_Q)
    q[3] = 2.2
    target = jaco2.frame_pose(jaco2.state(q=q))
    limit = tasks.JointLimit(jaco2, 3, None, 1.65)
    return state, limit, tasks.EndEffectorPose(jaco2, target, gain=5.0)


@pytest.mark.parametrize("backend", BACKENDS)
def test_active_inequality_keeps_next_step_value_within_bound(jaco2, backend):
    """An inequality the lower task pushes against binds: sigma + J zeta dt stays at its safety bound."""
    state, limit, pose = _pushing_into_limit(jaco2)
    dt = 0.01
    free = HQP(Hierarchy([pose]), backend, dt=dt).solve(state).zeta
    assert state.q[3] + free[3] * dt > 1.65  # without the limit the joint would cross it
    report = HQP(Hierarchy([limit, pose]), backend, dt=dt).solve(state)
    assert state.q[3] + report.zeta[3] * dt <= 1.65 + BOUND_TOL
    assert report.branch == ("joint_limit_3",) and report.admissible


def test_closed_loop_stays_within_safety(jaco2):
    """In closed loop (taskqp.simulate, unchanged) the joint never passes its safety threshold."""
    state, limit, pose = _pushing_into_limit(jaco2)
    log = taskqp.simulate(HQP(Hierarchy([limit, pose])), state, 1.0)
    assert log.values["joint_limit_3"].max() <= 1.65 + BOUND_TOL
    assert log.values["joint_limit_3"][-1, 0] == pytest.approx(1.65, abs=1e-6)


def test_infeasible_level_gives_least_violation(jaco2):
    """A joint past its safety threshold by more than one step can undo: back at full speed, no exception."""
    q = np.array(NOMINAL_Q)
    q[3] = 1.85
    state = jaco2.state(q=q)
    limit = tasks.JointLimit(jaco2, 3, None, 1.65)
    pose = tasks.EndEffectorPose(jaco2, jaco2.frame_pose(jaco2.state(q=NOMINAL_Q)))
    report = HQP(Hierarchy([limit, pose])).solve(state)
    vmax = jaco2.arm.velocity_limits[3]
    assert report.zeta[3] == pytest.approx(-vmax, abs=1e-8)
    assert not report.admissible
    assert report.slacks["joint_limit_3"] == pytest.approx(-vmax - (1.65 - 1.85) / 0.01, abs=1e-6)


def test_conflicting_set_tasks_of_one_level_share_the_violation(jaco2):
    """sigma >= 1 and sigma <= -1 at one level, both one step away: the least-squares compromise."""
    c = np.eye(7)[0]
    above = LinearSetTask(
        jaco2, c, Thresholds.from_safety(lower=1.0, activation_margin=0.1, physical_margin=0.1), name="above"
    )
    below = LinearSetTask(
        jaco2, c, Thresholds.from_safety(upper=-1.0, activation_margin=0.1, physical_margin=0.1), name="below"
    )
    report = HQP(Hierarchy([[above, below]]), velocity_limits=np.inf).solve(jaco2.state())
    assert report.zeta[0] == pytest.approx(0.0, abs=1e-8)
    assert report.slacks == pytest.approx({"above": -100.0, "below": 100.0})


def test_nan_jacobian_raises_naming_the_task(jaco2):
    """A NaN in a task's Jacobian raises SolverError naming that task and its level."""
    bad = LinearTask(jaco2, np.full((1, 7), np.nan), [0.0], name="broken")
    with pytest.raises(SolverError, match="'broken' \\(level 1\\)") as caught:
        HQP(Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0, 0.5]), bad])).solve(jaco2.state())
    assert caught.value.level == 1


class _NaNValue(LinearSetTask):
    def value(self, state):
        return np.array([np.nan])


def test_nan_set_based_value_raises_naming_the_task(jaco2):
    """A set-based task whose value is NaN raises SolverError naming it and 'value'."""
    bad = _NaNValue(jaco2, np.eye(7)[0], Thresholds.from_safety(-1.0, 1.0), name="nan_limit")
    with pytest.raises(SolverError, match="'nan_limit' \\(level 0\\) has a non-finite value"):
        HQP(Hierarchy([bad, tasks.EndEffectorPosition(jaco2, [0.3, 0, 0.5])])).solve(jaco2.state())


def _reference_problem(uvms):
    """13-DOF UVMS: joint limits (joint 4 active), end-effector pose, vehicle attitude."""
    state = uvms.state(position=[0, 0, 5.0], rpy=[0.1, -0.05, 0.3], q=[0.0, 0.8, 0.0, 1.645, 0.0, 0.8, 0.0])
    q = np.array(NOMINAL_Q)
    q[3] = 2.2
    target = uvms.frame_pose(uvms.state(position=[0.05, 0, 5.0], rpy=[0.1, -0.05, 0.3], q=q))
    limits = [tasks.JointLimit(uvms, j, -1.7, 1.65) for j in range(7)]
    hierarchy = Hierarchy(
        [limits, tasks.EndEffectorPose(uvms, target, gain=5.0), tasks.VehicleAttitude(uvms)]
    )
    return hierarchy, state


def test_backends_agree_on_the_reference_problem(uvms):
    """Every backend returns the same zeta on a UVMS problem with a binding joint limit."""
    hierarchy, state = _reference_problem(uvms)
    reports = {backend: HQP(hierarchy, backend).solve(state) for backend in BACKENDS}
    reference = reports["proxqp"].zeta
    assert reports["proxqp"].branch == ("joint_limit_3",)
    for backend, report in reports.items():
        np.testing.assert_allclose(report.zeta, reference, atol=BACKEND_TOL, err_msg=backend)


def test_proxqp_objects_are_built_once_and_rebuilt_on_structure_change(uvms):
    """Warm start: one proxsuite QP per level over a run; a hierarchy change rebuilds them."""
    hierarchy, state = _reference_problem(uvms)
    solver = HQP(hierarchy, velocity_limits="arm")  # the vehicle unbounded, as before the default limits
    log = taskqp.simulate(solver, state, 0.1)
    built = solver._qp_backend.builds
    assert built <= len(hierarchy) + 1  # one per level and the minimum-norm level
    taskqp.simulate(solver, log.final_state, 0.2)
    assert solver._qp_backend.builds == built
    hierarchy.disable("vehicle_attitude")
    solver.solve(log.final_state)
    assert solver._qp_backend.builds > built


class _WrongBackend(QPBackend):
    """Says it solved the QP but returns a point that violates its constraints."""

    name = "wrong"

    def __init__(self):
        self.calls = []

    def solve(self, qp, slot, *, cold=False):
        self.calls.append(cold)
        n = qp.H.shape[0]
        return QPResult(
            np.full(n, 10.0), np.zeros(qp.A.shape[0]), np.zeros(qp.C.shape[0]), np.zeros(n), "LIED", True
        )


def test_residual_check_retries_cold_then_raises_with_level_and_status(jaco2):
    """A backend answer failing the KKT check is retried cold, then raises with level and status."""
    solver = HQP(Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0.1, 0.6])]), fallback=None)
    solver._qp_backend = wrong = _WrongBackend()
    with pytest.raises(SolverError, match="level 0 .*LIED.*KKT residuals") as caught:
        solver.solve(jaco2.state(q=NOMINAL_Q))
    assert wrong.calls == [False, True]
    assert caught.value.level == 0 and caught.value.status == "LIED"


def test_missing_backend_says_what_to_install(jaco2, monkeypatch):
    """A backend whose package is missing raises TaskqpError naming the pip package."""
    real_import = taskqp.solvers.hqp.backends.importlib.import_module

    def fake_import(name, *args):
        if name == "clarabel":
            raise ImportError("No module named 'clarabel'")
        return real_import(name, *args)

    monkeypatch.setattr(taskqp.solvers.hqp.backends.importlib, "import_module", fake_import)
    with pytest.raises(taskqp.TaskqpError, match="pip install clarabel"):
        HQP(Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0, 0.5])]), "clarabel")


def test_bad_configuration_raises(jaco2):
    """Unknown backends, non-positive regularisation and weights raise TaskqpError naming what is valid."""
    h = Hierarchy([tasks.EndEffectorPosition(jaco2, [0.3, 0, 0.5])])
    with pytest.raises(taskqp.TaskqpError, match="valid backends: proxqp, osqp"):
        HQP(h, "quadprog")
    with pytest.raises(taskqp.TaskqpError, match="regularization"):
        HQP(h, regularization=0.0)
    with pytest.raises(taskqp.TaskqpError, match="weights must be finite and > 0"):
        HQP(h, weights=np.zeros(7))


def test_report_fields(jaco2):
    """The report has STPIK's fields: zeta (nv,), per-task errors, active set-based tasks, a time."""
    state, limit, pose = _pushing_into_limit(jaco2)
    report = HQP(Hierarchy([limit, pose])).solve(state)
    assert report.zeta.shape == (7,) and set(report.task_errors) == {"joint_limit_3", "ee_pose"}
    assert report.active == (("joint_limit_3", "upper"),) and report.solver == "hqp-proxqp"
    assert report.time_s > 0 and report.qps >= 1


@pytest.mark.parametrize("backend", ["proxqp", "daqp-hierarchical"])
def test_weights_pick_the_minimum_weighted_norm_solution_as_stpik(uvms, backend):
    """With W heavier on the vehicle (Eq. 2.41), HQP's zeta equals weighted undamped STPIK's."""
    state = uvms.state(position=[0, 0, 5.0], rpy=[0.1, -0.05, 0.3], q=NOMINAL_Q)
    task = tasks.EndEffectorPosition(uvms, uvms.frame_pose(state)[0] + [0.1, 0.05, 0.0])
    weights = np.r_[np.full(6, 100.0), np.ones(7)]
    hierarchy = Hierarchy([task])
    expected = (
        STPIK(hierarchy, damping=NoDamping(), weights=weights, velocity_limits=np.inf).solve(state).zeta
    )
    got = HQP(hierarchy, backend, weights=weights, velocity_limits=np.inf).solve(state).zeta
    np.testing.assert_allclose(got, expected, atol=AGREEMENT_TOL)
    assert np.linalg.norm(got[:6]) < 0.2 * np.linalg.norm(
        HQP(hierarchy, backend, velocity_limits=np.inf).solve(state).zeta[:6]
    )
