"""The assistive framework's rules without a browser: exclusions, the depth/altitude switch,
always-on limits, refusals, the spin counter, command frames, kinematic/dynamic driving."""

import math

import numpy as np
import pytest

from taskqp.errors import TaskqpError
from taskqp.operator import AssistiveFramework
from taskqp.operator.assistance import ALWAYS_ON, SWITCH_MARGIN
from taskqp.operator.realtime import ConsoleSession
from taskqp.operator.scenario import Box, Scenario
from taskqp.operator.telemetry import SpinCounter, wrap
from taskqp.operator.vehicle_sim import VehicleSimulator
from tasks import HeightMap


def _ridge_scenario() -> Scenario:
    """Seabed 110 m deep except a plateau at 104 m for x in [8, 15] (ramps 3 m long)."""
    x = np.array([-20.0, 5.0, 8.0, 15.0, 18.0, 60.0])
    y = np.array([-20.0, 20.0])
    d = np.array([110.0, 110.0, 104.0, 104.0, 110.0, 110.0])
    seabed = HeightMap(x, y, np.repeat(d[:, None], 2, axis=1), outside="clamp")
    panel = Box("panel", np.array([50.0, 0.0, 109.0]), np.array([0.2, 1.0, 1.0]))
    return Scenario(seabed, panel, [], np.array([0.0, 0.0, 100.0]), np.zeros(3))


@pytest.fixture
def framework() -> AssistiveFramework:
    return AssistiveFramework(_ridge_scenario())


def _at(fw, x, z=100.0, rpy=(0.0, 0.0, 0.0)):
    return fw.robot.state(position=[x, 0.0, z], rpy=rpy)


def test_attitude_and_field_of_view_are_never_enabled_together(framework):
    """Enabling one of attitude / field of view disables the other, both ways."""
    framework.toggle("attitude", True)
    changes = framework.toggle("field_of_view", True)
    assert framework.enabled("field_of_view") and not framework.enabled("attitude")
    assert any("attitude disabled" in c for c in changes)
    framework.toggle("attitude", True)
    assert framework.enabled("attitude") and not framework.enabled("field_of_view")


def test_auto_depth_and_auto_altitude_are_never_enabled_together(framework):
    """Enabling auto-altitude disables auto-depth and the reverse."""
    framework.toggle("auto_depth", True)
    framework.toggle("auto_altitude", True)
    assert framework.enabled("auto_altitude") and not framework.enabled("auto_depth")
    framework.toggle("auto_depth", True)
    assert framework.enabled("auto_depth") and not framework.enabled("auto_altitude")


def test_limits_are_always_on_and_cannot_be_toggled(framework):
    """Roll/pitch/yaw limits are enabled from the start and are not operator toggles."""
    for name in ALWAYS_ON:
        assert framework.hierarchy.is_enabled(name)
        with pytest.raises(TaskqpError, match="unknown task"):
            framework.toggle(name, False)


def test_auto_depth_hands_over_to_auto_altitude_over_the_plateau_and_back(framework):
    """Fig. 4.14: at 100 m over 110 m (10 m clear) auto-depth holds; over the 104 m plateau the
    desired depth would leave 4 m < 5 m minimum: auto-altitude takes over at minimum + margin;
    past the plateau auto-depth returns."""
    fw = framework
    fw.set_parameter("minimum_altitude", 5.0)
    fw.toggle("auto_depth", True)
    fw.step(_at(fw, 0.0), 0.0)
    assert fw.hierarchy.is_enabled("auto_depth") and not fw.hierarchy.is_enabled("auto_altitude")
    fw.step(_at(fw, 11.0), 1.0)
    assert fw.switched_to_altitude
    assert fw.hierarchy.is_enabled("auto_altitude") and not fw.hierarchy.is_enabled("auto_depth")
    assert fw.altitude_task.reference(0.0)[0][0] == pytest.approx(5.0 + SWITCH_MARGIN)
    report = fw.step(_at(fw, 11.0, z=100.0), 1.01)
    # 4 m above the plateau, the altitude task (target 6 m) makes the vehicle rise: zeta_z < 0 (NED)
    assert report.zeta[2] < 0.0
    fw.step(_at(fw, 30.0, z=98.0), 2.0)
    assert not fw.switched_to_altitude
    assert fw.hierarchy.is_enabled("auto_depth") and not fw.hierarchy.is_enabled("auto_altitude")


def test_no_switch_without_auto_depth_and_switch_off_with_it(framework):
    """The switch acts only while auto-depth is requested; disabling auto-depth while switched
    disables the auto-altitude that stood in for it."""
    fw = framework
    fw.step(_at(fw, 11.0), 0.0)
    assert not fw.switched_to_altitude and not fw.hierarchy.is_enabled("auto_altitude")
    fw.toggle("auto_depth", True)
    fw.step(_at(fw, 11.0), 0.1)
    assert fw.switched_to_altitude
    fw.toggle("auto_depth", False)
    assert not fw.hierarchy.is_enabled("auto_altitude") and not fw.hierarchy.is_enabled("auto_depth")


def test_closed_loop_over_the_plateau_keeps_the_minimum_altitude(framework):
    """Flown at 1 m/s over the plateau with auto-depth and minimum altitude on, the measured
    altitude never passes the minimum altitude's safety threshold by more than 0.2 m."""
    fw = framework
    fw.toggle("auto_depth", True)
    fw.toggle("minimum_altitude", True)
    fw.set_command([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    state, lowest = _at(fw, 0.0), math.inf
    for k in range(2200):
        report = fw.step(state, 0.01 * k)
        lowest = min(lowest, fw.altitude_reading.altitude)
        state = fw.robot.integrate(state, report.zeta, 0.01)
    safety = fw.minimum_altitude_task.thresholds.lower_safety
    assert lowest > safety - 0.2
    assert state.position[0] > 20.0 and state.position[2] == pytest.approx(100.0, abs=0.3)


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("depth_target", "abc", "must be a number"),
        ("depth_target", 9999, r"must be in \[0, 500\]"),
        ("minimum_altitude", float("nan"), "finite"),
        ("no_such", 1.0, "unknown parameter"),
        ("fov_target", "moon", "unknown target"),
    ],
)
def test_bad_parameters_are_refused_and_change_nothing(framework, name, value, message):
    """Non-numeric, out-of-range, unknown: a TaskqpError naming what is valid; parameters unchanged."""
    before = dict(framework.parameters)
    with pytest.raises(TaskqpError, match=message):
        framework.set_parameter(name, value)
    assert framework.parameters == before


def test_spin_counter_counts_turns_both_ways():
    """2.5 turns clockwise in 0.1 rad steps (wrapped yaw) read 2 right spins; 3 turns back, 0.5
    left (no completed spin); 1 more turn back, 1 left spin."""
    counter = SpinCounter(0.0)
    yaw = 0.0
    for _ in range(int(round(2.5 * 2 * math.pi / 0.1))):
        yaw += 0.1
        counter.update(wrap(yaw))
    assert counter.turns == pytest.approx(yaw / (2 * math.pi), abs=1e-9)
    assert (counter.right_spins, counter.left_spins) == (2, 0)
    for _ in range(int(round(4.0 * 2 * math.pi / 0.1))):
        yaw -= 0.1
        counter.update(wrap(yaw))
        if abs(yaw / (2 * math.pi) + 0.5) < 0.01:
            assert (counter.right_spins, counter.left_spins) == (0, 0)
    assert counter.turns == pytest.approx(yaw / (2 * math.pi), abs=1e-9)
    assert (counter.right_spins, counter.left_spins) == (0, 1)


def test_tether_yaw_limit_reads_the_unwrapped_yaw(framework):
    """After a turn and a quarter to the right the tether limit's value is 2.5 pi, not the wrapped 0.5 pi."""
    fw = framework
    for k in range(1, 126):
        fw.spins.update(wrap(k * 0.02 * math.pi))
    state = _at(fw, 0.0, rpy=(0.0, 0.0, wrap(125 * 0.02 * math.pi)))
    assert fw.yaw_limit.value(state)[0] == pytest.approx(2.5 * math.pi, abs=1e-9)


def test_inertial_command_moves_north_whatever_the_heading(framework):
    """A north command in the inertial frame moves a vehicle yawed 90 deg north; in the body frame, east."""
    fw = framework
    east_facing = _at(fw, 0.0, rpy=(0.0, 0.0, math.pi / 2))
    fw.set_command([0.5, 0.0, 0.0, 0.0, 0.0, 0.0], frame="inertial")
    zeta = fw.step(east_facing, 0.0).zeta
    np.testing.assert_allclose(east_facing.R_IB @ zeta[:3], [0.5, 0.0, 0.0], atol=1e-9)
    fw.set_frame("body")
    assert fw.hierarchy.is_enabled("operator_body") and not fw.hierarchy.is_enabled("operator_inertial")
    zeta = fw.step(east_facing, 0.01).zeta
    np.testing.assert_allclose(east_facing.R_IB @ zeta[:3], [0.0, 0.5, 0.0], atol=1e-9)
    with pytest.raises(TaskqpError, match="command frame must be one of"):
        fw.set_frame("sideways")


def test_roll_commands_are_stopped_by_the_roll_limit(framework):
    """Commanding a roll rate for 5 s, the roll stays below its physical limit (45 deg + margin)."""
    fw = framework
    fw.set_command([0.0, 0.0, 0.0, 0.4, 0.0, 0.0])
    state = _at(fw, 0.0)
    for k in range(500):
        state = fw.robot.integrate(state, fw.step(state, 0.01 * k).zeta, 0.01)
    limit = fw.roll_limit.thresholds
    assert limit.upper_activation - 0.02 < state.rpy[0] < limit.upper_physical


def test_dynamic_mode_follows_the_reference_velocity_and_switching_keeps_the_pose(framework):
    """The Girona 500 plant under the velocity PI reaches a 0.5 m/s surge reference within 2 %
    in 6 s; switching modes keeps the pose."""
    fw = framework
    state = _at(fw, 0.0)
    sim = VehicleSimulator(fw.robot, fw.scenario.vehicle, state, mode="dynamic")
    for _ in range(600):
        sim.step([0.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert sim.twist[0] == pytest.approx(0.5, rel=0.02)
    assert np.max(np.abs(sim.twist[1:])) < 0.01
    pose = sim.state.position.copy()
    sim.set_mode("kinematic")
    np.testing.assert_array_equal(sim.state.position, pose)
    sim.step(sim.twist)
    with pytest.raises(TaskqpError, match="driving mode"):
        sim.set_mode("warp")


def test_session_requests_refuse_bad_input_and_keep_stepping():
    """The console session answers a bad request with a TaskqpError and keeps its loop stepping."""
    session = ConsoleSession(AssistiveFramework(_ridge_scenario()))
    for message in (
        {"type": "toggle", "task": "warp_drive", "on": True},
        {"type": "toggle", "task": "auto_depth", "on": "yes"},
        {"type": "command", "velocity": [1, 2, 3]},
        {"type": "command", "velocity": [0, 0, 0, 0, 0, 1e9]},
        {"type": "launch"},
    ):
        with pytest.raises(TaskqpError):
            session.request(message)
    steps = session.steps
    session.step_for(0.1)
    assert session.steps == steps + 10
    assert "auto_depth enabled" in session.request({"type": "toggle", "task": "auto_depth", "on": True})
