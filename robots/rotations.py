"""Attitude representations of thesis §2.2: roll-pitch-yaw, unit quaternion, T(eta2).

Quaternions are scalar-first, ``[eta, eps_x, eps_y, eps_z]`` with ``eta >= 0`` (§2.2.2).
``R_IB`` is the rotation from the body frame B to the inertial NED frame I (R_B^I).
"""

from __future__ import annotations

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_matrix, as_unit_quaternion, as_vector

#: |cos(theta)| below which T(eta2) of eq. (2.13) is treated as singular.
PITCH_SINGULARITY_TOLERANCE = 1e-9


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors (numpy's np.cross costs ~15 us per call; this ~1 us).

    Args:
        a, b: 3-vectors.

    Returns:
        a x b (3,).
    """
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def skew(v: np.ndarray) -> np.ndarray:
    """S(v): the 3x3 matrix with S(v) w = v x w.

    Args:
        v: a 3-vector.

    Returns:
        S(v) (3, 3).
    """
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rpy_to_rotation(rpy) -> np.ndarray:
    """R_B^I from roll, pitch, yaw in the zyx convention, Eq. (2.3).

    Args:
        rpy: [roll, pitch, yaw] [rad].

    Returns:
        The rotation matrix (3, 3).
    """
    phi, theta, psi = as_vector(rpy, 3, "rpy")
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.array(
        [
            [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
            [sp * ct, cp * cf + sp * st * sf, -cp * sf + st * sp * cf],
            [-st, ct * sf, ct * cf],
        ]
    )


def rotation_to_rpy(R) -> np.ndarray:
    """Roll, pitch, yaw of a rotation matrix (inverse of Eq. 2.3); pitch in [-pi/2, pi/2].

    At pitch = +-pi/2 roll and yaw are not separable (the representation singularity); roll is
    then set to 0 and yaw carries the whole rotation about z.

    Args:
        R: a rotation matrix (3, 3).

    Returns:
        [roll, pitch, yaw] [rad].
    """
    return rotation_to_rpy_unchecked(as_matrix(R, (3, 3), "R"))


def rotation_to_rpy_unchecked(R: np.ndarray) -> np.ndarray:
    """:func:`rotation_to_rpy` for a matrix the library computed itself (no validation).

    Args:
        R: a rotation matrix (3, 3).

    Returns:
        [roll, pitch, yaw] [rad].
    """
    theta = float(np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])))
    if np.hypot(R[0, 0], R[1, 0]) < PITCH_SINGULARITY_TOLERANCE:
        return np.array([0.0, theta, float(np.arctan2(-R[0, 1], R[1, 1]))])
    return np.array([float(np.arctan2(R[2, 1], R[2, 2])), theta, float(np.arctan2(R[1, 0], R[0, 0]))])


def quaternion_to_rotation(quaternion) -> np.ndarray:
    """R(Q) from a unit quaternion, Eq. (2.8).

    Args:
        quaternion: [eta, eps_x, eps_y, eps_z], unit norm.

    Returns:
        The rotation matrix (3, 3).
    """
    eta, ex, ey, ez = as_unit_quaternion(quaternion)
    return np.array(
        [
            [2 * (eta**2 + ex**2) - 1, 2 * (ex * ey - eta * ez), 2 * (ex * ez + eta * ey)],
            [2 * (ex * ey + eta * ez), 2 * (eta**2 + ey**2) - 1, 2 * (ey * ez - eta * ex)],
            [2 * (ex * ez - eta * ey), 2 * (ey * ez + eta * ex), 2 * (eta**2 + ez**2) - 1],
        ]
    )


def rotation_to_quaternion(R) -> np.ndarray:
    """Unit quaternion of a rotation matrix (Shepperd's method).

    Args:
        R: a rotation matrix (3, 3).

    Returns:
        [eta, eps] with eta >= 0.
    """
    return rotation_to_quaternion_unchecked(as_matrix(R, (3, 3), "R"))


def rotation_to_quaternion_unchecked(R: np.ndarray) -> np.ndarray:
    """:func:`rotation_to_quaternion` for a matrix the library computed itself (no validation).

    Args:
        R: a rotation matrix (3, 3).

    Returns:
        [eta, eps] with eta >= 0.
    """
    r00, r11, r22 = R[0, 0], R[1, 1], R[2, 2]
    trace = r00 + r11 + r22
    if trace >= r00 and trace >= r11 and trace >= r22:
        k = 0
    elif r00 >= r11 and r00 >= r22:
        k = 1
    else:
        k = 2 if r11 >= r22 else 3
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + trace)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    elif k == 1:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = np.array([(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s])
    elif k == 2:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] + R[1, 1] - R[2, 2])
        q = np.array([(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s])
    else:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] - R[1, 1] + R[2, 2])
        q = np.array([(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s])
    q /= np.sqrt(q @ q)
    return -q if q[0] < 0.0 else q


def rpy_to_quaternion(rpy) -> np.ndarray:
    """Unit quaternion of roll, pitch, yaw (through Eq. 2.3).

    Args:
        rpy: [roll, pitch, yaw] [rad].

    Returns:
        [eta, eps] with eta >= 0.
    """
    return rotation_to_quaternion(rpy_to_rotation(rpy))


def quaternion_to_rpy(quaternion) -> np.ndarray:
    """Roll, pitch, yaw of a unit quaternion.

    Args:
        quaternion: [eta, eps], unit norm.

    Returns:
        [roll, pitch, yaw] [rad].
    """
    return rotation_to_rpy(quaternion_to_rotation(quaternion))


def euler_rate_matrix(rpy) -> np.ndarray:
    """T(eta2) of Eq. (2.13): eta2_dot = T(eta2) nu2 (Eq. 2.14).

    Args:
        rpy: [roll, pitch, yaw] [rad].

    Returns:
        T (3, 3); a TaskqpError at the representation singularity cos(pitch) = 0.
    """
    return euler_rate_matrix_unchecked(as_vector(rpy, 3, "rpy"))


def euler_rate_matrix_unchecked(rpy: np.ndarray) -> np.ndarray:
    """:func:`euler_rate_matrix` for angles the library computed itself (still raises at the
    representation singularity).

    Args:
        rpy: [roll, pitch, yaw] [rad], a float array.

    Returns:
        T (3, 3).
    """
    phi, theta = float(rpy[0]), float(rpy[1])
    ct = np.cos(theta)
    if abs(ct) < PITCH_SINGULARITY_TOLERANCE:
        raise TaskqpError(
            f"T(eta2) is singular at pitch = {theta:.6g} rad (cos(pitch) = 0, Eq. 2.13): "
            "use the quaternion representation near pitch = +-pi/2"
        )
    cf, sf, tt = np.cos(phi), np.sin(phi), np.tan(theta)
    return np.array([[1.0, sf * tt, cf * tt], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])


def euler_rate_matrix_inverse(rpy) -> np.ndarray:
    """T^-1(eta2) of Eq. (2.13): nu2 = T^-1(eta2) eta2_dot (Eq. 2.12); defined everywhere.

    Args:
        rpy: [roll, pitch, yaw] [rad].

    Returns:
        T^-1 (3, 3).
    """
    phi, theta, _ = as_vector(rpy, 3, "rpy")
    cf, sf, ct, st = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta)
    return np.array([[1.0, 0.0, -st], [0.0, cf, ct * sf], [0.0, -sf, ct * cf]])


def quaternion_multiply(a, b) -> np.ndarray:
    """Hamilton product a * b of scalar-first quaternions.

    Args:
        a, b: quaternions [eta, eps].

    Returns:
        a * b (4,).
    """
    a0, av = a[0], np.asarray(a[1:])
    b0, bv = b[0], np.asarray(b[1:])
    return np.concatenate(([a0 * b0 - av @ bv], a0 * bv + b0 * av + cross3(av, bv)))


def quaternion_error(quaternion_desired, quaternion) -> np.ndarray:
    """Orientation error e_o = eta eps_d - eta_d eps - S(eps_d) eps (inertial frame).

    The vector part of Q_d * Q^-1 (Siciliano et al., Robotics, eq. 3.91): zero iff the two
    orientations coincide, and its CLIK law converges for any K > 0; the sign ambiguity is removed
    by taking the shorter rotation.

    Args:
        quaternion_desired: Q_d [eta, eps], unit norm.
        quaternion: Q [eta, eps], unit norm.

    Returns:
        e_o (3,) (about sin(angle / 2) times the axis).
    """
    qd = as_unit_quaternion(quaternion_desired, "desired quaternion")
    q = as_unit_quaternion(quaternion, "quaternion")
    return quaternion_error_unchecked(qd, q)


def quaternion_error_unchecked(qd: np.ndarray, q: np.ndarray) -> np.ndarray:
    """:func:`quaternion_error` for unit quaternions the library computed itself.

    Args:
        qd: Q_d [eta, eps].
        q: Q [eta, eps].

    Returns:
        e_o (3,).
    """
    if qd @ q < 0.0:
        qd = -qd
    eps_d, eps = qd[1:], q[1:]
    return q[0] * eps_d - qd[0] * eps - cross3(eps_d, eps)
