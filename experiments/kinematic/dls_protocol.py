"""The thesis' DLS protocol (§4.2.1): single-task end-effector position CLIK with a damping
strategy, on a straight line with a trapezoidal velocity profile.

At each sample t_k = k Ts the reference rate x_r = xdot_d + K (x_d - x) (Eq. 4.6), the thin
SVD of the 3 x n position Jacobian, the strategy's step qdot (Eq. 4.8), and
q_{k+1} = q_k + Ts qdot. Nothing clips qdot: what a strategy commands is what is logged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import robots
from robots.validation import as_scalar, as_vector
from taskqp.errors import TaskqpError
from taskqp.solvers.damping.base import DampingInput, DampingStrategy
from taskqp.trajectories import Segment
from tasks import EndEffectorPosition

#: Acceleration (and deceleration) phase of the trapezoidal profile, as a fraction of Tf.
BLEND_FRACTION = 0.2


class TrapezoidalLine(Segment):
    """x_d(t) on the segment start -> goal with a trapezoidal speed profile over ``duration``
    (accelerate for BLEND_FRACTION * Tf, cruise, decelerate), then constant at the goal: a
    :class:`taskqp.trajectories.Segment` in 3-D, called as t -> (x_d, xdot_d).
    """

    def __init__(self, start, goal, duration: float, blend_fraction: float = BLEND_FRACTION) -> None:
        blend = as_scalar(blend_fraction, "TrapezoidalLine blend_fraction", positive=True)
        if blend > 0.5:
            raise TaskqpError(f"TrapezoidalLine blend_fraction must be in (0, 0.5], got {blend}")
        super().__init__(
            as_vector(start, 3, "TrapezoidalLine start"),
            as_vector(goal, 3, "TrapezoidalLine goal"),
            duration,
            accel_fraction=blend,
        )


@dataclass(frozen=True)
class ClikLog:
    """Samples of one run (k = 0 .. steps-1): time [s], end-effector and desired position [m],
    commanded joint velocities [rad/s], damping lambda, s_min, iterations of the strategy."""

    t: np.ndarray
    x: np.ndarray
    x_d: np.ndarray
    qdot: np.ndarray
    damping: np.ndarray
    s_min: np.ndarray
    iterations: np.ndarray

    @property
    def error_norm(self) -> np.ndarray:
        """||x_d - x|| [m] at each sample."""
        return np.linalg.norm(self.x_d - self.x, axis=1)

    @property
    def qdot_norm(self) -> np.ndarray:
        return np.linalg.norm(self.qdot, axis=1)


def run_clik(
    robot: robots.UVMS,
    q0,
    target: TrapezoidalLine,
    strategy: DampingStrategy,
    *,
    dt: float,
    duration: float,
    gain: float = 1.0,
    max_norm: float = np.inf,
    max_abs=None,
) -> ClikLog:
    """One CLIK run of Eq. (4.6)-(4.8) from joint positions q0; ``max_norm`` and ``max_abs``
    are the bounds handed to the strategy (||qdot||_max; per-joint |qdot_j| limits)."""
    dt = as_scalar(dt, "dt", positive=True)
    steps = int(round(as_scalar(duration, "duration", positive=True) / dt))
    if steps < 2:
        raise TaskqpError(f"duration / dt must give at least 2 samples, got duration={duration}, dt={dt}")
    limits = None if max_abs is None else as_vector(max_abs, robot.nv, "max_abs")
    task = EndEffectorPosition(robot, target, gain=gain)
    state = robot.state(q=q0)
    n = robot.nv
    t = np.arange(steps) * dt
    x, x_d, qdot = np.empty((steps, 3)), np.empty((steps, 3)), np.empty((steps, n))
    damping, s_min, iterations = np.empty(steps), np.empty(steps), np.empty(steps, dtype=int)
    for k in range(steps):
        x[k] = task.value(state)
        x_d[k] = target(t[k])[0]
        U, s, Vt = np.linalg.svd(task.jacobian(state), full_matrices=False)
        result = strategy.solve(
            DampingInput(U, s, Vt, task.reference_rate(state, t[k]), max_norm=max_norm, max_abs=limits)
        )
        qdot[k], damping[k], s_min[k], iterations[k] = result.step, result.damping, s[-1], result.iterations
        state = robot.integrate(state, result.step, dt)
    return ClikLog(t, x, x_d, qdot, damping, s_min, iterations)
