"""Simulation campaigns: map one scene function over many scenes.

In-process (``workers=1``), on a local process pool (the default, one worker per core), or on
a Dask cluster when given its scheduler address (``scheduler="tcp://host:8786"``; needs the
``cluster`` extra: ``pip install 'taskqp[cluster]'``). Results come back in the order of the
items whatever the order of completion, and progress is reported as scenes finish.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TypeVar

from taskqp.errors import TaskqpError

Item = TypeVar("Item")
Result = TypeVar("Result")
Progress = Callable[[int, int, str], None]


def run_campaign(
    function: Callable[[Item], Result],
    items: Iterable[Item],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
    label: str = "campaign",
    connect_timeout: float = 10.0,
) -> list[Result]:
    """``[function(item) for item in items]``, in parallel.

    ``function`` must be importable by the workers (a module-level function) and its items and
    results picklable. ``workers``: local processes (default: the machine's cores; 1 runs in
    this process, for debugging and tests). ``scheduler``: a Dask scheduler address, which
    takes precedence over ``workers``; ``connect_timeout`` [s] bounds the wait for it.
    """
    items = list(items)
    report = progress or (lambda done, total, text: None)
    if not items:
        return []
    if scheduler is not None:
        return _on_dask(function, items, scheduler, report, label, connect_timeout)
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise TaskqpError(f"workers must be >= 1, got {workers}")
    if workers == 1 or len(items) == 1:
        results = []
        for done, item in enumerate(items, start=1):
            results.append(function(item))
            report(done, len(items), label)
        return results
    return _on_pool(function, items, min(workers, len(items)), report, label)


def _collect(futures: dict, total: int, report: Progress, label: str, completed: Iterable) -> list:
    results: list = [None] * total
    for done, future in enumerate(completed, start=1):
        results[futures[future]] = future.result()
        report(done, total, label)
    return results


def _on_pool(function, items: Sequence, workers: int, report: Progress, label: str) -> list:
    # spawn: workers start clean (no inherited BLAS threads or locks from the parent)
    with ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = {pool.submit(function, item): i for i, item in enumerate(items)}
        return _collect(futures, len(items), report, label, as_completed(futures))


def _on_dask(
    function, items: Sequence, scheduler: str, report: Progress, label: str, connect_timeout: float
) -> list:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError as err:
        raise TaskqpError(
            "a Dask scheduler was given but Dask is not installed: pip install 'taskqp[cluster]'"
        ) from err
    try:
        client = Client(scheduler, timeout=f"{connect_timeout}s")
    except (OSError, TimeoutError) as err:
        raise TaskqpError(f"cannot reach the Dask scheduler at {scheduler!r}: {err}") from err
    try:
        futures = client.map(function, items, pure=False)
        index = {future: i for i, future in enumerate(futures)}
        return _collect(index, len(items), report, label, dask_completed(futures))
    finally:
        client.close()
