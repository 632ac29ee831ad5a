"""The vehicle under the assistive controller: kinematic or dynamic, switchable at run time (§4.3.2).

- ``"kinematic"`` — the thesis' kinematic plugin: the reference velocity zeta_d is applied
  exactly, the pose integrated on SE(3);
- ``"dynamic"`` — the Girona 500 plant (Eq. 2.20, RK4) driven by the body-frame velocity PI of
  Eq. (3.47) (the thesis' dynamic plugin is a PID on the velocity: a second-order response).

Switching keeps the pose and the body twist, so the vehicle does not jump; the PI's integral
starts from zero on entering the dynamic mode.
"""

from __future__ import annotations

import numpy as np

import robots
from robots.validation import as_vector
from taskqp.control import ClosedLoop, VelocityPI
from taskqp.errors import TaskqpError

MODES = ("kinematic", "dynamic")
#: Velocity PI gains for the Girona 500 [N s/m, N m s/rad; N/m, N m/rad] and the integral clamp.
K_P = np.array([300.0, 300.0, 300.0, 200.0, 200.0, 200.0])
K_I = np.array([300.0, 300.0, 300.0, 100.0, 100.0, 100.0])
INTEGRAL_LIMIT = np.array([300.0, 300.0, 300.0, 60.0, 60.0, 60.0])


class VehicleSimulator:
    """Holds the vehicle's state; ``step(zeta_d)`` advances it by ``dt`` [s] in the current mode."""

    def __init__(
        self,
        robot: robots.UVMS,
        vehicle: robots.VehicleParameters,
        state: robots.State,
        *,
        mode: str = "kinematic",
        dt: float = 0.01,
        current=(0.0, 0.0, 0.0),
    ) -> None:
        self.robot = robot
        self.dt = float(dt)
        self.loop = ClosedLoop(vehicle, VelocityPI(K_P, K_I, INTEGRAL_LIMIT), dt=self.dt)
        self.current = as_vector(current, 3, "current")
        self.state = state
        self.twist = np.zeros(6)
        self.mode = "kinematic"
        self._x: np.ndarray | None = None
        self.set_mode(mode)

    def set_mode(self, mode: str) -> None:
        """Switch between "kinematic" and "dynamic", keeping pose and twist."""
        if mode not in MODES:
            raise TaskqpError(f"driving mode must be one of {', '.join(MODES)}, got {mode!r}")
        if mode == "dynamic" and self.mode != "dynamic":
            self._x = self.loop.initial_state(
                self.state.position, quaternion=self.state.quaternion, nu=self.twist
            )
        self.mode = mode

    def step(self, zeta_d) -> robots.State:
        """Apply the reference body twist zeta_d [m/s, rad/s] (6,) for one sample."""
        zeta_d = np.asarray(zeta_d, dtype=float)
        if self.mode == "kinematic":
            self.state = self.robot.integrate(self.state, zeta_d, self.dt)
            self.twist = zeta_d.copy()
            return self.state
        x = self._x
        if x is None:
            raise TaskqpError("the dynamic state is missing: switch with set_mode('dynamic')")
        R = self.state.R_IB
        reference = np.concatenate((x[0:3], x[3:7], R @ zeta_d[:3], R @ zeta_d[3:6]))
        x, _ = self.loop.step(x, reference, self.current)
        self._x = x
        self.twist = x[7:13].copy()
        self.state = self.robot.state(position=x[0:3], quaternion=x[3:7])
        return self.state
