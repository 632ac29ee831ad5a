"""CasADi (SX) expressions of the plant: Eq. (2.8), (2.10), (2.19)-(2.20), (3.13), the actuators
(2.26, 3.23-3.25, 3.29) and one RK4 step. An independent implementation of ``robots``' numpy
model, so that the two can check each other (tests/taskqp/test_codegen.py)."""

from __future__ import annotations

import casadi as ca
import numpy as np

from robots.actuation.actuators import DirectWrench, IdealThrusters, ThrusterDynamics
from robots.errors import TaskqpError
from robots.vehicle.parameters import VehicleParameters


def cross(a, b):
    """a x b of two 3x1 SX."""
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def skew(v):
    """S(v) with S(v) w = v x w."""
    return ca.vertcat(ca.horzcat(0, -v[2], v[1]), ca.horzcat(v[2], 0, -v[0]), ca.horzcat(-v[1], v[0], 0))


def rotation(q):
    """R_IB(Q) of Eq. (2.8), scalar-first Q."""
    eta, ex, ey, ez = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(2 * (eta * eta + ex * ex) - 1, 2 * (ex * ey - eta * ez), 2 * (ex * ez + eta * ey)),
        ca.horzcat(2 * (ex * ey + eta * ez), 2 * (eta * eta + ey * ey) - 1, 2 * (ey * ez - eta * ex)),
        ca.horzcat(2 * (ex * ez - eta * ey), 2 * (ey * ez + eta * ex), 2 * (eta * eta + ez * ez) - 1),
    )


def quaternion_rate(q, omega):
    """Q_dot = 1/2 Q * [0, omega], omega in the body frame."""
    eps = q[1:4]
    return 0.5 * ca.vertcat(-ca.dot(eps, omega), q[0] * omega + cross(eps, omega))


def coriolis_force(M: np.ndarray, nu):
    """C(nu) nu in the skew-symmetric form of Fossen 2011, Thm 3.2 (see robots.vehicle.hydrodynamics)."""
    Mnu = ca.mtimes(ca.DM(M), nu)
    a, b = Mnu[0:3], Mnu[3:6]
    return ca.vertcat(cross(nu[3:6], a), cross(nu[0:3], a) + cross(nu[3:6], b))


def restoring_force(vehicle: VehicleParameters, R):
    """g(R) of Eq. (3.13)."""
    z_B = R[2, :].T
    f_g = vehicle.weight * z_B
    f_b = -vehicle.buoyancy * z_B
    return -ca.vertcat(f_g + f_b, cross(ca.DM(vehicle.r_g), f_g) + cross(ca.DM(vehicle.r_b), f_b))


def acceleration(vehicle: VehicleParameters, R, nu, tau, current_B):
    """nu_dot of Eq. (2.20) in the form M_RB nu_dot + M_A nu_r_dot (see robots.vehicle.model)."""
    nu_r = nu - ca.vertcat(current_B, ca.DM.zeros(3))
    current_rate = ca.vertcat(cross(current_B, nu[3:6]), ca.DM.zeros(3))
    damping = (ca.DM(vehicle.linear_damping) + ca.DM(vehicle.quadratic_damping) * ca.fabs(nu_r)) * nu_r
    rhs = (
        tau
        - coriolis_force(vehicle.rigid_body_mass_matrix, nu)
        - coriolis_force(vehicle.added_mass, nu_r)
        - damping
        - restoring_force(vehicle, R)
        + ca.mtimes(ca.DM(vehicle.added_mass), current_rate)
    )
    return ca.mtimes(ca.DM(vehicle.mass_matrix_inverse), rhs)


def actuator_command(actuators, tau_c):
    """(u, number saturated): the allocation of robots.actuation.actuators, Eq. (2.26) / (3.29)."""
    if isinstance(actuators, DirectWrench):
        return tau_c, ca.SX(0)
    raw = ca.mtimes(ca.DM(actuators.allocator.pseudo_inverse), tau_c)
    if isinstance(actuators, IdealThrusters):
        limit = actuators.max_thrust
    elif isinstance(actuators, ThrusterDynamics):
        raw = raw / actuators.k_inf_hat
        limit = actuators.thruster.v_max
    else:
        raise TaskqpError(f"no symbolic model for actuators {actuators!r}")
    saturated = ca.sum1(ca.fabs(raw) > limit)
    return ca.fmin(ca.fmax(raw, -limit), limit), saturated


def actuator_wrench(actuators, state, u, nu_r):
    """tau_v on the hull (robots.actuation.actuators: wrench)."""
    if isinstance(actuators, DirectWrench):
        return u
    tcm = ca.DM(actuators.layout.tcm)
    if isinstance(actuators, IdealThrusters):
        return ca.mtimes(tcm, u)
    t = actuators.thruster
    thrust = t.c_t * state * ca.fabs(state) * t.k1
    if actuators.current_degradation:
        thrust = thrust * ca.exp(t.k2 * ca.mtimes(ca.DM(actuators.layout.directions), nu_r[0:3]))
    return ca.mtimes(tcm, thrust)


def actuator_state_derivative(actuators, state, u):
    """Eq. (3.23) for Yoerger thrusters; nothing for the static models."""
    if isinstance(actuators, ThrusterDynamics):
        t = actuators.thruster
        return -t.alpha * state * ca.fabs(state) + t.beta * u
    return ca.SX(0, 1)


def plant_derivative(vehicle: VehicleParameters, actuators, x, u, current_I):
    """d/dt [eta1, Q, nu, actuator states]: Eq. (2.10), the quaternion rate, Eq. (2.20), (3.23)."""
    q, nu, act = x[3:7], x[7:13], x[13:]
    R = rotation(q)
    current_B = ca.mtimes(R.T, current_I)
    nu_r = nu - ca.vertcat(current_B, ca.DM.zeros(3))
    tau = actuator_wrench(actuators, act, u, nu_r)
    return ca.vertcat(
        ca.mtimes(R, nu[0:3]),
        quaternion_rate(q, nu[3:6]),
        acceleration(vehicle, R, nu, tau, current_B),
        actuator_state_derivative(actuators, act, u),
    )


def plant_wrench(actuators, x, u, current_I):
    """tau_v in state x (for logging)."""
    R = rotation(x[3:7])
    nu_r = x[7:13] - ca.vertcat(ca.mtimes(R.T, current_I), ca.DM.zeros(3))
    return actuator_wrench(actuators, x[13:], u, nu_r)


def rk4_step(f, x, dt: float):
    """One RK4 step of x_dot = f(x), quaternion x[3:7] renormalised (as robots.vehicle.model.rk4_step)."""
    k1 = f(x)
    k2 = f(x + 0.5 * dt * k1)
    k3 = f(x + 0.5 * dt * k2)
    k4 = f(x + dt * k3)
    x_next = x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    q = x_next[3:7] / ca.norm_2(x_next[3:7])
    return ca.vertcat(x_next[0:3], q, x_next[7:])
