"""Time-varying references for equality tasks: callables t -> (sigma_d, sigma_dot_d).

Trapezoidal velocity profiles (the thesis' protocol, §4.2.1), straight segments, circles,
waypoint lists, and a pose trajectory combining a position path with an orientation.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from robots.validation import as_scalar, as_unit_quaternion, as_vector
from taskqp.errors import TaskqpError


def _trapezoid_constants(duration: float, accel_fraction: float) -> tuple[float, float, float]:
    """(t_a, cruise rate v, acceleration a) of the normalised profile; validates its inputs."""
    duration = as_scalar(duration, "duration", positive=True)
    accel_fraction = check_accel_fraction(accel_fraction)
    ta = accel_fraction * duration
    v = 1.0 / (duration - ta)
    return ta, v, v / ta


def check_accel_fraction(accel_fraction: float) -> float:
    """The fraction of a trapezoidal profile spent accelerating: a number in (0, 0.5]."""
    value = as_scalar(accel_fraction, "accel_fraction")
    if not 0.0 < value <= 0.5:
        raise TaskqpError(f"accel_fraction must be in (0, 0.5], got {accel_fraction}")
    return value


def trapezoidal(t: float, duration: float, accel_fraction: float = 0.2) -> tuple[float, float]:
    """Path parameter s(t) in [0, 1] and its rate for a trapezoidal velocity profile.

    Constant acceleration for ``accel_fraction * duration``, cruise, symmetric deceleration;
    s = 0 before t = 0 and s = 1 after ``duration``.

    Args:
        t: time [s].
        duration: the profile's duration [s].
        accel_fraction: the share of ``duration`` spent accelerating (and decelerating).

    Returns:
        (s, s_dot [1/s]).
    """
    ta, v, a = _trapezoid_constants(duration, accel_fraction)
    t = as_scalar(t, "t")
    if t <= 0.0:
        return 0.0, 0.0
    if t >= duration:
        return 1.0, 0.0
    if t < ta:
        return 0.5 * a * t * t, a * t
    if t <= duration - ta:
        return 0.5 * a * ta * ta + v * (t - ta), v
    rest = duration - t
    return 1.0 - 0.5 * a * rest * rest, a * rest


def trapezoidal_samples(
    t: np.ndarray, duration: float, accel_fraction: float = 0.2
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`trapezoidal` at every time of an array (references precomputed in bulk).

    Args:
        t: times [s].
        duration: the profile's duration [s].
        accel_fraction: the share of ``duration`` spent accelerating.

    Returns:
        (s, s_dot [1/s]), arrays shaped like ``t``.
    """
    ta, v, a = _trapezoid_constants(duration, accel_fraction)
    t = np.clip(as_vector(np.ravel(t), None, "t").reshape(np.shape(t)), 0.0, duration)
    rest = duration - t
    s = np.where(
        t < ta,
        0.5 * a * t**2,
        np.where(t <= duration - ta, 0.5 * a * ta**2 + v * (t - ta), 1.0 - 0.5 * a * rest**2),
    )
    rate = np.where(t < ta, a * t, np.where(t <= duration - ta, v, a * rest))
    return s, rate


class Segment:
    """Straight line from ``start`` to ``goal`` over ``duration`` [s] with a trapezoidal profile,
    starting at ``t0``."""

    def __init__(self, start, goal, duration: float, *, t0: float = 0.0, accel_fraction: float = 0.2) -> None:
        self.start = as_vector(start, None, "start")
        self.goal = as_vector(goal, self.start.shape[0], "goal")
        self.duration = as_scalar(duration, "duration", positive=True)
        self.t0 = as_scalar(t0, "t0")
        self.accel_fraction = check_accel_fraction(accel_fraction)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        s, sdot = trapezoidal(t - self.t0, self.duration, self.accel_fraction)
        delta = self.goal - self.start
        return self.start + s * delta, sdot * delta


class Circle:
    """A circle of ``radius`` [m] about ``centre`` in the plane spanned by unit vectors
    ``u`` and ``v``, one turn every ``period`` [s] (constant speed), starting at centre + r u.

    With ``ramp`` > 0 the angular speed ramps up over the first ``ramp`` seconds (smooth start).
    """

    def __init__(
        self, centre, radius: float, period: float, *, u=(0.0, 1.0, 0.0), v=(0.0, 0.0, 1.0), ramp: float = 0.0
    ) -> None:
        self.centre = as_vector(centre, 3, "centre")
        self.radius = as_scalar(radius, "radius", positive=True)
        self.period = as_scalar(period, "period", positive=True)
        self.ramp = as_scalar(ramp, "ramp", nonnegative=True)
        u, v = as_vector(u, 3, "u"), as_vector(v, 3, "v")
        if abs(np.linalg.norm(u) - 1) > 1e-9 or abs(np.linalg.norm(v) - 1) > 1e-9 or abs(u @ v) > 1e-9:
            raise TaskqpError("u and v must be orthonormal vectors spanning the circle's plane")
        self.u, self.v = u, v

    def _phase(self, t: float) -> tuple[float, float]:
        """Angle and angular rate: omega (t - ramp/2) after the ramp, omega t^2 / (2 ramp) on it."""
        omega = 2 * np.pi / self.period
        if t <= 0.0:
            return 0.0, 0.0
        if t >= self.ramp:
            return omega * (t - 0.5 * self.ramp), omega
        return 0.5 * omega * t * t / self.ramp, omega * t / self.ramp

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        phase, rate = self._phase(t)
        c, s = np.cos(phase), np.sin(phase)
        position = self.centre + self.radius * (c * self.u + s * self.v)
        velocity = self.radius * rate * (-s * self.u + c * self.v)
        return position, velocity


class Waypoints:
    """Straight segments through ``points`` at a cruise ``speed`` [m/s] (trapezoidal per
    segment), optionally holding ``dwell`` seconds at each waypoint."""

    def __init__(
        self,
        points: Sequence[Sequence[float]],
        speed: float,
        *,
        dwell: float = 0.0,
        accel_fraction: float = 0.2,
    ) -> None:
        if isinstance(points, (str, bytes)) or not isinstance(points, Sequence | np.ndarray):
            raise TaskqpError(f"Waypoints needs a sequence of points, got {type(points).__name__}")
        if len(points) < 2:
            raise TaskqpError("Waypoints needs at least two points")
        first = as_vector(points[0], None, "waypoint 0")
        vertices = [as_vector(p, first.shape[0], f"waypoint {i}") for i, p in enumerate(points)]
        accel_fraction = check_accel_fraction(accel_fraction)
        speed = as_scalar(speed, "speed", positive=True)
        dwell = as_scalar(dwell, "dwell", nonnegative=True)
        self.segments: list[Segment] = []
        t = 0.0
        for a, b in zip(vertices[:-1], vertices[1:]):
            length = float(np.linalg.norm(b - a))
            if length == 0.0:
                continue
            duration = length / speed / (1.0 - accel_fraction)  # peak speed = speed
            self.segments.append(Segment(a, b, duration, t0=t, accel_fraction=accel_fraction))
            t += duration + dwell
        if not self.segments:
            raise TaskqpError("Waypoints: all points coincide")
        self.points = points
        self.duration = t - dwell

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        for segment in self.segments:
            if t < segment.t0 + segment.duration:
                return segment(t)
        return self.segments[-1](t)


class PoseTrajectory:
    """A pose reference for FramePose tasks: a position trajectory and a fixed (or callable)
    orientation; returns ([p, quaternion], [p_dot, omega])."""

    def __init__(self, position: Callable, orientation) -> None:
        if not callable(position):
            raise TaskqpError(f"position must be a callable t -> (p, p_dot), got {type(position).__name__}")
        self.position = position
        if callable(orientation):
            self.orientation = orientation
        else:
            quaternion = as_unit_quaternion(orientation, "orientation")
            self.orientation = lambda t: (quaternion, np.zeros(3))

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        p, pdot = self.position(t)
        quaternion, omega = self.orientation(t)
        return np.concatenate((p, quaternion)), np.concatenate((pdot, omega))
