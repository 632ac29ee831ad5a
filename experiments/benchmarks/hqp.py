"""``taskqp bench hqp``: median step time of HQP on every backend beside STPIK's, in one run.

The problems (experiments.benchmarks.problems): the STPIK bench problems (a) Jaco2 with 7 joint
limits + end-effector pose and (b) the 13-DOF UVMS with 7 joint limits + end-effector pose +
vehicle attitude, as ``taskqp bench stpik`` builds them (limits inactive), and (a'), (b') with
joint 4's limit at work along a closed-loop run; every solver steps through the same state
sequence (interleaved calls, so machine noise hits every solver alike). ``ratio`` is the solver's
median over STPIK's (fast search, default damping) timed in the same interleaved group; the
slow backends (osqp, clarabel: ~ms a step) form a second group with fewer repeats.

``daqp-raw``: DAQP's own solve of the same problems daqp-hierarchical builds (prebuilt, one
per state), timed in the first group; ``ratio_to_raw`` = daqp-hierarchical's median over it
(the target: <= 1.6), i.e. what evaluating the tasks, building the problem and the report
add around the solver.
"""

from __future__ import annotations

from experiments.benchmarks.problems import bench_problems
from taskqp import HQP, STPIK, TaskqpError
from taskqp.solvers.hqp.backends import BACKENDS
from taskqp.tools.registry import Benchmark
from taskqp.tools.timing import summarize, time_calls

#: The slow backends (interior-point / ADMM, ~ms a step) get fewer repeats so the bench stays short.
SLOW_BACKENDS = ("osqp", "clarabel")
SLOW_REPEAT_FRACTION = 0.25
#: The issue's target for daqp-hierarchical over its raw DAQP solve.
TARGET_RAW_RATIO = 1.6


def raw_daqp(problem, solver: HQP):
    """A callable solving, in turn, DAQP's prebuilt problem of each of the problem's states."""
    native = solver._native
    if native is None:
        raise TaskqpError("raw_daqp needs an HQP on the daqp-hierarchical backend")
    prebuilt = []
    for state in problem.states:
        levels = solver.evaluate(state, 0.0).levels
        prebuilt.append([a.copy() for a in native.problem(levels, solver.weights, solver.velocity_limits)])
    count = [0]

    def solve():
        problem_now = prebuilt[count[0] % len(prebuilt)]
        count[0] += 1
        return native.solve_problem(problem_now)

    return solve


def _time(problem, solvers: dict, repeat: int) -> dict[str, dict[str, float]]:
    calls = {name: problem.cycling(solver) for name, solver in solvers.items()}
    if "hqp-daqp-hierarchical" in solvers:
        calls["daqp-raw"] = raw_daqp(problem, solvers["hqp-daqp-hierarchical"])
    return {name: summarize(samples) for name, samples in time_calls(calls, repeat=repeat).items()}


def run(repeat: int) -> list[dict]:
    rows = []
    for problem in bench_problems():
        groups = [
            (repeat, [b for b in BACKENDS if b not in SLOW_BACKENDS]),
            (max(int(repeat * SLOW_REPEAT_FRACTION), 10), list(SLOW_BACKENDS)),
        ]
        for index, (count, backends) in enumerate(groups):
            solvers = {"stpik": STPIK(problem.hierarchy)}  # timed in every group, for the ratios
            solvers.update({f"hqp-{b}": HQP(problem.hierarchy, b) for b in backends})
            timings = _time(problem, solvers, count)
            for name, stats in timings.items():
                if name == "stpik" and index > 0:
                    continue
                rows.append(
                    {
                        "problem": problem.name,
                        "solver": name,
                        "repeat": count,
                        "median_us": stats["median_us"],
                        "p95_us": stats["p95_us"],
                        "ratio_to_stpik": stats["median_us"] / timings["stpik"]["median_us"],
                    }
                )
                if name == "hqp-daqp-hierarchical":
                    rows[-1]["ratio_to_raw"] = stats["median_us"] / timings["daqp-raw"]["median_us"]
                    rows[-1]["target"] = f"ratio_to_raw <= {TARGET_RAW_RATIO:g}"
    return rows


BENCHMARK = Benchmark(
    name="hqp",
    description="HQP step time on every backend beside STPIK's, bench problems (a) and (b)",
    run=run,
)
