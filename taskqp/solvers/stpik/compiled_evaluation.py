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

The table and its upkeep are the shared :class:`taskqp.solvers.task_table.TaskTable` (per
step in Python only: the check that no task's gain, thresholds or reference was replaced, the
time-varying references r(t), the per-step obstacle shapes), which HQP's compiled evaluation
uses too; the report's dict of task errors is built here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.chain import KinematicChain
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik.levels import Block
from taskqp.solvers.stpik.packed import SIDE_NAMES, PackedStep, unpack
from taskqp.solvers.task_table import CompiledTasks, TaskTable
from tasks.compiled import OK, evaluate_activated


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


class StepTable(TaskTable):
    """The shared task table with STPIK's views of its buffers: the step with no set-based task
    active and the equality blocks per level (the same objects at every step)."""

    def __init__(self, levels: list[list], nv: int) -> None:
        super().__init__(levels, nv)
        if not self.supported:
            return
        #: the step with no set-based task active (its arrays are the table's buffers)
        self.idle = PackedStep(
            self.A, self.r, self.eq_start, self.rows[:0], self.rates[:0], self.levels[:0], self.sides[:0]
        )
        #: the equality blocks per level: views of A and r, the same at every step
        self.blocks = tuple(unpack(self.idle)[0])


class CompiledEvaluation(CompiledTasks[StepTable]):
    """``CompiledEvaluation(hierarchy, weights_inv_sqrt).evaluate_packed(state, t)`` -> a
    :class:`CompiledStep`, or None where the Python evaluator must run (see the module docstring).

    Args (constructor):
        hierarchy: the hierarchy (its enabled tasks are re-read when its version changes).
        weights_inv_sqrt: W^(-1/2) (nv,) of Eq. (2.41), multiplying every Jacobian column
            (None: unweighted).
    """

    def __init__(self, hierarchy: Hierarchy, weights_inv_sqrt: np.ndarray | None = None) -> None:
        super().__init__(hierarchy)
        w = np.ones(self.nv) if weights_inv_sqrt is None else np.asarray(weights_inv_sqrt, dtype=float)
        self.weights = np.ascontiguousarray(w)

    def _build(self, levels: list[list], chain: KinematicChain) -> StepTable:
        table = StepTable(levels, self.nv)
        if table.supported:
            table.bind(chain, self.weights)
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


__all__ = ["CompiledEvaluation", "CompiledStep", "StepTable"]
