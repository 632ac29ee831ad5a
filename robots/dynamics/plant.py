"""The simulated UVMS: coupled dynamics (Eq. 2.22), thrusters (2.26) and joint motors (2.27), RK4.

State ``x = [eta1 (3), Q (4), nu (6), q (n), qdot (n), thruster states]``: the vehicle plant's
layout (:mod:`robots.vehicle.plant`) with the joints inserted before the actuator states. Input
``u = [u_tr, u_q]`` (Eq. 2.27): what the thrusters take (wrench, thrusts or voltages) and the joint
torque commands [N m], held over the step, as is the inertial current [m/s]. Integration: one
classical RK4 step on the embedding of SE(3) x R^n (position, quaternion, joints) with the
quaternion renormalised after the step — the vehicle plant's scheme, so that with a massless arm
the two agree to rounding.
"""

from __future__ import annotations

import numpy as np

from robots.actuation.actuators import DirectWrench
from robots.actuation.joint_motors import JointMotors
from robots.dynamics.model import UVMSDynamics
from robots.errors import TaskqpError
from robots.rotations import rpy_to_quaternion
from robots.state import State
from robots.validation import as_unit_quaternion, as_vector
from robots.vehicle.model import quaternion_rate, rk4_step, rotation


class UVMSPlant:
    """The coupled plant. ``thrusters``: a model of :mod:`robots.actuation.actuators` (default
    :class:`DirectWrench`); ``motors``: :class:`JointMotors` (default unlimited)."""

    def __init__(self, dynamics: UVMSDynamics, thrusters=None, motors: JointMotors | None = None) -> None:
        self.dynamics = dynamics
        self.thrusters = DirectWrench() if thrusters is None else thrusters
        n = dynamics.n_joints
        self.motors = JointMotors(np.full(n, np.inf)) if motors is None else motors
        if self.motors.n_inputs != n:
            raise TaskqpError(f"motors must drive the arm's {n} joints, got {self.motors.n_inputs}")
        self.n_joints = n
        self.q_slice = slice(13, 13 + n)
        self.qdot_slice = slice(13 + n, 13 + 2 * n)
        self.rigid_size = 13 + 2 * n
        self.n_states = self.rigid_size + self.thrusters.n_states
        self.n_inputs = self.thrusters.n_inputs + n

    def __repr__(self) -> str:
        return f"UVMSPlant({self.dynamics!r}, {self.thrusters!r}, {self.motors!r})"

    def initial_state(
        self, position=(0.0, 0.0, 0.0), rpy=None, *, quaternion=None, q=None, nu=None, qdot=None
    ) -> np.ndarray:
        """Validated state vector (identity attitude, zero joints and rates by default)."""
        n = self.n_joints
        if quaternion is None:
            quaternion = rpy_to_quaternion(np.zeros(3) if rpy is None else rpy)
        return np.concatenate(
            (
                as_vector(position, 3, "position"),
                as_unit_quaternion(quaternion),
                as_vector(np.zeros(6) if nu is None else nu, 6, "nu"),
                as_vector(np.zeros(n) if q is None else q, n, "q"),
                as_vector(np.zeros(n) if qdot is None else qdot, n, "qdot"),
                np.zeros(self.thrusters.n_states),
            )
        )

    def state_from(self, robot_state: State, zeta=None) -> np.ndarray:
        """Plant state at a :class:`robots.State` with velocity zeta = [nu, qdot] (default rest)."""
        zeta = np.zeros(6 + self.n_joints) if zeta is None else as_vector(zeta, 6 + self.n_joints, "zeta")
        return self.initial_state(
            robot_state.position,
            quaternion=robot_state.quaternion,
            q=robot_state.q,
            nu=zeta[:6],
            qdot=zeta[6:],
        )

    def robot_state(self, x: np.ndarray) -> State:
        """The kinematic :class:`robots.State` of plant state x (what STPIK measures)."""
        quaternion = x[3:7] / np.linalg.norm(x[3:7])
        if quaternion[0] < 0.0:
            quaternion = -quaternion
        return State._trusted(x[0:3].copy(), quaternion, x[self.q_slice].copy(), True)

    def zeta(self, x: np.ndarray) -> np.ndarray:
        """[nu, qdot] of x."""
        return np.concatenate((x[7:13], x[self.qdot_slice]))

    @staticmethod
    def configuration(x: np.ndarray, n: int) -> np.ndarray:
        """Pinocchio configuration [eta1, eps, eta, q] of x (quaternion normalised for the kinematics)."""
        quaternion = x[3:7] / np.linalg.norm(x[3:7])
        return np.concatenate((x[0:3], quaternion[1:], quaternion[:1], x[13 : 13 + n]))

    def generalized_force(self, x: np.ndarray, u: np.ndarray, current_I: np.ndarray) -> np.ndarray:
        """tau_uvms = [tau_v; tau_q] of Eq. (2.27) that the actuators produce in state x."""
        R = rotation(x[3:7])
        nu_r = x[7:13].copy()
        nu_r[:3] -= R.T @ current_I
        k = self.thrusters.n_inputs
        tau_v = self.thrusters.wrench(x[self.rigid_size :], u[:k], nu_r)
        return np.concatenate((tau_v, self.motors.torque(u[k:])))

    def derivative(self, x: np.ndarray, u: np.ndarray, current_I: np.ndarray) -> np.ndarray:
        n = self.n_joints
        quaternion, nu = x[3:7], x[7:13]
        R = rotation(quaternion)
        zeta = np.concatenate((nu, x[self.qdot_slice]))
        tau = self.generalized_force(x, u, current_I)
        accel = self.dynamics.acceleration(self.configuration(x, n), zeta, tau, current_I, R)
        k = self.thrusters.n_inputs
        return np.concatenate(
            (
                R @ nu[:3],
                quaternion_rate(quaternion, nu[3:]),
                accel[:6],
                zeta[6:],
                accel[6:],
                self.thrusters.state_derivative(x[self.rigid_size :], u[:k]),
            )
        )

    def step(self, x: np.ndarray, u: np.ndarray, current_I: np.ndarray, dt: float) -> np.ndarray:
        """x after dt [s] by RK4 (quaternion renormalised). Raises TaskqpError on a non-finite result."""
        x_next = rk4_step(lambda y: self.derivative(y, u, current_I), x, dt)
        if not np.all(np.isfinite(x_next)):
            raise TaskqpError(
                f"UVMSPlant.step gave a non-finite state: check x, u, current_I and dt = {dt!r}"
            )
        return x_next

    def kinetic_energy(self, x: np.ndarray) -> float:
        return self.dynamics.kinetic_energy(self.configuration(x, self.n_joints), self.zeta(x))
