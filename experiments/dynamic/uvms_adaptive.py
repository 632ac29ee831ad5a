"""``taskqp run uvms-adaptive``: thesis §3.3.2, the UVMS adaptive control with and without arm knowledge
(Fig. 3.19-3.21 and the "20% lower peak vehicle orientation error with arm knowledge").

The whole cascade runs closed (taskqp.control.stack): STPIK at 100 Hz generates an end-effector pose
trajectory (trapezoidal velocity profile) with the vehicle's null roll-pitch and the manipulability as
secondary tasks; the integrated references go to the vehicle's adaptive law (reduced regressors:
Eq. 3.18 for the vehicle, 3.22 per link, 9 + 42 parameters with arm knowledge, 9 without) and to a
joint PID; thrusters and torque-limited motors drive the coupled vehicle-arm model (robots.dynamics,
one 10 ms RK4 step per sample, within 5e-9 of 2.5 ms steps). Each law first runs its own learning
phase (station keeping, arm still, §3.3.1; every parameter from zero), then all track the same EE
trajectory. A third run starts the links' parameters at the arm model's values ("links from the
model"): the ideal case of the law.

Stand-ins (the thesis' vehicle of its ref. [17] and the TRIDENT arm tables are unpublished): Girona 500,
the TRIDENT project's vehicle (``robots.girona500``), carrying ``robots.arms.trident_arm_7dof`` at 6% of
the dry weight; an 8-thruster layout of the Fig. 2.5 kind (the BlueROV2 Heavy geometry scaled x3,
150 N per thruster: estimated); arm links twice as dense as water (estimated), with the drag of
``robots.dynamics.links``. Magnitudes therefore differ from Fig. 3.19-3.21; the comparison (ratio of
the peaks) is what is reproduced. The options vary one setting at a time (learning time, move
duration, EE rotation, arm density, adaptation rates, manipulability gain); docs/uvms_dynamics.md
("Why arm knowledge helps more here than in the thesis") tabulates them.
"""

from __future__ import annotations

import numpy as np

import robots
import taskqp
from experiments.plotting import new_figure, save
from robots.actuation.actuators import IdealThrusters
from robots.actuation.joint_motors import JointMotors
from robots.actuation.thrusters import ThrusterLayout, bluerov2_heavy_layout
from robots.dynamics import UVMSDynamics, UVMSPlant
from robots.rotations import quaternion_multiply, rotation_to_quaternion_unchecked
from taskqp.control.joint_control import JointPID
from taskqp.control.recursive import Chain, reduced_parameters
from taskqp.control.stack import ClosedStack, StackLog
from taskqp.control.tuning import adaptive_law
from taskqp.control.uvms_law import RecursiveAdaptiveLaw
from taskqp.solvers.stpik.solver import THESIS_OPTIONS
from taskqp.tools.registry import Experiment, Option, RunContext
from taskqp.trajectories import PoseTrajectory, Segment, trapezoidal
from tasks import EndEffectorPose, ManipulabilityGradient, Task, VehicleAttitude, VehiclePose

DT = 0.01
PLANT_SUBSTEPS = 1  # one 10 ms RK4 step: within 5e-9 of four 2.5 ms steps over 3 s (checked)
#: Arm start [rad]: elbow bent, the hand ahead of and below the vehicle.
Q0 = np.array([0.0, 0.6, 0.0, 1.2, 0.0, 0.8, 0.0])
#: EE move: translation [m] and rotation (axis, angle [rad]) over MOVE_S, then a hold.
EE_TRANSLATION = np.array([0.30, 0.25, 0.20])
EE_ROTATION = (np.array([0.0, 0.0, 1.0]), 0.5)
LEARNING_S, MOVE_S, HOLD_S = 60.0, 20.0, 10.0
ARM_DENSITY = 2000.0  # [kg/m^3], estimated
THRUST_MAX = 150.0  # [N] per thruster, estimated
MOTOR_LIMITS = np.array([80.0] * 4 + [25.0] * 3)  # [N m], estimated
ARMATURE = np.array([0.5] * 4 + [0.1] * 3)  # reflected rotor inertia [kg m^2], estimated
THESIS_RATIO = 0.8  # "20% lower than the peak error obtained by the other controller"


class Scene:
    """Vehicle, arm, coupled model, plant, chain and the true reduced parameters."""

    def __init__(self, arm_density: float = ARM_DENSITY, ee_angle: float = EE_ROTATION[1]) -> None:
        from robots.dynamics.links import default_link_hydrodynamics

        self.ee_angle = ee_angle  # [rad] EE rotation about EE_ROTATION's axis over the move
        self.vehicle = robots.girona500()
        arm = robots.arms.trident_arm_7dof()
        self.robot = robots.UVMS(
            arm, vehicle=self.vehicle, mount=robots.mount_from([0.5, 0.0, 0.35], [0, np.pi / 2, 0])
        )
        links = [
            default_link_hydrodynamics(self.robot.model.inertias[j], arm_density, self.vehicle.rho)
            for j in range(2, self.robot.model.njoints)
        ]
        self.dynamics = UVMSDynamics(self.robot, self.vehicle, links, armature=ARMATURE)
        layout = bluerov2_heavy_layout()
        thrusters = IdealThrusters(ThrusterLayout(3.0 * layout.positions, layout.directions), THRUST_MAX)
        self.plant = UVMSPlant(self.dynamics, thrusters, JointMotors(MOTOR_LIMITS))
        self.chain = Chain.from_uvms(self.robot)
        self.theta_true = reduced_parameters(
            self.robot, self.vehicle, [l.volume for l in links], [l.cob for l in links]
        )
        self.state0 = self.robot.state(q=Q0)

    def law(
        self,
        arm_knowledge: bool,
        arm_model: bool = False,
        link_rate: float = 1.0,
        vehicle_rate: float = 1.0,
    ) -> RecursiveAdaptiveLaw:
        """Gains of taskqp.control.tuning.adaptive_law (bandwidth 1 rad/s) with the vehicle's 9 adaptation
        rates times ``vehicle_rate``, the links' rates ``link_rate`` times the vehicle's GB and F rates;
        parameters start at zero, except, with ``arm_model``, the links' at the arm's model values
        (theta_i of Eq. 3.22)."""
        base = adaptive_law(self.vehicle, bandwidth=1.0)
        K_theta = base.K_theta / vehicle_rate
        theta0 = np.zeros(9 + (6 * self.chain.n_joints if arm_knowledge else 0))
        if arm_knowledge and arm_model:
            theta0[9:] = self.theta_true[9:]
        return RecursiveAdaptiveLaw(
            self.chain,
            K_s=base.K_s,
            K_theta=K_theta,
            K_theta_links=K_theta[:6] / link_rate,
            arm_knowledge=arm_knowledge,
            theta0=theta0,
        )

    def joint_pid(self) -> JointPID:
        inertia = np.diag(self.dynamics.mass_matrix(self.state0.configuration))[6:]
        return JointPID.tuned(inertia, bandwidth=10.0, integral_time=1.0)

    def stack(self, hierarchy, law, backend: str = "compiled") -> ClosedStack:
        return ClosedStack(
            taskqp.STPIK(hierarchy, **THESIS_OPTIONS),
            self.plant,
            law,
            self.joint_pid(),
            dt=DT,
            plant_substeps=PLANT_SUBSTEPS,
            backend=backend,
        )

    def ee_trajectory(self, duration: float) -> PoseTrajectory:
        p0, R0 = self.robot.frame_pose(self.state0)
        Q0_ee = rotation_to_quaternion_unchecked(R0)
        axis, angle = EE_ROTATION[0], self.ee_angle

        def orientation(t: float):
            s, rate = trapezoidal(t, duration)
            half = 0.5 * angle * s
            return quaternion_multiply(np.r_[np.cos(half), np.sin(half) * axis], Q0_ee), rate * angle * axis

        return PoseTrajectory(Segment(p0, p0 + EE_TRANSLATION, duration), orientation)

    def hierarchy(self, duration: float, manipulability_gain: float = 0.5) -> taskqp.Hierarchy:
        """EE pose, then null roll-pitch, then the manipulability gradient (left out at gain 0)."""
        levels: list[list[Task]] = [
            [EndEffectorPose(self.robot, self.ee_trajectory(duration), gain=1.0)],
            [VehicleAttitude(self.robot, gain=1.0)],
        ]
        if manipulability_gain > 0:
            levels.append([ManipulabilityGradient(self.robot, gain=manipulability_gain)])
        return taskqp.Hierarchy(levels)

    def station_keeping(self) -> taskqp.Hierarchy:
        p, R = self.robot.frame_pose(self.state0, "vehicle")
        return taskqp.Hierarchy([[VehiclePose(self.robot, (p, rotation_to_quaternion_unchecked(R)))]])


def ee_errors(log: StackLog, trajectory) -> tuple[np.ndarray, np.ndarray]:
    """||p_d - p_ee|| [m] and ||eps~|| of the EE quaternion error, per sample."""
    from taskqp.control.laws import body_quaternion_error

    position, orientation = np.empty(log.t.size), np.empty(log.t.size)
    for k, t in enumerate(log.t):
        desired, _ = trajectory(t)
        position[k] = np.linalg.norm(desired[:3] - log.ee_position[k])
        orientation[k] = np.linalg.norm(body_quaternion_error(log.ee_quaternion[k], desired[3:]))
    return position, orientation


def run(ctx: RunContext) -> dict:
    scale, backend = ctx.options["time_scale"], ctx.options["backend"]
    density = ctx.options["arm_density"]
    scene = Scene(density, ctx.options["ee_angle"])
    move, learning_s = ctx.options["move_s"] * scale, ctx.options["learning_s"] * scale
    rates = {"link_rate": ctx.options["link_rate"], "vehicle_rate": ctx.options["vehicle_rate"]}
    runs: dict[str, StackLog] = {}
    errors: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    summary_runs: dict[str, dict] = {}
    labels = {
        "with arm knowledge": (True, False),
        "with arm knowledge, links from the model": (True, True),
        "without arm knowledge": (False, False),
    }
    total = 2 * len(labels)
    done = 0
    trajectory = scene.ee_trajectory(move)
    for label, (knowledge, arm_model) in labels.items():
        law = scene.law(knowledge, arm_model, **rates)
        theta, joint_state = law.initial_state(), None
        if learning_s > 0:
            learning = scene.stack(scene.station_keeping(), law, backend).run(scene.state0, learning_s)
            theta, joint_state = np.asarray(learning.final_law_state), learning.final_joint_state
        done += 1
        ctx.progress(done, total, "uvms-adaptive")
        stack = scene.stack(scene.hierarchy(move, ctx.options["manipulability_gain"]), law, backend)
        log = stack.run(scene.state0, move + HOLD_S * scale, law_state=theta, joint_state=joint_state)
        runs[label] = log
        done += 1
        ctx.progress(done, total, "uvms-adaptive")
        p_err, o_err = ee_errors(log, trajectory)
        v_pos = np.linalg.norm(log.vehicle_error[:, :3], axis=1)
        v_ori = np.linalg.norm(log.vehicle_error[:, 3:], axis=1)
        summary_runs[label] = {
            "law": repr(law),
            "parameters": law.size,
            "vehicle_orientation_error_peak": float(v_ori.max()),
            "vehicle_orientation_error_rms": float(np.sqrt(np.mean(v_ori**2))),
            "vehicle_roll_pitch_error_peak": float(np.linalg.norm(log.vehicle_error[:, 3:5], axis=1).max()),
            "vehicle_yaw_error_peak": float(np.abs(log.vehicle_error[:, 5]).max()),
            "vehicle_position_error_peak_m": float(v_pos.max()),
            "ee_position_error_peak_m": float(p_err.max()),
            "ee_orientation_error_peak": float(o_err.max()),
            "control_moment_peak_Nm": float(np.linalg.norm(log.tau_c[:, 3:], axis=1).max()),
            "control_force_peak_N": float(np.linalg.norm(log.tau_c[:, :3], axis=1).max()),
            "thruster_saturated_samples": int(np.count_nonzero(log.thrusters_saturated)),
            "motor_saturated_samples": int(np.count_nonzero(log.motors_saturated)),
            "learned_vehicle_parameters": dict(zip(law.parameter_names[:9], theta[:9].round(4).tolist())),
            "real_time_factor_cpu": log.cpu_real_time_factor,
            "real_time_factor_wall": log.real_time_factor,
            "backend": log.backend,
        }
        errors[label] = (p_err, o_err)
    _figures(ctx, runs, errors)
    peak = {label: float(run["vehicle_orientation_error_peak"]) for label, run in summary_runs.items()}
    with_arm, without = peak["with arm knowledge"], peak["without arm knowledge"]
    modelled = peak["with arm knowledge, links from the model"]
    ratio = with_arm / without
    arm_mass = sum(inertia.mass for inertia in scene.robot.model.inertias[2:])
    share = 100 * arm_mass / (scene.vehicle.mass + arm_mass)
    return {
        "scene": (
            f"{scene.vehicle!r} + {scene.robot.arm.name} ({arm_mass:.2f} kg, {share:.1f}% of the dry weight), "
            "8 thrusters, torque-limited joint motors, joint PID"
        ),
        "durations_s": {"learning": learning_s, "move": move, "hold": HOLD_S * scale},
        "link_adaptation_rate_relative_to_vehicle": ctx.options["link_rate"],
        "vehicle_adaptation_rate_relative_to_tuning": ctx.options["vehicle_rate"],
        "manipulability_gain": ctx.options["manipulability_gain"],
        "ee_angle_rad": ctx.options["ee_angle"],
        "table": {
            "peak vehicle orientation error, with arm knowledge": with_arm,
            "peak vehicle orientation error, without arm knowledge": without,
            "ratio with / without": ratio,
            "reduction": f"{100 * (1 - ratio):.1f}% lower with arm knowledge",
            "peak vehicle orientation error, with arm knowledge, links from the model": modelled,
            "ratio (links from the model) / without": modelled / without,
            "thesis": "20% lower with arm knowledge (ratio 0.8), §3.3.2",
        },
        "runs": summary_runs,
        "estimated": [
            "vehicle: Girona 500 stands in for the thesis' ref. [17] vehicle (robots.girona500 docstring)",
            "arm: TRIDENT 7-DOF stand-in geometry, mass split, limits (robots.arms.trident_arm_7dof)",
            f"arm density {density:g} kg/m^3 (buoyancy), link drag from robots.dynamics.links",
            f"thruster layout (BlueROV2 Heavy geometry x3) and {THRUST_MAX:g} N per thruster",
            f"motor torque limits {MOTOR_LIMITS.tolist()} N m and armature {ARMATURE.tolist()} kg m^2",
        ],
    }


def _figures(
    ctx: RunContext, runs: dict[str, StackLog], errors: dict[str, tuple[np.ndarray, np.ndarray]]
) -> None:
    norm = np.linalg.norm
    panels = {
        "fig3_19_control.png": (
            "Fig. 3.19: control forces and moments",
            ("||control force|| [N]", "||control moment|| [N m]"),
            {
                label: (norm(log.tau_c[:, :3], axis=1), norm(log.tau_c[:, 3:], axis=1))
                for label, log in runs.items()
            },
        ),
        "fig3_20_vehicle_errors.png": (
            "Fig. 3.20: vehicle error norms",
            ("vehicle position error [m]", "vehicle orientation error ||eps~||"),
            {
                label: (norm(log.vehicle_error[:, :3], axis=1), norm(log.vehicle_error[:, 3:], axis=1))
                for label, log in runs.items()
            },
        ),
        "fig3_21_ee_errors.png": (
            "Fig. 3.21: end-effector error norms",
            ("EE position error [m]", "EE orientation error ||eps~||"),
            errors,
        ),
    }
    for name, (title, ylabels, series) in panels.items():
        fig, axes = new_figure(2, 1, size=(8, 6))
        for label, (top, bottom) in series.items():
            t = runs[label].t
            axes[0, 0].plot(t, top, label=label)
            axes[1, 0].plot(t, bottom, label=label)
        axes[0, 0].set_ylabel(ylabels[0])
        axes[1, 0].set_ylabel(ylabels[1])
        axes[1, 0].set_xlabel("t [s]")
        axes[0, 0].set_title(title)
        axes[0, 0].legend()
        save(fig, ctx.out_dir / name)


EXPERIMENT = Experiment(
    name="uvms-adaptive",
    description="§3.3.2: STPIK -> UVMS adaptive law (3.44, with/without arm knowledge) + joint PID -> coupled plant",
    run=run,
    options=(
        Option("time_scale", float, 1.0, "multiplies every phase duration (e.g. 0.05 for a smoke run)"),
        Option("backend", str, "compiled", "dynamic layer: compiled (C, cached) | vm | numpy"),
        Option("arm_density", float, ARM_DENSITY, "arm links' density [kg/m^3] (their weight in water)"),
        Option(
            "link_rate", float, 1.0, "links' adaptation rates relative to the vehicle's GB and F rates", 1e-12
        ),
        Option(
            "vehicle_rate", float, 1.0, "the vehicle's 9 adaptation rates relative to adaptive_law's", 1e-12
        ),
        Option("learning_s", float, LEARNING_S, "station-keeping learning phase [s] (0: none)", 0.0),
        Option("move_s", float, MOVE_S, "duration of the EE move [s] (trapezoidal profile)", 1.0),
        Option("ee_angle", float, EE_ROTATION[1], "EE rotation about the vertical over the move [rad]"),
        Option("manipulability_gain", float, 0.5, "gain of the manipulability task (0: task left out)", 0.0),
    ),
)
