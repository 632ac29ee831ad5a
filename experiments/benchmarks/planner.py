"""``taskqp bench planner``: the global planner's stages on the planner-jaco2 scene (initial
plan, known obstacles), over seeds; medians per stage and in total, for two IK-check steps."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from experiments.planning.planner_scenes import jaco2, jaco2_scene
from taskqp.planning import GlobalPlanner, IKCheckConfig, PlannerConfig, TaskSuite
from taskqp.tools.registry import Benchmark

#: Plans per configuration at most (each is a whole RRT-Connect + IK-check run).
MAX_PLANS = 40
STAGES = ("rrt_connect_s", "shortcut_s", "smoothing_s", "time_law_s", "ik_check_s")


def run(repeat: int) -> list[dict]:
    robot = jaco2()
    q0, goal, scene = jaco2_scene(robot)
    rows = []
    for ik_dt in (0.1, 0.05):
        planner = GlobalPlanner(
            robot, TaskSuite(), PlannerConfig(ik_check=replace(IKCheckConfig(), dt=ik_dt))
        )
        results = [planner.plan(q0, goal, scene, seed=seed) for seed in range(1, min(repeat, MAX_PLANS) + 1)]
        row = {"ik_check_dt_s": ik_dt, "plans": len(results), "ok": sum(r.ok for r in results)}
        for stage in STAGES:
            row[stage.replace("_s", "_ms")] = float(
                np.median([r.stage_times.get(stage, 0.0) for r in results]) * 1e3
            )
        row["total_median_ms"] = float(np.median([r.planning_time_s for r in results]) * 1e3)
        row["total_p90_ms"] = float(np.percentile([r.planning_time_s for r in results], 90) * 1e3)
        row["target_ms"] = "< 50"
        rows.append(row)
    return rows


BENCHMARK = Benchmark(
    name="planner",
    description=(
        "global planner stages (RRT-Connect, shortcut, B-spline, time law, IK-check) on the "
        "planner-jaco2 scene"
    ),
    run=run,
)
