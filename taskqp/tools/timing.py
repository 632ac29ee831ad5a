"""Side-by-side timing: interleaved repeats, medians and percentiles (benchmarks only, never tests)."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def time_calls(
    functions: dict[str, Callable[[], object]], repeat: int = 2000, inner: int = 1
) -> dict[str, np.ndarray]:
    """Per-call durations [s] of each function, interleaved round-robin so that machine noise
    hits all of them alike. ``inner`` calls are timed together and divided."""
    names = list(functions)
    samples = {name: np.empty(repeat) for name in names}
    for fn in functions.values():  # warm-up
        fn()
    clock = time.perf_counter
    for r in range(repeat):
        for name in names:
            fn = functions[name]
            start = clock()
            for _ in range(inner):
                fn()
            samples[name][r] = (clock() - start) / inner
    return samples


def summarize(samples: np.ndarray) -> dict[str, float]:
    """Median, p95 and p99 in microseconds."""
    us = samples * 1e6
    return {
        "median_us": float(np.median(us)),
        "p95_us": float(np.percentile(us, 95)),
        "p99_us": float(np.percentile(us, 99)),
    }
