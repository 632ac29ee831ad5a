"""The coupled UVMS plant of robots.dynamics as CasADi expressions, for code generation.

An independent implementation of Eq. (2.22) with the thesis' recursions: twists by the velocity
propagation (3.34) and bias accelerations a_i = U_i^T a_{i-1} + nu_i x (qdot_i s_i); each body's
bias wrench h_i = I_i a_i + nu_i x* I_i nu_i - f_ext,i summed back by the wrench recursion (3.36),
h_{i-1} += U_i h_i, whose joint components s_i^T h_i and vehicle part h_0 are the bias; the mass
matrix by composite inertias (CRBA in the thesis' frames: I^c_{i-1} = I_{i-1} + U_i I^c_i U_i^T),
plus the vehicle's added mass and the motors' armature; the hull's hydrodynamics and the links'
weight, buoyancy and drag as in robots.dynamics. The numpy plant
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


def _spd_solve(M, b):
    """M^-1 b for a symmetric positive definite SX matrix by an unpivoted LDL^T factorisation
    (~n^3/6 operations, against the ~n^3 of casadi.solve's symbolic QR)."""
    n = M.shape[0]
    L = [[None] * n for _ in range(n)]
    D = [None] * n
    for j in range(n):
        D[j] = M[j, j] - sum((L[j][k] * L[j][k] * D[k] for k in range(j)), ca.SX(0))
        for i in range(j + 1, n):
            L[i][j] = (M[i, j] - sum((L[i][k] * L[j][k] * D[k] for k in range(j)), ca.SX(0))) / D[j]
    y = [None] * n
    for i in range(n):
        y[i] = b[i] - sum((L[i][k] * y[k] for k in range(i)), ca.SX(0))
    x = [None] * n
    for i in range(n - 1, -1, -1):
        x[i] = y[i] / D[i] - sum((L[k][i] * x[k] for k in range(i + 1, n)), ca.SX(0))
    return ca.vertcat(*x)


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
        n = chain.n_joints
        sw, vehicle = d.switches, d.vehicle
        quaternion = x[3:7]
        R_hull = sx.rotation(quaternion)  # as the numpy plant: the step's own quaternion
        R_IB = sx.rotation(quaternion / ca.norm_2(quaternion))  # the kinematics: normalised
        nu, q, qdot = x[7:13], x[13 : 13 + n], x[13 + n : 13 + 2 * n]
        g, rho = vehicle.gravity, vehicle.rho
        e_z = ca.DM([0.0, 0.0, 1.0])
        # forward: velocity propagation (3.34), bias accelerations, each body's bias wrench h_i
        twist, accel = nu, ca.SX.zeros(6, 1)
        maps, axes, wrenches = [], [], [sx.coriolis_force(self.inertias[0], nu)]
        R_acc = ca.SX.eye(3)
        for i in range(n):
            R, p = _joint_transform_sx(chain, i, q[i])
            U = _wrench_map_sx(R, p)
            s = ca.DM(chain.unit_twist(i))
            twist = ca.mtimes(U.T, twist) + qdot[i] * s
            accel = ca.mtimes(U.T, accel) + _crm(twist, qdot[i] * s)
            R_acc = ca.mtimes(R_acc, R)
            R_Ii = ca.mtimes(R_IB, R_acc)
            down = ca.mtimes(R_Ii.T, e_z)
            h = ca.mtimes(ca.DM(self.inertias[i + 1]), accel) + sx.coriolis_force(self.inertias[i + 1], twist)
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
            maps.append(U)
            axes.append(s)
            wrenches.append(h - ca.vertcat(force, moment))
        # backward: wrench recursion (3.36) for the bias, composite inertias for M (CRBA)
        bias = [None] * (n + 6)
        M = ca.SX.zeros(6 + n, 6 + n)
        f = wrenches[n]
        composite = ca.DM(self.inertias[n])
        for i in range(n - 1, -1, -1):  # link i + 1 (joint i) in frame i + 1
            bias[6 + i] = ca.mtimes(axes[i].T, f)
            F = ca.mtimes(composite, axes[i])
            M[6 + i, 6 + i] = ca.mtimes(axes[i].T, F)
            for j in range(i - 1, -2, -1):  # carry F up to frame j + 1 (j = -1: the vehicle)
                F = ca.mtimes(maps[j + 1], F)
                if j >= 0:
                    M[6 + j, 6 + i] = M[6 + i, 6 + j] = ca.mtimes(axes[j].T, F)
            M[0:6, 6 + i] = F
            M[6 + i, 0:6] = F.T
            f = wrenches[i] + ca.mtimes(maps[i], f)
            composite = ca.DM(self.inertias[i]) + ca.mtimes([maps[i], composite, maps[i].T])
        M[0:6, 0:6] = composite + ca.DM(d._M_A)
        M = M + ca.diag(ca.DM(self.armature))
        bias_vector = ca.vertcat(f + self._vehicle_terms(R_hull, nu, current_I), *bias[6:])
        return _spd_solve(M, tau - bias_vector)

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
