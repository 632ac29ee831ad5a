"""The whole control cascade closed (thesis Fig. 1.4, Fig. 3.23, §3.3.2):

    kinematic control (any solver: STPIK, HQP, ...) at 1/dt on the measured state
      -> integrated references: vehicle pose and twist, joint positions and rates
      -> dynamic control: a vehicle law (adaptive 3.4 / 3.44, PID, velocity PI) + joint controllers
      -> allocation: thrusters through the TCM (2.26), torque-limited joint motors (2.27)
      -> the coupled plant (2.22), integrated with ``plant_substeps`` RK4 steps per sample.

The solver is any object with ``solve(state, t)`` returning a report with ``.zeta`` (nu_d in the
measured body axes, then qdot_d). The references follow §3.3.2: the desired position/orientation
and velocities sent to the dynamic layer are integrated from zeta_d, starting at the measured state:
v_d^I = R_IB nu_d1, omega_d^I = R_IB nu_d2 and p_d, Q_d, q_d their integrals (explicit, on SE(3)).
The dynamic layer runs at the kinematic rate (zero-order hold); its numpy step or one code-generated
CasADi function (law + joint PID + allocation, ``backend="compiled"`` or ``"vm"``). Every layer is
logged at each sample (:class:`StackLog`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from robots.dynamics.plant import UVMSPlant
from robots.rotations import quaternion_multiply, rotation_to_quaternion_unchecked
from robots.state import State
from robots.validation import as_scalar, as_vector
from robots.vehicle.model import rotation
from taskqp.control import symbolic as sx
from taskqp.control.codegen import AUTO, CompiledFunction, compile_function
from taskqp.control.laws import REFERENCE_SIZE
from taskqp.control.uvms_symbolic import SymbolicUVMSPlant
from taskqp.errors import TaskqpError

BACKENDS = ("numpy", "compiled", "vm")


@dataclass
class StackLog:
    """Arrays over the run's samples (row k: the measured state at t[k] and what each layer did)."""

    t: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    nu: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    zeta_d: np.ndarray
    vehicle_reference: np.ndarray
    q_d: np.ndarray
    qdot_d: np.ndarray
    tau_c: np.ndarray
    tau_v: np.ndarray
    thruster_input: np.ndarray
    tau_q_c: np.ndarray
    tau_q: np.ndarray
    thrusters_saturated: np.ndarray
    motors_saturated: np.ndarray
    vehicle_error: np.ndarray
    s: np.ndarray
    law_state: np.ndarray
    ee_position: np.ndarray
    ee_quaternion: np.ndarray
    solve_time: np.ndarray
    task_errors: dict[str, np.ndarray] = field(default_factory=dict)
    backend: str = "numpy"
    wall_time_s: float = 0.0
    cpu_time_s: float = 0.0
    final_x: np.ndarray | None = None
    final_law_state: np.ndarray | None = None
    final_joint_state: np.ndarray | None = None

    @classmethod
    def allocate(cls, steps: int, n: int, law_states: int, thrusters: int) -> StackLog:
        z = np.zeros
        return cls(
            t=z(steps), position=z((steps, 3)), quaternion=z((steps, 4)), nu=z((steps, 6)), q=z((steps, n)),
            qdot=z((steps, n)), zeta_d=z((steps, 6 + n)), vehicle_reference=z((steps, REFERENCE_SIZE)),
            q_d=z((steps, n)), qdot_d=z((steps, n)), tau_c=z((steps, 6)), tau_v=z((steps, 6)),
            thruster_input=z((steps, thrusters)),
            tau_q_c=z((steps, n)), tau_q=z((steps, n)), thrusters_saturated=z(steps), motors_saturated=z(steps),
            vehicle_error=z((steps, 6)), s=z((steps, 6)), law_state=z((steps, law_states)),
            ee_position=z((steps, 3)), ee_quaternion=z((steps, 4)), solve_time=z(steps),
        )  # fmt: skip

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall-clock second of the run."""
        return self.simulated_s / self.wall_time_s if self.wall_time_s > 0 else np.inf

    @property
    def cpu_real_time_factor(self) -> float:
        """Simulated seconds per second of this process' CPU time (one core; robust to a shared machine)."""
        return self.simulated_s / self.cpu_time_s if self.cpu_time_s > 0 else np.inf

    @property
    def simulated_s(self) -> float:
        """Simulated duration [s]."""
        return float(self.t.size) * float(self.t[1] - self.t[0]) if self.t.size > 1 else 0.0


def _integrate_quaternion(quaternion: np.ndarray, omega_I: np.ndarray, dt: float) -> np.ndarray:
    """Q after rotating at the inertial rate omega_I for dt: exp(omega dt / 2) * Q."""
    angle = float(np.linalg.norm(omega_I)) * dt
    if angle < 1e-15:
        return quaternion
    axis = omega_I / np.linalg.norm(omega_I)
    out = quaternion_multiply(np.r_[np.cos(0.5 * angle), np.sin(0.5 * angle) * axis], quaternion)
    return out / np.linalg.norm(out)


class ClosedStack:
    """STPIK (or any solver) -> references -> vehicle law + joint controller -> allocation -> plant.

    Args:
        solver: object with ``solve(state, t)`` -> report with ``.zeta`` and ``.task_errors``.
        plant: the coupled :class:`~robots.dynamics.plant.UVMSPlant` (its thrusters and motors are the
            allocation's too).
        vehicle_law: AdaptiveLaw, PID, VelocityPI (``step(p, Q, nu, ref, z, dt)``) or
            RecursiveAdaptiveLaw (``uses_joints``: ``step(..., q=q)``).
        joint_controller: JointPID or ComputedTorque.
        dt: kinematic and dynamic sample time [s] (0.01: STPIK at 100 Hz).
        plant_substeps: RK4 steps of the plant per sample.
        current_I: inertial ocean current [m/s], constant.
        backend: ``numpy``, ``compiled`` (the dynamic layer as generated C) or ``vm``.
    """

    def __init__(
        self,
        solver,
        plant: UVMSPlant,
        vehicle_law,
        joint_controller,
        *,
        dt: float = 0.01,
        plant_substeps: int = 2,
        current_I=(0.0, 0.0, 0.0),
        backend: str = "numpy",
        ee_frame: str = "ee",
    ) -> None:
        if not callable(getattr(solver, "solve", None)):
            raise TaskqpError(f"solver must have solve(state, t), got {type(solver).__name__}")
        if backend not in BACKENDS:
            raise TaskqpError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.solver = solver
        self.plant = plant
        self.robot = plant.dynamics.robot
        self.law = vehicle_law
        self.joints = joint_controller
        self.dt = as_scalar(dt, "dt", positive=True)
        self.plant_substeps = int(plant_substeps)
        if self.plant_substeps < 1:
            raise TaskqpError(f"plant_substeps must be >= 1, got {plant_substeps}")
        self.current_I = as_vector(current_I, 3, "current_I")
        self.backend = backend
        self.ee_frame = ee_frame
        self.robot.frame_id(ee_frame)
        self.n = plant.n_joints
        self._uses_joints = bool(getattr(vehicle_law, "uses_joints", False))
        self.compiled_backend = "numpy"
        self._sample = self._numpy_sample if backend == "numpy" else self._compiled_sample(backend)

    def __repr__(self) -> str:
        return (
            f"ClosedStack({type(self.solver).__name__}, {self.law!r}, {self.joints!r}, dt={self.dt:g}, "
            f"{self.plant_substeps} plant steps/sample, {self.backend})"
        )

    # ----------------------------------------------------------------- the dynamic layer
    def _numpy_controllers(self, x, ref, q_d, qdot_d, z_law, z_joint):
        p, quaternion, nu = x[0:3], x[3:7], x[7:13]
        q, qdot = x[self.plant.q_slice], x[self.plant.qdot_slice]
        if self._uses_joints:
            out = self.law.step(p, quaternion, nu, ref, z_law, self.dt, q=q)
        else:
            out = self.law.step(p, quaternion, nu, ref, z_law, self.dt)
        if hasattr(self.joints, "measure"):
            configuration = self.plant.configuration(x, self.n)
            self.joints.measure(configuration, self.plant.zeta(x))
        tau_q_c, z_joint_next = self.joints.step(q, qdot, q_d, qdot_d, z_joint, self.dt)
        u_thr, n_thr = self.plant.thrusters.command(out.tau)
        tau_q, n_mot = self.plant.motors.command(tau_q_c)
        return u_thr, tau_q, n_thr, n_mot, out.tau, tau_q_c, out.error, out.s, out.state, z_joint_next

    def symbolic_controllers(self) -> ca.Function:
        """The dynamic layer of one sample as a CasADi function
        ``(x_rigid, reference, q_d, qdot_d, z_law, z_joint) -> (u_thr, tau_q, sat_thr, sat_mot, tau_c,
        tau_q_c, e, s, z_law_next, z_joint_next)``."""
        if not hasattr(self.joints, "symbolic"):
            raise TaskqpError(f"{self.joints!r} has no symbolic twin: use backend='numpy'")
        n = self.n
        x = ca.SX.sym("x", 13 + 2 * n)
        ref = ca.SX.sym("reference", REFERENCE_SIZE)
        q_d, qdot_d = ca.SX.sym("q_d", n), ca.SX.sym("qdot_d", n)
        z_law, z_joint = ca.SX.sym("z_law", self.law.n_states), ca.SX.sym("z_joint", self.joints.n_states)
        q, qdot = x[13 : 13 + n], x[13 + n : 13 + 2 * n]
        if self._uses_joints:
            out = self.law.symbolic(x[0:3], x[3:7], x[7:13], ref, z_law, self.dt, q=q)
        else:
            out = self.law.symbolic(x[0:3], x[3:7], x[7:13], ref, z_law, self.dt)
        tau_q_c, z_joint_next = self.joints.symbolic(q, qdot, q_d, qdot_d, z_joint, self.dt)
        u_thr, sat_thr = sx.actuator_command(self.plant.thrusters, out.tau)
        limits = ca.DM(np.minimum(self.plant.motors.torque_limits, 1e12))
        tau_q = ca.fmin(ca.fmax(tau_q_c, -limits), limits)
        sat_mot = ca.sum1(ca.fabs(tau_q_c) > limits)
        return ca.Function(
            "taskqp_uvms_controllers",
            [x, ref, q_d, qdot_d, z_law, z_joint],
            [u_thr, tau_q, sat_thr, sat_mot, out.tau, tau_q_c, out.error, out.s, out.state, z_joint_next],
        )

    def symbolic_sample(self) -> ca.Function:
        """One whole sample — dynamic layer, allocation and the plant's RK4 steps — as one CasADi
        function ``(x, reference, q_d, qdot_d, z_law, z_joint, current) -> (x_next, tau_v, u_thr, tau_q,
        sat_thr, sat_mot, tau_c, tau_q_c, e, s, z_law_next, z_joint_next)``; the plant is
        :class:`~taskqp.control.uvms_symbolic.SymbolicUVMSPlant`, its derivative generated once."""
        controllers = self.symbolic_controllers()
        symbolic = SymbolicUVMSPlant(self.plant)
        derivative, wrench = symbolic.derivative_function(), symbolic.wrench_function()
        n = self.n
        x = ca.MX.sym("x", self.plant.n_states)
        ref = ca.MX.sym("reference", REFERENCE_SIZE)
        q_d, qdot_d = ca.MX.sym("q_d", n), ca.MX.sym("qdot_d", n)
        z_law, z_joint = ca.MX.sym("z_law", self.law.n_states), ca.MX.sym("z_joint", self.joints.n_states)
        current = ca.MX.sym("current", 3)
        outs = controllers(x[: 13 + 2 * n], ref, q_d, qdot_d, z_law, z_joint)
        u = ca.vertcat(outs[0], outs[1])
        x_next = symbolic.step_mx(derivative, x, u, current, self.dt, self.plant_substeps)
        return ca.Function(
            "taskqp_uvms_sample",
            [x, ref, q_d, qdot_d, z_law, z_joint, current],
            [x_next, wrench(x, u, current), *outs],
        )

    def _numpy_sample(self, x, ref, q_d, qdot_d, z_law, z_joint):
        u_thr, tau_q, n_thr, n_mot, tau_c, tau_q_c, e, s, z1, z2 = self._numpy_controllers(
            x, ref, q_d, qdot_d, z_law, z_joint
        )
        u = np.concatenate((u_thr, tau_q))
        tau_v = self.plant.generalized_force(x, u, self.current_I)[:6]
        h = self.dt / self.plant_substeps
        x_next = x
        for _ in range(self.plant_substeps):
            x_next = self.plant.step(x_next, u, self.current_I, h)
        return x_next, tau_v, u_thr, tau_q, n_thr, n_mot, tau_c, tau_q_c, e, s, z1, z2

    def _compiled_sample(self, backend: str) -> Callable:
        sample_function = self.symbolic_sample()
        # one packed input and one packed output: the call overhead grows with the argument count
        inputs = [ca.MX.sym(f"in{k}", sample_function.size1_in(k)) for k in range(sample_function.n_in())]
        packed = ca.Function(
            "taskqp_uvms_sample_packed",
            [ca.vertcat(*inputs)],
            [ca.vertcat(*sample_function(*inputs))],
        )
        function: CompiledFunction = compile_function(
            packed, compiler=AUTO if backend == "compiled" else None
        )
        self.compiled_backend = function.backend
        sizes = [sample_function.size1_out(k) for k in range(sample_function.n_out())]
        cuts = np.cumsum(sizes)[:-1]
        current = self.current_I

        def sample(x, ref, q_d, qdot_d, z_law, z_joint):
            out = np.asarray(function(np.concatenate((x, ref, q_d, qdot_d, z_law, z_joint, current)))).ravel()
            outs = np.split(out, cuts)
            if not np.all(np.isfinite(outs[0])):
                raise TaskqpError(
                    "the compiled UVMS sample gave a non-finite state: check gains, dt and limits"
                )
            outs[4], outs[5] = float(outs[4][0]), float(outs[5][0])
            return tuple(outs)

        return sample

    # ----------------------------------------------------------------- the run
    def run(
        self,
        state0: State,
        duration: float,
        *,
        zeta0=None,
        law_state=None,
        joint_state=None,
        progress: Callable[[int, int, str], None] | None = None,
        label: str = "closed stack",
    ) -> StackLog:
        """Simulate ``duration`` seconds from the kinematic state ``state0`` (at rest unless ``zeta0``).

        Returns the :class:`StackLog`; ``log.final_x``, ``final_law_state``, ``final_joint_state`` are
        the plant and controller states after the last sample (to chain runs)."""
        duration = as_scalar(duration, "duration", positive=True)
        steps = int(round(duration / self.dt))
        if steps < 1:
            raise TaskqpError(f"duration {duration} s is shorter than one sample of {self.dt} s")
        plant, n, dt = self.plant, self.n, self.dt
        x = plant.state_from(state0, zeta0)
        z_law = (
            self.law.initial_state()
            if law_state is None
            else as_vector(law_state, self.law.n_states, "law_state")
        )
        z_joint = self.joints.initial_state() if joint_state is None else joint_state
        log = StackLog.allocate(steps, n, self.law.n_states, plant.thrusters.n_inputs)
        log.backend = self.compiled_backend
        p_d, quaternion_d, q_d = state0.position.copy(), state0.quaternion.copy(), state0.q.copy()
        reference = np.zeros(REFERENCE_SIZE)
        tick = max(steps // 100, 1)
        started, cpu_started = time.perf_counter(), time.process_time()
        for k in range(steps):
            t = k * dt
            state = plant.robot_state(x)
            report = self.solver.solve(state, t)
            zeta_d = report.zeta
            R = rotation(state.quaternion)
            v_d, w_d = R @ zeta_d[0:3], R @ zeta_d[3:6]
            qdot_d = zeta_d[6:]
            reference[0:3], reference[3:7], reference[7:10], reference[10:13] = p_d, quaternion_d, v_d, w_d
            x_next, tau_v, u_thr, tau_q, n_thr, n_mot, tau_c, tau_q_c, e, s, z_law_next, z_joint_next = (
                self._sample(x, reference, q_d, qdot_d, z_law, z_joint)
            )
            log.t[k] = t
            log.position[k], log.quaternion[k], log.nu[k] = x[0:3], state.quaternion, x[7:13]
            log.q[k], log.qdot[k] = x[plant.q_slice], x[plant.qdot_slice]
            log.zeta_d[k], log.vehicle_reference[k], log.q_d[k], log.qdot_d[k] = (
                zeta_d,
                reference,
                q_d,
                qdot_d,
            )
            log.tau_c[k], log.tau_v[k], log.thruster_input[k] = tau_c, tau_v, u_thr
            log.tau_q_c[k], log.tau_q[k] = tau_q_c, tau_q
            log.thrusters_saturated[k], log.motors_saturated[k] = n_thr, n_mot
            log.vehicle_error[k], log.s[k], log.law_state[k] = e, s, z_law
            p_ee, R_ee = self.robot.frame_pose(state, self.ee_frame)
            log.ee_position[k] = p_ee
            log.ee_quaternion[k] = rotation_to_quaternion_unchecked(R_ee)
            log.solve_time[k] = getattr(report, "time_s", 0.0)
            for name, error in getattr(report, "task_errors", {}).items():
                if name not in log.task_errors:
                    log.task_errors[name] = np.full(steps, np.nan)
                log.task_errors[name][k] = error
            x = x_next
            z_law, z_joint = z_law_next, z_joint_next
            p_d = p_d + dt * v_d
            quaternion_d = _integrate_quaternion(quaternion_d, w_d, dt)
            q_d = q_d + dt * qdot_d
            if progress is not None and (k % tick == 0 or k == steps - 1):
                progress(k + 1, steps, label)
        log.wall_time_s = time.perf_counter() - started
        log.cpu_time_s = time.process_time() - cpu_started
        log.final_x, log.final_law_state, log.final_joint_state = x, z_law, z_joint
        return log
