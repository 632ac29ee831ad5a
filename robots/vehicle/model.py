"""Vehicle equations of motion (Eq. 2.10, 2.20) and their RK4 integration on the quaternion.

The rigid state is ``x = [eta1 (3), Q (4), nu (6)]``: NED position [m], scalar-first unit
quaternion of R_IB, body twist [m/s, rad/s]; actuator states (e.g. propeller speeds) follow.
Eq. (2.20) is implemented in the form of Fossen 2011 (eq. 10.8),
``M_RB nu_dot + C_RB(nu) nu + M_A nu_r_dot + C_A(nu_r) nu_r + D(nu_r) nu_r + g(R) = tau``,
which is the thesis' equation with the rigid-body inertia acting on the absolute velocity and
the added mass on the relative one; for a current constant in the inertial frame
``nu_c_dot = [-omega x nu_c1, 0]`` in body axes. The current is held constant over a step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robots.vehicle.hydrodynamics import coriolis_force, cross, damping_force, restoring_force
from robots.vehicle.parameters import VehicleParameters

POSITION = slice(0, 3)
QUATERNION = slice(3, 7)
TWIST = slice(7, 13)
RIGID_STATE_SIZE = 13


def rotation(quaternion: np.ndarray) -> np.ndarray:
    """R_IB of Eq. (2.8) without validation (the hot path; the library checks at its boundary).

    Args:
        quaternion: [eta, eps], unit norm.

    Returns:
        R_IB (3, 3).
    """
    eta, ex, ey, ez = quaternion
    return np.array(
        [
            [2 * (eta * eta + ex * ex) - 1, 2 * (ex * ey - eta * ez), 2 * (ex * ez + eta * ey)],
            [2 * (ex * ey + eta * ez), 2 * (eta * eta + ey * ey) - 1, 2 * (ey * ez - eta * ex)],
            [2 * (ex * ez - eta * ey), 2 * (ey * ez + eta * ex), 2 * (eta * eta + ez * ez) - 1],
        ]
    )


def quaternion_rate(quaternion: np.ndarray, omega_B: np.ndarray) -> np.ndarray:
    """Q_dot = 1/2 Q * [0, omega] with omega in the body frame: the quaternion form of Eq. (2.12).

    Args:
        quaternion: [eta, eps].
        omega_B: body angular velocity (3,) [rad/s].

    Returns:
        Q_dot (4,) [1/s].
    """
    eta, eps = quaternion[0], quaternion[1:]
    return 0.5 * np.concatenate(([-eps @ omega_B], eta * omega_B + cross(eps, omega_B)))


class VehicleModel:
    """nu_dot of Eq. (2.20) for one :class:`~robots.vehicle.parameters.VehicleParameters`."""

    def __init__(self, vehicle: VehicleParameters) -> None:
        self.vehicle = vehicle
        self._M_RB = vehicle.rigid_body_mass_matrix
        self._M_A = vehicle.added_mass
        self._M_inv = vehicle.mass_matrix_inverse

    def acceleration(
        self, R_IB: np.ndarray, nu: np.ndarray, tau: np.ndarray, current_B: np.ndarray
    ) -> np.ndarray:
        """nu_dot of Eq. (2.20).

        Args:
            R_IB: the attitude (3, 3).
            nu: the body twist (6,) [m/s, rad/s].
            tau: the wrench on the hull (6,) [N, N m].
            current_B: the current nu_c1 in body axes (3,) [m/s].

        Returns:
            nu_dot (6,) [m/s^2, rad/s^2].
        """
        v = self.vehicle
        nu_r = nu.copy()
        nu_r[:3] -= current_B
        current_rate = np.concatenate((cross(current_B, nu[3:]), np.zeros(3)))
        rhs = (
            tau
            - coriolis_force(self._M_RB, nu)
            - coriolis_force(self._M_A, nu_r)
            - damping_force(v.linear_damping, v.quadratic_damping, nu_r)
            - restoring_force(v.weight, v.buoyancy, v.r_g, v.r_b, R_IB)
            + self._M_A @ current_rate
        )
        return self._M_inv @ rhs


def rk4_step(f: Callable[[np.ndarray], np.ndarray], x: np.ndarray, dt: float) -> np.ndarray:
    """One classical Runge-Kutta step of x_dot = f(x); the quaternion block is renormalised after.

    Args:
        f: the state derivative.
        x: the plant state.
        dt: the step [s].

    Returns:
        The state after ``dt``.
    """
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    x_next = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    x_next[QUATERNION] /= np.linalg.norm(x_next[QUATERNION])
    return x_next
