"""The one-step safety check (taskqp.solvers.safety) on a fast vehicle near its minimum altitude."""

import numpy as np
import pytest

import taskqp
import tasks
from taskqp import HQP, STPIK, Hierarchy
from taskqp.solvers.safety import DEPTH_TOLERANCE, OneStepSafety

DT = 0.01
MINIMUM = 1.0  # [m]


def _at_minimum_altitude(uvms):
    """Level vehicle exactly at its minimum altitude above a flat seabed 6 m deep (NED)."""
    seabed = tasks.FlatSeabed(6.0)
    state = uvms.state(position=[0.0, 0.0, 6.0 - MINIMUM], rpy=[0.0, 0.0, 0.0], q=np.full(7, 0.3))
    altitude = tasks.MinimumAltitude(uvms, seabed, MINIMUM)
    return altitude, state


def test_nose_down_surge_sinks_although_the_first_order_prediction_says_not(uvms):
    """Surge 1.5 m/s with a nose-down pitch rate: J zeta = 0 for the altitude (level vehicle),
    but the exactly integrated step curves down ~u q dt^2 / 2; the check shrinks the step until
    the altitude does not drop, and leaves a harmless step alone."""
    altitude, state = _at_minimum_altitude(uvms)
    check = OneStepSafety(Hierarchy([altitude, tasks.VehicleAttitude(uvms)]))
    zeta = np.zeros(uvms.nv)
    zeta[0], zeta[4] = 1.5, -2.0  # surge [m/s], pitch rate [rad/s] (nose down in NED)
    assert abs(float(altitude.jacobian(state)[0] @ zeta)) < 1e-9  # first order: no sinking
    sunk = altitude.value(uvms.integrate(state, zeta, DT))[0]
    assert sunk < MINIMUM - 1e-5  # the exact step goes past the minimum
    outcome = check.check(state, zeta, DT)
    assert 0.0 < outcome.factor < 1.0 and outcome.deepened == ("vehicle_minimum_altitude",)
    after = altitude.value(uvms.integrate(state, outcome.zeta, DT))[0]
    assert after >= MINIMUM - DEPTH_TOLERANCE
    np.testing.assert_allclose(outcome.zeta, outcome.factor * zeta)
    harmless = np.zeros(uvms.nv)
    harmless[2] = -0.5  # heave up
    passed = check.check(state, harmless, DT)
    assert passed.factor == 1.0 and passed.deepened == () and passed.zeta is harmless


@pytest.mark.parametrize("solver", ["stpik", "hqp"])
def test_solvers_apply_the_check_with_the_loop_dt(uvms, solver):
    """STPIK (dt from the constructor or solve) and HQP run the check; the returned step leaves
    the altitude no deeper past its minimum, with a vehicle the arm task drives down fast."""
    altitude, state = _at_minimum_altitude(uvms)
    p, R = uvms.frame_pose(state)
    pose = tasks.EndEffectorPose(uvms, (p + [1.5, 0.0, 0.3], R), gain=5.0)
    pitch = tasks.VehicleAttitude(uvms, [0.0, -0.6], gain=10.0)  # asks for a fast nose-down pitch
    hierarchy = Hierarchy([altitude, pitch, pose])
    if solver == "stpik":
        unchecked = STPIK(hierarchy, velocity_limits=np.inf, safety_check=False).solve(state, 0.0, dt=DT)
        made = STPIK(hierarchy, velocity_limits=np.inf)
        report = made.solve(state, 0.0, dt=DT)
        assert (
            STPIK(hierarchy, velocity_limits=np.inf, dt=DT).solve(state).safety_factor == report.safety_factor
        )
        assert made.solve(state).safety_factor == 1.0  # no dt anywhere: no check
    else:
        unchecked = HQP(hierarchy, dt=DT, velocity_limits=np.inf, safety_check=False).solve(state)
        report = HQP(hierarchy, dt=DT, velocity_limits=np.inf).solve(state)
    assert altitude.value(uvms.integrate(state, unchecked.zeta, DT))[0] < MINIMUM - 10 * DEPTH_TOLERANCE
    assert report.safety_factor < 1.0 and report.safety_deepened == ("vehicle_minimum_altitude",)
    after = altitude.value(uvms.integrate(state, report.zeta, DT))[0]
    assert after >= MINIMUM - DEPTH_TOLERANCE


def test_check_rejects_a_bad_dt(uvms):
    altitude, state = _at_minimum_altitude(uvms)
    with pytest.raises(taskqp.TaskqpError, match="dt"):
        OneStepSafety(Hierarchy([altitude])).check(state, np.zeros(uvms.nv), 0.0)


def _sinking_vehicle(uvms, depth: float):
    """A level vehicle ``depth`` [m] below its minimum altitude, with the hierarchy's check."""
    altitude, _ = _at_minimum_altitude(uvms)
    state = uvms.state(position=[0.0, 0.0, 6.0 - MINIMUM + depth], rpy=[0.0, 0.0, 0.0], q=np.full(7, 0.3))
    return altitude, state, OneStepSafety(Hierarchy([altitude]))


def test_a_task_resting_at_the_band_edge_does_not_creep_past_it(uvms):
    """A vehicle pressed down at the edge of the DEPTH_TOLERANCE band, each step asking to sink
    by less than ROUND_OFF: the checked steps never end past the band, however many (the
    former limit max(d + ROUND_OFF, band) let it deeper by up to ROUND_OFF a step)."""
    altitude, state, check = _sinking_vehicle(uvms, DEPTH_TOLERANCE - 2e-13)
    zeta = np.zeros(uvms.nv)
    zeta[2] = 5e-11  # heave down [m/s]: 5e-13 m a step
    shrunk = 0
    for _ in range(40):
        outcome = check.check(state, zeta, DT)
        shrunk += outcome.factor < 1.0
        state = uvms.integrate(state, outcome.zeta, DT)
        assert MINIMUM - altitude.value(state)[0] <= DEPTH_TOLERANCE
    assert shrunk > 0  # the band's edge was reached and held


def test_a_task_beyond_the_band_may_not_go_deeper(uvms):
    """Beyond the band (a start outside the limits) the limit is the start depth + ROUND_OFF:
    a sinking step is shrunk, a rising one passes."""
    _, state, check = _sinking_vehicle(uvms, 1e-3)
    zeta = np.zeros(uvms.nv)
    zeta[2] = 1e-6  # heave down: 1e-8 m
    assert check.check(state, zeta, DT).factor < 1.0
    zeta[2] = -1e-6
    assert check.check(state, zeta, DT).factor == 1.0


def _reference_check(hierarchy, state, zeta, dt):
    """The check as first written: every task evaluated on the exactly integrated state."""
    from taskqp.solvers.safety import BISECTIONS, ROUND_OFF

    robot = hierarchy.robot
    set_based = [
        t for level in hierarchy.enabled_levels() for t in level if isinstance(t, tasks.SetBasedTask)
    ]

    def depths(at):
        return np.array([t.thresholds.classify(float(t.value(at)[0]))[1] for t in set_based])

    start = depths(state)
    limit = np.array([DEPTH_TOLERANCE if d <= DEPTH_TOLERANCE else d + ROUND_OFF for d in start])
    if np.all(depths(robot.integrate(state, zeta, dt)) <= limit):
        return 1.0
    low, high = 0.0, 1.0
    for _ in range(BISECTIONS):
        middle = 0.5 * (low + high)
        if np.all(depths(robot.integrate(state, middle * zeta, dt)) <= limit):
            low = middle
        else:
            high = middle
    return low


def test_joint_limits_checked_as_arrays_equal_the_integrated_check(jaco2, uvms):
    """Joint limits' end values q_i + zeta_i dt are bitwise Pinocchio's integration, and the
    check (joint limits as arrays, the altitude on the integrated state) gives the factor of the
    check evaluating every task on the integrated state, on random states near the limits."""
    from experiments.benchmarks.problems import seven_joint_limits

    rng = np.random.default_rng(11)
    for robot in (jaco2, uvms):
        limits = seven_joint_limits(robot)
        extra = [tasks.MinimumAltitude(robot, tasks.FlatSeabed(6.0), MINIMUM)] if robot.floating else []
        hierarchy = Hierarchy([limits + extra])
        check = OneStepSafety(hierarchy)
        factors = []
        for _ in range(40):
            state = robot.random_state(rng)
            q = state.q.copy()
            task = limits[rng.integers(7)]
            q[task.joint] = task.thresholds.upper_safety + rng.uniform(-0.01, 0.002)
            state = (
                robot.state(q=q)
                if not robot.floating
                else robot.state(
                    position=[0.0, 0.0, 6.0 - MINIMUM + rng.uniform(-0.002, 0.01)],
                    quaternion=state.quaternion,
                    q=q,
                )
            )
            zeta = rng.normal(size=robot.nv) * 0.5
            end = robot.integrate(state, zeta, DT)
            np.testing.assert_array_equal(state.q + zeta[robot.nv - 7 :] * DT, end.q)
            factor = check.check(state, zeta, DT).factor
            assert factor == _reference_check(hierarchy, state, zeta, DT)
            factors.append(factor)
        assert min(factors) < 1.0 and max(factors) == 1.0  # both outcomes occurred
