"""Pose references with trapezoidal velocity profiles (thesis §3.3.1), as rows for the laws.

A reference row is ``[p_d (3), Q_d (4), v_d^I (3), omega_d^I (3)]`` (see taskqp.control.laws).
Each :class:`PoseSegment` moves from where the previous one ended to its target in ``duration``
seconds along a straight line and a single-axis rotation, with the path parameter following a
trapezoidal velocity profile (accelerate, cruise, decelerate).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from robots.errors import TaskqpError
from robots.rotations import (
    euler_rate_matrix_inverse,
    quaternion_multiply,
    rpy_to_quaternion,
    rpy_to_rotation,
)
from robots.validation import as_scalar, as_vector
from taskqp.trajectories import trapezoidal_samples


@dataclass(frozen=True)
class PoseSegment:
    """Go to ``position`` [m] and ``rpy`` [rad] (None: keep) in ``duration`` [s]."""

    duration: float
    position: tuple | None = None
    rpy: tuple | None = None


def trapezoid(t: np.ndarray, duration: float, accel_fraction: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """Path parameter sigma(t) in [0, 1] and its rate [1/s] for a trapezoidal speed profile
    (:func:`taskqp.trajectories.trapezoidal_samples`, with this module's default blend)."""
    return trapezoidal_samples(t, duration, accel_fraction)


def _axis_angle(q: np.ndarray) -> tuple[np.ndarray, float]:
    q = q if q[0] >= 0 else -q
    norm = np.linalg.norm(q[1:])
    if norm < 1e-12:
        return np.array([0.0, 0.0, 1.0]), 0.0
    return q[1:] / norm, 2.0 * np.arctan2(norm, q[0])


def pose_references(
    segments, dt: float, position=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), accel_fraction: float = 0.25
) -> np.ndarray:
    """(N, 13) reference rows sampled every ``dt`` [s] through the segments, from the given start pose."""
    dt = as_scalar(dt, "dt", positive=True)
    p0 = as_vector(position, 3, "position")
    q0 = rpy_to_quaternion(as_vector(rpy, 3, "rpy"))
    rows = []
    for i, seg in enumerate(segments):
        steps = int(round(as_scalar(seg.duration, f"segment {i} duration", positive=True) / dt))
        p1 = p0 if seg.position is None else as_vector(seg.position, 3, f"segment {i} position")
        q1 = q0 if seg.rpy is None else rpy_to_quaternion(as_vector(seg.rpy, 3, f"segment {i} rpy"))
        delta = quaternion_multiply(q1, q0 * np.array([1.0, -1.0, -1.0, -1.0]))  # q1 * q0^-1, inertial axis
        axis, angle = _axis_angle(delta)
        sigma, rate = trapezoid(np.arange(steps) * dt, seg.duration, accel_fraction)
        block = np.empty((steps, 13))
        block[:, 0:3] = p0 + sigma[:, None] * (p1 - p0)
        half = 0.5 * angle * sigma
        for k in range(steps):
            block[k, 3:7] = quaternion_multiply(
                np.concatenate(([np.cos(half[k])], np.sin(half[k]) * axis)), q0
            )
        block[:, 7:10] = rate[:, None] * (p1 - p0)
        block[:, 10:13] = (rate * angle)[:, None] * axis
        rows.append(block)
        p0, q0 = p1, q1
    if not rows:
        raise TaskqpError("pose_references needs at least one segment")
    return np.vstack(rows)


def attitude_excitation(
    seconds: float, dt: float, amplitude: float, periods=(30.0, 41.0), position=(0.0, 0.0, 0.0)
) -> np.ndarray:
    """(N, 13) rows holding ``position`` while roll and pitch follow amplitude * sin(2 pi t / period)
    [rad, s], yaw 0: the persistent excitation that makes the parameters of (3.18)/(3.22)
    identifiable (§3.1.2). The angular velocity is R T^-1(eta2) eta2_dot (Eq. 2.12), inertial."""
    dt = as_scalar(dt, "dt", positive=True)
    a = as_scalar(amplitude, "amplitude", nonnegative=True)
    w = 2.0 * np.pi / as_vector(periods, 2, "periods")
    t = np.arange(int(round(as_scalar(seconds, "seconds", positive=True) / dt))) * dt
    rows = np.zeros((t.size, 13))
    rows[:, 0:3] = as_vector(position, 3, "position")
    for k, tk in enumerate(t):
        rpy = np.array([a * np.sin(w[0] * tk), a * np.sin(w[1] * tk), 0.0])
        rates = np.array([a * w[0] * np.cos(w[0] * tk), a * w[1] * np.cos(w[1] * tk), 0.0])
        rows[k, 3:7] = rpy_to_quaternion(rpy)
        rows[k, 10:13] = rpy_to_rotation(rpy) @ euler_rate_matrix_inverse(rpy) @ rates
    return rows


def __getattr__(name: str):
    """``Segment``: the deprecated name of :class:`PoseSegment` (one release)."""
    if name == "Segment":
        warnings.warn(
            "taskqp.control.references.Segment is deprecated; use PoseSegment "
            "(taskqp.trajectories.Segment is the straight-line reference)",
            DeprecationWarning,
            stacklevel=2,
        )
        return PoseSegment
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
