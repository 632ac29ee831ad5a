"""``taskqp run compare-solvers``: STPIK (fast and exhaustive), HQP on every backend and mink's
weighted QP on a seeded campaign of random scenes (experiments.kinematic.solver_scenes), in closed loop
on the kinematic model (taskqp.simulate).

Per solver: success rate (end-effector within SUCCESS_POSITION_TOL and SUCCESS_ANGLE_TOL at
the end; over all scenes and over the reachable ones), final errors, the largest depth past a
safety threshold and past a physical threshold over all set-based tasks and steps after the
first (a scene that starts outside a limit contributes its initial depth to every solver, so
the growth of each task's depth beyond its start is reported too, "deepened"),
steps to converge (from when the end-effector stays within tolerance), time per step (median,
p95, p99; each solver's own ``report.time_s``), and runs that raised (e.g. mink's QP is
infeasible when a joint starts outside its limits). Writes summary.json, a time-per-step box
plot and a violation histogram, prints the table.

``--solvers a,b,c`` picks the solvers by their registered names (:func:`taskqp.make_solver`,
entry-point group ``taskqp.solvers``: a solver another package registers can be compared too);
the default is :data:`SOLVERS`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from experiments.kinematic.solver_scenes import (
    DEFAULT_ARM,
    build_hierarchy,
    make_robot,
    make_scene,
    start_state,
)
from experiments.plotting import new_figure, save
from robots.rotations import quaternion_to_rotation
from taskqp import make_solver, simulate, solver_names
from taskqp.errors import TaskqpError
from taskqp.solvers.hqp.backends import BACKENDS
from taskqp.tools.campaign import run_campaign
from taskqp.tools.cli import format_table
from taskqp.tools.registry import Experiment, Option, RunContext
from tasks.end_effector import rotation_vector

SOLVERS = ("stpik-fast", "stpik-exhaustive", "stpik-sns", *(f"hqp-{b}" for b in BACKENDS), "mink", "pink")
SUCCESS_POSITION_TOL = 0.01  # [m]
SUCCESS_ANGLE_TOL = 0.05  # [rad]
#: Bin edges of the violation histogram (depth past safety, rad or m); 0 gets its own bin.
VIOLATION_BINS = (0.0, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1, np.inf)


def parse_solvers(text: str) -> tuple[str, ...]:
    """The ``--solvers`` option: comma-separated registered names (empty: :data:`SOLVERS`).

    Args:
        text: e.g. "stpik-fast,hqp-proxqp".

    Returns:
        The names, in the order given.

    Raises:
        TaskqpError: an unknown or repeated name (the message lists the registered ones).
    """
    if not text.strip():
        return SOLVERS
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    valid = solver_names()
    unknown = [n for n in names if n not in valid]
    if unknown or len(set(names)) != len(names):
        raise TaskqpError(
            f"--solvers {text!r}: unknown or repeated names {unknown or names}; registered: {', '.join(valid)}"
        )
    return names


def _pose_errors(hierarchy, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] and angle [rad] errors of logged EE pose values [p, rotation vector]."""
    desired, _ = hierarchy.task("ee_pose").reference(0.0)
    R_target = quaternion_to_rotation(desired[3:])
    position = np.linalg.norm(values[:, :3] - desired[:3], axis=1)
    angle = np.array([np.linalg.norm(pin.log3(pin.exp3(w) @ R_target.T)) for w in values[:, 3:]])
    return position, angle


def _depths(log) -> dict[str, float]:
    """Largest depth past a safety / physical threshold over set-based tasks and steps >= 1,
    and the largest growth of the safety depth beyond each task's depth at the start."""
    out = {"safety": 0.0, "physical": 0.0, "safety_growth": 0.0}
    for name, th in log.thresholds.items():
        v = log.values[name][:, 0]
        for kind in ("safety", "physical"):
            depth = np.zeros_like(v)
            if f"upper_{kind}" in th:
                depth = np.maximum(depth, v - th[f"upper_{kind}"])
            if f"lower_{kind}" in th:
                depth = np.maximum(depth, th[f"lower_{kind}"] - v)
            out[kind] = max(out[kind], float(depth[1:].max(initial=0.0)))
            if kind == "safety":
                out["safety_growth"] = max(
                    out["safety_growth"], float((depth[1:] - depth[0]).max(initial=0.0))
                )
    return out


@dataclass(frozen=True)
class SceneJob:
    """What a worker needs to run one scene (picklable)."""

    index: int
    seed: int
    duration: float
    dt: float
    solvers: tuple[str, ...]
    arm: str = DEFAULT_ARM


def run_scene(job: SceneJob) -> dict:
    """One scene with every solver: {"scene": ..., "runs": {solver: metrics}}."""
    duration, dt, solvers = job.duration, job.dt, job.solvers
    scene = make_scene(job.index, job.seed, job.arm)
    robot = make_robot(scene.robot, scene.arm)
    runs = {}
    for name in solvers:
        hierarchy = build_hierarchy(scene, robot)
        try:
            log = simulate(make_solver(name, hierarchy, dt=dt), start_state(scene, robot), duration, dt=dt)
        except TaskqpError as err:
            runs[name] = {"failed": str(err).splitlines()[0]}
            continue
        p, R = robot.frame_pose(log.final_state)
        values = np.vstack((log.values["ee_pose"], np.concatenate((p, rotation_vector(R)))[None, :]))
        position, angle = _pose_errors(hierarchy, values)
        within = (position <= SUCCESS_POSITION_TOL) & (angle <= SUCCESS_ANGLE_TOL)
        outside = np.flatnonzero(~within)
        converged_at = None if not within[-1] else int(outside[-1] + 1 if outside.size else 0)
        depths = _depths(log)
        runs[name] = {
            "success": bool(within[-1]),
            "final_position_error_m": float(position[-1]),
            "final_angle_error_rad": float(angle[-1]),
            "depth_past_safety": depths["safety"],
            "depth_past_physical": depths["physical"],
            "safety_depth_growth": depths["safety_growth"],
            "steps_to_converge": converged_at,
            "step_times_s": log.solve_time,
        }
    return {"scene": scene.describe(), "runs": runs}


def _percentiles(samples: np.ndarray) -> dict[str, float]:
    us = samples * 1e6
    return {
        "median": float(np.median(us)),
        "p95": float(np.percentile(us, 95)),
        "p99": float(np.percentile(us, 99)),
    }


def _aggregate(results: list[dict], solvers: tuple[str, ...]) -> dict:
    summary = {}
    for name in solvers:
        runs = [(r["scene"], r["runs"][name]) for r in results]
        done = [(s, m) for s, m in runs if "failed" not in m]
        reachable = [m for s, m in done if s["reachable"]]
        n_reachable = sum(1 for s, _ in runs if s["reachable"])
        steps = [m["steps_to_converge"] for _, m in done if m["steps_to_converge"] is not None]
        times = np.concatenate([m["step_times_s"] for _, m in done]) if done else np.zeros(1)
        summary[name] = {
            "runs": len(runs),
            "failed_runs": len(runs) - len(done),
            "success_rate": sum(m["success"] for _, m in done) / max(len(runs), 1),
            "success_rate_reachable": sum(m["success"] for m in reachable) / max(n_reachable, 1),
            "final_position_error_m": {
                "median": _median([m["final_position_error_m"] for _, m in done]),
                "max": _max([m["final_position_error_m"] for _, m in done]),
            },
            "final_angle_error_rad": {"median": _median([m["final_angle_error_rad"] for _, m in done])},
            "depth_past_safety": {
                "max": _max([m["depth_past_safety"] for _, m in done]),
                "scenes_past": sum(m["depth_past_safety"] > VIOLATION_BINS[1] for _, m in done),
            },
            "depth_past_physical": {
                "max": _max([m["depth_past_physical"] for _, m in done]),
                "scenes_past": sum(m["depth_past_physical"] > VIOLATION_BINS[1] for _, m in done),
            },
            "safety_depth_growth": {
                "max": _max([m["safety_depth_growth"] for _, m in done]),
                "scenes": sum(m["safety_depth_growth"] > VIOLATION_BINS[1] for _, m in done),
            },
            "steps_to_converge": {"median": _median(steps), "mean": float(np.mean(steps)) if steps else None},
            "time_per_step_us": _percentiles(times),
            "failures": sorted({m["failed"] for _, m in runs if "failed" in m}),
        }
    return summary


def _median(values) -> float | None:
    return float(np.median(values)) if len(values) else None


def _max(values) -> float | None:
    return float(np.max(values)) if len(values) else None


def _table(summary: dict) -> list[dict]:
    rows = []
    for name, s in summary.items():
        t = s["time_per_step_us"]
        rows.append(
            {
                "solver": name,
                "success": f"{s['success_rate']:.0%}",
                "reachable": f"{s['success_rate_reachable']:.0%}",
                "pos err med [mm]": None
                if s["final_position_error_m"]["median"] is None
                else s["final_position_error_m"]["median"] * 1e3,
                "past safety max": s["depth_past_safety"]["max"],
                "scenes past safety": s["depth_past_safety"]["scenes_past"],
                "deepened max": s["safety_depth_growth"]["max"],
                "scenes deepened": s["safety_depth_growth"]["scenes"],
                "past physical max": s["depth_past_physical"]["max"],
                "scenes past physical": s["depth_past_physical"]["scenes_past"],
                "steps to conv (med)": s["steps_to_converge"]["median"],
                "t med/p95/p99 [us]": f"{t['median']:.0f}/{t['p95']:.0f}/{t['p99']:.0f}",
                "failed": s["failed_runs"],
            }
        )
    return rows


def _figures(results: list[dict], solvers: tuple[str, ...], out_dir) -> None:
    fig, axes = new_figure(1, 1, size=(10.0, 4.5))
    ax = axes[0, 0]
    samples = [
        np.concatenate(
            [r["runs"][n]["step_times_s"] for r in results if "failed" not in r["runs"][n]]
            or [np.full(1, np.nan)]
        )
        * 1e6
        for n in solvers
    ]
    ax.boxplot(samples, showfliers=False)
    ax.set_xticks(range(1, len(solvers) + 1), solvers, rotation=30, ha="right")
    ax.set_yscale("log")
    ax.set_ylabel("time per step [us]")
    ax.set_title("Time per control step (whiskers 1.5 IQR, outliers hidden)")
    save(fig, out_dir / "time_per_step.png")

    fig, axes = new_figure(1, 1, size=(10.0, 4.5))
    ax = axes[0, 0]
    edges = np.array(VIOLATION_BINS)
    labels = ["0"] + [f"({a:g}, {b:g}]" for a, b in zip(edges[1:-1], edges[2:])]
    labels[-1] = f"> {edges[-2]:g}"
    width = 0.8 / len(solvers)
    for k, name in enumerate(solvers):
        depths = np.array(
            [r["runs"][name]["depth_past_safety"] for r in results if "failed" not in r["runs"][name]]
        )
        counts = [int(np.sum(depths <= edges[1]))] + [
            int(np.sum((depths > a) & (depths <= b))) for a, b in zip(edges[1:-1], edges[2:])
        ]
        ax.bar(np.arange(len(counts)) + k * width, counts, width, label=name)
    ax.set_xticks(np.arange(len(labels)) + 0.4 - width / 2, labels)
    ax.set_xlabel("largest depth past a safety threshold in a scene [rad or m]")
    ax.set_ylabel("scenes")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Safety-threshold violations per scene")
    save(fig, out_dir / "violations.png")


def run(ctx: RunContext) -> dict:
    options = ctx.options
    scenes, duration, dt = options["scenes"], options["duration"], options["dt"]
    if scenes < 1 or options["workers"] < 0:
        raise TaskqpError(f"--scenes must be >= 1 and --workers >= 0, got {scenes} and {options['workers']}")
    solvers = parse_solvers(options["solvers"])
    arm = options.get("robot", DEFAULT_ARM)
    make_robot("jaco2", arm)  # an unknown arm fails here, before the campaign starts
    jobs = [SceneJob(i, options["seed"], duration, dt, solvers, arm) for i in range(scenes)]
    results = run_campaign(
        run_scene,
        jobs,
        workers=options["workers"] or None,
        scheduler=options["scheduler"] or None,
        progress=ctx.progress,
        label="compare-solvers",
        journal=ctx.journal(),
    )
    summary = _aggregate(results, solvers)
    _figures(results, solvers, ctx.out_dir)
    table = _table(summary)
    print(format_table(table))
    per_scene = [
        {
            **r["scene"],
            "runs": {n: {k: v for k, v in m.items() if k != "step_times_s"} for n, m in r["runs"].items()},
        }
        for r in results
    ]
    return {
        "scenes": scenes,
        "robot": arm,
        "failed_scenes": results.failure_summary(),
        "seed": options["seed"],
        "duration_s": duration,
        "dt_s": dt,
        "tolerances": {"position_m": SUCCESS_POSITION_TOL, "angle_rad": SUCCESS_ANGLE_TOL},
        "solvers": summary,
        "table": table,
        "per_scene": per_scene,
    }


EXPERIMENT = Experiment(
    name="compare-solvers",
    description=(
        "STPIK (fast, exhaustive), HQP on every backend, mink and pink on seeded random scenes of an "
        "arm, fixed and on its vehicle: success, errors, violations, time per step"
    ),
    run=run,
    options=(
        Option("scenes", int, 100, "number of random scenes (half Jaco2, half UVMS)"),
        Option("duration", float, 5.0, "closed-loop duration of each run [s]"),
        Option("dt", float, 0.01, "control period [s]"),
        Option("seed", int, 0, "campaign seed"),
        Option(
            "robot",
            str,
            DEFAULT_ARM,
            "the arm: jaco2_dh (thesis Table 5.1) or a shipped URDF arm (jaco2, gen3, oberon7)",
        ),
        Option(
            "solvers",
            str,
            "",
            "comma-separated solver names from the taskqp.solvers registry (default: all built-in)",
        ),
        Option("workers", int, 0, "local worker processes; 0: one per core, 1: in this process"),
        Option(
            "scheduler", str, "", "Dask scheduler address (tcp://host:8786) to run the scenes on a cluster"
        ),
    ),
)
