"""``taskqp run dexrov-singularity``: the first experiment of thesis §4.4.5 (Fig. 4.26-4.28).

On the 6-DOF intervention arm preset, fixed base (the DexROV arm's table is unpublished): the
end-effector follows a circle in the y-z plane of the arm base at constant speed with a
constant orientation, and the circle takes the wrist through a singular configuration
(q5 -> 0: the wrist axes 4 and 6 line up; the minimum singular value of J drops to ~3e-3 on
the undamped path). Four variants:

- hierarchy ``pose``: end-effector pose alone (the thesis' run), or ``manipulability``:
  the manipulability minimum w >= w_m (Eq. 4.33-4.34) above the pose;
- damping: ``caccavale`` (singular-region DLS, Eq. 4.17) or ``baerlocher`` (norm-bounded by
  ``MAX_NORM``, Eq. 4.18-4.19).

As the thesis reports, the damping keeps the joint rates bounded at the price of an
orientation error near the singularity; the manipulability task keeps w above w_m, trading
the pose error where the circle asks for a singular wrist.
"""

from __future__ import annotations

import numpy as np

import robots
import taskqp
from experiments.plotting import new_figure, save
from robots.rotations import quaternion_error, rotation_to_quaternion
from taskqp.solvers.damping.strategies import make_damping
from taskqp.solvers.stpik.solver import THESIS_OPTIONS
from taskqp.tools.registry import Experiment, Option, RunContext
from taskqp.trajectories import Circle, PoseTrajectory
from tasks import EndEffectorPose, ManipulabilityLimit, Task

#: Start configuration [rad]: the wrist bent by q5 = 0.28 rad.
Q0 = np.array([0.0, 0.4, 0.6, 0.0, 0.28, 0.0])
RADIUS = 0.12  # [m]
PERIOD = 20.0  # [s] per turn
RAMP = 2.0  # [s]
GAIN = 2.0  # CLIK gain of the pose task [1/s]
#: Manipulability minimum w_m (start: w = 0.067) and the norm bound of the Baerlocher damping [rad/s].
MANIPULABILITY_MINIMUM = 0.03
MAX_NORM = 1.0
DAMPINGS = ("caccavale", "baerlocher")
HIERARCHIES = ("pose", "manipulability")


def _reference(robot: robots.UVMS) -> PoseTrajectory:
    p0, R0 = robot.frame_pose(robot.state(q=Q0))
    # starts at the start pose and goes up (-z) first, in the y-z plane of the arm base (= inertial here)
    circle = Circle(
        p0.copy() + np.array([0.0, 0.0, RADIUS]), RADIUS, PERIOD, u=(0, 0, -1.0), v=(0, 1.0, 0), ramp=RAMP
    )
    return PoseTrajectory(circle, rotation_to_quaternion(R0.copy()))


def _run_variant(robot, hierarchy_name: str, damping: str, duration: float, dt: float, ctx, label: str):
    reference = _reference(robot)
    pose = EndEffectorPose(robot, reference, gain=GAIN, name="ee_pose")
    levels: list[Task] = [pose]
    if hierarchy_name == "manipulability":
        levels.insert(0, ManipulabilityLimit(robot, MANIPULABILITY_MINIMUM, name="manipulability"))
    solver = taskqp.STPIK(
        taskqp.Hierarchy(levels), damping=make_damping(damping), max_norm=MAX_NORM, **THESIS_OPTIONS
    )
    log = taskqp.simulate(solver, robot.state(q=Q0), duration, dt=dt, progress=ctx.progress, label=label)
    position_error, orientation_error, w, s_min = (np.zeros(len(log.t)) for _ in range(4))
    for k, (t, q) in enumerate(zip(log.t, log.q)):
        state = robot.state(q=q)
        p, R = robot.frame_pose(state)
        desired, _ = reference(t)
        position_error[k] = np.linalg.norm(desired[:3] - p)
        orientation_error[k] = np.linalg.norm(quaternion_error(desired[3:], rotation_to_quaternion(R)))
        w[k] = robot.manipulability(state)
        s_min[k] = np.linalg.svd(robot.arm_jacobian(state), compute_uv=False)[-1]
    rates = np.abs(log.zeta)
    summary = {
        "min_manipulability": float(w.min()),
        "min_singular_value": float(s_min.min()),
        "peak_joint_rate_rad_s": float(rates.max()),
        "peak_joint_rate_norm_rad_s": float(np.linalg.norm(log.zeta, axis=1).max()),
        "max_position_error_m": float(position_error.max()),
        "rms_position_error_m": float(np.sqrt(np.mean(position_error**2))),
        "max_quaternion_error": float(orientation_error.max()),
        "rms_quaternion_error": float(np.sqrt(np.mean(orientation_error**2))),
        "q5_range_rad": [float(log.q[:, 4].min()), float(log.q[:, 4].max())],
    }
    series = {"t": log.t, "q": log.q, "w": w, "s_min": s_min, "pos": position_error, "ori": orientation_error}
    return summary, series


def _figures(series: dict, ctx: RunContext) -> None:
    out = ctx.out_dir
    fig, axes = new_figure(2, 1, size=(8, 6))
    for label, s in series.items():
        axes[0, 0].plot(s["t"], s["s_min"], label=label)
        axes[1, 0].plot(s["t"], s["w"], label=label)
    axes[0, 0].set_yscale("log")
    axes[0, 0].set_ylabel("min singular value of J")
    axes[1, 0].axhline(MANIPULABILITY_MINIMUM, color="tab:red", linestyle="--", linewidth=1, label="w_m")
    axes[1, 0].set_ylabel("manipulability w")
    axes[1, 0].set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    axes[0, 0].set_title("dexrov-singularity: minimum singular value (Fig. 4.26) and manipulability")
    save(fig, out / "singular_values.png")
    fig, axes = new_figure(2, 1, size=(8, 6))
    for label, s in series.items():
        axes[0, 0].plot(s["t"], s["pos"] * 1e3, label=label)
        axes[1, 0].plot(s["t"], s["ori"], label=label)
    axes[0, 0].set_ylabel("position error [mm]")
    axes[1, 0].set_ylabel("quaternion error")
    axes[1, 0].set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=7)
    axes[0, 0].set_title("position and orientation error (Fig. 4.27)")
    save(fig, out / "errors.png")
    fig, axes = new_figure(len(series), 1, size=(8, 2.0 * len(series) + 0.6))
    for ax, (label, s) in zip(axes[:, 0], series.items()):
        for j in range(s["q"].shape[1]):
            ax.plot(s["t"], s["q"][:, j], label=f"q{j + 1}")
        ax.set_ylabel(f"{label}\n[rad]", fontsize=7)
    axes[0, 0].legend(ncol=6, fontsize=7)
    axes[0, 0].set_title("joint positions (Fig. 4.28)")
    axes[-1, 0].set_xlabel("t [s]")
    save(fig, out / "joints.png")


def run(ctx: RunContext) -> dict:
    duration, dt = ctx.options["duration"], ctx.options["dt"]
    robot = robots.UVMS.fixed_base(robots.arms.intervention_6dof())
    results, series = {}, {}
    for hierarchy_name in HIERARCHIES:
        for damping in DAMPINGS:
            label = f"{hierarchy_name}_{damping}"
            results[label], series[label] = _run_variant(
                robot, hierarchy_name, damping, duration, dt, ctx, label
            )
    _figures(series, ctx)
    return {
        "arm": "intervention_6dof, fixed base (robots.arms; stands in for the DexROV arm)",
        "trajectory": {
            "radius_m": RADIUS,
            "period_s": PERIOD,
            "plane": "y-z of the arm base",
            "start_q_rad": Q0,
        },
        "manipulability_minimum": MANIPULABILITY_MINIMUM,
        "baerlocher_max_norm_rad_s": MAX_NORM,
        "variants": results,
    }


EXPERIMENT = Experiment(
    name="dexrov-singularity",
    description="Thesis §4.4.5 exp. 1: EE circle through a wrist singularity, with/without manipulability, two DLS",
    run=run,
    options=(
        Option("duration", float, 22.0, "simulated time per variant [s] (one turn: 21 s)"),
        Option("dt", float, 0.01, "sampling time [s]"),
    ),
)
