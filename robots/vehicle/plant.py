"""The simulated vehicle: hull dynamics (Eq. 2.20) plus actuator states, one RK4 step at a time."""

from __future__ import annotations

import numpy as np

from robots.errors import TaskqpError
from robots.rotations import rpy_to_quaternion
from robots.validation import as_scalar, as_unit_quaternion, as_vector
from robots.vehicle.model import (
    QUATERNION,
    RIGID_STATE_SIZE,
    TWIST,
    VehicleModel,
    quaternion_rate,
    rk4_step,
    rotation,
)
from robots.vehicle.parameters import VehicleParameters


class Plant:
    """State ``x = [eta1, Q, nu, actuator states]``; input ``u`` as the actuators take it
    (wrench, thrusts or voltages), held over the step; current nu_c^I [m/s] held too."""

    def __init__(self, vehicle: VehicleParameters, actuators) -> None:
        if not isinstance(vehicle, VehicleParameters):
            raise TaskqpError(f"Plant needs a VehicleParameters, got {type(vehicle).__name__}")
        for method in ("wrench", "state_derivative"):
            if not callable(getattr(actuators, method, None)) or not isinstance(
                getattr(actuators, "n_states", None), int
            ):
                raise TaskqpError(
                    f"actuators must be DirectWrench, IdealThrusters or ThrusterDynamics, got {actuators!r}"
                )
        self.vehicle = vehicle
        self.model = VehicleModel(vehicle)
        self.actuators = actuators
        self.n_states = RIGID_STATE_SIZE + actuators.n_states

    def initial_state(
        self, position=(0.0, 0.0, 0.0), rpy=None, *, quaternion=None, nu=None, actuator_state=None
    ) -> np.ndarray:
        """A validated state vector.

        Args:
            position: eta1 (3,) [m], inertial NED.
            rpy: [roll, pitch, yaw] [rad] (or give ``quaternion``; identity by default).
            quaternion: [eta, eps].
            nu: body twist (6,) [m/s, rad/s] (default 0).
            actuator_state: the actuators' states (default 0).

        Returns:
            x = [eta1, Q, nu, actuator states].
        """
        if quaternion is None:
            quaternion = rpy_to_quaternion(np.zeros(3) if rpy is None else rpy)
        parts = [
            as_vector(position, 3, "position"),
            as_unit_quaternion(quaternion),
            as_vector(np.zeros(6) if nu is None else nu, 6, "nu"),
            as_vector(
                np.zeros(self.actuators.n_states) if actuator_state is None else actuator_state,
                self.actuators.n_states,
                "actuator_state",
            ),
        ]
        return np.concatenate(parts)

    def relative_twist(self, x: np.ndarray, current_I: np.ndarray) -> np.ndarray:
        """nu_r = nu - [R^T nu_c^I, 0] of Eq. (2.19).

        Args:
            x: the plant state.
            current_I: the inertial current (3,) [m/s].

        Returns:
            nu_r (6,) [m/s, rad/s].
        """
        nu_r = x[TWIST].copy()
        nu_r[:3] -= rotation(x[QUATERNION]).T @ current_I
        return nu_r

    def wrench(self, x: np.ndarray, u: np.ndarray, current_I: np.ndarray) -> np.ndarray:
        """tau_v acting on the hull.

        Args:
            x: the plant state.
            u: the actuators' input (wrench, thrusts or voltages).
            current_I: the inertial current (3,) [m/s].

        Returns:
            tau_v (6,) [N, N m].
        """
        return self.actuators.wrench(x[RIGID_STATE_SIZE:], u, self.relative_twist(x, current_I))

    def derivative(self, x: np.ndarray, u: np.ndarray, current_I: np.ndarray) -> np.ndarray:
        """x_dot of the rigid body (Eq. 2.12, 2.20) and of the actuators.

        Args:
            x: the plant state.
            u: the actuators' input, held over the step.
            current_I: the inertial current (3,) [m/s].

        Returns:
            x_dot, shaped like ``x``.
        """
        q, nu = x[QUATERNION], x[TWIST]
        R = rotation(q)
        current_B = R.T @ current_I
        nu_r = nu.copy()
        nu_r[:3] -= current_B
        actuator_state = x[RIGID_STATE_SIZE:]
        tau = self.actuators.wrench(actuator_state, u, nu_r)
        return np.concatenate(
            (
                R @ nu[:3],
                quaternion_rate(q, nu[3:]),
                self.model.acceleration(R, nu, tau, current_B),
                self.actuators.state_derivative(actuator_state, u),
            )
        )

    def step(self, x: np.ndarray, u: np.ndarray, current_I: np.ndarray, dt: float) -> np.ndarray:
        """x after dt by RK4 on [eta1, Q, nu, actuator states] (quaternion renormalised).

        Args:
            x: the plant state.
            u: the actuators' input, held over the step.
            current_I: the inertial current (3,) [m/s], held over the step.
            dt: the step [s].

        Returns:
            The next state; a non-finite result (bad x, u or current, or a step too long) raises a
            TaskqpError, so do a wrong-length or non-finite x, u or current and dt <= 0.
        """
        x = as_vector(x, self.n_states, "x")
        n_inputs = getattr(self.actuators, "n_inputs", None)
        u = as_vector(u, n_inputs, "u (actuator input)")
        current_I = as_vector(current_I, 3, "current_I")
        dt = as_scalar(dt, "dt", positive=True)
        x_next = rk4_step(lambda y: self.derivative(y, u, current_I), x, dt)
        if not np.all(np.isfinite(x_next)):
            raise TaskqpError(
                f"Plant.step gave a non-finite state: check x, u, current_I and dt = {dt!r} for {self.vehicle.name}"
            )
        return x_next
