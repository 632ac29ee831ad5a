"""The coupled UVMS plant of robots.dynamics as CasADi expressions, for code generation.

An independent implementation of Eq. (2.22): the body Jacobians come from the velocity propagation
of Eq. (3.34) (J_i = U_i^T J_{i-1} + s_i e_i^T), the mass matrix is sum_i J_i^T I_i J_i plus the
vehicle's added mass and the motors' armature, the bias sum_i J_i^T (I_i a_i + nu_i x* I_i nu_i -
f_ext,i) with the bias accelerations a_i = U_i^T a_{i-1} + nu_i x (qdot_i s_i); the hull's
hydrodynamics and the links' weight, buoyancy and drag as in robots.dynamics. The numpy plant
(Pinocchio) and this one check each other (tests/taskqp/control/test_uvms_symbolic.py).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from robots.dynamics.plant import UVMSPlant
from robots.rotations import skew
from taskqp.control import symbolic as sx
from taskqp.control.recursive import Chain, _joint_transform_sx, _wrench_map_sx


def _spatial_inertia(inertia) -> np.ndarray:
    """6x6 inertia about the frame origin, [v; w] ordering (Fossen's M_RB form)."""
    m, c = float(inertia.mass), np.array(inertia.lever)
    S = skew(c)
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * S
    M[3:, :3] = m * S
    M[3:, 3:] = np.array(inertia.inertia) - m * S @ S
    return M


def _crm(twist, motion):
    v, w = twist[0:3], twist[3:6]
    return ca.vertcat(sx.cross(w, motion[0:3]) + sx.cross(v, motion[3:6]), sx.cross(w, motion[3:6]))


class SymbolicUVMSPlant:
    """CasADi twin of a :class:`robots.dynamics.plant.UVMSPlant` (same state, input and switches)."""

    def __init__(self, plant: UVMSPlant) -> None:
        self.plant = plant
        self.dynamics = dynamics = plant.dynamics
        self.chain = Chain.from_uvms(dynamics.robot)
        model = dynamics.model
        self.inertias = [_spatial_inertia(model.inertias[j]) for j in range(1, model.njoints)]
        self.link_mass = np.array([model.inertias[j].mass for j in range(2, model.njoints)])
        self.link_com = np.array([np.array(model.inertias[j].lever) for j in range(2, model.njoints)])
        self.armature = np.array(model.armature, dtype=float)

    def acceleration(self, x, tau, current_I):
        """zeta_dot of Eq. (2.22) for the plant state x (SX) and generalized force tau."""
        d, chain = self.dynamics, self.chain
        n, nv = chain.n_joints, 6 + chain.n_joints
        sw, vehicle = d.switches, d.vehicle
        quaternion = x[3:7]
        R_hull = sx.rotation(quaternion)  # as the numpy plant: the step's own quaternion
        R_IB = sx.rotation(quaternion / ca.norm_2(quaternion))  # the kinematics: normalised
        nu, q, qdot = x[7:13], x[13 : 13 + n], x[13 + n : 13 + 2 * n]
        g, rho = vehicle.gravity, vehicle.rho
        e_z = ca.DM([0.0, 0.0, 1.0])
        J = ca.horzcat(ca.SX.eye(6), ca.SX.zeros(6, n))
        twist, accel = nu, ca.SX.zeros(6, 1)
        M = ca.mtimes([J.T, ca.DM(self.inertias[0]), J])
        bias = ca.mtimes(J.T, sx.coriolis_force(self.inertias[0], twist))
        R_acc = ca.SX.eye(3)
        for i in range(n):
            R, p = _joint_transform_sx(chain, i, q[i])
            U = _wrench_map_sx(R, p)
            s = ca.DM(chain.unit_twist(i))
            twist = ca.mtimes(U.T, twist) + qdot[i] * s
            accel = ca.mtimes(U.T, accel) + _crm(twist, qdot[i] * s)
            column = ca.SX.zeros(6, nv)
            column[:, 6 + i] = s
            J = ca.mtimes(U.T, J) + column
            R_acc = ca.mtimes(R_acc, R)
            R_Ii = ca.mtimes(R_IB, R_acc)
            down = ca.mtimes(R_Ii.T, e_z)
            inertia = ca.DM(self.inertias[i + 1])
            h = ca.mtimes(inertia, accel) + sx.coriolis_force(self.inertias[i + 1], twist)
            weight = (self.link_mass[i] * g * sw.gravity) * down
            lift = -(rho * g * d.links[i].volume * sw.link_buoyancy) * down
            cob = ca.DM(d.links[i].cob)
            force = weight + lift
            moment = sx.cross(ca.DM(self.link_com[i]), weight) + sx.cross(cob, lift)
            if sw.link_drag:
                v_rel = twist[0:3] + sx.cross(twist[3:6], cob) - ca.mtimes(R_Ii.T, current_I)
                w = twist[3:6]
                drag = -(ca.DM(d._d_lin[i]) + ca.DM(d._d_quad[i]) * ca.fabs(v_rel)) * v_rel
                force = force + drag
                moment = (
                    moment + sx.cross(cob, drag) - (ca.DM(d._a_lin[i]) + ca.DM(d._a_quad[i]) * ca.fabs(w)) * w
                )
            h = h - ca.vertcat(force, moment)
            M = M + ca.mtimes([J.T, inertia, J])
            bias = bias + ca.mtimes(J.T, h)
        M = M + ca.diag(ca.DM(self.armature))
        M[0:6, 0:6] = M[0:6, 0:6] + ca.DM(d._M_A)
        bias[0:6] = bias[0:6] + self._vehicle_terms(R_hull, nu, current_I)
        return ca.solve(M, tau - bias)

    def _vehicle_terms(self, R, nu, current_I):
        d, vehicle = self.dynamics, self.dynamics.vehicle
        z_B = R[2, :].T
        f_g, f_b = d._weight * z_B, -d._buoyancy * z_B
        terms = -ca.vertcat(f_g + f_b, sx.cross(ca.DM(vehicle.r_g), f_g) + sx.cross(ca.DM(vehicle.r_b), f_b))
        current_B = ca.mtimes(R.T, current_I)
        nu_r = nu - ca.vertcat(current_B, ca.DM.zeros(3))
        if d.switches.added_mass:
            rate = ca.vertcat(sx.cross(current_B, nu[3:6]), ca.DM.zeros(3))
            terms = terms + sx.coriolis_force(d._M_A, nu_r) - ca.mtimes(ca.DM(d._M_A), rate)
        if d.switches.damping:
            terms = (
                terms
                + (ca.DM(vehicle.linear_damping) + ca.DM(vehicle.quadratic_damping) * ca.fabs(nu_r)) * nu_r
            )
        return terms

    def derivative(self, x, u, current_I):
        """d/dt of the plant state (as robots.dynamics.plant.UVMSPlant.derivative)."""
        plant, n = self.plant, self.chain.n_joints
        k = plant.thrusters.n_inputs
        quaternion, nu = x[3:7], x[7:13]
        R = sx.rotation(quaternion)
        nu_r = nu - ca.vertcat(ca.mtimes(R.T, current_I), ca.DM.zeros(3))
        thruster_state = x[plant.rigid_size :]
        tau_v = sx.actuator_wrench(plant.thrusters, thruster_state, u[0:k], nu_r)
        limits = ca.DM(np.minimum(plant.motors.torque_limits, 1e12))
        tau_q = ca.fmin(ca.fmax(u[k:], -limits), limits)
        accel = self.acceleration(x, ca.vertcat(tau_v, tau_q), current_I)
        return ca.vertcat(
            ca.mtimes(R, nu[0:3]),
            sx.quaternion_rate(quaternion, nu[3:6]),
            accel[0:6],
            x[13 + n : 13 + 2 * n],
            accel[6:],
            sx.actuator_state_derivative(plant.thrusters, thruster_state, u[0:k]),
        )

    def step(self, x, u, current_I, dt: float, substeps: int = 1):
        """``substeps`` RK4 steps of dt / substeps (quaternion renormalised after each)."""
        h = dt / substeps
        for _ in range(substeps):
            x = sx.rk4_step(lambda y: self.derivative(y, u, current_I), x, h)
        return x

    def derivative_function(self) -> ca.Function:
        """``(x, u, current) -> x_dot`` as one SX function (generated once in C)."""
        x = ca.SX.sym("x", self.plant.n_states)
        u = ca.SX.sym("u", self.plant.n_inputs)
        current = ca.SX.sym("current", 3)
        return ca.Function("taskqp_uvms_derivative", [x, u, current], [self.derivative(x, u, current)])

    def wrench_function(self) -> ca.Function:
        """``(x, u, current) -> tau_v`` (what the thrusters produce, for logging)."""
        plant = self.plant
        x = ca.SX.sym("x", plant.n_states)
        u = ca.SX.sym("u", plant.n_inputs)
        current = ca.SX.sym("current", 3)
        R = sx.rotation(x[3:7])
        nu_r = x[7:13] - ca.vertcat(ca.mtimes(R.T, current), ca.DM.zeros(3))
        k = plant.thrusters.n_inputs
        tau_v = sx.actuator_wrench(plant.thrusters, x[plant.rigid_size :], u[0:k], nu_r)
        return ca.Function("taskqp_uvms_wrench", [x, u, current], [tau_v])

    def step_mx(self, f: ca.Function, x, u, current_I, dt: float, substeps: int = 1):
        """RK4 steps calling the derivative function ``f`` (so its code is generated once)."""
        h = dt / substeps
        for _ in range(substeps):
            x = sx.rk4_step(lambda y: f(y, u, current_I), x, h)
        return x
