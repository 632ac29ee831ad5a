"""HQP's task evaluation: every equality row, and only the set-based rows that can bind.

A set-based task gives the row lo <= c zeta <= hi with lo = (sigma_s,l - sigma)/dt and
hi = (sigma_s,u - sigma)/dt (:func:`taskqp.solvers.evaluation.rate_bounds`). Every QP of HQP
keeps |zeta_i| <= b_i (the velocity limits, hard), so |c zeta| <= sum_i |c_i| b_i = L. When
lo < -L - PRUNE_MARGIN and hi > L + PRUNE_MARGIN the row holds, with at least PRUNE_MARGIN to
spare, at every point of every level's feasible set: its slack is 0 at every optimum and it is
never active, so dropping it leaves every level's set of optima, hence the solution, unchanged
(the last, minimum-norm level has a unique optimum). A task far inside its safety thresholds
whose rate cannot reach them within the velocity limits over one step is such a row; its
slack (0) and its not binding are what the report gives for it.

Where :mod:`tasks.compiled` covers the hierarchy, a step is one numba call
(:class:`taskqp.solvers.hqp.compiled_rows.CompiledBindingRows`; ``compiled=False`` turns it
off, and so do ``TASKQP_COMPILED=0`` and ``taskqp.solvers.stpik.kernels.use_compiled(False)``
around building the evaluator). Otherwise, and whenever the compiled path declines a step, the
Python path here runs, the reference: joint limits (:class:`tasks.JointLimit`, c = e_i,
L = b_i) evaluated for a whole level at once (their values are joint coordinates); every other
task as :class:`taskqp.solvers.evaluation.Evaluator` does, with the same formulas, so the rows
kept are bitwise the Evaluator's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from taskqp.errors import SolverError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.evaluation import (
    Evaluation,
    Evaluator,
    LevelRows,
    checked_jacobian,
    clik_reference,
    rate_bounds,
    stacked_equality,
)
from taskqp.solvers.hqp.compiled_rows import CompiledBindingRows
from taskqp.solvers.joint_limits import is_joint_limit, one_coordinate_joints
from taskqp.solvers.stpik import kernels
from tasks import JointLimit, SetBasedTask

#: A set-based row is dropped only when it holds with this much to spare [task units/s] at
#: every velocity within the limits (module doc); above the report's binding tolerance (1e-7),
#: so a dropped row is never reported binding, and far above the round-off of c zeta.
PRUNE_MARGIN = 1e-6


class _JointGroup:
    """The joint limits of one level: per task (position among the level's set-based tasks,
    task, joint, velocity column, Jacobian row e_i^T of Eq. 4.32), evaluated in plain Python
    floats (a value is one joint coordinate), with the formulas of Thresholds.classify and
    rate_bounds."""

    def __init__(self, tasks: list[tuple[int, JointLimit]], robot) -> None:
        offset = robot.nv - robot.n_joints
        entries = []
        for position, task in tasks:
            row = np.zeros(robot.nv)
            row[offset + task.joint] = 1.0
            entries.append((position, task, task.joint, offset + task.joint, row))
        self.entries = tuple(entries)


@dataclass(frozen=True)
class _Level:
    """One enabled level: its equality tasks, its set-based tasks (in order), the joint
    limits among them as a :class:`_JointGroup` and the others as (position, task)."""

    index: int
    equality: tuple
    equality_names: tuple[str, ...]
    set_names: tuple[str, ...]
    joints: _JointGroup | None
    others: tuple[tuple[int, SetBasedTask], ...]


class BindingRowsEvaluator:
    """``BindingRowsEvaluator(hierarchy, dt).evaluate(state, t, limits) -> Evaluation`` with
    the set-based rows that can bind only (module doc).

    Args (constructor):
        hierarchy: the hierarchy.
        dt: the control period [s] of the rate bounds.
        compiled: evaluate compiled where covered (None: ``kernels.enabled()``); False: the
            Python path only.
    """

    def __init__(self, hierarchy: Hierarchy, dt: float, compiled: bool | None = None) -> None:
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        self.nv = self.robot.nv
        self.dt = float(dt)
        self._reference = Evaluator(hierarchy, set_based="bounds", dt=dt)  # names the non-finite task
        self._version = -1
        self._levels: list[_Level] = []
        self._empty = np.zeros((0, self.nv))
        self._none = np.zeros(0)
        self._errors_template: dict[str, float] = {}
        self._slacks_template: dict[str, float] = {}
        self._joints_exact = one_coordinate_joints(self.robot)
        if compiled is None:
            compiled = kernels.enabled()
        self.compiled: CompiledBindingRows | None = (
            CompiledBindingRows(hierarchy, self.dt, PRUNE_MARGIN, self._joints_exact) if compiled else None
        )

    def zero_slacks(self) -> dict[str, float]:
        """{name: 0.0} for every enabled set-based task, in the hierarchy's order (the slacks of
        the dropped rows; a solver overwrites the kept ones')."""
        self.plan()
        return dict(self._slacks_template)

    def plan(self) -> list[_Level]:
        """The enabled levels, rebuilt when the hierarchy's version changes."""
        if self._version != self.hierarchy.version:
            levels: list[_Level] = []
            names: list[str] = []
            for index, tasks in enumerate(self.hierarchy.enabled_levels()):
                equality = tuple(t for t in tasks if not isinstance(t, SetBasedTask))
                set_based = [t for t in tasks if isinstance(t, SetBasedTask)]
                joint = [
                    (p, t) for p, t in enumerate(set_based) if isinstance(t, JointLimit) and is_joint_limit(t)
                ]
                others = tuple((p, t) for p, t in enumerate(set_based) if not is_joint_limit(t))
                levels.append(
                    _Level(
                        index,
                        equality,
                        tuple(t.name for t in equality),
                        tuple(t.name for t in set_based),
                        _JointGroup(joint, self.robot) if joint else None,
                        others,
                    )
                )
                names.extend(t.name for t in tasks)
            self._levels = levels
            self._errors_template = dict.fromkeys(names, 0.0)
            self._slacks_template = dict.fromkeys((n for level in levels for n in level.set_names), 0.0)
            self._version = self.hierarchy.version
        return self._levels

    def evaluate(self, state, t: float, limits: np.ndarray) -> Evaluation:
        """:meth:`evaluate_rows`'s Evaluation alone, its arrays its own (copies of the compiled
        evaluator's buffers)."""
        evaluation = self.evaluate_rows(state, t, limits)[0]
        if self.compiled is None:
            return evaluation
        equality = [
            None if block is None else (block[0].copy(), block[1].copy()) for block in evaluation.equality
        ]
        levels = tuple(
            LevelRows(
                rows.index,
                rows.equality_names,
                rows.A.copy(),
                rows.r.copy(),
                rows.set_names,
                rows.C.copy(),
                rows.lower.copy(),
                rows.upper.copy(),
            )
            for rows in evaluation.levels
        )
        return Evaluation(levels, evaluation.task_errors, evaluation.active, (), equality)

    def evaluate_rows(self, state, t: float, limits: np.ndarray) -> tuple[Evaluation, bool]:
        """Evaluate every enabled task once; keep the set-based rows that can bind: compiled
        where covered (its arrays are then the compiled evaluator's buffers, overwritten by the
        next call), else :meth:`evaluate_python`.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.
            limits: the velocity limits b (nv,) every QP keeps (inf: none).

        Returns:
            The :class:`~taskqp.solvers.evaluation.Evaluation` (``active`` and ``task_errors``
            of every task; ``levels`` with the kept set-based rows, in order), and whether
            every set-based task is a joint limit whose row was dropped (then no velocity within
            the limits takes any of them past its safety threshold in one step of dt, exactly:
            q_i moves by zeta_i dt, |zeta_i| <= b_i, and each is more than (b_i + PRUNE_MARGIN) dt
            inside both its safety thresholds).

        Raises:
            SolverError: a Jacobian has the wrong shape, or a value, Jacobian or reference is
                NaN/inf (named as :class:`~taskqp.solvers.evaluation.Evaluator` names it).
        """
        if self.compiled is not None:
            result = self.compiled.evaluate_rows(state, t, limits)
            if result is not None:
                return result
        return self.evaluate_python(state, t, limits)

    def evaluate_python(self, state, t: float, limits: np.ndarray) -> tuple[Evaluation, bool]:
        """:meth:`evaluate_rows` in Python, the reference (fresh arrays at every call)."""
        nv, dt, empty, none = self.nv, self.dt, self._empty, self._none
        plan = self.plan()
        errors = dict(self._errors_template)
        levels: list[LevelRows] = []
        equality: list[tuple[np.ndarray, np.ndarray] | None] = []
        crossed: list[tuple[int, int, str, str]] = []  # (level, position, name, side)
        checksum = 0.0
        finite_limits = np.isfinite(limits)
        clear = self._joints_exact
        limits_list = None
        for level in plan:
            index = level.index
            if level.equality:
                eq_rows, eq_rates = [], []
                for task in level.equality:
                    eq_rows.append(checked_jacobian(task, state, nv, index))
                    rate, errors[task.name] = clik_reference(task, state, t)
                    eq_rates.append(rate)
                A, r = stacked_equality(eq_rows, eq_rates)
                checksum += A.sum() + r.sum()
                equality.append((A, r))
            else:
                A, r = empty, none
                equality.append(None)
            kept: list[tuple[int, np.ndarray, float, float]] = []  # (position, row, lo, hi)
            group = level.joints
            if group is not None:
                values = state.q.tolist()
                if limits_list is None:
                    limits_list = limits.tolist()
                for position, task, joint, column, row in group.entries:
                    value = values[joint]
                    checksum += value
                    side, depth = task.thresholds.classify(value)
                    if side is not None:
                        errors[task.name] = depth
                        crossed.append((index, position, task.name, side.value))
                    lo, hi = rate_bounds(task, value, dt)
                    reach = limits_list[column] + PRUNE_MARGIN
                    if lo >= -reach or hi <= reach:
                        kept.append((position, row, lo, hi))
            for position, task in level.others:
                clear = False
                value = float(task.value(state)[0])
                side, errors[task.name] = task.thresholds.classify(value)
                if side is not None:
                    crossed.append((index, position, task.name, side.value))
                row = checked_jacobian(task, state, nv, index)[0]
                lo, hi = rate_bounds(task, value, dt)
                checksum += row.sum() + (0.0 if math.isfinite(value) else math.nan)
                spare = row != 0.0
                if np.any(spare & ~finite_limits):
                    kept.append((position, row, lo, hi))
                    continue
                reach = float(np.abs(row[spare]) @ limits[spare]) + PRUNE_MARGIN
                if lo >= -reach or hi <= reach:
                    kept.append((position, row, lo, hi))
            if kept:
                clear = False
                if len(kept) > 1 and group is not None and level.others:
                    kept.sort(key=lambda item: item[0])
                names = level.set_names
                levels.append(
                    LevelRows(
                        index,
                        level.equality_names,
                        A,
                        r,
                        tuple(names[p] for p, *_ in kept),
                        np.array([row for _, row, _, _ in kept]),
                        np.array([lo for _, _, lo, _ in kept]),
                        np.array([hi for _, _, _, hi in kept]),
                    )
                )
            else:
                levels.append(LevelRows(index, level.equality_names, A, r, (), empty, none, none))
        if not math.isfinite(checksum):
            self._reference.evaluate(state, t)  # raises, naming the task
            raise SolverError("a task's value, Jacobian or reference is not finite")
        if len(crossed) > 1:
            crossed.sort(key=lambda item: (item[0], item[1]))
        active = tuple((name, side) for _, _, name, side in crossed)
        return Evaluation(tuple(levels), errors, active, (), equality), clear


__all__ = ["PRUNE_MARGIN", "BindingRowsEvaluator"]
