"""``taskqp bench planner``: the global planner's stages on the planner-jaco2 scene (initial
plan, known obstacles), over seeds; medians per stage and in total, with the IK-check at the
thesis' 10 ms step compiled (the whole loop in one numba call, taskqp.planning.ik_kernel:
``loop`` says how many checks ran it) and on the pure Python path (Python loop, evaluation
and search; interleaved, plan by plan), and at the former 0.1 s step; then the verdict
agreement of the compiled and the Python IK-check on a random campaign
(experiments.benchmarks.ik_agreement). The compiled loop is loaded before timing
(``IKCheck.warm_up``; its cold compile is in docs/performance.md)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from experiments.benchmarks.ik_agreement import verdicts
from experiments.planning.planner_scenes import jaco2, jaco2_scene
from taskqp.planning import GlobalPlanner, IKCheckConfig, PlannerConfig, TaskSuite
from taskqp.solvers.stpik import kernels
from taskqp.tools.registry import Benchmark

#: Plans per configuration at most (each is a whole RRT-Connect + IK-check run).
MAX_PLANS = 40
#: Random problems of the agreement campaign per repeat (at most AGREEMENT_MAX).
AGREEMENT_PER_REPEAT, AGREEMENT_MAX = 2, 60
STAGES = ("rrt_connect_s", "shortcut_s", "smoothing_s", "time_law_s", "ik_check_s")
#: The issue's target for the median planning time with the IK-check at 10 ms [ms].
TARGET_MS = 20.0


def _row(label: str, ik_dt: float, results, loops: dict) -> dict:
    row = {"ik_check": label, "ik_check_dt_s": ik_dt, "plans": len(results), "ok": sum(r.ok for r in results)}
    row["loop"] = f"{loops['compiled']} compiled / {loops['python']} python"
    for stage in STAGES:
        row[stage.replace("_s", "_ms")] = float(
            np.median([r.stage_times.get(stage, 0.0) for r in results]) * 1e3
        )
    row["total_median_ms"] = float(np.median([r.planning_time_s for r in results]) * 1e3)
    row["total_p90_ms"] = float(np.percentile([r.planning_time_s for r in results], 90) * 1e3)
    row["target_ms"] = f"<= {TARGET_MS:g}" if ik_dt == 0.01 else ""
    return row


def run(repeat: int) -> list[dict]:
    robot = jaco2()
    q0, goal, scene = jaco2_scene(robot)
    seeds = range(1, min(repeat, MAX_PLANS) + 1)
    rows = []
    for ik_dt in (0.01, 0.1):
        planner = GlobalPlanner(
            robot, TaskSuite(), PlannerConfig(ik_check=replace(IKCheckConfig(), dt=ik_dt))
        )
        planner.ik_check.warm_up()
        results: dict[bool, list] = {True: [], False: []}
        loops: dict[bool, dict] = {True: {"compiled": 0, "python": 0}, False: {"compiled": 0, "python": 0}}
        for seed in seeds:  # interleaved: both paths see the same machine load
            for compiled in (True, False):
                before = dict(planner.ik_check.loops)
                with kernels.use_compiled(compiled):
                    results[compiled].append(planner.plan(q0, goal, scene, seed=seed))
                for way, count in planner.ik_check.loops.items():
                    loops[compiled][way] += count - before[way]
        rows.append(_row("compiled", ik_dt, results[True], loops[True]))
        rows.append(_row("python", ik_dt, results[False], loops[False]))
    campaign = verdicts(min(AGREEMENT_PER_REPEAT * repeat, AGREEMENT_MAX), seed=2026)
    rows.append(
        {
            "ik_check": "agreement compiled = python (random problems, 10 ms)",
            "plans": campaign["problems"],
            "ik_checks": campaign["checks"],
            "loop": f"{campaign['compiled_loops']} compiled / {campaign['checks']} checks",
            "ok": campaign["agree"],
            "disagreements": ",".join(map(str, campaign["disagreements"])) or "none",
            "total_median_ms": campaign["ms_compiled"],
            "python_median_ms": campaign["ms_python"],
        }
    )
    return rows


BENCHMARK = Benchmark(
    name="planner",
    description=(
        "global planner stages (RRT-Connect, shortcut, B-spline, time law, IK-check) on the "
        "planner-jaco2 scene, compiled vs Python IK-check, and their verdict agreement"
    ),
    run=run,
)
