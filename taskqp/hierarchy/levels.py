"""The task hierarchy: ordered levels of equal-priority tasks, enabled and disabled at run time.

Enabling/disabling removes a task from (or returns it to) the hierarchy the solvers see; it is
not set-based activation, which the solvers decide each step from the task's value (§4.3.2).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Iterator, Sequence

import numpy as np

from robots import UVMS
from taskqp.errors import TaskqpError
from tasks import EqualityTask, SetBasedTask, Task

LevelSpec = Task | Sequence[Task]


class Hierarchy:
    """``Hierarchy([level, level, ...])``: a level is a task or a list of tasks; level 0 is
    the highest priority. Task names must be unique; all tasks share one robot."""

    def __init__(self, levels: Iterable[LevelSpec]) -> None:
        self._levels: list[list[Task]] = []
        self._disabled: set[str] = set()
        self._names: set[str] = set()  # every task's name: O(1) uniqueness checks
        self._robot: UVMS | None = None
        self.version = 0  # bumped on every structural change, so solvers can refresh caches
        if isinstance(levels, (Task, str, bytes)) or not isinstance(levels, Iterable):
            raise TaskqpError(
                f"Hierarchy needs a list of levels (each a task or a list of tasks), got {type(levels).__name__}"
            )
        for level in levels:
            self.append_level(level)
        if not self._levels:
            raise TaskqpError("a hierarchy needs at least one level")

    # ------------------------------------------------------------------ structure
    @staticmethod
    def _as_level(level: LevelSpec) -> list[Task]:
        if isinstance(level, Task):
            tasks = [level]
        elif isinstance(level, (str, bytes)) or not isinstance(level, Iterable):
            raise TaskqpError(
                f"a level is a task or a list of tasks (tasks.*), got {type(level).__name__} {level!r}"
            )
        else:
            tasks = list(level)
        if not tasks:
            raise TaskqpError("a level needs at least one task")
        for task in tasks:
            if not isinstance(task, (EqualityTask, SetBasedTask)):
                raise TaskqpError(f"a level holds equality or set-based tasks (tasks.*), got {task!r}")
        return tasks

    def _check_new(self, tasks: list[Task]) -> None:
        """Unique names and one robot; O(len(tasks)) with the name set (building N levels is linear)."""
        new_names = [t.name for t in tasks]
        duplicates = sorted({n for n in new_names if n in self._names} | _repeated(new_names))
        if duplicates:
            raise TaskqpError(
                f"task names must be unique in a hierarchy; repeated: {', '.join(duplicates)} (pass name=...)"
            )
        robot = self._robot if self._robot is not None else tasks[0].robot
        if any(t.robot is not robot for t in tasks):
            raise TaskqpError("all tasks of a hierarchy must be built on the same robot")

    def _register(self, tasks: list[Task]) -> None:
        self._names.update(t.name for t in tasks)
        if self._robot is None:
            self._robot = tasks[0].robot

    def append_level(self, level: LevelSpec) -> None:
        """Add a level below the others (lowest priority)."""
        self.insert_level(len(self._levels), level)

    def insert_level(self, index: int, level: LevelSpec) -> None:
        """Insert a level at priority ``index`` (0 = highest, ``len(self)`` = lowest)."""
        index = self._check_position(index, "insert_level index")
        tasks = self._as_level(level)
        self._check_new(tasks)
        self._levels.insert(index, tasks)
        self._register(tasks)
        self.version += 1

    def add_task(self, task: Task, level: int) -> None:
        """Add ``task`` to an existing level (equal priority with its tasks)."""
        if not isinstance(task, (EqualityTask, SetBasedTask)):
            raise TaskqpError(f"add_task needs an equality or set-based task (tasks.*), got {task!r}")
        target = self._level(level)
        self._check_new([task])
        target.append(task)
        self._register([task])
        self.version += 1

    def remove(self, name: str) -> Task:
        """Remove a task for good (an emptied level disappears)."""
        index, task = self._find(name)
        self._levels[index].remove(task)
        if not self._levels[index]:
            del self._levels[index]
        self._disabled.discard(name)
        self._names.discard(name)
        self.version += 1
        return task

    def move_level(self, index: int, to: int) -> None:
        """Reorder: move level ``index`` to priority ``to``."""
        index = self._check_index(index)
        to = self._check_index(to)
        level = self._levels.pop(index)
        self._levels.insert(to, level)
        self.version += 1

    def reorder(self, order: Sequence[int]) -> None:
        """Put the levels in the given order of their current indices."""
        if isinstance(order, (str, bytes)) or not isinstance(order, Iterable):
            raise TaskqpError(f"reorder needs a permutation of 0..{len(self._levels) - 1}, got {order!r}")
        order = list(order)
        if any(isinstance(i, bool) or not isinstance(i, (int, np.integer)) for i in order) or sorted(
            order
        ) != list(range(len(self._levels))):
            raise TaskqpError(f"reorder needs a permutation of 0..{len(self._levels) - 1}, got {list(order)}")
        self._levels = [self._levels[i] for i in order]
        self.version += 1

    # ------------------------------------------------------------------ enable / disable
    def disable(self, name: str) -> None:
        """Take a task out of the hierarchy the solvers see, keeping its place (§4.3.2)."""
        self._find(name)
        self._disabled.add(name)
        self.version += 1

    def enable(self, name: str) -> None:
        """Return a disabled task to its place."""
        self._find(name)
        self._disabled.discard(name)
        self.version += 1

    def is_enabled(self, name: str) -> bool:
        self._find(name)
        return name not in self._disabled

    # ------------------------------------------------------------------ queries
    @property
    def robot(self) -> UVMS:
        if self._levels:
            return self._levels[0][0].robot
        if self._robot is None:
            raise TaskqpError("this hierarchy holds no task, so no robot")
        return self._robot

    @property
    def levels(self) -> list[list[Task]]:
        """All levels (copies of the lists), disabled tasks included."""
        return [list(level) for level in self._levels]

    def enabled_levels(self) -> list[list[Task]]:
        """The levels the solvers see: disabled tasks left out, emptied levels kept as []."""
        return [[t for t in level if t.name not in self._disabled] for level in self._levels]

    def tasks(self) -> Iterator[Task]:
        for level in self._levels:
            yield from level

    def task(self, name: str) -> Task:
        return self._find(name)[1]

    def level_of(self, name: str) -> int:
        return self._find(name)[0]

    def __len__(self) -> int:
        return len(self._levels)

    def __repr__(self) -> str:
        body = "; ".join(
            ", ".join(t.name + ("" if t.name not in self._disabled else " (off)") for t in lvl)
            for lvl in self._levels
        )
        return f"Hierarchy([{body}])"

    def _find(self, name: str) -> tuple[int, Task]:
        if not isinstance(name, str):
            raise TaskqpError(f"a task is named by a string, got {type(name).__name__} {name!r}")
        for index, level in enumerate(self._levels):
            for task in level:
                if task.name == name:
                    return index, task
        raise TaskqpError(f"no task named {name!r}; tasks: {', '.join(t.name for t in self.tasks())}")

    def _check_index(self, index: int) -> int:
        """An existing level's index (negative counts from the lowest priority, as in a list)."""
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            raise TaskqpError(f"a level index is an integer, got {type(index).__name__} {index!r}")
        if not -len(self._levels) <= index < len(self._levels):
            raise TaskqpError(f"level index {index} out of range 0..{len(self._levels) - 1}")
        return int(index) % len(self._levels)

    def _check_position(self, index: int, what: str) -> int:
        """A place to insert a level: 0..len(self) (no silent clamping as list.insert does)."""
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
            raise TaskqpError(f"{what} is an integer, got {type(index).__name__} {index!r}")
        if not 0 <= index <= len(self._levels):
            raise TaskqpError(f"{what} {index} out of range 0..{len(self._levels)}")
        return int(index)

    def _level(self, index: int) -> list[Task]:
        return self._levels[self._check_index(index)]


def _repeated(names: list[str]) -> set[str]:
    return {name for name, count in Counter(names).items() if count > 1}
