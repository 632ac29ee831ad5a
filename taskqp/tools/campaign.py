"""Simulation campaigns: map one scene function over many scenes, losing only the scenes that fail.

In-process (``workers=1``), on a local pool of worker processes (the default, one per core), or
on a Dask cluster when given its scheduler address (``scheduler="tcp://host:8786"``; needs the
``cluster`` extra: ``pip install 'taskqp[cluster]'``).

On the local pool each worker process runs one scene at a time: a scene that raises is recorded
with its traceback, and a worker that exits or dies on a signal (a segfault in a C extension)
costs only the scene it was running; a new worker takes its place. With a ``journal`` path,
every finished scene (its result, or its failure with the traceback) is appended to a JSONL
file as it finishes; a campaign given the same journal again skips the scenes recorded there
(resume). Ctrl-C stops the workers at once and raises :class:`CampaignInterrupted`; what
finished is in the journal. In-process runs (``workers=1``) catch exceptions too, but a scene
that kills the process kills the campaign: use them for debugging.

:func:`run_campaign` returns :class:`CampaignResults`: the successful results in item order
(a list), and ``.failures``, one :class:`SceneFailure` per failed scene.
"""

from __future__ import annotations

import contextlib
import dataclasses
import fcntl
import hashlib
import json
import multiprocessing
import os
import signal
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Sequence
from multiprocessing.connection import wait
from pathlib import Path
from typing import Any, BinaryIO, TypeVar, cast

import numpy as np

from taskqp.errors import TaskqpError

Item = TypeVar("Item")
Result = TypeVar("Result")
Progress = Callable[[int, int, str], None]

JOURNAL_FORMAT = 2
#: Seconds between checks of the workers while waiting (bounds the reaction to Ctrl-C).
POLL_S = 0.2


@dataclasses.dataclass(frozen=True)
class SceneFailure:
    """One scene that did not return: ``kind`` is ``"exception"``, ``"exit"`` (the worker
    exited, with ``exit_code``) or ``"signal"`` (the worker died on a signal, e.g. SIGSEGV)."""

    index: int
    kind: str
    error: str
    traceback: str = ""
    exit_code: int | None = None


class CampaignResults(list):
    """The successful results in item order, with ``failures`` (:class:`SceneFailure`) and
    ``resumed`` (how many scenes were read back from the journal)."""

    def __init__(self, results: Iterable = (), failures: Sequence[SceneFailure] = (), resumed: int = 0):
        super().__init__(results)
        self.failures = list(failures)
        self.resumed = resumed

    def failure_summary(self) -> dict:
        """``{"count", "by_kind", "scenes": [{index, kind, error}]}`` for a summary.json."""
        kinds: dict[str, int] = {}
        for failure in self.failures:
            kinds[failure.kind] = kinds.get(failure.kind, 0) + 1
        return {
            "count": len(self.failures),
            "by_kind": kinds,
            "scenes": [{"index": f.index, "kind": f.kind, "error": f.error} for f in self.failures],
        }


class CampaignInterrupted(KeyboardInterrupt):
    """Ctrl-C during a campaign: the workers were stopped; ``done`` scenes are in ``journal``."""

    def __init__(self, done: int, total: int, journal: Path | None) -> None:
        where = f"; they are in {journal} and a rerun resumes from there" if journal else ""
        super().__init__(f"campaign interrupted after {done} of {total} scenes{where}")
        self.done, self.total, self.journal = done, total, journal


def to_json(value: Any) -> Any:
    """A JSON-compatible copy: dataclasses as dicts, numpy arrays and scalars as lists and numbers,
    non-finite floats as None / "inf" / "-inf"."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): to_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_json(value.tolist())
    if isinstance(value, np.generic):
        return to_json(value.item())
    if isinstance(value, float) and not np.isfinite(value):
        return None if np.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, Path):
        return str(value)
    return value


# ---------------------------------------------------------------------------------- journal
class Journal:
    """An append-only JSONL record of a campaign: a header naming the campaign, then one line per
    finished scene, carrying the scene's index and the key (hash) of its item. A record counts
    only for the item it was made from, so a campaign grown to more scenes reuses the ones done."""

    def __init__(self, path: Path | str, label: str, keys: Sequence[str]) -> None:
        self.path = Path(path)
        self.label, self.keys = label, list(keys)
        self.records: dict[int, dict] = {}
        self._handle: BinaryIO | None = None

    def open(self) -> Journal:
        """Lock the file, read what a previous run recorded (checking it is this campaign's),
        and append from there."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        handle = self.path.open("a+b")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            raise TaskqpError(f"another run of this campaign is writing {self.path}; wait for it") from None
        try:
            handle.seek(0)
            data = handle.read()
            if data and not data.endswith(b"\n"):  # a line cut short by a killed writer
                data = data[: data.rfind(b"\n") + 1]
                handle.truncate(len(data))
            self._parse(data)
        except BaseException:
            handle.close()
            raise
        self._handle = handle
        if not data:
            self._write({"journal": JOURNAL_FORMAT, "campaign": self.label, "items": len(self.keys)})
        return self

    def _parse(self, data: bytes) -> None:
        lines = data.decode("utf-8", errors="replace").splitlines()
        if not lines:
            return
        try:
            header = json.loads(lines[0])
        except ValueError:
            header = {}
        if header.get("journal") != JOURNAL_FORMAT or header.get("campaign") != self.label:
            raise TaskqpError(
                f"{self.path} is the journal of another campaign ({header.get('campaign')!r}, not "
                f"{self.label!r}); delete it or give another journal path"
            )
        for line in lines[1:]:
            with contextlib.suppress(ValueError):
                record = json.loads(line)
                index = record.get("index") if isinstance(record, dict) else None
                if (
                    isinstance(index, int)
                    and 0 <= index < len(self.keys)
                    and record.get("key") == self.keys[index]
                ):
                    self.records[index] = record

    def _write(self, record: dict) -> None:
        if self._handle is None:
            raise TaskqpError(f"journal {self.path} is not open")
        self._handle.write((json.dumps(record, allow_nan=False, default=repr) + "\n").encode("utf-8"))
        self._handle.flush()

    def add(self, record: dict) -> None:
        record = {**record, "key": self.keys[record["index"]]}
        self.records[record["index"]] = record
        if self._handle is not None:
            self._write(record)

    def close(self) -> None:
        if self._handle is not None:
            with contextlib.suppress(OSError):
                os.fsync(self._handle.fileno())
            self._handle.close()
            self._handle = None


def item_key(item: Any) -> str:
    """The journal key of an item: a hash of its repr (dataclasses and tuples of numbers repr exactly)."""
    return hashlib.sha256(repr(item).encode()).hexdigest()[:16]


def _ok_record(index: int, result: Any, elapsed: float, encode: Callable) -> dict:
    return {"index": index, "status": "ok", "elapsed_s": elapsed, "result": to_json(encode(result))}


def _failure_record(failure: SceneFailure) -> dict:
    return {"index": failure.index, "status": "failed", **to_json(failure)}


# ---------------------------------------------------------------------------------- runner
def run_campaign(
    function: Callable[[Item], Result],
    items: Iterable[Item],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: Progress | None = None,
    label: str = "campaign",
    connect_timeout: float = 10.0,
    journal: Path | str | None = None,
    encode: Callable[[Result], Any] | None = None,
    decode: Callable[[Any], Result] | None = None,
) -> CampaignResults:
    """``[function(item) for item in items]`` in parallel, keeping every scene that finishes.

    Args:
        function: a module-level function (importable by the workers); items and results picklable.
        items: the scenes.
        workers: local processes (default: the machine's cores; 1 runs in this process).
        scheduler: a Dask scheduler address; takes precedence over ``workers``.
        progress: called as ``progress(done, total, label)`` when a scene finishes.
        label: the campaign's name in progress reports and in the journal.
        connect_timeout: [s] bound on the wait for the Dask scheduler.
        journal: JSONL file: finished scenes are appended as they finish; scenes found there
            from an earlier run of the same campaign (same label, same item at the same index)
            are not run again.
        encode, decode: a result to a JSON-compatible value and back (default: identity; the
            journal stores :func:`to_json` of the encoded value).

    Returns:
        The successful results in item order, with ``.failures`` and ``.resumed``.

    Raises:
        CampaignInterrupted: on Ctrl-C, after stopping the workers.
    """
    items = list(items)
    encode = encode or (lambda result: result)
    decode = decode or (lambda value: value)
    report = progress or (lambda done, total, text: None)
    pool_size = (os.cpu_count() or 1) if workers is None else int(workers)
    if scheduler is None and pool_size < 1:
        raise TaskqpError(f"workers must be >= 1, got {pool_size}")
    book = Journal(journal, label, [item_key(item) for item in items]) if journal is not None else None
    results: dict[int, Any] = {}
    failures: dict[int, SceneFailure] = {}
    if book is not None:
        book.open()
        for index, record in book.records.items():
            if record.get("status") == "ok":
                results[index] = decode(record.get("result"))
            elif record.get("status") == "failed":
                fields = {f.name for f in dataclasses.fields(SceneFailure)}
                failures[index] = SceneFailure(**{k: v for k, v in record.items() if k in fields})
    resumed = len(results) + len(failures)
    todo = [(i, item) for i, item in enumerate(items) if i not in results and i not in failures]
    total = len(items)

    def finished(index: int, outcome: Any, elapsed: float) -> None:
        if isinstance(outcome, SceneFailure):
            failures[index] = outcome
            record = _failure_record(outcome)
        else:
            results[index] = outcome
            record = _ok_record(index, outcome, elapsed, encode)
        if book is not None:
            book.add(record)
        report(len(results) + len(failures), total, label)

    try:
        if todo:
            if scheduler is not None:
                _on_dask(function, todo, scheduler, finished, connect_timeout)
            elif pool_size == 1 or len(todo) == 1:
                _in_process(function, todo, finished)
            else:
                _on_pool(function, todo, min(pool_size, len(todo)), finished)
    except KeyboardInterrupt:
        raise CampaignInterrupted(len(results) + len(failures), total, book.path if book else None) from None
    finally:
        if book is not None:
            book.close()
    return CampaignResults(
        [results[i] for i in sorted(results)], [failures[i] for i in sorted(failures)], resumed
    )


def _capture(function: Callable, item: Any) -> tuple[bool, Any, float]:
    start = time.perf_counter()
    try:
        return True, function(item), time.perf_counter() - start
    except Exception as err:  # a failing scene is data, not a crash of the campaign
        return False, (f"{type(err).__name__}: {err}", traceback.format_exc()), time.perf_counter() - start


def _in_process(function: Callable, todo: list, finished: Callable) -> None:
    for index, item in todo:
        ok, value, elapsed = _capture(function, item)
        finished(index, value if ok else SceneFailure(index, "exception", *value), elapsed)


def _worker_main(connection, function: Callable) -> None:
    """A pool worker: receive (index, item), send back the outcome, until told to stop (None)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    while True:
        try:
            task = connection.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        index, item = task
        ok, value, elapsed = _capture(function, item)
        try:
            connection.send((index, ok, value, elapsed))
        except Exception as err:  # an unpicklable result is that scene's failure
            message = f"the result could not be sent back: {type(err).__name__}: {err}"
            connection.send((index, False, (message, traceback.format_exc()), elapsed))


class _Pool:
    """Worker processes, each running one scene at a time; a dead worker is replaced."""

    def __init__(self, function: Callable, size: int) -> None:
        self.function = function
        self.context = multiprocessing.get_context("spawn")  # workers start clean (no inherited locks)
        self.size = size
        self.workers: dict[Any, list] = {}  # connection -> [process, (index, started) or None]

    def start_worker(self) -> None:
        parent, child = self.context.Pipe()
        process = self.context.Process(target=_worker_main, args=(child, self.function), daemon=True)
        process.start()
        child.close()
        self.workers[parent] = [process, None]

    def assign(self, connection, todo: deque) -> None:
        if todo:
            index, item = todo.popleft()
            self.workers[connection][1] = (index, time.perf_counter())
            connection.send((index, item))
        else:
            with contextlib.suppress(OSError):
                connection.send(None)
            self.workers[connection][1] = None

    def stop(self) -> None:
        for process, _ in self.workers.values():
            if process.is_alive():
                process.kill()
        for connection, (process, _) in self.workers.items():
            process.join(timeout=1.0)
            connection.close()
        self.workers.clear()


def _death(index: int, exit_code: int | None) -> SceneFailure:
    if exit_code is not None and exit_code < 0:
        try:
            name = signal.Signals(-exit_code).name
        except ValueError:
            name = f"signal {-exit_code}"
        return SceneFailure(
            index, "signal", f"the worker died on {name} while running this scene", "", exit_code
        )
    message = f"the worker exited with status {exit_code} while running this scene"
    return SceneFailure(index, "exit", message, "", exit_code)


def _on_pool(function: Callable, todo: list, size: int, finished: Callable) -> None:
    queue = deque(todo)
    pool = _Pool(function, size)
    try:
        for _ in range(size):
            pool.start_worker()
        for connection in list(pool.workers):
            pool.assign(connection, queue)
        while any(job is not None for _, job in pool.workers.values()):
            sentinels = {process.sentinel: conn for conn, (process, _) in pool.workers.items()}
            ready = wait([*pool.workers, *sentinels], timeout=POLL_S)
            for connection in [cast(Any, r) for r in ready if r in pool.workers]:
                try:
                    index, ok, value, elapsed = connection.recv()
                except (EOFError, OSError):
                    continue  # the worker died: its sentinel reports it below
                finished(index, value if ok else SceneFailure(index, "exception", *value), elapsed)
                pool.workers[connection][1] = None
                pool.assign(connection, queue)
            for sentinel in [r for r in ready if r in sentinels]:
                connection = sentinels[sentinel]
                process, job = pool.workers.pop(connection)
                process.join()
                connection.close()
                if job is not None:
                    finished(job[0], _death(job[0], process.exitcode), time.perf_counter() - job[1])
                if queue:
                    pool.start_worker()
                    pool.assign(next(reversed(pool.workers)), queue)
    finally:
        pool.stop()


def _on_dask(function, todo: list, scheduler: str, finished: Callable, connect_timeout: float) -> None:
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
    futures: list = []
    try:
        futures = client.map(_capture, [function] * len(todo), [item for _, item in todo], pure=False)
        index = {future.key: i for future, (i, _) in zip(futures, todo)}
        for future in dask_completed(futures):
            i = index[future.key]
            try:
                ok, value, elapsed = future.result()
            except Exception as err:  # e.g. KilledWorker: the scene took its workers down
                finished(
                    i, SceneFailure(i, "exit", f"{type(err).__name__}: {err}", traceback.format_exc()), 0.0
                )
                continue
            finished(i, value if ok else SceneFailure(i, "exception", *value), elapsed)
    finally:
        with contextlib.suppress(Exception):
            client.cancel(futures)
        client.close()
