"""``taskqp run compare-solvers``: STPIK (fast and exhaustive, the thesis' rule), HQP on every backend
and mink's/pink's weighted QP on a seeded campaign of random scenes (experiments.kinematic.solver_scenes),
in closed loop on the kinematic model (taskqp.simulate).

Protocols (``--protocols``): "reach" (the target pose as a constant reference) and "tracking"
(a trapezoidal straight line with a slerp of the orientation from the start pose to the target
over TRACKING_MOVE_FRACTION of the run, then a hold; tracking errors during the motion).

Statistics (experiments.kinematic.solver_statistics): success rates with 95 % Wilson intervals,
over reachable targets next to the violation rates; the paired per-scene comparison (exact
McNemar) of the ``--pair`` solvers, and each of their discordant scenes restarted from the
loser's final state (experiments.kinematic.restarts: "slow", "solver-specific" or "shared
minimum"; ``--no-restarts`` skips it); success over reachable at CHECKPOINTS of the run, the
earliest from which it no longer changes ("converged horizon") and the time the runs take to
converge. Seeds: the solvers' options were developed on ``--seed 0``, the "barrier-residual"
preference on a scene of seed 1 and chosen as the default on seeds 2 and 3; report on held-out
seeds (HELD_OUT_SEEDS; ``--seeds 4,5`` pools them in one table, the paired comparison over all their
scenes).

Per solver: success rate (end-effector within SUCCESS_POSITION_TOL and SUCCESS_ANGLE_TOL at
the end; over all scenes and over the reachable ones), final errors, the largest depth past a
safety threshold and past a physical threshold over all set-based tasks and steps after the
first (a scene that starts outside a limit contributes its initial depth to every solver, so
the growth of each task's depth beyond its start is reported too, "deepened"),
steps to converge (from when the end-effector stays within tolerance), the runs whose velocity
reference chatters (experiments.kinematic.smoothness: over the last quarter of the run, the
median largest one-step change of a component above a tenth of its bound; reachable and
unreachable targets apart), time per step (median,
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

from experiments.kinematic.restarts import RestartJob, discordant_jobs, restart_scene, tally
from experiments.kinematic.smoothness import CHATTER_THRESHOLD, chatter_index
from experiments.kinematic.solver_scenes import (
    DEFAULT_ARM,
    make_robot,
    make_scene,
    protocol_hierarchy,
    start_state,
)
from experiments.kinematic.solver_statistics import paired_comparison, wilson_interval
from experiments.kinematic.violations import depth_past, growth
from experiments.plotting import new_figure, save
from robots.rotations import quaternion_to_rotation
from taskqp import make_solver, simulate, solver_names
from taskqp.errors import TaskqpError
from taskqp.solvers.base import velocity_bounds
from taskqp.solvers.hqp.backends import BACKENDS
from taskqp.tools.campaign import run_campaign
from taskqp.tools.cli import format_table
from taskqp.tools.registry import Experiment, Option, RunContext
from tasks.end_effector import rotation_vector

SOLVERS = (
    "stpik-fast",
    "stpik-exhaustive",
    "stpik-thesis",
    "stpik-sns",
    "stpik-barrier",
    *(f"hqp-{b}" for b in BACKENDS),
    "mink",
    "pink",
)
PROTOCOLS = ("reach", "tracking")
#: Fractions of the run at which success over reachable targets is counted (convergence).
CHECKPOINTS = (0.25, 0.5, 0.75, 1.0)
#: The tracking protocol moves the reference over this fraction of the run, then holds it.
TRACKING_MOVE_FRACTION = 0.6
#: The solver options were developed on seed 0, "barrier-residual" on a scene of seed 1, and
#: seeds 2 and 3 chose it as the default (docs/stpik.md): results on these are not held out.
CONSULTED_SEEDS = (0, 1, 2, 3)
#: Seeds held out from every choice so far, for reporting (``--seeds 4,5``; reported so far: 4-11).
HELD_OUT_SEEDS = tuple(range(4, 12))
#: The default paired comparison: STPIK's new default against HQP on proxsuite.
DEFAULT_PAIR = ("stpik-fast", "hqp-proxqp")
SUCCESS_POSITION_TOL = 0.01  # [m]
SUCCESS_ANGLE_TOL = 0.05  # [rad]
#: Bin edges of the violation histogram (depth past safety, rad or m); 0 gets its own bin.
VIOLATION_BINS = (0.0, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1, np.inf)


def parse_seeds(text: str, seed: int) -> tuple[int, ...]:
    """The ``--seeds`` option: comma-separated seeds or ranges ("4,5", "2-5"; empty: ``seed``).

    Args:
        text: the option's text.
        seed: the ``--seed`` option, used when ``text`` is empty.

    Returns:
        The seeds, in the order given.

    Raises:
        TaskqpError: a malformed, negative, empty or repeated entry.
    """
    if not text.strip():
        return (seed,)
    seeds: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        bounds = part.split("-")
        try:
            if len(bounds) == 1:
                seeds.append(int(bounds[0]))
            elif len(bounds) == 2 and int(bounds[0]) <= int(bounds[1]):
                seeds.extend(range(int(bounds[0]), int(bounds[1]) + 1))
            else:
                raise ValueError(part)
        except ValueError:
            raise TaskqpError(f"--seeds {text!r}: give seeds >= 0 or ranges a-b, comma-separated") from None
    if len(set(seeds)) != len(seeds):
        raise TaskqpError(f"--seeds {text!r}: a seed is repeated")
    return tuple(seeds)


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


def _pose_errors(hierarchy, values: np.ndarray, t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Position [m] and angle [rad] errors of logged EE pose values [p, rotation vector] from the
    reference at time ``t`` [s]."""
    desired, _ = hierarchy.task("ee_pose").reference(t)
    R_target = quaternion_to_rotation(desired[3:])
    position = np.linalg.norm(values[:, :3] - desired[:3], axis=1)
    angle = np.array([np.linalg.norm(pin.log3(pin.exp3(w) @ R_target.T)) for w in values[:, 3:]])
    return position, angle


def _depths(log) -> dict[str, float]:
    """Largest depth past a safety / physical threshold over set-based tasks and steps >= 1, and
    the largest growth of each depth beyond the shallowest it had been before
    (:func:`experiments.kinematic.violations.growth`)."""
    out = {"safety": 0.0, "physical": 0.0, "safety_growth": 0.0, "physical_growth": 0.0}
    for name, th in log.thresholds.items():
        v = log.values[name][:, 0]
        for kind in ("safety", "physical"):
            depth = depth_past(v, th, kind)
            out[kind] = max(out[kind], float(depth[1:].max(initial=0.0)))
            out[f"{kind}_growth"] = max(out[f"{kind}_growth"], growth(depth))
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
    protocol: str = "reach"


def run_scene(job: SceneJob) -> dict:
    """One scene with every solver: {"scene": ..., "runs": {solver: metrics}}."""
    duration, dt, solvers = job.duration, job.dt, job.solvers
    scene = make_scene(job.index, job.seed, job.arm)
    robot = make_robot(scene.robot, scene.arm)
    move = TRACKING_MOVE_FRACTION * duration
    runs = {}
    for name in solvers:
        hierarchy = protocol_hierarchy(scene, robot, job.protocol, move)
        try:
            log = simulate(make_solver(name, hierarchy, dt=dt), start_state(scene, robot), duration, dt=dt)
        except TaskqpError as err:
            runs[name] = {"failed": str(err).splitlines()[0]}
            continue
        p, R = robot.frame_pose(log.final_state)
        values = np.vstack((log.values["ee_pose"], np.concatenate((p, rotation_vector(R)))[None, :]))
        position, angle = _pose_errors(hierarchy, values, duration)
        within = _reached(position, angle)
        outside = np.flatnonzero(~within)
        converged_at = None if not within[-1] else int(outside[-1] + 1 if outside.size else 0)
        depths = _depths(log)
        steps = len(within) - 1
        runs[name] = {
            "success": bool(within[-1]),
            "success_at": [bool(within[int(round(c * steps))]) for c in CHECKPOINTS],
            "final_position_error_m": float(position[-1]),
            "final_angle_error_rad": float(angle[-1]),
            "depth_past_safety": depths["safety"],
            "depth_past_physical": depths["physical"],
            "safety_depth_growth": depths["safety_growth"],
            "physical_depth_growth": depths["physical_growth"],
            "steps_to_converge": converged_at,
            "chatter_index": chatter_index(log.zeta, velocity_bounds(robot)),
            "step_times_s": log.solve_time,
        }
        if job.protocol == "tracking":
            moving = log.t <= move
            reference = np.array([hierarchy.task("ee_pose").reference(t)[0][:3] for t in log.t[moving]])
            error = np.linalg.norm(log.values["ee_pose"][moving, :3] - reference, axis=1)
            runs[name]["tracking_position_rms_m"] = float(np.sqrt(np.mean(error**2)))
            runs[name]["tracking_position_max_m"] = float(error.max())
    return {"scene": {**scene.describe(), "seed": job.seed, "protocol": job.protocol}, "runs": runs}


def _final_errors(hierarchy, robot, state, t: float) -> tuple[float, float]:
    """Position [m] and angle [rad] errors of the end-effector at ``state`` from the reference at ``t``."""
    p, R = robot.frame_pose(state)
    position, angle = _pose_errors(hierarchy, np.concatenate((p, rotation_vector(R)))[None, :], t)
    return float(position[0]), float(angle[0])


def _reached(position, angle):
    """The success test: end-effector within both tolerances (scalars or arrays)."""
    return (position <= SUCCESS_POSITION_TOL) & (angle <= SUCCESS_ANGLE_TOL)


def restart_discordant(job: RestartJob) -> dict:
    """A discordant scene of the pair, classified by restarts (experiments.kinematic.restarts)."""
    return restart_scene(job, _final_errors, _reached)


def _rate(successes: int, n: int) -> dict:
    """A rate with its 95 % Wilson interval."""
    low, high = wilson_interval(successes, n)
    return {"count": successes, "n": n, "rate": successes / n if n else None, "ci95": [low, high]}


def _convergence(reachable: list[dict], dt: float) -> dict:
    """Success over reachable at each checkpoint, the converged horizon and the time to converge."""
    counts = [sum(m["success_at"][k] for m in reachable) for k in range(len(CHECKPOINTS))]
    horizon = next(c for k, c in enumerate(CHECKPOINTS) if all(x == counts[-1] for x in counts[k:]))
    steps = [m["steps_to_converge"] for m in reachable if m["steps_to_converge"] is not None]
    return {
        "checkpoints": list(CHECKPOINTS),
        "successes_at": counts,
        "converged_horizon_fraction": horizon,
        "time_to_converge_s": {
            "median": float(np.median(steps)) * dt if steps else None,
            "p90": float(np.percentile(steps, 90)) * dt if steps else None,
        },
    }


def _percentiles(samples: np.ndarray) -> dict[str, float]:
    us = samples * 1e6
    return {
        "median": float(np.median(us)),
        "p95": float(np.percentile(us, 95)),
        "p99": float(np.percentile(us, 99)),
    }


def _aggregate(results: list[dict], solvers: tuple[str, ...], dt: float = 0.01) -> dict:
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
                # deeper past it than at the start (runs of older summaries: their depth)
                "scenes_deepened": sum(
                    m.get("physical_depth_growth", m["depth_past_physical"]) > VIOLATION_BINS[1]
                    for _, m in done
                ),
            },
            "safety_depth_growth": {
                "max": _max([m["safety_depth_growth"] for _, m in done]),
                "scenes": sum(m["safety_depth_growth"] > VIOLATION_BINS[1] for _, m in done),
            },
            "steps_to_converge": {"median": _median(steps), "mean": float(np.mean(steps)) if steps else None},
            "chattering": _chattering(done),
            "time_per_step_us": _percentiles(times),
            "failures": sorted({m["failed"] for _, m in runs if "failed" in m}),
            "reachable": _rate(sum(m["success"] for m in reachable), n_reachable),
            "violations": {
                "past_safety": _rate(
                    sum(m["depth_past_safety"] > VIOLATION_BINS[1] for _, m in done), len(runs)
                ),
                "deepened_past_safety": _rate(
                    sum(m["safety_depth_growth"] > VIOLATION_BINS[1] for _, m in done), len(runs)
                ),
                "past_physical": _rate(
                    sum(m["depth_past_physical"] > VIOLATION_BINS[1] for _, m in done), len(runs)
                ),
            },
            "convergence": _convergence(reachable, dt),
        }
        tracking = [m for _, m in done if "tracking_position_rms_m" in m]
        if tracking:
            summary[name]["tracking_position_rms_m"] = {
                "median": _median([m["tracking_position_rms_m"] for m in tracking]),
                "max": _max([m["tracking_position_max_m"] for m in tracking]),
            }
    return summary


def _chattering(done: list[tuple[dict, dict]]) -> dict:
    """Runs whose chatter index passes CHATTER_THRESHOLD (experiments.kinematic.smoothness), with
    their 95 % interval, over the reachable and the unreachable targets, and the median index."""
    out: dict = {"threshold": CHATTER_THRESHOLD}
    for label, reachable in (("reachable", True), ("unreachable", False)):
        runs = [m for s, m in done if s["reachable"] is reachable and "chatter_index" in m]
        out[label] = {
            **_rate(sum(m["chatter_index"] > CHATTER_THRESHOLD for m in runs), len(runs)),
            "median_index": _median([m["chatter_index"] for m in runs]),
        }
    return out


def _paired(results: list[dict], pair: tuple[str, str]) -> dict | None:
    """The paired comparison of the ``pair`` on the reachable scenes both ran (failed = no success)."""
    a, b = pair
    if not results or a not in results[0]["runs"] or b not in results[0]["runs"]:
        return None
    rows = [r for r in results if r["scene"]["reachable"]]
    return {
        "a": a,
        "b": b,
        **paired_comparison(
            [bool(r["runs"][a].get("success", False)) for r in rows],
            [bool(r["runs"][b].get("success", False)) for r in rows],
        ),
    }


def _median(values) -> float | None:
    return float(np.median(values)) if len(values) else None


def _max(values) -> float | None:
    return float(np.max(values)) if len(values) else None


def _table(summary: dict) -> list[dict]:
    rows = []
    for name, s in summary.items():
        t = s["time_per_step_us"]
        reach = s["reachable"]
        low, high = reach["ci95"]
        past = s["violations"]["past_safety"]
        rows.append(
            {
                "solver": name,
                "success": f"{s['success_rate']:.0%}",
                "reachable [95% CI]": f"{reach['count']}/{reach['n']} {s['success_rate_reachable']:.0%} "
                f"[{low:.0%}, {high:.0%}]",
                "conv. horizon": f"{s['convergence']['converged_horizon_fraction']:.2f} T",
                "past safety %": f"{past['rate']:.0%}" if past["rate"] is not None else None,
                "pos err med [mm]": None
                if s["final_position_error_m"]["median"] is None
                else s["final_position_error_m"]["median"] * 1e3,
                "past safety max": s["depth_past_safety"]["max"],
                "scenes past safety": s["depth_past_safety"]["scenes_past"],
                "deepened max": s["safety_depth_growth"]["max"],
                "scenes deepened": s["safety_depth_growth"]["scenes"],
                "past physical max": s["depth_past_physical"]["max"],
                "scenes past physical": s["depth_past_physical"]["scenes_past"],
                "of which deeper than at start": s["depth_past_physical"]["scenes_deepened"],
                "steps to conv (med)": s["steps_to_converge"]["median"],
                "chattering reach./unreach.": _chatter_cell(s["chattering"]),
                "t med/p95/p99 [us]": f"{t['median']:.0f}/{t['p95']:.0f}/{t['p99']:.0f}",
                "failed": s["failed_runs"],
            }
        )
    return rows


def _chatter_cell(chattering: dict) -> str:
    """The chattering runs as "a/n b/m", over the reachable and the unreachable targets."""
    return " ".join(f"{chattering[k]['count']}/{chattering[k]['n']}" for k in ("reachable", "unreachable"))


def _figures(results: list[dict], solvers: tuple[str, ...], out_dir, suffix: str = "") -> None:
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
    save(fig, out_dir / f"time_per_step{suffix}.png")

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
    save(fig, out_dir / f"violations{suffix}.png")


def parse_protocols(text: str) -> tuple[str, ...]:
    """The ``--protocols`` option: a comma list of :data:`PROTOCOLS`.

    Args:
        text: e.g. "reach,tracking".

    Returns:
        The protocols, in the order given.

    Raises:
        TaskqpError: an unknown, repeated or missing name.
    """
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names or len(set(names)) != len(names) or any(n not in PROTOCOLS for n in names):
        raise TaskqpError(f"--protocols {text!r}: give a comma list of {', '.join(PROTOCOLS)}")
    return names


def _campaign(ctx: RunContext, function, jobs: list, name: str):
    """``function`` over ``jobs`` on the run's workers or scheduler, journaled as ``name``."""
    options = ctx.options
    return run_campaign(
        function,
        jobs,
        workers=options["workers"] or None,
        scheduler=options["scheduler"] or None,
        progress=ctx.progress,
        label=f"compare-solvers {name.replace('-', ' ')}",
        journal=ctx.journal(name),
    )


def _run_protocol(
    ctx: RunContext, protocol: str, solvers: tuple[str, ...], pair, arm: str, seeds: tuple[int, ...]
) -> dict:
    options = ctx.options
    scenes, duration, dt = options["scenes"], options["duration"], options["dt"]
    jobs = [SceneJob(i, seed, duration, dt, solvers, arm, protocol) for seed in seeds for i in range(scenes)]
    results = _campaign(ctx, run_scene, jobs, protocol)
    summary = _aggregate(results, solvers, dt)
    suffix = "" if protocol == "reach" else f"_{protocol}"
    _figures(results, solvers, ctx.out_dir, suffix)
    table = _table(summary)
    print(f"protocol: {protocol}")
    print(format_table(table))
    paired = _paired(results, pair)
    if paired is not None:
        print(
            f"paired ({paired['a']} vs {paired['b']}, reachable scenes): both {paired['both']}, only "
            f"{paired['a']} {paired['only_a']}, only {paired['b']} {paired['only_b']}, neither "
            f"{paired['neither']}; exact McNemar p = {paired['p_value']:.3g}"
        )
        if options.get("restarts", True):
            paired["restarts"] = _restarts(ctx, protocol, results, pair, arm)
    per_scene = [
        {
            **r["scene"],
            "runs": {n: {k: v for k, v in m.items() if k != "step_times_s"} for n, m in r["runs"].items()},
        }
        for r in results
    ]
    return {
        "failed_scenes": results.failure_summary(),
        "solvers": summary,
        "table": table,
        "paired": paired,
        "per_scene": per_scene,
    }


def _restarts(ctx: RunContext, protocol: str, results: list[dict], pair, arm: str) -> dict:
    """The pair's discordant scenes restarted from the loser's final state (restarts module)."""
    duration, dt = ctx.options["duration"], ctx.options["dt"]
    jobs = discordant_jobs(results, pair, duration, dt, arm, TRACKING_MOVE_FRACTION)
    scenes = _campaign(ctx, restart_discordant, jobs, f"{protocol}-restarts")
    counts = tally(list(scenes), pair)
    for direction, by_class in counts.items():
        found = ", ".join(f"{k} {n}" for k, n in by_class.items() if n)
        print(f"  {direction}, restarted from the loser's final state: {found or 'none'}")
    return {"counts": counts, "scenes": list(scenes)}


def run(ctx: RunContext) -> dict:
    options = ctx.options
    scenes, duration, dt = options["scenes"], options["duration"], options["dt"]
    if scenes < 1 or options["workers"] < 0:
        raise TaskqpError(f"--scenes must be >= 1 and --workers >= 0, got {scenes} and {options['workers']}")
    solvers = parse_solvers(options["solvers"])
    protocols = parse_protocols(options.get("protocols", "reach"))
    pair_text = options.get("pair", ",".join(DEFAULT_PAIR))
    pair = tuple(n.strip() for n in pair_text.split(","))
    if len(pair) != 2:
        raise TaskqpError(f"--pair must name two solvers (a,b), got {pair_text!r}")
    arm = options.get("robot", DEFAULT_ARM)
    make_robot("jaco2", arm)  # an unknown arm fails here, before the campaign starts
    seeds = parse_seeds(options.get("seeds", ""), options["seed"])
    out = {
        "scenes": scenes,
        "robot": arm,
        "seed": seeds[0],
        "seeds": list(seeds),
        "held_out": not any(seed in CONSULTED_SEEDS for seed in seeds),
        "duration_s": duration,
        "dt_s": dt,
        "tolerances": {"position_m": SUCCESS_POSITION_TOL, "angle_rad": SUCCESS_ANGLE_TOL},
        "protocols": list(protocols),
    }
    for protocol in protocols:
        result = _run_protocol(ctx, protocol, solvers, pair, arm, seeds)
        if protocol == "reach":  # the reach protocol's results at the top level, as before
            out.update(result)
        else:
            out[protocol] = result
    return out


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
            "seeds",
            str,
            "",
            "comma list or ranges of seeds (4,5 or 2-5): --scenes scenes of each, pooled in one table "
            "(overrides --seed)",
        ),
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
        Option(
            "protocols", str, "reach", "comma list: reach (constant target), tracking (line + slerp, hold)"
        ),
        Option(
            "pair", str, ",".join(DEFAULT_PAIR), "the two solvers compared scene by scene (exact McNemar)"
        ),
        Option(
            "restarts",
            bool,
            True,
            "restart the pair's discordant scenes from the loser's final state: slow, solver-specific "
            "or shared minimum (experiments.kinematic.restarts)",
        ),
        Option("workers", int, 0, "local worker processes; 0: one per core, 1: in this process"),
        Option(
            "scheduler", str, "", "Dask scheduler address (tcp://host:8786) to run the scenes on a cluster"
        ),
    ),
)
