"""Experiments and benchmarks found through entry points, so the CLI never imports them directly.

A distribution registers ``name = "module:OBJECT"`` under the groups ``taskqp.experiments``
(an :class:`Experiment`) or ``taskqp.benchmarks`` (a :class:`Benchmark`); users' own packages
can register theirs the same way.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from taskqp.errors import TaskqpError

EXPERIMENT_GROUP = "taskqp.experiments"
BENCHMARK_GROUP = "taskqp.benchmarks"


#: Options that change how a campaign runs, not what it computes (left out of journal names).
EXECUTION_OPTIONS = frozenset({"workers", "scheduler"})


@dataclass(frozen=True)
class Option:
    """A command-line option of an experiment: ``--name VALUE`` (a flag when type is bool).

    ``minimum``/``maximum`` bound a number (inclusive), ``choices`` lists the valid values;
    the CLI checks them, and that floats are finite, before the experiment runs.
    """

    name: str
    type: type
    default: Any
    help: str
    minimum: float | None = None
    maximum: float | None = None
    choices: tuple | None = None

    def check(self, value: Any) -> None:
        """Raise TaskqpError naming the option and what is valid when ``value`` is not."""
        flag = "--" + self.name.replace("_", "-")
        if self.choices is not None and value not in self.choices:
            raise TaskqpError(f"{flag} must be one of {', '.join(map(str, self.choices))}, got {value!r}")
        if self.type in (int, float) and not isinstance(value, bool):
            if isinstance(value, float) and not math.isfinite(value):
                raise TaskqpError(f"{flag} must be a finite number, got {value}")
            if self.minimum is not None and value < self.minimum:
                raise TaskqpError(f"{flag} must be >= {self.minimum:g}, got {value}")
            if self.maximum is not None and value > self.maximum:
                raise TaskqpError(f"{flag} must be <= {self.maximum:g}, got {value}")


@dataclass
class RunContext:
    """What an experiment run gets: where to write, its options, a progress reporter, and where
    to leave its 3-D scenes (``add_scene``) for ``taskqp run NAME --view``.

    ``out_dir`` is the run's own (fresh) folder; ``journal_dir``, when set, holds the campaign
    journals that survive an interrupted run so that the same command resumes it.
    """

    out_dir: Path
    options: dict[str, Any]
    progress: Callable[[int, int, str], None] = field(default=lambda done, total, label: None)
    scenes: list[tuple[str, Any, Any]] = field(default_factory=list)
    experiment: str = "experiment"
    journal_dir: Path | None = None
    #: the journals handed out by :meth:`journal` (the CLI moves them into the run's folder)
    journals: list[Path] = field(default_factory=list)

    def journal(self, name: str = "scenes", *, shared_by: tuple[str, ...] = ()) -> Path | None:
        """The JSONL journal of this run's campaign ``name`` (None when the run keeps none):
        one file per experiment and options (``workers``/``scheduler`` aside). Options in
        ``shared_by`` (e.g. ``("scenes",)`` when scene i does not depend on how many there are)
        share one journal, so a larger campaign reuses the scenes a smaller one finished."""
        if self.journal_dir is None:
            return None
        ignored = EXECUTION_OPTIONS | set(shared_by)
        relevant = {k: v for k, v in sorted(self.options.items()) if k not in ignored}
        key = hashlib.sha256(json.dumps(relevant, default=str).encode()).hexdigest()[:12]
        path = self.journal_dir / f"{self.experiment}-{name}-{key}.jsonl"
        if path not in self.journals:
            self.journals.append(path)
        return path

    def add_scene(self, label: str, log, hierarchy) -> None:
        """Offer a run (a SimulationLog and the hierarchy that made it) for the 3-D replay."""
        self.scenes.append((str(label), log, hierarchy))


@dataclass(frozen=True)
class Experiment:
    """A reproduction or campaign: ``run(ctx)`` writes figures into ``ctx.out_dir`` and returns
    the summary (JSON-serialisable), which the CLI saves as ``summary.json``."""

    name: str
    description: str
    run: Callable[[RunContext], dict]
    options: tuple[Option, ...] = ()


@dataclass(frozen=True)
class Benchmark:
    """A timing benchmark: ``run(repeat)`` returns rows (dicts) printed as one table."""

    name: str
    description: str
    run: Callable[[int], list[dict]]


def _load(group: str, kind: type) -> dict[str, Any]:
    found = {}
    for point in entry_points(group=group):
        obj = point.load()
        if not isinstance(obj, kind):
            raise TaskqpError(f"entry point {point.name!r} in {group} is not a {kind.__name__}: {obj!r}")
        found[point.name] = obj
    return dict(sorted(found.items()))


def experiments() -> dict[str, Experiment]:
    return _load(EXPERIMENT_GROUP, Experiment)


def benchmarks() -> dict[str, Benchmark]:
    return _load(BENCHMARK_GROUP, Benchmark)


def lookup(kind: str, name: str, table: dict[str, Any]) -> Any:
    try:
        return table[name]
    except KeyError:
        raise TaskqpError(
            f"unknown {kind} {name!r}; available: {', '.join(table) or '(none registered)'}"
        ) from None
