"""``taskqp bench dynamics``: simulated closed-loop steps per second (law + allocation + actuators +
RK4 plant), plain numpy vs the compiled CasADi step, in one interleaved run on one core.

Rows: numpy (one Python step per sample); compiled, one call per sample (the per-call overhead
of casadi.external dominates); compiled, 1000 samples per call (mapaccum); the CasADi VM, 1000
samples per call. Targets (issue 7): compiled >= 10x numpy and >= 20,000 steps/s.
"""

from __future__ import annotations

import numpy as np

import robots
from taskqp.control import ClosedLoop
from taskqp.control.references import PoseSegment, pose_references
from taskqp.control.tuning import adaptive_law
from taskqp.tools.registry import Benchmark
from taskqp.tools.timing import summarize, time_calls

BATCH = 1000
SINGLE = 50


def _loops() -> dict[str, ClosedLoop]:
    v = robots.bluerov2_heavy()
    layout = robots.bluerov2_heavy_layout()
    law = adaptive_law(v)
    return {
        "adaptive 3.18 + 8 static thrusters": ClosedLoop(v, law, robots.IdealThrusters(layout, 30.4)),
        "adaptive 3.18 + 8 Yoerger thrusters": ClosedLoop(
            v, law, robots.ThrusterDynamics(layout, robots.t200())
        ),
    }


def run(repeat: int) -> list[dict]:
    samples = max(3, min(int(repeat), 200))
    refs = pose_references([PoseSegment(BATCH * 0.01, position=(0.5, 0.0, 0.2), rpy=(0.0, 0.0, 0.5))], 0.01)
    current = np.array([0.2, 0.2, 0.0])
    rows = []
    for label, loop in _loops().items():
        x0 = loop.initial_state()
        batch = loop.compiled(BATCH, "compiled")
        vm = loop.compiled(BATCH, "vm")
        single = loop.step_function("compiled")
        refs_T, cur_T = refs.T.copy(), np.tile(current, (BATCH, 1)).T.copy()

        def numpy_steps():
            x = x0
            for k in range(SINGLE):
                x, _ = loop.step(x, refs[k], current)

        def compiled_single():
            x = x0
            for k in range(SINGLE):
                x, _ = single(x, refs[k], current)

        timings = time_calls(
            {
                "numpy": numpy_steps,
                "single": compiled_single,
                "batch": lambda: batch(x0, refs_T, cur_T),
                "vm": lambda: vm(x0, refs_T, cur_T),
            },
            repeat=samples,
        )
        per_step = {
            "numpy": summarize(timings["numpy"])["median_us"] / SINGLE,
            "single": summarize(timings["single"])["median_us"] / SINGLE,
            "batch": summarize(timings["batch"])["median_us"] / BATCH,
            "vm": summarize(timings["vm"])["median_us"] / BATCH,
        }
        for path, name in (
            ("numpy", "numpy, 1 step/call"),
            ("single", "compiled C, 1 step/call"),
            ("batch", f"compiled C, {BATCH} steps/call"),
            ("vm", f"CasADi VM, {BATCH} steps/call"),
        ):
            rows.append(
                {
                    "loop": label,
                    "path": name
                    if path != "batch" or batch.backend == "compiled"
                    else name + " (no compiler: VM)",
                    "us_per_step": per_step[path],
                    "steps_per_s": 1e6 / per_step[path],
                    "x_numpy": per_step["numpy"] / per_step[path],
                    "target": {"batch": ">= 10x numpy, >= 20000 steps/s"}.get(path, ""),
                }
            )
    return rows


BENCHMARK = Benchmark(
    name="dynamics",
    description="closed-loop simulated steps/s: numpy vs compiled CasADi (1 and 1000 steps per call) vs VM",
    run=run,
)
