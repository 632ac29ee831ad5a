"""The valve stem (friction, stops) and the wrist wrench sensor."""

import numpy as np

from robots.rotations import rpy_to_rotation
from taskqp.interaction import Valve, ValveParameters, WrenchSensor


def test_valve_holds_below_its_breakaway_torque_and_turns_above():
    """Stiction holds |tau| <= tau_c for good; above it the valve reaches (tau - tau_c) / b."""
    params = ValveParameters(inertia=0.02, viscous=0.5, coulomb=0.8, stops=(-10.0, 10.0))
    valve = Valve(params)
    for _ in range(1000):
        valve.step(0.79, 0.001)
    assert valve.angle == 0.0 and valve.rate == 0.0
    for _ in range(1000):
        valve.step(-1.8, 0.001)
    np.testing.assert_allclose(valve.rate, -(1.8 - 0.8) / 0.5, rtol=1e-3)


def test_valve_stops_at_its_stop():
    """Driven past its lower stop the angle is clamped there and the rate is zero."""
    valve = Valve(ValveParameters(stops=(-0.5, 0.2)))
    for _ in range(5000):
        valve.step(-5.0, 0.001)
    assert valve.angle == -0.5 and valve.rate == 0.0


def test_sensor_reports_the_wrench_about_its_own_origin_in_its_frame():
    """A force at the EE origin reads as that force plus the lever-arm torque, in sensor axes; round trip exact."""
    sensor = WrenchSensor(offset=(0.0, 0.0, -0.1))
    R = rpy_to_rotation([0.4, -0.2, 1.1])
    p = np.array([1.0, 0.2, 0.5])
    force, torque = np.array([3.0, -1.0, 2.0]), np.array([0.1, 0.0, -0.2])
    reading = sensor.measure(force, torque, p, R)
    lever = p - sensor.origin(p, R)
    np.testing.assert_allclose(reading[:3], R.T @ force, atol=1e-12)
    np.testing.assert_allclose(reading[3:], R.T @ (torque + np.cross(lever, force)), atol=1e-12)
    np.testing.assert_allclose(
        sensor.to_end_effector(reading, p, R), np.concatenate((force, torque)), atol=1e-12
    )


def test_sensor_noise_is_seeded_and_bias_is_added():
    """Same seed, same readings; the mean of many noisy readings of a zero wrench is the bias."""
    bias = np.array([0.5, -0.2, 0.1, 0.01, 0.0, -0.02])
    readings = []
    for _ in range(2):
        sensor = WrenchSensor(noise=(0.3, 0.03), bias=bias, seed=7)
        readings.append(
            np.array([sensor.measure(np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3)) for _ in range(4000)])
        )
    np.testing.assert_array_equal(readings[0], readings[1])
    np.testing.assert_allclose(readings[0].mean(axis=0), bias, atol=0.02)
    np.testing.assert_allclose(readings[0].std(axis=0), [0.3] * 3 + [0.03] * 3, rtol=0.05)
