"""Torque-limited joint motors: the tau_q part of Eq. (2.27), u_q -> tau_q = sat(u_q)."""

from __future__ import annotations

import numpy as np

from robots.errors import TaskqpError


class JointMotors:
    """n motors, each applying the commanded torque clipped to +-``torque_limits`` [N m]
    (``np.inf`` for an unlimited one). ``command`` reports how many saturated."""

    def __init__(self, torque_limits) -> None:
        limits = np.atleast_1d(np.asarray(torque_limits, dtype=float))
        if limits.ndim != 1 or np.any(np.isnan(limits)) or np.any(limits <= 0.0):
            raise TaskqpError(f"torque_limits must be > 0 (inf allowed), got {limits}")
        self.torque_limits = limits
        self.n_inputs = limits.shape[0]

    @classmethod
    def uniform(cls, n: int, limit: float) -> JointMotors:
        return cls(np.full(int(n), float(limit)))

    def command(self, tau_c: np.ndarray) -> tuple[np.ndarray, float]:
        """(tau_q applied, number of saturated motors) for the commanded torques [N m]."""
        saturated = float(np.count_nonzero(np.abs(tau_c) > self.torque_limits))
        return np.clip(tau_c, -self.torque_limits, self.torque_limits), saturated

    def torque(self, u: np.ndarray) -> np.ndarray:
        """The torque the motors apply for input u (plant side) [N m]."""
        return np.clip(u, -self.torque_limits, self.torque_limits)

    def __repr__(self) -> str:
        return f"JointMotors({self.n_inputs}, max {self.torque_limits.max():g} N m)"
