"""The IK-check's verdicts compiled (the whole loop in one numba call, taskqp.planning.ik_kernel,
on the compiled evaluation, search and level kernel) and on the pure Python reference path,
on random planning problems (experiments.planning.planner_scenes.random_problem): the
global planner run both ways from the same seed must try the same paths and reach the same
verdict on each (a differing verdict would change the attempts that follow)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from experiments.planning.planner_scenes import jaco2, random_problem
from taskqp.planning import GlobalPlanner, IKCheckConfig, PlannerConfig, TaskSuite
from taskqp.solvers.stpik import kernels


def verdicts(problems: int, *, seed: int = 0, ik_dt: float = 0.01) -> dict:
    """Plan ``problems`` random problems with the compiled and the Python IK-check.

    Args:
        problems: how many random problems.
        seed: the campaign seed (problem k uses ``default_rng([seed, k])``).
        ik_dt: the IK-check step [s].

    Returns:
        {"problems", "checks" (IK-checks compared), "agree" (problems whose every verdict
        agrees), "disagreements" (the differing problems' indices), "compiled_loops" (compiled
        checks that ran the compiled loop), "ms_compiled", "ms_python" (median planning time
        per problem [ms])}.
    """
    robot = jaco2()
    config = PlannerConfig(ik_check=replace(IKCheckConfig(), dt=ik_dt))
    planner = GlobalPlanner(robot, TaskSuite(), config)
    planner.ik_check.warm_up()
    start_loops = planner.ik_check.loops["compiled"]
    agree, checks, different = 0, 0, []
    times: dict[bool, list[float]] = {True: [], False: []}
    for k in range(problems):
        q0, goal, scene, _ = random_problem(robot, np.random.default_rng([seed, k]))
        runs = {}
        for compiled in (True, False):
            with kernels.use_compiled(compiled):
                result = planner.plan(q0, goal, scene, seed=1 + k)
            runs[compiled] = [(a.path_status, a.ik_reason) for a in result.attempts]
            times[compiled].append(result.planning_time_s)
        checks += sum(1 for _, reason in runs[True] if reason is not None)
        if runs[True] == runs[False]:
            agree += 1
        else:
            different.append(k)
    return {
        "problems": problems,
        "checks": checks,
        "agree": agree,
        "disagreements": different,
        "compiled_loops": planner.ik_check.loops["compiled"] - start_loops,
        "ms_compiled": float(np.median(times[True]) * 1e3),
        "ms_python": float(np.median(times[False]) * 1e3),
    }


__all__ = ["verdicts"]
