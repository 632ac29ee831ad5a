"""A hierarchy's enabled tasks as the arrays of :mod:`tasks.compiled`, kept in step with the tasks.

:class:`TaskTable` encodes every enabled task with :func:`tasks.compiled.task_row` (tasks in
level order; an equality task's rows numbered among the stacked equality rows), or says the
hierarchy is not covered, and holds the output buffers of
:func:`tasks.compiled.evaluate_activated` (Eq. 2.43 / 4.1). Per step in Python only:
:meth:`TaskTable.sync` re-reads the gain, thresholds and reference of a task that replaced one
(``Task.revision``), and :meth:`TaskTable.refresh` evaluates the time-varying references r(t)
(constant ones are read once) and re-reads the shapes of obstacle distances looked up in a
scene or moving (:class:`tasks.Obstacle`).

:class:`CompiledTasks` keeps a solver's table current (rebuilt when the hierarchy's version
changes) and readies it for a step (:meth:`CompiledTasks.prepare`). Each solver's compiled
evaluation is one: STPIK's (:mod:`taskqp.solvers.stpik.compiled_evaluation`) and HQP's
(:mod:`taskqp.solvers.hqp.compiled_rows`), each with a table subclass adding its own buffers.
"""

from __future__ import annotations

from operator import attrgetter
from typing import Generic, TypeVar

import numpy as np

from robots.chain import KinematicChain
from robots.errors import TaskqpError
from robots.state import State
from taskqp.hierarchy.levels import Hierarchy
from tasks import ObstacleDistance, SetBasedTask
from tasks.compiled import (
    COLUMNS_FLOAT,
    COLUMNS_INT,
    COLUMNS_REFERENCE,
    REFERENCE_RATE,
    SHAPES,
    encode_shape,
    task_row,
    write_parameters,
)
from tasks.geometry import Obstacle
from tasks.references import Constant

_REVISION = attrgetter("revision")


class TaskTable:
    """``TaskTable(levels, nv)``: the tasks of ``levels`` (the enabled levels, each a list of
    tasks) as ``ints``, ``floats``, ``references``, and the buffers of
    :func:`tasks.compiled.evaluate_activated`'s outputs (``A``, ``r``, ``rows``, ``rates``,
    ``levels``, ``sides``, ``errors``, ``active``); ``supported`` False when a task is not
    covered (then nothing else is set)."""

    def __init__(self, levels: list[list], nv: int) -> None:
        tasks = [(index, task) for index, level in enumerate(levels) for task in level]
        self.tasks = [task for _, task in tasks]
        self.names = [task.name for task in self.tasks]
        #: each task's enabled level
        self.task_levels = [index for index, _ in tasks]
        self.ints = np.zeros((len(tasks), COLUMNS_INT), dtype=np.int64)
        self.floats = np.zeros((len(tasks), COLUMNS_FLOAT))
        self.references = np.zeros((len(tasks), COLUMNS_REFERENCE))
        #: rows of each level's stacked equality tasks
        self.equality_sizes = [0] * len(levels)
        self.supported = True
        row = 0
        for i, (index, task) in enumerate(tasks):
            encoded = task_row(task, index, row)
            if encoded is None:
                self.supported = False
                return
            self.ints[i], self.floats[i] = encoded
            if not isinstance(task, SetBasedTask):
                self.equality_sizes[index] += task.dim
                row += task.dim
        #: the number of stacked equality rows
        self.equality_rows = row
        #: where each level's equality rows start in A (and the end, last)
        self.eq_start = np.zeros(len(levels) + 1, dtype=np.int64)
        self.eq_start[1:] = np.cumsum(self.equality_sizes)
        self.equality = [(i, task) for i, task in enumerate(self.tasks) if not isinstance(task, SetBasedTask)]
        self.set_based = [task for task in self.tasks if isinstance(task, SetBasedTask)]
        #: equality tasks whose reference is evaluated at every step (not a Constant)
        self.moving: dict[int, tuple[object, int]] = {}
        for i, task in self.equality:
            self._read_reference(i, task)
        self.revisions = list(map(_REVISION, self.tasks))
        self.revision = sum(self.revisions)
        #: obstacle distances whose shape is read at every step (scene look-ups, moving obstacles)
        self.shapes = [
            (i, task)
            for i, task in enumerate(self.tasks)
            if type(task) is ObstacleDistance and (task.scene is not None or type(task.obstacle) is Obstacle)
        ]
        #: whether references or shapes are read at every step
        self.dynamic = bool(self.moving or self.shapes)
        n_set = len(self.set_based)
        self.A, self.r = np.zeros((row, nv)), np.zeros(row)
        self.rows, self.rates = np.zeros((n_set, nv)), np.zeros(n_set)
        self.levels = np.zeros(n_set, dtype=np.int64)
        self.sides = np.zeros(n_set, dtype=np.int64)
        self.errors = np.zeros(len(tasks))
        self.active = np.zeros(len(tasks), dtype=np.int64)
        #: evaluate_activated's arguments after the configuration, in its order (:meth:`bind`)
        self.arguments: tuple = ()

    def bind(self, chain: KinematicChain, weights: np.ndarray) -> None:
        """Set :attr:`arguments` for the robot's chain and the column weights W^(-1/2) (nv,)
        of Eq. (2.41) (ones: unweighted)."""
        self.arguments = (chain.joints, chain.geometry, self.ints, self.floats, self.references, weights)
        self.arguments += (self.A, self.r, self.rows, self.rates, self.levels, self.sides)
        self.arguments += (self.errors, self.active)

    def _write_reference(self, i: int, reference: tuple[np.ndarray, np.ndarray], dim: int) -> None:
        desired, rate = reference
        self.references[i, : len(desired)] = desired
        self.references[i, REFERENCE_RATE : REFERENCE_RATE + dim] = rate

    def _read_reference(self, i: int, task) -> None:
        reference = task.reference
        self.moving.pop(i, None)
        if type(reference) is Constant:
            self._write_reference(i, reference(0.0), task.dim)
        else:
            self.moving[i] = (reference, task.dim)

    def sync(self) -> None:
        """Re-read the gain, thresholds and reference of every task that replaced one since
        the last call (``Task.revision`` only grows: its sum is checked first)."""
        if sum(map(_REVISION, self.tasks)) == self.revision:
            return
        revisions = list(map(_REVISION, self.tasks))
        for i, (task, old, new) in enumerate(zip(self.tasks, self.revisions, revisions)):
            if old != new:
                write_parameters(task, self.floats[i])
                if not isinstance(task, SetBasedTask):
                    self._read_reference(i, task)
        self.revisions, self.revision = revisions, sum(revisions)
        self.dynamic = bool(self.moving or self.shapes)

    def refresh(self, t: float) -> bool:
        """Evaluate the moving references at t and re-read the per-step shapes.

        Args:
            t: time [s] on the references' clock.

        Returns:
            False when a reference or shape cannot be written (the Python path then decides).
        """
        try:
            for i, (reference, dim) in self.moving.items():
                self._write_reference(i, reference(t), dim)  # type: ignore[operator]
        except (ValueError, TypeError):
            return False
        for i, task in self.shapes:
            shape = task.obstacle
            if shape is not None and not isinstance(shape, (*SHAPES, Obstacle)):
                return False
            if not encode_shape(self.ints[i], self.floats[i], shape):
                return False
        return True


Table = TypeVar("Table", bound=TaskTable)


class CompiledTasks(Generic[Table]):
    """A hierarchy's current task table (of a subclass' kind, :meth:`_build`) on its robot's
    :class:`robots.chain.KinematicChain`; none when the hierarchy or the robot is not covered.

    Args (constructor):
        hierarchy: the hierarchy (its enabled tasks are re-read when its version changes).
    """

    def __init__(self, hierarchy: Hierarchy) -> None:
        robot = hierarchy.robot
        self.hierarchy = hierarchy
        self.nv = robot.nv
        self._nq = robot.model.nq
        try:
            self.chain: KinematicChain | None = KinematicChain.of(robot)
        except TaskqpError:
            self.chain = None
        self._version = -1
        self._table: Table | None = None

    def _build(self, levels: list[list], chain: KinematicChain) -> Table:
        """A table of the enabled ``levels``, bound to ``chain`` when supported."""
        raise NotImplementedError

    def table(self) -> Table | None:
        """The current task table (rebuilt after a hierarchy change, its parameters re-read
        after a replaced gain, threshold or reference); None when the hierarchy is not covered."""
        table = self._table
        if self._version != self.hierarchy.version:
            table = None
            if self.chain is not None:
                table = self._build(self.hierarchy.enabled_levels(), self.chain)
                if not table.supported:
                    table = None
            self._table = table
            self._version = self.hierarchy.version
        elif table is not None:
            table.sync()
        return table

    @property
    def covers(self) -> bool:
        """Whether the hierarchy as it stands is evaluated compiled."""
        return self.table() is not None

    def prepare(self, state, t: float = 0.0) -> Table | None:
        """The table ready for a step at (state, t): current, its moving references and
        per-step shapes refreshed at t; None where the Python evaluator must run (the
        hierarchy not covered, a reference or shape that cannot be written, not this robot's
        state).

        Args:
            state: the robot state.
            t: time [s] on the references' clock.

        Returns:
            The table (its ``arguments`` are the kernel's after the configuration), or None.
        """
        table = self.table()
        if table is None or (table.dynamic and not table.refresh(t)):
            return None
        if type(state) is not State or state.configuration.shape[0] != self._nq:
            return None  # not this robot's state: the Python path raises its TaskqpError
        return table


__all__ = ["CompiledTasks", "TaskTable"]
