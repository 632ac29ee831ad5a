"""Arm joint controllers: the thesis' low-level joint PID (§3.3.2) and a computed-torque variant.

A joint controller maps (q, qdot, q_d, qdot_d, its state z, dt) to commanded torques [N m] and its
next state; the PID also has a CasADi twin (``symbolic``) so that it code-generates with the
vehicle law. Discrete updates are explicit Euler at the sample time, as the vehicle laws.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from robots.dynamics.model import UVMSDynamics
from robots.errors import TaskqpError
from robots.validation import as_vector


def _joint_gains(values, n: int, name: str) -> np.ndarray:
    g = np.atleast_1d(np.asarray(values, dtype=float))
    if g.shape[0] not in (1, n) or g.ndim != 1 or not np.all(np.isfinite(g)) or np.any(g < 0.0):
        raise TaskqpError(f"{name} must be a scalar or {n} finite values >= 0, got {values!r}")
    return np.broadcast_to(g, (n,)).astype(float)


class JointPID:
    """tau = K_P (q_d - q) + K_D (qdot_d - qdot) + w, w_dot = K_I (q_d - q), w clamped to
    +-``integral_limit`` [N m] (anti-windup); n joints."""

    def __init__(self, n: int, K_P, K_D, K_I=0.0, integral_limit=None) -> None:
        self.n = int(n)
        self.K_P = _joint_gains(K_P, self.n, "K_P")
        self.K_D = _joint_gains(K_D, self.n, "K_D")
        self.K_I = _joint_gains(K_I, self.n, "K_I")
        self.limit = (
            np.full(self.n, np.inf)
            if integral_limit is None
            else _joint_gains(integral_limit, self.n, "integral_limit")
        )
        self.n_states = self.n

    @classmethod
    def tuned(
        cls,
        inertia,
        bandwidth: float = 5.0,
        damping: float = 1.0,
        integral_time: float = 4.0,
        integral_limit=None,
    ) -> JointPID:
        """Gains placing each joint's closed loop, seen as a rigid inertia I_i [kg m^2] (e.g. the
        diagonal of M plus the armature), at ``bandwidth`` [rad/s] with ``damping``:
        K_P = I w^2, K_D = 2 zeta w I, K_I = K_P / ``integral_time`` [s]."""
        inertia = np.atleast_1d(np.asarray(inertia, dtype=float))
        w = float(bandwidth)
        K_P = inertia * w * w
        return cls(inertia.shape[0], K_P, 2.0 * damping * w * inertia, K_P / integral_time, integral_limit)

    def initial_state(self, integral=None) -> np.ndarray:
        return np.zeros(self.n) if integral is None else as_vector(integral, self.n, "joint integral")

    def step(self, q, qdot, q_d, qdot_d, z, dt: float) -> tuple[np.ndarray, np.ndarray]:
        e = q_d - q
        tau = self.K_P * e + self.K_D * (qdot_d - qdot) + z
        return tau, np.clip(z + dt * self.K_I * e, -self.limit, self.limit)

    def symbolic(self, q, qdot, q_d, qdot_d, z, dt: float):
        e = q_d - q
        tau = ca.DM(self.K_P) * e + ca.DM(self.K_D) * (qdot_d - qdot) + z
        limit = ca.DM(np.minimum(self.limit, 1e12))
        return tau, ca.fmin(ca.fmax(z + dt * ca.DM(self.K_I) * e, -limit), limit)

    def __repr__(self) -> str:
        return f"JointPID(K_P={self.K_P.max():g}, K_D={self.K_D.max():g}, K_I={self.K_I.max():g})"


class ComputedTorque:
    """tau = M_qq(q) (qddot_d + K_D (qdot_d - qdot) + K_P (q_d - q)) + n_q(q, zeta): the arm rows of
    the coupled model (Eq. 2.22), with the vehicle's acceleration taken as zero and the reference
    acceleration as the backward difference of qdot_d. numpy only (it calls Pinocchio)."""

    n_states = 0

    def __init__(self, dynamics: UVMSDynamics, K_P, K_D) -> None:
        self.dynamics = dynamics
        self.n = dynamics.n_joints
        self.K_P = _joint_gains(K_P, self.n, "K_P")
        self.K_D = _joint_gains(K_D, self.n, "K_D")
        self.n_states = self.n  # remembers qdot_d for the reference acceleration
        self._configuration: np.ndarray | None = None
        self._zeta: np.ndarray | None = None

    def initial_state(self, qdot_d=None) -> np.ndarray:
        return np.zeros(self.n) if qdot_d is None else as_vector(qdot_d, self.n, "qdot_d")

    def measure(self, configuration: np.ndarray, zeta: np.ndarray) -> None:
        """The full measured state (vehicle pose and twist), needed by the model's bias."""
        self._configuration, self._zeta = configuration, zeta

    def step(self, q, qdot, q_d, qdot_d, z, dt: float) -> tuple[np.ndarray, np.ndarray]:
        if self._configuration is None or self._zeta is None:
            raise TaskqpError("ComputedTorque needs measure(configuration, zeta) before step")
        arm = slice(6, 6 + self.n)
        M = self.dynamics.mass_matrix(self._configuration)[arm, arm]
        bias = self.dynamics.bias(self._configuration, self._zeta, np.zeros(3))[arm]
        accel = (qdot_d - z) / dt + self.K_D * (qdot_d - qdot) + self.K_P * (q_d - q)
        return M @ accel + bias, np.asarray(qdot_d, dtype=float).copy()

    def __repr__(self) -> str:
        return f"ComputedTorque(K_P={self.K_P.max():g}, K_D={self.K_D.max():g})"
