"""``taskqp run valve-turning``: the DexROV "turn the valve" runs of thesis §4.4.6 (Fig. 4.33-4.42).

The 6-DOF intervention arm preset (robots.arms; the DexROV arm's table is unpublished) on a
vehicle holding station in front of the mock-up panel; the loop of
:mod:`taskqp.interaction.dexrov`: admittance filter -> STPIK (joint limits, buoyancy-foam and
panel walls, manipulability (off while grasping and turning), station keeping, EE pose) ->
kinematic robot -> compliant contact with the panel and the valve handle -> wrist sensor.
The valve is turned 90° clockwise and back, as in the trials, on a timeline compressed from
the thesis' ~300 s to 64 s (``--time-scale`` stretches it).

- **known**: the valve pose known exactly (Experiment 1: no unexpected collision);
- **misestimated**: the panel estimated ``offset`` too deep (2-3 cm along the normal, up to
  1 cm sideways, 3-5° about the valve axis, up to 1.5° of tilt; drawn from ``--seed``; the normal
  offset always points into the panel, the case of Fig. 4.38): the gripper meets the panel
  and the handle unexpectedly and the admittance filter yields;
- each again without the admittance filter (x_d = x_r): the peak force shows why it is there.
"""

from __future__ import annotations

import numpy as np

import robots
from experiments.plotting import new_figure, save
from robots.rotations import quaternion_error, quaternion_to_rotation, rotation_to_rpy
from robots.uvms import mount_from
from taskqp.errors import TaskqpError
from taskqp.interaction import (
    PHASES,
    AdmittanceFilter,
    InteractionLog,
    ManipulationLoop,
    Panel,
    ValveTurningSchedule,
    WrenchSensor,
    dexrov_hierarchy,
)
from taskqp.tools.registry import Experiment, Option, RunContext
from tasks import JointLimit

#: Arm base in the vehicle body frame: under the vehicle, on its starboard side, z0 up [m, rad].
MOUNT = ((0.9, 0.3, 0.6), (np.pi, 0.0, 0.0))
#: The vehicle's station: it holds this pose (NED, identity attitude).
STATION = (np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]))
#: Rest configuration of the arm [rad].
Q_REST = np.array([0.0, -0.3, 0.3, 0.0, 1.0, 0.0])
#: The real panel: valve centre [m], outward normal (towards the vehicle), handle direction at 0.
PANEL = ((1.77, 0.3, 1.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
TURN_DEG = 90.0
#: Admittance filter (Eq. 4.40), filter frame = the estimated grasp frame (z along the valve axis):
#: translation mass [kg], damping [N s/m], stiffness [N/m]; rotation [kg m^2], [N m s/rad], [N m].
ADMITTANCE = {
    "mass": [20.0, 20.0, 20.0, 0.5, 0.5, 0.5],
    "damping": [300.0, 300.0, 300.0, 6.0, 6.0, 6.0],
    "stiffness": [300.0, 300.0, 300.0, 20.0, 20.0, 20.0],
}
#: Wrist sensor noise (sigma force [N], torque [N m]).
SENSOR_NOISE = (0.1, 0.01)
#: Run (1) must turn the valve by the requested angle within this tolerance [deg].
VALVE_TOLERANCE_DEG = 3.0


def robot_model() -> robots.UVMS:
    return robots.UVMS(robots.arms.intervention_6dof(), mount=mount_from(*MOUNT))


def misestimate(panel: Panel, seed: int) -> tuple[Panel, dict]:
    """The panel as a poor-visibility estimate sees it (module doc), and the offsets drawn."""
    rng = np.random.default_rng(seed)
    depth = rng.uniform(0.02, 0.03)
    lateral = rng.uniform(-0.01, 0.01, size=2)
    yaw = np.deg2rad(rng.uniform(3.0, 5.0)) * rng.choice([-1.0, 1.0])
    tilt = np.deg2rad(rng.uniform(-1.5, 1.5, size=2))
    translation = -depth * panel.normal + lateral[0] * panel.u0 + lateral[1] * panel.v0
    offsets = {
        "depth_into_panel_m": depth,
        "lateral_m": lateral,
        "about_valve_axis_deg": np.rad2deg(yaw),
        "tilt_deg": np.rad2deg(tilt),
    }
    return panel.offset(translation, yaw, tilt), offsets


def _margins(log: InteractionLog, hierarchy) -> dict:
    sim = log.kinematics()
    joints = {}
    for task in hierarchy.tasks():
        if isinstance(task, JointLimit):
            values = sim.values[task.name][:, 0]
            th = task.thresholds
            to_safety = np.minimum(values - th.lower_safety, th.upper_safety - values)
            to_physical = np.minimum(values - th.lower_physical, th.upper_physical - values)
            joints[task.name] = {
                "min_to_safety_rad": float(to_safety.min()),
                "min_to_physical_rad": float(max(to_physical.min(), 0.0)),
            }
    walls = {}
    for name in ("foam_wall", "panel_wall"):
        task = hierarchy.task(name)
        values = sim.values[name][:, 0]
        walls[name] = {
            "min_distance_m": float(values.min()),
            "min_to_safety_m": float(values.min() - task.thresholds.lower_safety),
            "min_to_physical_m": float(max(values.min() - task.thresholds.lower_physical, 0.0)),
            "active_fraction": float(np.mean(sim.active[name] != 0)),
        }
    return {
        "joint_limits": joints,
        "min_joint_margin_to_safety_rad": min(j["min_to_safety_rad"] for j in joints.values()),
        "min_joint_margin_to_physical_rad": min(j["min_to_physical_rad"] for j in joints.values()),
        "walls": walls,
        "manipulability_min": float(np.nanmin(sim.values["manipulability"])),
        "manipulability_enabled_fraction_per_phase": {
            phase: float(np.mean(log.manipulability_enabled[log.phase == i]))
            for i, phase in enumerate(PHASES)
        },
    }


def _valve_summary(log: InteractionLog, schedule: ValveTurningSchedule, requested_angle: float) -> dict:
    start = log.valve_angle[int(round(schedule.window("turn_clockwise")[0] / (log.t[1] - log.t[0])))]
    reached = float(log.valve_angle.min())
    return {
        "requested_turn_deg": TURN_DEG,
        "angle_at_rotation_start_deg": float(np.rad2deg(start)),
        "reached_angle_deg": float(np.rad2deg(reached)),
        "requested_angle_deg": float(np.rad2deg(requested_angle)),
        "turned_deg": float(np.rad2deg(start - reached)),
        "reached_minus_requested_deg": float(np.rad2deg(reached - requested_angle)),
        "final_angle_deg": float(np.rad2deg(log.valve_angle[-1])),
    }


def _wrench_summary(log: InteractionLog) -> dict:
    force = np.linalg.norm(log.reading[:, :3], axis=1)
    torque = np.linalg.norm(log.reading[:, 3:], axis=1)
    per_phase = {
        phase: {
            "peak_force_N": float(force[log.phase == i].max()),
            "peak_torque_Nm": float(torque[log.phase == i].max()),
        }
        for i, phase in enumerate(PHASES)
    }
    return {
        "peak_force_N": float(force.max()),
        "peak_torque_Nm": float(torque.max()),
        "per_phase": per_phase,
        "max_panel_penetration_m": float(max(log.panel_penetration.max(), 0.0)),
        "max_handle_penetration_m": float(max(log.handle_penetration.max(), 0.0)),
    }


def _tracking(log: InteractionLog) -> dict:
    position = np.linalg.norm(log.desired[:, :3] - log.actual[:, :3], axis=1)
    orientation = np.array(
        [np.linalg.norm(quaternion_error(d, a)) for d, a in zip(log.desired[:, 3:], log.actual[:, 3:])]
    )
    compliance = np.linalg.norm(log.desired[:, :3] - log.requested[:, :3], axis=1)
    return {
        "max_position_error_m": float(position.max()),
        "max_quaternion_error": float(orientation.max()),
        "max_desired_minus_requested_m": float(compliance.max()),
    }


def _rotating_deviation(log: InteractionLog, schedule: ValveTurningSchedule, R_IF: np.ndarray) -> dict:
    """|x_d - x_r| per axis of the filter frame (z = the valve axis) while rotating [m, rad]: the
    largest over the phase, and over its part after the clockwise turn (by then the deviation about
    the valve axis left over from the compliant grasp has returned to zero: K_f stops feeding it)."""
    mask = log.phase == PHASES.index("rotating")
    after = mask & (log.t >= schedule.window("hold")[0])
    position = np.abs((log.desired[:, :3] - log.requested[:, :3]) @ R_IF)
    rotation = np.abs(
        np.array(
            [
                R_IF.T @ (2.0 * quaternion_error(d, r))
                for d, r in zip(log.desired[:, 3:], log.requested[:, 3:])
            ]
        )
    )
    return {
        "position_m": position[mask].max(axis=0),
        "rotation_rad": rotation[mask].max(axis=0),
        "position_after_turn_m": position[after].max(axis=0),
        "rotation_after_turn_rad": rotation[after].max(axis=0),
    }


def _rpy(quaternions: np.ndarray, R_ref: np.ndarray) -> np.ndarray:
    """Roll-pitch-yaw of each orientation relative to ``R_ref`` (the grasp frame: the valve turn is
    a yaw, far from the pitch = +-90° gimbal lock that inertial angles hit here)."""
    return np.unwrap(
        np.array([rotation_to_rpy(R_ref.T @ quaternion_to_rotation(q)) for q in quaternions]), axis=0
    )


def _shade_phases(ax, log: InteractionLog) -> None:
    colours = {1: "tab:orange", 2: "tab:green"}
    for index, colour in colours.items():
        mask = log.phase == index
        if np.any(mask):
            ax.fill_between(
                log.t, 0, 1, where=mask, transform=ax.get_xaxis_transform(), color=colour, alpha=0.08
            )


def _figures(
    log: InteractionLog, hierarchy, R_ref: np.ndarray, label: str, ctx: RunContext, full: bool
) -> None:
    out, t = ctx.out_dir, log.t
    fig, axes = new_figure(3, 1, size=(8, 7))
    for i, axis in enumerate("xyz"):
        axes[0, 0].plot(t, log.reading[:, i], label=f"f_{axis}")
        axes[1, 0].plot(t, log.reading[:, 3 + i], label=f"tau_{axis}")
    axes[2, 0].plot(t, np.rad2deg(log.valve_angle), color="tab:purple")
    axes[0, 0].set_ylabel("force [N] (sensor frame)")
    axes[1, 0].set_ylabel("torque [N m]")
    axes[2, 0].set_ylabel("valve angle [deg]")
    axes[2, 0].set_xlabel("t [s]")
    for ax in axes[:, 0]:
        _shade_phases(ax, log)
    axes[0, 0].legend(ncol=3, fontsize=7)
    axes[1, 0].legend(ncol=3, fontsize=7)
    axes[0, 0].set_title(
        f"{label}: measured wrench, valve angle (Fig. 4.33/4.38); grasp orange, rotating green"
    )
    save(fig, out / f"{label}_wrench.png")
    if not full:
        return
    for first, second, name, title in (
        (
            log.requested,
            log.desired,
            "requested_desired",
            "requested (blue) vs desired (red), Fig. 4.34/4.39",
        ),
        (log.desired, log.actual, "desired_actual", "desired (blue) vs actual (red), Fig. 4.35/4.40"),
    ):
        fig, axes = new_figure(3, 2, size=(10, 7))
        rpy_a, rpy_b = _rpy(first[:, 3:], R_ref), _rpy(second[:, 3:], R_ref)
        for i, axis in enumerate("xyz"):
            axes[i, 0].plot(t, first[:, i], color="tab:blue")
            axes[i, 0].plot(t, second[:, i], color="tab:red", linestyle="--")
            axes[i, 0].set_ylabel(f"{axis} [m]")
            axes[i, 1].plot(t, np.rad2deg(rpy_a[:, i]), color="tab:blue")
            axes[i, 1].plot(t, np.rad2deg(rpy_b[:, i]), color="tab:red", linestyle="--")
            axes[i, 1].set_ylabel(f"{('roll', 'pitch', 'yaw')[i]} in grasp frame [deg]", fontsize=8)
        axes[2, 0].set_xlabel("t [s]")
        axes[2, 1].set_xlabel("t [s]")
        axes[0, 0].set_title(f"{label}: {title}")
        save(fig, out / f"{label}_{name}.png")
    fig, axes = new_figure(2, 1, size=(8, 5))
    axes[0, 0].plot(t, np.linalg.norm(log.desired[:, :3] - log.actual[:, :3], axis=1) * 1e3)
    axes[0, 0].set_ylabel("position error [mm]")
    axes[1, 0].plot(
        t, [np.linalg.norm(quaternion_error(d, a)) for d, a in zip(log.desired[:, 3:], log.actual[:, 3:])]
    )
    axes[1, 0].set_ylabel("quaternion error")
    axes[1, 0].set_xlabel("t [s]")
    axes[0, 0].set_title(f"{label}: desired vs actual, Fig. 4.36/4.41")
    save(fig, out / f"{label}_errors.png")
    joints = [task for task in hierarchy.tasks() if isinstance(task, JointLimit)]
    fig, axes = new_figure(len(joints), 1, size=(8, 1.6 * len(joints) + 0.8))
    for ax, task in zip(axes[:, 0], joints):
        ax.plot(t, log.kinematics().values[task.name][:, 0], color="tab:blue")
        for value in (task.thresholds.lower_safety, task.thresholds.upper_safety):
            ax.axhline(value, color="tab:red", linestyle="--", linewidth=1)
        ax.set_ylabel(f"q{task.joint + 1} [rad]", fontsize=8)
    axes[0, 0].set_title(f"{label}: joint positions (blue) and safety thresholds (red), Fig. 4.37/4.42")
    axes[-1, 0].set_xlabel("t [s]")
    save(fig, out / f"{label}_joints.png")


def run_case(
    estimate: Panel, *, admittance: bool, time_scale: float, dt: float, seed: int, ctx=None, label="run"
):
    """One run: returns (summary, log, hierarchy)."""
    robot = robot_model()
    panel = Panel(*PANEL)
    state = robot.state(q=Q_REST)
    p_rest, R_rest = robot.frame_pose(state)
    rest = (p_rest.copy(), R_rest.copy())
    hierarchy = dexrov_hierarchy(robot, estimate, STATION)
    schedule = ValveTurningSchedule(estimate, rest, turn=np.deg2rad(TURN_DEG), time_scale=time_scale)
    filt = AdmittanceFilter(**ADMITTANCE, dt=dt, R_IF=estimate.grasp_pose()[1]) if admittance else None
    sensor = WrenchSensor(noise=SENSOR_NOISE, seed=seed)
    loop = ManipulationLoop(robot, hierarchy, panel, schedule, admittance=filt, sensor=sensor, dt=dt)
    progress = ctx.progress if ctx is not None else None
    log = loop.run(state, progress=progress, label=label)
    # the requested gripper yaw in the real valve's angle: the estimate's zero plus the turn
    yaw_offset = np.arctan2(estimate.u0 @ panel.v0, estimate.u0 @ panel.u0)
    summary = {
        "admittance": admittance,
        "valve": _valve_summary(log, schedule, yaw_offset - np.deg2rad(TURN_DEG)),
        "wrench": _wrench_summary(log),
        "margins": _margins(log, hierarchy),
        "tracking": _tracking(log),
        "rotating_phase_desired_minus_requested": _rotating_deviation(log, schedule, estimate.grasp_pose()[1])
        if admittance
        else None,
        "duration_s": schedule.duration,
    }
    return summary, log, hierarchy


def run(ctx: RunContext) -> dict:
    opts = ctx.options
    panel = Panel(*PANEL)
    wrong, offsets = misestimate(panel, opts["seed"])
    cases = {
        "known": (panel, True),
        "misestimated": (wrong, True),
        "known_no_admittance": (panel, False),
        "misestimated_no_admittance": (wrong, False),
    }
    chosen = [c.strip() for c in opts["cases"].split(",")] if opts["cases"] != "all" else list(cases)
    unknown = sorted(set(chosen) - set(cases))
    if unknown:
        raise TaskqpError(
            f"--cases: unknown {', '.join(unknown)}; valid: all or a comma list of {', '.join(cases)}"
        )
    results = {}
    for label in chosen:
        estimate, admittance = cases[label]
        summary, log, hierarchy = run_case(
            estimate,
            admittance=admittance,
            time_scale=opts["time_scale"],
            dt=opts["dt"],
            seed=opts["seed"],
            ctx=ctx,
            label=label,
        )
        _figures(log, hierarchy, estimate.grasp_pose()[1], label, ctx, full=admittance)
        results[label] = summary
    known = results["known"]["valve"] if "known" in results else None
    ratio = (
        results["misestimated_no_admittance"]["wrench"]["peak_force_N"]
        / results["misestimated"]["wrench"]["peak_force_N"]
        if {"misestimated", "misestimated_no_admittance"} <= set(results)
        else None
    )
    table = [
        {
            "run": label,
            "valve_reached_deg": r["valve"]["reached_angle_deg"],
            "valve_requested_deg": r["valve"]["requested_angle_deg"],
            "turned_deg": r["valve"]["turned_deg"],
            "peak_force_N": r["wrench"]["peak_force_N"],
            "peak_torque_Nm": r["wrench"]["peak_torque_Nm"],
            "min_joint_margin_to_safety_rad": r["margins"]["min_joint_margin_to_safety_rad"],
            "min_joint_margin_to_physical_rad": r["margins"]["min_joint_margin_to_physical_rad"],
            "foam_wall_margin_m": r["margins"]["walls"]["foam_wall"]["min_to_safety_m"],
            "panel_wall_margin_m": r["margins"]["walls"]["panel_wall"]["min_to_safety_m"],
            "max_panel_penetration_m": r["wrench"]["max_panel_penetration_m"],
        }
        for label, r in results.items()
    ]
    return {
        "arm": "intervention_6dof on a vehicle holding station (robots.arms; stands in for the DexROV arm)",
        "timeline_s": next(iter(results.values()))["duration_s"],
        "misestimate": offsets,
        "admittance": ADMITTANCE,
        "valve_tolerance_deg": VALVE_TOLERANCE_DEG,
        "known_valve_within_tolerance": (
            None if known is None else bool(abs(known["reached_minus_requested_deg"]) <= VALVE_TOLERANCE_DEG)
        ),
        "table": table,
        "runs": results,
        "misestimated_peak_force_ratio_without_over_with_admittance": ratio,
    }


EXPERIMENT = Experiment(
    name="valve-turning",
    description="Thesis §4.4.6: DexROV turn-the-valve, valve pose known / mis-estimated, with and without admittance",
    run=run,
    options=(
        Option("time_scale", float, 1.0, "stretch of the 64 s timeline (0.25: a 16 s run)"),
        Option("dt", float, 0.01, "sampling time [s]"),
        Option("seed", int, 4, "seed of the pose mis-estimate and of the sensor noise"),
        Option("cases", str, "all", "comma list of runs: known, misestimated, known_no_admittance, ..."),
    ),
)
