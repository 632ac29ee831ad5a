"""``taskqp run planner-jaco2``: the §5.2 experiment of set-based task-constrained motion
planning on the fixed-base Jaco2 7-DOF (Table 5.1).

Four obstacles, two of which stay while two are moved onto the end-effector's path during the
motion (one of them unknown until t = 3 s); start to goal 0.95 m at 0.1 m/s. The global planner
(RRT-Connect + IK-check) plans on the scene perceived at t = 0 and keeps re-planning and
optimising in a second process (Algorithm 2) while the STPIK local planner runs at 100 Hz on the
task list of §5.2. Figures like Fig. 5.5-5.7; the summary gives minimum distances, violations,
re-plans and planning times.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import replace

import numpy as np

from experiments.planning import planner_figures as figures
from experiments.planning.planner_scenes import jaco2, jaco2_perception
from taskqp.errors import TaskqpError
from taskqp.planning import (
    GlobalPlanner,
    IKCheckConfig,
    LoopConfig,
    PlannerConfig,
    ReplanConfig,
    TaskSuite,
    run_combined,
)
from taskqp.planning.margins import clearance_history, constraint_report
from taskqp.planning.suite import JACO2_POINTS
from taskqp.tools.registry import Experiment, Option, RunContext

#: The planning-time target of the issue [ms] (the thesis reports 250 ms on a 4-core laptop).
TARGET_MS = 50.0


def planner_config(ctx: RunContext) -> PlannerConfig:
    return PlannerConfig(ik_check=replace(IKCheckConfig(), dt=ctx.options["ik_dt"]))


def _stats_ms(times_s) -> dict:
    ms = np.asarray(times_s, dtype=float) * 1e3
    if ms.size == 0:
        return {"count": 0}
    return {
        "count": int(ms.size),
        "median": float(np.median(ms)),
        "p90": float(np.percentile(ms, 90)),
        "max": float(ms.max()),
        "mean": float(ms.mean()),
    }


def run(ctx: RunContext) -> dict:
    robot, suite, seed = jaco2(), TaskSuite(), ctx.options["seed"]
    config = planner_config(ctx)
    planner = GlobalPlanner(robot, suite, config)

    def plan(q, goal, scene):
        result = planner.plan(q, goal, scene, seed=seed)
        if not result.ok:
            raise TaskqpError(f"planner-jaco2: the initial plan failed: {result.report}")
        return result.trajectory

    q0, goal, perception = jaco2_perception(robot, plan)
    loop = LoopConfig(clock=ctx.options["clock"], duration=ctx.options["duration"] or None)
    result = run_combined(
        robot,
        suite,
        perception,
        q0,
        goal,
        robot_factory=jaco2,
        planner_config=config,
        replan_config=ReplanConfig(optimise=ctx.options["optimise"]),
        loop_config=loop,
        seed=seed,
        progress=ctx.progress,
    )
    if not result.initial.ok:
        raise TaskqpError(f"planner-jaco2: {result.initial.report}")
    out = ctx.out_dir
    figures.obstacle_distances(
        result,
        (("ee", "end-effector"), ("wrist", "wrist")),
        out / "fig5_5_ee_wrist_distances.png",
        "Fig. 5.5: safety-related set-based tasks",
    )
    figures.obstacle_distances(
        result, (("elbow", "elbow"),), out / "fig5_6a_elbow_distances.png", "Fig. 5.6a: elbow"
    )
    figures.joints_and_self_hits(result, out / "fig5_6b_5_7_joints_self_hits.png")
    final_scene = perception.scene_at(float(result.log.t[-1]))
    figures.paths(result, final_scene.obstacles, out / "paths.png")
    figures.planning_times(result.planning_times_s, out / "planning_times.png", TARGET_MS)
    result.log.save(out / "log.npz")

    constraints = constraint_report(result.log, result.tasks)
    watched = tuple(p for p in JACO2_POINTS if p.name in ("ee", "wrist", "elbow"))
    independent, _ = clearance_history(robot, result.log, perception, watched)
    kinds = Counter(r.kind for r in result.replies)
    stage = {
        k: _stats_ms([r.stage_times.get(k, 0.0) for r in result.replies if r.planning_time_s > 0])
        for k in ("rrt_connect_s", "shortcut_s", "smoothing_s", "time_law_s", "ik_check_s")
    }
    initial = result.initial
    return {
        "robot": repr(robot),
        "start_goal_distance_m": float(np.linalg.norm(goal - initial.trajectory.positions[0])),
        "obstacles": {
            "static": [o.name for o in perception.base.obstacles],
            "moved": [
                {
                    "name": t.obstacle.name,
                    "appears_at_s": t.appears_at,
                    "moves_s": t.moving_between(),
                    "to": t.keyframes[-1][1],
                }
                for t in perception.tracks
            ],
        },
        "hierarchy": [[task.name for task in level] for level in result.tasks.hierarchy.levels],
        "initial_plan": {
            "planning_time_ms": initial.planning_time_s * 1e3,
            "attempts": len(initial.attempts),
            "ik_failures": initial.ik_failures,
            "stage_ms": {k: v * 1e3 for k, v in initial.stage_times.items()},
            "path_length_m": initial.trajectory.length,
            "duration_s": initial.trajectory.duration,
        },
        "goal_reached_at_s": result.goal_reached_at,
        "replans": kinds.get("replan", 0),
        "optimisations": kinds.get("optimised", 0),
        "failed_replans": kinds.get("failed", 0),
        "replies": dict(kinds),
        "handovers": [
            {
                "t": h.t,
                "kind": h.kind,
                "t_request": h.t_request,
                "planning_ms": h.planning_time_s * 1e3,
                "late": h.late,
            }
            for h in result.handovers
        ],
        "planning_time_ms": {
            "all": _stats_ms(result.planning_times_s),
            "replans": _stats_ms(
                [r.planning_time_s for r in result.replies if r.kind in ("replan", "failed")]
            ),
            "stages_background": stage,
        },
        "planning_target_ms": TARGET_MS,
        "ik_check_dt_s": config.ik_check.dt,
        "minimum_distance_m": {
            name: value
            for name, value in constraints["minimum"].items()
            if not name.startswith("joint_limit")
        },
        "joint_range_rad": {
            name: value for name, value in constraints["minimum"].items() if name.startswith("joint_limit")
        },
        "violations": constraints["violations"],
        "safety_intrusions": constraints["safety_intrusions"],
        "deepest_past_safety": constraints["deepest_past_safety"],
        "independent_min_clearance_m": {
            p.name: float(np.nanmin(independent[:, k])) for k, p in enumerate(watched)
        },
        "loop": {
            "clock": loop.clock,
            "steps": int(result.log.t.shape[0]),
            "deadline_misses": result.deadline_misses,
            "step_cpu_ms": {
                "median": float(np.median(result.step_cpu_s) * 1e3),
                "p99": float(np.percentile(result.step_cpu_s, 99) * 1e3),
                "max": float(result.step_cpu_s.max() * 1e3),
            },
            "catch_up_wait_s": result.catch_up_wait_s,
        },
    }


EXPERIMENT = Experiment(
    name="planner-jaco2",
    description=(
        "§5.2: Jaco2 7-DOF, four obstacles (two moved during the motion), OMPL global planner + "
        "STPIK local planner with background re-planning"
    ),
    run=run,
    options=(
        Option("seed", int, 1, "seed of the initial plan (OMPL's RNG)"),
        Option("clock", str, "simulated", "local-loop clock: simulated (deterministic) or realtime"),
        Option("duration", float, 0.0, "length of the run [s] (0: 1.6 x the initial trajectory + 4 s)"),
        # 0.1 s, not the library's 10 ms, keeps this run's summary as before; with the compiled
        # IK-check loop a 10 ms re-plan takes ~30-60 ms and the run reaches its goal at 10 ms too
        # (docs/performance.md)
        Option("ik_dt", float, 0.1, "IK-check simulation step [s] (0.01: the thesis' control step)"),
        Option(
            "optimise", bool, True, "let the background planner optimise the path when nothing is violated"
        ),
    ),
)
