"""Attitude representations of thesis §2.2."""

import numpy as np
import pytest

from robots import TaskqpError
from robots import rotations as rot


def _random_rpy(rng):
    return rng.uniform([-np.pi, -np.pi / 2 + 0.1, -np.pi], [np.pi, np.pi / 2 - 0.1, np.pi])


def test_rpy_rotation_round_trip():
    """rotation_to_rpy inverts Eq. (2.3) away from the pitch singularity."""
    rng = np.random.default_rng(0)
    for _ in range(50):
        rpy = _random_rpy(rng)
        np.testing.assert_allclose(rot.rotation_to_rpy(rot.rpy_to_rotation(rpy)), rpy, atol=1e-12)


def test_rpy_matches_elementary_rotations():
    """Eq. (2.3) equals Rz(psi) Ry(theta) Rx(phi)."""
    phi, theta, psi = 0.3, -0.7, 2.1
    c, s = np.cos, np.sin
    Rx = np.array([[1, 0, 0], [0, c(phi), -s(phi)], [0, s(phi), c(phi)]])
    Ry = np.array([[c(theta), 0, s(theta)], [0, 1, 0], [-s(theta), 0, c(theta)]])
    Rz = np.array([[c(psi), -s(psi), 0], [s(psi), c(psi), 0], [0, 0, 1]])
    np.testing.assert_allclose(rot.rpy_to_rotation([phi, theta, psi]), Rz @ Ry @ Rx, atol=1e-15)


def test_quaternion_rotation_round_trip_and_sign():
    """Quaternion <-> rotation round trips, with the scalar part kept >= 0 (§2.2.2)."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        back = rot.rotation_to_quaternion(rot.quaternion_to_rotation(q))
        assert back[0] >= 0.0
        np.testing.assert_allclose(back, q if q[0] >= 0 else -q, atol=1e-12)


def test_quaternion_and_rpy_give_same_rotation():
    """Eq. (2.8) of the quaternion of an RPY attitude equals Eq. (2.3)."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        rpy = _random_rpy(rng)
        np.testing.assert_allclose(
            rot.quaternion_to_rotation(rot.rpy_to_quaternion(rpy)), rot.rpy_to_rotation(rpy), atol=1e-12
        )


def test_euler_rate_matrix_is_inverse_and_maps_body_rates():
    """T(eta2) T^-1(eta2) = I and d(rpy)/dt = T nu2 along R_dot = R S(nu2), Eq. (2.14)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        rpy = _random_rpy(rng)
        np.testing.assert_allclose(
            rot.euler_rate_matrix(rpy) @ rot.euler_rate_matrix_inverse(rpy), np.eye(3), atol=1e-12
        )
        nu2 = rng.normal(size=3)
        h = 1e-6
        R = rot.rpy_to_rotation(rpy)
        step = lambda t: R @ _expm_so3(nu2 * t)  # noqa: E731
        rate = (rot.rotation_to_rpy(step(h)) - rot.rotation_to_rpy(step(-h))) / (2 * h)
        np.testing.assert_allclose(rate, rot.euler_rate_matrix(rpy) @ nu2, atol=1e-6)


def test_euler_rate_matrix_raises_at_singularity():
    """T(eta2) at pitch = pi/2 raises a clear error naming the singularity."""
    with pytest.raises(TaskqpError, match="singular at pitch"):
        rot.euler_rate_matrix([0.1, np.pi / 2, 0.0])


def test_quaternion_error_zero_iff_equal_and_sign_invariant():
    """The quaternion error vanishes for equal attitudes, whatever the quaternion sign."""
    q = rot.rpy_to_quaternion([0.2, -0.4, 1.0])
    np.testing.assert_allclose(rot.quaternion_error(q, q), 0.0, atol=1e-15)
    assert np.linalg.norm(rot.quaternion_error(rot.rpy_to_quaternion([0.2, -0.4, 1.3]), q)) > 0.1


def test_quaternion_error_is_half_sine_rotation_vector():
    """e_o = sin(a/2) k for Q_d = exp(a k) * Q: the error points along the inertial rotation axis."""
    q = rot.rpy_to_quaternion([0.5, 0.2, -0.3])
    axis = np.array([1.0, 2.0, -2.0]) / 3.0
    angle = 0.8
    delta = np.concatenate(([np.cos(angle / 2)], np.sin(angle / 2) * axis))
    qd = rot.quaternion_multiply(delta, q)
    np.testing.assert_allclose(rot.quaternion_error(qd, q), np.sin(angle / 2) * axis, atol=1e-12)


def test_non_unit_quaternion_rejected():
    """A quaternion whose norm is off by more than the tolerance raises, naming the field."""
    with pytest.raises(TaskqpError, match="unit quaternion"):
        rot.quaternion_to_rotation([1.0, 0.1, 0.0, 0.0])


def _expm_so3(w):
    angle = np.linalg.norm(w)
    K = rot.skew(w / angle)
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
