"""The planned trajectory r(t) (thesis §5.1.3): a smoothed path time-parametrised with a
trapezoidal speed profile at a cruise speed and sampled at Ts.

§5.2 uses an end-effector cruise velocity of 0.1 m/s and a sampling time of 10 ms. A
re-planned trajectory starts at the planned state at t_B (§5.1.4) with the speed the current
trajectory has there, so the reference speed is continuous across a hand-over.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.validation import as_scalar
from taskqp.errors import TaskqpError

#: §5.2: end-effector cruise velocity [m/s] and sampling time Ts [s].
CRUISE_SPEED = 0.1
SAMPLING_TIME = 0.01
#: Acceleration of the trapezoidal profile [m/s^2] (1 s to reach the cruise speed).
ACCELERATION = 0.1


@dataclass(frozen=True)
class TrapezoidalProfile:
    """Arc length s(t) over a path of ``length`` [m]: from ``initial_speed`` up to
    ``cruise_speed`` at ``acceleration``, cruise, and down to rest at the end (triangular when
    the path is too short to reach the cruise speed)."""

    length: float
    cruise_speed: float = CRUISE_SPEED
    acceleration: float = ACCELERATION
    initial_speed: float = 0.0

    def __post_init__(self) -> None:
        as_scalar(self.length, "length", nonnegative=True)
        as_scalar(self.cruise_speed, "cruise_speed", positive=True)
        as_scalar(self.acceleration, "acceleration", positive=True)
        as_scalar(self.initial_speed, "initial_speed", nonnegative=True)

    @property
    def _phases(self) -> tuple[float, float, float, float, float]:
        """(v0, peak speed, acceleration up, acceleration down, cruise time)."""
        L, a, v0 = self.length, self.acceleration, self.initial_speed
        if L <= 0.0:
            return 0.0, 0.0, a, a, 0.0
        if v0 * v0 / (2 * a) >= L:  # cannot stop within L at the nominal rate: brake harder
            return v0, v0, a, v0 * v0 / (2 * L), 0.0
        peak = max(self.cruise_speed, v0)
        up, down = (peak**2 - v0**2) / (2 * a), peak**2 / (2 * a)
        if up + down > L:
            peak = float(np.sqrt((2 * a * L + v0**2) / 2))
            up, down = (peak**2 - v0**2) / (2 * a), peak**2 / (2 * a)
        return v0, peak, a, a, (L - up - down) / peak

    @property
    def duration(self) -> float:
        v0, peak, a_up, a_down, cruise = self._phases
        return (peak - v0) / a_up + cruise + peak / a_down if peak > 0 else 0.0

    def __call__(self, t: float) -> tuple[float, float]:
        """(s, s_dot) at time ``t`` [s] from the start of the profile."""
        s, sdot = self.sample(np.array([t], dtype=float))
        return float(s[0]), float(sdot[0])

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The profile at many times.

        Args:
            t: times [s] from the profile's start.

        Returns:
            (s [m], s_dot [m/s]) shaped like ``t``; before 0 at rest at 0 with the initial speed,
            after the end at rest at the end.
        """
        v0, peak, a_up, a_down, cruise = self._phases
        t1 = (peak - v0) / a_up
        t2 = t1 + cruise
        t3 = t2 + (peak / a_down if peak > 0 else 0.0)
        s1 = v0 * t1 + 0.5 * a_up * t1 * t1
        up, tau = np.clip(t, 0.0, t1), np.clip(t - t2, 0.0, t3 - t2)
        s = np.where(
            t < t1,
            v0 * up + 0.5 * a_up * up * up,
            s1 + peak * np.clip(t - t1, 0.0, cruise) + peak * tau - 0.5 * a_down * tau * tau,
        )
        sdot = np.where(t < t1, v0 + a_up * up, np.where(t < t2, peak, peak - a_down * tau))
        done = t >= t3
        return np.where(done, self.length, np.where(t <= 0.0, 0.0, s)), np.where(
            done, 0.0, np.where(t <= 0.0, v0, sdot)
        )


@dataclass
class Trajectory:
    """r(t) sampled every ``dt`` from ``t0`` (absolute time of the loop's clock [s]):
    ``positions`` / ``velocities`` (N, 3). ``path`` is the smoothed geometric path it follows.

    The IK-check fills ``plan_t``, ``plan_q`` and ``plan_points`` (positions of the watched
    robot points, (M, k, 3), names in ``point_names``): the planned robot motion, which the
    background planner checks against new perceptions and re-plans from (§5.1.4).
    """

    t0: float
    dt: float
    positions: np.ndarray
    velocities: np.ndarray
    path: np.ndarray
    ident: int = 0
    kind: str = "initial"
    plan_t: np.ndarray | None = None
    plan_q: np.ndarray | None = None
    plan_points: np.ndarray | None = None
    point_names: tuple[str, ...] = ()
    info: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return (self.positions.shape[0] - 1) * self.dt

    @property
    def end_time(self) -> float:
        return self.t0 + self.duration

    @property
    def goal(self) -> np.ndarray:
        return self.positions[-1]

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.path, axis=0), axis=1).sum())

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(p_d, pdot_d) at time t: linear between samples, the first sample before t0
        (at rest) and the goal after the end (at rest)."""
        x = (t - self.t0) / self.dt
        last = self.positions.shape[0] - 1
        if x <= 0.0:
            return self.positions[0], np.zeros(3)
        if x >= last:
            return self.positions[last], np.zeros(3)
        k = int(x)
        w = x - k
        return (1 - w) * self.positions[k] + w * self.positions[k + 1], (1 - w) * self.velocities[
            k
        ] + w * self.velocities[k + 1]

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """r(t) at many times, the formula of ``__call__`` vectorised (the same values, bit for bit).

        Args:
            times: (N,) times [s].

        Returns:
            (p_d (N, 3) [m], pdot_d (N, 3) [m/s]).
        """
        x = (np.asarray(times, dtype=float) - self.t0) / self.dt
        last = self.positions.shape[0] - 1
        inside = (x > 0.0) & (x < last)
        k = np.where(inside, x, 0.0).astype(int)
        w = (np.where(inside, x, 0.0) - k)[:, None]
        below = np.minimum(k + 1, last)
        desired = (1 - w) * self.positions[k] + w * self.positions[below]
        rates = (1 - w) * self.velocities[k] + w * self.velocities[below]
        desired[x <= 0.0], rates[x <= 0.0] = self.positions[0], 0.0
        desired[x >= last], rates[x >= last] = self.positions[last], 0.0
        return desired, rates

    def planned_q(self, t: float) -> np.ndarray:
        """The joint positions the IK-check planned (linear between its samples).

        Args:
            t: time [s].

        Returns:
            The joint positions (n,) [rad]; a trajectory not checked yet raises a TaskqpError.
        """
        if self.plan_q is None or self.plan_t is None:
            raise TaskqpError("this trajectory has not been through the IK-check: no planned joint motion")
        return np.array([np.interp(t, self.plan_t, self.plan_q[:, j]) for j in range(self.plan_q.shape[1])])


def time_parametrise(
    path,
    *,
    cruise_speed: float = CRUISE_SPEED,
    acceleration: float = ACCELERATION,
    dt: float = SAMPLING_TIME,
    t0: float = 0.0,
    initial_speed: float = 0.0,
) -> Trajectory:
    """r(t) along a polyline with a :class:`TrapezoidalProfile` (§5.1.3: "an interpolation ...
    with a specific desired sampling time T_s"): positions by arc length, velocities s_dot times
    the segment's unit tangent.

    Args:
        path: (N, 3) way-points [m].
        cruise_speed: the profile's cruise speed [m/s].
        acceleration: its acceleration [m/s^2].
        dt: sampling time [s].
        t0: start time [s].
        initial_speed: speed at t0 [m/s].

    Returns:
        The sampled :class:`Trajectory`.
    """
    path = np.atleast_2d(np.asarray(path, dtype=float))
    if path.ndim != 2 or path.shape[1] != 3 or path.shape[0] < 2:
        raise TaskqpError(f"path must be an (N >= 2, 3) array of positions, got shape {path.shape}")
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    keep = np.concatenate(([True], seg > 1e-12))
    path, seg = path[keep], seg[seg > 1e-12]
    if path.shape[0] < 2:
        return _at_rest(path[0], t0, dt)
    arc = np.concatenate(([0.0], np.cumsum(seg)))
    profile = TrapezoidalProfile(float(arc[-1]), cruise_speed, acceleration, initial_speed)
    steps = int(np.ceil(profile.duration / dt)) + 1
    s, sdot = profile.sample(dt * np.arange(steps))
    s = np.clip(s, 0.0, arc[-1])
    index = np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(seg) - 1)
    w = ((s - arc[index]) / seg[index])[:, None]
    positions = (1 - w) * path[index] + w * path[index + 1]
    tangents = (path[index + 1] - path[index]) / seg[index][:, None]
    velocities = sdot[:, None] * tangents
    positions[-1], velocities[-1] = path[-1], 0.0
    return Trajectory(float(t0), float(dt), positions, velocities, path)


def _at_rest(point: np.ndarray, t0: float, dt: float) -> Trajectory:
    positions = np.array([point, point])
    return Trajectory(float(t0), float(dt), positions, np.zeros((2, 3)), positions.copy())
