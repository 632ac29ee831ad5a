"""STPIK's task evaluation compiled: a hierarchy's tasks as a table, one numba call per step.

:class:`CompiledEvaluation` gives what :class:`taskqp.solvers.evaluation.Evaluator` gives STPIK
with ``set_based="activated"`` (the equality rows and CLIK rates of Eq. 2.43, the set-based
tasks past an activation threshold with the rates of Eq. 4.1, every task's error), already in
the weighted coordinates of Eq. (2.41) and in the flat format of
:class:`~taskqp.solvers.stpik.packed.PackedStep`. The tasks it covers are those of
:mod:`tasks.compiled`; a hierarchy with any other task (or a robot joint the compiled
kinematics do not cover) is not compiled, and :meth:`CompiledEvaluation.evaluate_packed`
returns None so that the caller runs the Python evaluator, which stays the reference. None is
also returned when a value, row or rate is not finite (the Python evaluator then raises the
error naming the task) and at the Euler angles' singularity (it raises there too).

Per step in Python only: the check that no task's gain, thresholds or reference was replaced
(``Task.revision``; the new values are then re-read, and the table is rebuilt when the
hierarchy's version changes), the time-varying references r(t) (evaluated by
``task.reference(t)``; constant ones are cached), the shapes of obstacle distances read from a
scene or a moving :class:`tasks.Obstacle`, and the report's dict of task errors.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import attrgetter

import numpy as np

from robots.chain import KinematicChain
from robots.errors import TaskqpError
from robots.state import State
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik.levels import Block
from taskqp.solvers.stpik.packed import SIDE_NAMES, PackedStep, unpack
from tasks import ObstacleDistance, SetBasedTask
from tasks.compiled import (
    COLUMNS_FLOAT,
    COLUMNS_INT,
    COLUMNS_REFERENCE,
    OK,
    REFERENCE_RATE,
    SHAPES,
    encode_shape,
    evaluate_activated,
    task_row,
    write_parameters,
)
from tasks.geometry import Obstacle
from tasks.references import Constant

_REVISION = attrgetter("revision")


@dataclass(slots=True)
class CompiledStep:
    """One compiled evaluation: the packed rows (weighted; the arrays are the evaluation's
    buffers, valid until its next call), every task's error (as ``Evaluation.task_errors``),
    the active tasks as (name, side) and their names in the packed order, and the packed step
    unpacked (:func:`~taskqp.solvers.stpik.packed.unpack`) for the Python search: the equality
    blocks per level and the active rows."""

    packed: PackedStep
    task_errors: dict[str, float]
    active: tuple[tuple[str, str], ...]
    names: tuple[str, ...]
    equality: tuple[Block, ...]
    active_rows: tuple[ActiveRow, ...]


class TaskTable:
    """The enabled tasks of one hierarchy version as arrays, and the buffers of their outputs."""

    def __init__(self, levels: list[list], nv: int) -> None:
        tasks = [(index, task) for index, level in enumerate(levels) for task in level]
        self.tasks = [task for _, task in tasks]
        self.names = [task.name for task in self.tasks]
        self.supported = True
        self.ints = np.zeros((len(tasks), COLUMNS_INT), dtype=np.int64)
        self.floats = np.zeros((len(tasks), COLUMNS_FLOAT))
        self.references = np.zeros((len(tasks), COLUMNS_REFERENCE))
        sizes = [0] * len(levels)
        row = 0
        for i, (index, task) in enumerate(tasks):
            set_based = isinstance(task, SetBasedTask)
            encoded = task_row(task, index, row)
            if encoded is None:
                self.supported = False
                return
            self.ints[i], self.floats[i] = encoded
            if not set_based:
                sizes[index] += task.dim
                row += task.dim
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
        self.eq_start = np.zeros(len(levels) + 1, dtype=np.int64)
        self.eq_start[1:] = np.cumsum(sizes)
        n_set = len(self.set_based)
        self.A = np.zeros((row, nv))
        self.r = np.zeros(row)
        self.rows = np.zeros((n_set, nv))
        self.rates = np.zeros(n_set)
        self.levels = np.zeros(n_set, dtype=np.int64)
        self.sides = np.zeros(n_set, dtype=np.int64)
        self.errors = np.zeros(len(tasks))
        self.active = np.zeros(len(tasks), dtype=np.int64)
        #: the step with no set-based task active (its arrays are the buffers above)
        self.idle = PackedStep(
            self.A, self.r, self.eq_start, self.rows[:0], self.rates[:0], self.levels[:0], self.sides[:0]
        )
        #: the equality blocks per level: views of A and r, the same at every step
        self.blocks = tuple(unpack(self.idle)[0])
        #: whether references or shapes are read at every step
        self.dynamic = bool(self.moving or self.shapes)
        #: the kernel's arguments after the configuration (set by CompiledEvaluation)
        self.arguments: tuple = ()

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


class CompiledEvaluation:
    """``CompiledEvaluation(hierarchy, weights_inv_sqrt).evaluate_packed(state, t)`` -> a
    :class:`CompiledStep`, or None where the Python evaluator must run (see the module docstring).

    Args (constructor):
        hierarchy: the hierarchy (its enabled tasks are re-read when its version changes).
        weights_inv_sqrt: W^(-1/2) (nv,) of Eq. (2.41), multiplying every Jacobian column
            (None: unweighted).
    """

    def __init__(self, hierarchy: Hierarchy, weights_inv_sqrt: np.ndarray | None = None) -> None:
        robot = hierarchy.robot
        self.hierarchy = hierarchy
        self.nv = robot.nv
        self._nq = robot.model.nq
        try:
            self.chain: KinematicChain | None = KinematicChain.of(robot)
        except TaskqpError:
            self.chain = None
        w = np.ones(self.nv) if weights_inv_sqrt is None else np.asarray(weights_inv_sqrt, dtype=float)
        self.weights = np.ascontiguousarray(w)
        self._version = -1
        self._table: TaskTable | None = None

    def table(self) -> TaskTable | None:
        """The current task table (rebuilt after a hierarchy change, its parameters re-read
        after a replaced gain, threshold or reference); None when the hierarchy is not covered."""
        table = self._table
        if self._version != self.hierarchy.version:
            table = TaskTable(self.hierarchy.enabled_levels(), self.nv) if self.chain is not None else None
            self._table = table = table if table is not None and table.supported else None
            if table is not None:
                chain = self.chain  # the kernel's arguments after the configuration, in its order
                table.arguments = (chain.joints, chain.geometry, table.ints, table.floats, table.references)  # type: ignore[union-attr]
                table.arguments += (self.weights, table.A, table.r, table.rows, table.rates, table.levels)
                table.arguments += (table.sides, table.errors, table.active)
            self._version = self.hierarchy.version
        elif table is not None:
            table.sync()
        return table

    @property
    def covers(self) -> bool:
        """Whether the hierarchy as it stands is evaluated compiled."""
        return self.table() is not None

    def prepare(self, state, t: float = 0.0) -> TaskTable | None:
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

    def evaluate_packed(self, state, t: float = 0.0) -> CompiledStep | None:
        """Every enabled task at a state, compiled.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.

        Returns:
            The :class:`CompiledStep`, or None: run the Python evaluator instead (not covered,
            a non-finite value, the Euler singularity).
        """
        table = self.prepare(state, t)
        if table is None:
            return None
        n_active, status = evaluate_activated(state.configuration, *table.arguments)
        if status != OK:
            return None
        names = table.names
        errors = dict(zip(names, table.errors.tolist()))
        if n_active == 0:
            return CompiledStep(table.idle, errors, (), (), table.blocks, ())
        packed = PackedStep(
            table.A,
            table.r,
            table.eq_start,
            table.rows[:n_active],
            table.rates[:n_active],
            table.levels[:n_active],
            table.sides[:n_active],
        )
        active_names = tuple([names[i] for i in table.active[:n_active].tolist()])
        sides = [SIDE_NAMES[s] for s in packed.sides.tolist()]
        return CompiledStep(
            packed,
            errors,
            tuple(zip(active_names, sides)),
            active_names,
            table.blocks,
            tuple(unpack(packed, active_names)[1]),
        )


__all__ = ["CompiledEvaluation", "CompiledStep", "TaskTable"]
