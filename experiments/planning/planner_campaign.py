"""``taskqp run planner-campaign``: the §5.2 simulation campaign, and the reason the method
exists: the same scenes with STPIK alone.

Seeded random scenes (default 100): start and goal 0.7-1.2 m apart, 2-5 spheres and boxes
mostly near the start-goal segment, a concave bowl across it in about a third of them, and a
task set cycling from the end-effector alone to the whole §5.2 suite. Each scene is solved

- by the combined planner: the global planner (RRT-Connect + IK-check, bounded attempts) on the
  static scene, then the 100 Hz STPIK loop tracking the planned r(t);
- by STPIK alone: the same hierarchy tracking the straight segment at the same speed.

Both runs are judged by the same independent checks (forward kinematics of the logged joints:
end-effector, wrist and elbow never closer than the contact threshold to an obstacle or the
table, joints inside their mechanical range, goal reached within 2 cm). A local minimum is a run
that stays collision-free but never reaches the goal.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from experiments.planning.planner_scenes import jaco2, random_problem
from experiments.plotting import new_figure, save
from taskqp.planning import (
    SUITES,
    IKCheckConfig,
    LoopConfig,
    PlannerConfig,
    ScriptedPerception,
    TaskSuite,
    run_combined,
    run_stpik_alone,
)
from taskqp.planning.margins import clearance_history, joint_range_ok, reached
from taskqp.planning.suite import JACO2_POINTS
from taskqp.planning.trajectory import TrapezoidalProfile
from taskqp.tools.campaign import run_campaign
from taskqp.tools.registry import Experiment, Option, RunContext

#: Goal tolerance [m] and extra time after the nominal motion [s] of both methods.
GOAL_TOLERANCE = 0.02
SETTLE_S = 4.0
SUITE_ORDER = tuple(SUITES)
WATCHED = tuple(p for p in JACO2_POINTS if p.name in ("ee", "wrist", "elbow"))


@dataclass
class SceneOutcome:
    """One scene's results for both methods."""

    index: int
    suite: str
    trap: bool
    obstacles: int
    distance_m: float
    planned: bool
    planning_time_s: float
    attempts: int
    ik_checks: int
    ik_failures: int
    combined: str
    alone: str
    report: str = ""


def _verdict(robot, log, perception, goal, contact: float) -> str:
    """ "success", "collision" (a watched point within ``contact`` of an obstacle, below the
    table, or a joint out of range) or "stuck" (safe but the goal not reached)."""
    obstacles, walls = clearance_history(robot, log, perception, WATCHED)
    if (
        np.nanmin(obstacles, initial=np.inf) < contact
        or np.nanmin(walls, initial=np.inf) < 0.0
        or not joint_range_ok(robot, log)
    ):
        return "collision"
    return "success" if reached(log, goal, GOAL_TOLERANCE) is not None else "stuck"


def run_scene(index: int, seed: int, ik_dt: float) -> SceneOutcome:
    """Solve scene ``index`` of the campaign ``seed`` both ways."""
    robot = jaco2()
    rng = np.random.default_rng([seed, index])
    q0, goal, scene, trap = random_problem(robot, rng)
    suite_name = SUITE_ORDER[index % len(SUITE_ORDER)]
    suite = TaskSuite.named(suite_name)
    perception = ScriptedPerception(scene)
    contact = TaskSuite().obstacle_limits.physical
    config = PlannerConfig(ik_check=replace(IKCheckConfig(), dt=ik_dt))
    start = robot.frame_pose(robot.state(q=q0))[0]
    straight = TrapezoidalProfile(float(np.linalg.norm(goal - start))).duration
    combined = run_combined(
        robot,
        suite,
        perception,
        q0,
        goal,
        planner_config=config,
        background=False,
        seed=1 + 100 * index,
        loop_config=LoopConfig(duration=None),
    )
    initial = combined.initial
    checks = sum(1 for a in initial.attempts if a.ik_reason is not None)
    verdict = _verdict(robot, combined.log, perception, goal, contact) if initial.ok else "no plan"
    alone_log, _ = run_stpik_alone(
        robot,
        suite,
        perception,
        q0,
        goal,
        max(straight, combined.log.t[-1] if combined.log is not None else 0.0) + SETTLE_S,
    )
    return SceneOutcome(
        index,
        suite_name,
        trap,
        len(scene.obstacles),
        float(np.linalg.norm(goal - start)),
        initial.ok,
        initial.planning_time_s,
        len(initial.attempts),
        checks,
        initial.ik_failures,
        verdict,
        _verdict(robot, alone_log, perception, goal, contact),
        initial.report,
    )


def _rate(values) -> float:
    values = list(values)
    return float(np.mean(values)) if values else float("nan")


def summarise(outcomes: list[SceneOutcome]) -> dict:
    times = np.array([o.planning_time_s for o in outcomes if o.planned]) * 1e3
    table = {}
    for name in ("all",) + SUITE_ORDER:
        group = [o for o in outcomes if name == "all" or o.suite == name]
        if not group:
            continue
        table[name] = {
            "scenes": len(group),
            "combined_success": _rate(o.combined == "success" for o in group),
            "stpik_alone_success": _rate(o.alone == "success" for o in group),
            "stpik_alone_stuck": _rate(o.alone == "stuck" for o in group),
            "stpik_alone_collision": _rate(o.alone == "collision" for o in group),
            "local_minima_solved": sum(o.alone == "stuck" and o.combined == "success" for o in group),
        }
    checks = sum(o.ik_checks for o in outcomes)
    traps = [o for o in outcomes if o.trap]
    return {
        "scenes": len(outcomes),
        "success_rate": table["all"]["combined_success"],
        "stpik_alone_success_rate": table["all"]["stpik_alone_success"],
        "advantage_points": 100 * (table["all"]["combined_success"] - table["all"]["stpik_alone_success"]),
        "planning_time_ms": {
            "median": float(np.median(times)) if times.size else None,
            "p90": float(np.percentile(times, 90)) if times.size else None,
            "mean": float(times.mean()) if times.size else None,
        },
        "plan_found_rate": _rate(o.planned for o in outcomes),
        "ik_check_failure_rate": sum(o.ik_failures for o in outcomes) / checks if checks else None,
        "local_minima_stpik_alone": sum(o.alone == "stuck" for o in outcomes),
        "local_minima_solved_by_combined": sum(
            o.alone == "stuck" and o.combined == "success" for o in outcomes
        ),
        "trap_scenes": {
            "count": len(traps),
            "combined_success": _rate(o.combined == "success" for o in traps),
            "stpik_alone_success": _rate(o.alone == "success" for o in traps),
        },
        "by_suite": table,
        "outcomes": [asdict(o) for o in outcomes],
    }


def _figures(summary: dict, outcomes: list[SceneOutcome], ctx: RunContext) -> None:
    fig, axes = new_figure(1, 2, size=(11, 4), sharex=False)
    names = [n for n in summary["by_suite"] if n != "all"] + ["all"]
    x = np.arange(len(names))
    for offset, key, label in (
        (-0.2, "combined_success", "combined planner"),
        (0.2, "stpik_alone_success", "STPIK alone"),
    ):
        axes[0, 0].bar(x + offset, [100 * summary["by_suite"][n][key] for n in names], width=0.4, label=label)
    axes[0, 0].set_xticks(x, names, fontsize=7, rotation=15)
    axes[0, 0].set_ylabel("success [%]")
    axes[0, 0].legend(fontsize=8)
    times = [o.planning_time_s * 1e3 for o in outcomes if o.planned]
    if times:
        axes[0, 1].hist(times, bins=min(30, max(5, len(times) // 3)))
    axes[0, 1].set_xlabel("global planning time [ms] (planning + smoothing + IK-check)")
    axes[0, 1].set_ylabel("scenes")
    save(fig, ctx.out_dir / "campaign.png")


def _scene(args: tuple[int, int, float]) -> SceneOutcome:
    """One scene for the campaign runner (a module-level function, so workers can import it)."""
    return run_scene(*args)


def run(ctx: RunContext) -> dict:
    count, seed, workers, ik_dt = (
        ctx.options["scenes"],
        ctx.options["seed"],
        ctx.options["workers"],
        ctx.options["ik_dt"],
    )
    outcomes = run_campaign(
        _scene,
        [(index, seed, ik_dt) for index in range(count)],
        workers=workers,
        scheduler=ctx.options["scheduler"] or None,
        progress=ctx.progress,
        label="planner-campaign",
        journal=ctx.journal(),
        decode=lambda record: SceneOutcome(**record),
    )
    summary = {**summarise(outcomes), "failed_scenes": outcomes.failure_summary()}
    _figures(summary, outcomes, ctx)
    return summary


EXPERIMENT = Experiment(
    name="planner-campaign",
    description=(
        "seeded random scenes: combined global + local planner vs STPIK alone (success, planning "
        "time, IK-check failures, local minima)"
    ),
    run=run,
    options=(
        Option("scenes", int, 100, "number of random scenes"),
        Option("seed", int, 0, "campaign seed (scene i uses (seed, i))"),
        Option(
            "workers", int, 2, "processes (each scene is seeded on its own, so results do not depend on this)"
        ),
        Option("ik_dt", float, 0.1, "IK-check simulation step [s]"),
        Option(
            "scheduler",
            str,
            "",
            "Dask scheduler address (e.g. tcp://host:8786) to run the scenes on a cluster",
        ),
    ),
)
