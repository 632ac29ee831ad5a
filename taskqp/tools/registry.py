"""Experiments and benchmarks found through entry points, so the CLI never imports them directly.

A distribution registers ``name = "module:OBJECT"`` under the groups ``taskqp.experiments``
(an :class:`Experiment`) or ``taskqp.benchmarks`` (a :class:`Benchmark`); users' own packages
can register theirs the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

from taskqp.errors import TaskqpError

EXPERIMENT_GROUP = "taskqp.experiments"
BENCHMARK_GROUP = "taskqp.benchmarks"


@dataclass(frozen=True)
class Option:
    """A command-line option of an experiment: ``--name VALUE`` (a flag when type is bool)."""

    name: str
    type: type
    default: Any
    help: str


@dataclass
class RunContext:
    """What an experiment run gets: where to write, its options, a progress reporter, and where
    to leave its 3-D scenes (``add_scene``) for ``taskqp run NAME --view``."""

    out_dir: Path
    options: dict[str, Any]
    progress: Callable[[int, int, str], None] = field(default=lambda done, total, label: None)
    scenes: list[tuple[str, Any, Any]] = field(default_factory=list)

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
