"""``taskqp bench hqp``: median step time of HQP on every backend beside STPIK's, in one run.

The problems (experiments.benchmarks.problems): the STPIK bench problems (a) Jaco2 with 7 joint
limits + end-effector pose and (b) the 13-DOF UVMS with 7 joint limits + end-effector pose +
vehicle attitude, as ``taskqp bench stpik`` builds them (limits inactive), and (a'), (b') with
joint 4's limit at work along a closed-loop run; every solver steps through the same state
sequence (interleaved calls, so machine noise hits every solver alike). ``ratio`` is the solver's
median over STPIK's (fast search, default damping) timed in the same interleaved group; the
slow backends (osqp, clarabel: ~ms a step) form a second group with fewer repeats.

``raw_us``: the backend's own solves of the same problems, prebuilt (one per state), timed in
the same interleaved group: for daqp-hierarchical DAQP's ``daqp.solve`` of the lifted problem
it builds (with the set-based rows that can bind only), for the cascade backends the level
QPs the cascade solved at each state, on a backend object of their own (proxqp warm-started
from its previous solves, as in the cascade). ``ratio_to_raw`` = the HQP step's median over
it, i.e. what evaluating the tasks, building the problems, the checks and the report add
around the solver (the target for daqp-hierarchical: <= 1.6); ``ratio_to_raw_all_rows``:
over DAQP's solve of the problem with every set-based row (main's problem before the rows
were dropped), timed alongside; ``raw_model_us`` / ``ratio_to_raw_model``: over DAQP alone with
its workspace reused (one ``daqp.Model`` per problem layout, each call its update with the
state's problem and the cold working set, then its solve: what the step's own solve costs,
the floor of any wrapper that reuses the workspace; ``daqp.solve`` sets a workspace up every call).
"""

from __future__ import annotations

import numpy as np

from experiments.benchmarks.problems import bench_problems
from taskqp import HQP, STPIK, TaskqpError
from taskqp.solvers.hqp.backends import BACKENDS, make_backend
from taskqp.solvers.hqp.daqp_native import DAQP_TOLERANCE
from taskqp.tools.registry import Benchmark
from taskqp.tools.timing import summarize, time_calls

#: The slow backends (interior-point / ADMM, ~ms a step) get fewer repeats so the bench stays short.
SLOW_BACKENDS = ("osqp", "clarabel")
SLOW_REPEAT_FRACTION = 0.25
#: The issue's target for daqp-hierarchical over its raw DAQP solve.
TARGET_RAW_RATIO = 1.6


def _cycling(items: list, solve):
    """A zero-argument callable calling ``solve`` on the next item each call (wrapping around)."""
    count = [0]

    def call():
        item = items[count[0] % len(items)]
        count[0] += 1
        return solve(item)

    return call


def _prebuilt(problem, solver: HQP) -> list[list[np.ndarray]]:
    """DAQP's lifted problem of each of the problem's states as ``solver`` builds it (with its
    rows, dropped or all), copied: (H, f, A, bupper, blower, sense, break_points) per state."""
    native = solver._native
    if native is None:
        raise TaskqpError("the raw DAQP solves need an HQP on the daqp-hierarchical backend")
    return [
        [
            np.array(a, copy=True)
            for a in native.problem(
                solver.evaluate(state, 0.0).levels, solver.weights, solver.velocity_limits
            )
        ]
        for state in problem.states
    ]


def raw_daqp(problem, solver: HQP):
    """A callable solving, in turn, DAQP's prebuilt problem of each of the problem's states
    (as ``solver`` builds it: with its rows, dropped or all)."""
    return _cycling(_prebuilt(problem, solver), solver._native.solve_problem)


def raw_daqp_model(problem, solver: HQP):
    """A callable solving, in turn, DAQP's prebuilt problem of each state in a reused
    ``daqp.Model`` (one per problem layout, i.e. per shape of the constraint matrix, as the
    step keeps one per layout): each call updates it with the state's arrays and the cold
    working set, then solves (the answer is ``daqp.solve``'s)."""
    import daqp

    models: dict[tuple, object] = {}
    items = []
    for H, f, A, bupper, blower, sense, break_points in _prebuilt(problem, solver):
        key = (A.shape, tuple(break_points))
        if key not in models:
            model = daqp.Model()
            if model.setup(H, f, A, bupper, blower, sense.copy(), break_points=break_points)[0] < 0:
                raise TaskqpError(f"DAQP could not set up the {problem.name} problem")
            model.settings = {"primal_tol": DAQP_TOLERANCE, "dual_tol": DAQP_TOLERANCE}
            models[key] = model
        items.append((models[key], H, f, A, bupper, blower, sense))

    def solve(item):
        model, H, f, A, bupper, blower, sense = item
        model.update(H=H, f=f, A=A, bupper=bupper, blower=blower, sense=sense.copy())
        return model.solve()

    return _cycling(items, solve)


def raw_cascade(problem, backend: str):
    """A callable solving, in turn, the level QPs the cascade on ``backend`` solves at each of
    the problem's states (recorded from a run through them), on a backend object of its own
    (warm-started from its previous solves where the backend does that)."""
    solver = HQP(problem.hierarchy, backend)
    recorded: list = []
    solve_level = solver._solve_level

    def record(rows, qp):
        recorded[-1].append((rows.index, qp))
        return solve_level(rows, qp)

    solver._solve_level = record  # type: ignore[method-assign]
    for state in problem.states:
        recorded.append([])
        solver.solve(state)
    qp_backend = make_backend(backend)

    def solve(qps):
        return [qp_backend.solve(qp, index) for index, qp in qps]

    return _cycling(recorded, solve)


def _time(problem, solvers: dict, repeat: int) -> dict[str, dict[str, float]]:
    calls = {name: problem.cycling(solver) for name, solver in solvers.items()}
    for name, solver in solvers.items():
        if name == "hqp-daqp-hierarchical":
            calls["raw-daqp-hierarchical"] = raw_daqp(problem, solver)
            calls["raw-daqp-hierarchical-model"] = raw_daqp_model(problem, solver)
            calls["raw-daqp-hierarchical-all-rows"] = raw_daqp(
                problem, HQP(problem.hierarchy, "daqp-hierarchical", prune_rows=False)
            )
        elif name.startswith("hqp-"):
            calls[f"raw-{solver.backend}"] = raw_cascade(problem, solver.backend)
    return {name: summarize(samples) for name, samples in time_calls(calls, repeat=repeat).items()}


def run(repeat: int) -> list[dict]:
    rows = []
    for problem in bench_problems():
        groups = [
            (repeat, [b for b in BACKENDS if b not in SLOW_BACKENDS]),
            (max(int(repeat * SLOW_REPEAT_FRACTION), 10), list(SLOW_BACKENDS)),
        ]
        for index, (count, backends) in enumerate(groups):
            solvers: dict = {"stpik": STPIK(problem.hierarchy)}  # timed in every group, for the ratios
            solvers.update({f"hqp-{b}": HQP(problem.hierarchy, b) for b in backends})
            timings = _time(problem, solvers, count)
            for name, stats in timings.items():
                if (name == "stpik" and index > 0) or name.startswith("raw-"):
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
                if name.startswith("hqp-"):
                    raw = timings[f"raw-{name[4:]}"]["median_us"]
                    rows[-1]["raw_us"] = raw
                    rows[-1]["ratio_to_raw"] = stats["median_us"] / raw
                if name == "hqp-daqp-hierarchical":
                    all_rows = timings["raw-daqp-hierarchical-all-rows"]["median_us"]
                    rows[-1]["raw_all_rows_us"] = all_rows
                    rows[-1]["ratio_to_raw_all_rows"] = stats["median_us"] / all_rows
                    model = timings["raw-daqp-hierarchical-model"]["median_us"]
                    rows[-1]["raw_model_us"] = model
                    rows[-1]["ratio_to_raw_model"] = stats["median_us"] / model
                    rows[-1]["target"] = f"ratio_to_raw <= {TARGET_RAW_RATIO:g}"
    return rows


BENCHMARK = Benchmark(
    name="hqp",
    description="HQP step time on every backend beside STPIK's, bench problems (a) and (b)",
    run=run,
)
