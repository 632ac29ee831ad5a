"""The curved-wrist Jaco2 7-DOF preset (Kinova j2n7s300)."""

import numpy as np
import pytest

import robots


@pytest.fixture(scope="module")
def curved() -> robots.UVMS:
    return robots.UVMS.fixed_base(robots.arms.jaco2_7dof_curved())


def _axes(robot, q):
    state = robot.state(q=q)
    return [robot.frame_pose(state, f"joint{i}") for i in range(1, 8)]


def test_consecutive_axes_intersect_with_kinova_twists(curved):
    """As in Kinova's j2n7s300 geometry, consecutive joint axes intersect, with twists 90° x 4 then 60° x 2."""
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, 7)
    frames = _axes(curved, q)
    twists = []
    for (p1, R1), (p2, R2) in zip(frames[:-1], frames[1:]):
        z1, z2 = R1[:, 2], R2[:, 2]
        normal = np.cross(z1, z2)
        assert abs((p2 - p1) @ normal) / np.linalg.norm(normal) < 1e-12
        twists.append(np.degrees(np.arccos(abs(z1 @ z2))))
    np.testing.assert_allclose(twists, [90, 90, 90, 90, 60, 60], atol=1e-9)


def test_candle_pose_is_stretched_upwards(curved):
    """At q = 0 the arm points up, the hand parallel to the forearm and offset sideways by the wrist less e2."""
    state = curved.state(q=np.zeros(7))
    p, R = curved.frame_pose(state)
    forearm = curved.frame_pose(state, "joint5")[1][:, 2]
    assert abs(abs(R[:, 2] @ forearm) - 1.0) < 1e-12
    ratio = np.sin(np.radians(30)) / np.sin(np.radians(60))  # Kinova's sin(aa) / sin(2 aa)
    d4b, d5b, d6b = 0.2073 + ratio * 0.0741, ratio * 0.1482, ratio * 0.0741 + 0.160
    assert p[2] - 0.2755 == pytest.approx(0.410 + d4b + d5b * np.cos(np.radians(60)) + d6b, abs=1e-12)
    assert np.hypot(p[0], p[1]) == pytest.approx(
        d5b * np.sin(np.radians(60)) - 0.0098, abs=1e-12
    )  # wrist minus e2


def test_velocity_limits_are_kinova_actuators():
    """36°/s on the four large actuators, 48°/s on the three small ones; q2 and q4 bounded."""
    arm = robots.arms.jaco2_7dof_curved()
    np.testing.assert_allclose(arm.velocity_limits, np.radians([36] * 4 + [48] * 3))
    assert np.all(np.isfinite(arm.upper[[1, 3]])) and np.all(np.isinf(arm.upper[[0, 2, 4, 5, 6]]))
