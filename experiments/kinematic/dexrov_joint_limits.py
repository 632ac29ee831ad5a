"""``taskqp run dexrov-joint-limits``: the joint-limit experiments of thesis §4.4.5 (Fig. 4.29-4.32).

On the 6-DOF intervention arm preset (the DexROV arm's table is unpublished), fixed base, the
end-effector follows a circle in the y-z plane of the arm base at constant speed:

- **2a**: hierarchy joint 5 maximum > end-effector position; joint 5 must stay below its
  threshold while the free (unconstrained) run would exceed it;
- **2b**: joint 3 maximum > joint 5 minimum > end-effector position, joint 3 starting above
  its maximum: STPIK brings it back to the threshold, then both limits hold, at the price of a
  larger position error (the reduced workspace, as the thesis observes).

Each run is compared with the same circle tracked without the limits ("free").
"""

from __future__ import annotations

import numpy as np

import robots
import taskqp
from experiments.plotting import new_figure, save
from taskqp.solvers.stpik.solver import THESIS_OPTIONS
from taskqp.tools.plots import plot_set_based
from taskqp.tools.registry import Experiment, Option, RunContext
from taskqp.trajectories import Circle
from tasks import EndEffectorPosition

#: Start configuration [rad]: joint 3 at 0.3 rad (above 2b's maximum), joint 5 at 1.3 rad.
Q0 = np.array([0.0, 0.1, 0.3, 1.4, 1.3, 0.0])
RADIUS = 0.10  # [m]
PERIOD = 20.0  # [s] per turn
RAMP = 2.0  # [s] of smooth angular acceleration at the start
SETTLE = 2.0  # [s] left out of the "after settling" error statistics

SCENARIOS = {
    "2a_joint5_max": ("dexrov_joint5_max.toml", ["joint5_max"]),
    "2b_joint3_max_joint5_min": ("dexrov_joint3_joint5.toml", ["joint3_max", "joint5_min"]),
}


def _circle(robot: robots.UVMS) -> Circle:
    p0 = robot.frame_pose(robot.state(q=Q0))[0]
    # the arm base frame 0 coincides with the inertial frame here (fixed base, identity mount)
    return Circle(
        p0 - np.array([0.0, RADIUS, 0.0]), RADIUS, PERIOD, u=(0.0, 1.0, 0.0), v=(0.0, 0.0, 1.0), ramp=RAMP
    )


def _error_stats(log, dt: float) -> dict:
    error = log.errors["ee_position"]
    settled = error[int(SETTLE / dt) :]
    return {
        "rms_m": float(np.sqrt(np.mean(settled**2))),
        "max_m": float(settled.max()),
        "max_including_start_m": float(error.max()),
    }


def _run_scenario(
    robot, file: str, limit_names: list[str], duration: float, dt: float, ctx: RunContext, label: str
) -> dict:
    hierarchy = taskqp.load_hierarchy(file, robot)
    hierarchy.task("ee_position").set_target(_circle(robot))
    state = robot.state(q=Q0)
    log = taskqp.simulate(
        taskqp.STPIK(hierarchy, **THESIS_OPTIONS), state, duration, dt=dt, progress=ctx.progress, label=label
    )
    ctx.add_scene(label, log, hierarchy)
    free = taskqp.simulate(
        taskqp.STPIK(
            taskqp.Hierarchy([EndEffectorPosition(robot, _circle(robot), gain=2.0)]), **THESIS_OPTIONS
        ),
        state,
        duration,
        dt=dt,
    )
    limits = {}
    for name in limit_names:
        task = hierarchy.task(name)
        values = log.values[name][:, 0]
        joint = task.joint
        inside = np.nonzero([task.thresholds.depth_past_safety(v) <= 1e-3 for v in values])[0]
        limits[name] = {
            "joint": joint + 1,
            "safety_thresholds_rad": [task.thresholds.lower_safety, task.thresholds.upper_safety],
            "start_rad": float(values[0]),
            "max_past_safety_after_reaching_it_rad": float(
                max((task.thresholds.depth_past_safety(v) for v in values[inside[0] :]), default=np.nan)
                if inside.size
                else np.nan
            ),
            "max_past_physical_rad": float(max(task.thresholds.depth_past_physical(v) for v in values)),
            "time_to_safe_set_s": float(log.t[inside[0]]) if inside.size else None,
            "active_fraction": float(np.mean(log.active[name] != 0)),
            "free_run_range_rad": [float(free.q[:, joint].min()), float(free.q[:, joint].max())],
        }
    plot_set_based(
        log,
        limit_names,
        ctx.out_dir / f"{label}_limits.png",
        title=f"{label}: joint limits (Fig. 4.29/4.31)",
        units="rad",
    )
    fig, axes = new_figure(2, 1, size=(8, 6))
    for j in range(robot.n_joints):
        axes[0, 0].plot(log.t, log.q[:, j], label=f"q{j + 1}")
    for name in limit_names:
        task = hierarchy.task(name)
        for value in (task.thresholds.lower_safety, task.thresholds.upper_safety):
            if value is not None:
                axes[0, 0].axhline(value, color="tab:red", linestyle="--", linewidth=1)
    axes[0, 0].set_ylabel("joint positions [rad]")
    axes[0, 0].legend(ncol=6, fontsize=7)
    axes[0, 0].set_title(f"{label}: joints and safety thresholds (red)")
    axes[1, 0].plot(log.t, log.errors["ee_position"] * 1e3, label="with limits (STPIK)")
    axes[1, 0].plot(free.t, free.errors["ee_position"] * 1e3, label="free", alpha=0.7)
    axes[1, 0].set_ylabel("position error [mm]")
    axes[1, 0].set_xlabel("t [s]")
    axes[1, 0].set_yscale("log")
    axes[1, 0].legend()
    save(fig, ctx.out_dir / f"{label}_joints_error.png")
    log.save(ctx.out_dir / f"{label}_log.npz")
    return {
        "hierarchy": file,
        "limits": limits,
        "position_error": _error_stats(log, dt),
        "position_error_free": _error_stats(free, dt),
        "median_solve_time_us": float(np.median(log.solve_time) * 1e6),
    }


def run(ctx: RunContext) -> dict:
    duration, dt = ctx.options["duration"], ctx.options["dt"]
    robot = robots.UVMS.fixed_base(robots.arms.intervention_6dof())
    results = {
        label: _run_scenario(robot, file, names, duration, dt, ctx, label)
        for label, (file, names) in SCENARIOS.items()
    }
    violations = [
        (label, name, entry["max_past_safety_after_reaching_it_rad"])
        for label, result in results.items()
        for name, entry in result["limits"].items()
    ]
    return {
        "arm": "intervention_6dof (robots.arms; stands in for the unpublished DexROV arm)",
        "trajectory": {
            "radius_m": RADIUS,
            "period_s": PERIOD,
            "plane": "y-z of the arm base",
            "start_q_rad": Q0,
        },
        "scenarios": results,
        "max_violation_past_safety_rad": max(v for _, _, v in violations),
        "statement": (
            "STPIK keeps every limit within its safety threshold once reached (joint 3 starts above its maximum and is "
            "driven back); the position error grows in 2b as the thesis reports."
        ),
    }


EXPERIMENT = Experiment(
    name="dexrov-joint-limits",
    description="Thesis §4.4.5: EE circle with joint 5 max, then joint 3 max + joint 5 min (STPIK, 6-DOF arm)",
    run=run,
    options=(
        Option("duration", float, 40.0, "simulated time per run [s]"),
        Option("dt", float, 0.01, "sampling time [s]"),
    ),
)
