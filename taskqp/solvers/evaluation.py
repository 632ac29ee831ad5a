"""The one question every solver asks a task per step: its rows for a state and a time.

An equality task gives its Jacobian J and the CLIK reference rate r = sigma_dot_d + K sigma_tilde
(Eq. 2.43); a set-based task gives its value sigma and, as the solver needs it, either the rate
bounds keeping its next-step value sigma + J zeta dt within the safety thresholds (HQP, mink:
``set_based="bounds"``) or, when past an activation threshold, the equality row that drives it
to the crossed safety threshold (Eq. 4.1, STPIK: ``set_based="activated"``, Jacobians evaluated
for the active tasks only). Every task's error is measured once for the report. Jacobian shapes
and non-finite values are checked here, for every solver.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from tasks import EqualityTask, SetBasedTask, Side

SET_BASED_MODES = ("bounds", "activated")


@dataclass(slots=True)
class LevelRows:
    """One level at one state (read-only by convention; not frozen, which costs a setattr per
    field in the solvers' hot path): equality rows (A, r) and set-based rows (C, lower, upper).

    ``A`` (m, nv), ``r`` (m,) [task units/s]: the level's equality Jacobians and references, in
    the order of ``equality_names``; ``C`` (k, nv): the set-based Jacobian rows, with rate
    bounds ``lower``, ``upper`` (k,) (-inf/inf for an absent side), in the order of ``set_names``
    (empty with ``set_based="activated"``).
    """

    index: int
    equality_names: tuple[str, ...]
    A: np.ndarray
    r: np.ndarray
    set_names: tuple[str, ...]
    C: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @property
    def m(self) -> int:
        return self.A.shape[0]

    @property
    def k(self) -> int:
        return self.C.shape[0]


@dataclass(slots=True)
class ActiveRow:
    """A set-based task past an activation threshold (Eq. 4.1): its level, Jacobian row (nv,),
    the rate driving it to its safety threshold [task units/s], and the side crossed."""

    level: int
    name: str
    row: np.ndarray
    rate: float
    side: Side


@dataclass(slots=True)
class Evaluation:
    """Every enabled task evaluated once: the levels' rows, the errors the report gives, the
    set-based tasks past an activation threshold as (name, side), (``set_based="activated"``)
    their rows in level order, and per level its equality (A, r), None when it has none."""

    levels: tuple[LevelRows, ...]
    task_errors: dict[str, float]
    active: tuple[tuple[str, str], ...]
    active_rows: tuple[ActiveRow, ...] = ()
    equality: list[tuple[np.ndarray, np.ndarray] | None] = field(default_factory=list)


def checked_jacobian(task, state, nv: int, level: int) -> np.ndarray:
    """The task's Jacobian, shape-checked.

    Args:
        task: a tasks.Task.
        state: the robot state.
        nv: the robot's velocity dimension.
        level: the task's level (named in the error).

    Returns:
        J (task.dim, nv).

    Raises:
        SolverError: the Jacobian is not (task.dim, nv).
    """
    J = task.jacobian(state)
    if J.shape != (task.dim, nv):
        raise SolverError(
            f"task {task.name!r} returned a Jacobian of shape {J.shape}, expected ({task.dim}, {nv})",
            level=level,
        )
    return J


def clik_reference(task: EqualityTask, state, t: float) -> tuple[np.ndarray, float]:
    """The CLIK reference of an equality task (Eq. 2.43).

    Args:
        task: the equality task.
        state: the robot state.
        t: time [s] on the references' clock.

    Returns:
        (sigma_dot_d + K sigma_tilde [task units/s], ||sigma_tilde|| [task units]).
    """
    desired, desired_rate = task.reference(t)
    error = task.error_from(desired, state, t)
    return desired_rate + task.gain * error, math.sqrt(error @ error)


def stacked_equality(rows: list[np.ndarray], rates: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """A level's equality (A, r) from its tasks' Jacobians and references, in order.

    Args:
        rows: each task's Jacobian (dim, nv).
        rates: each task's reference rate (dim,).

    Returns:
        (A, r): one task's arrays as they are, several stacked.
    """
    if len(rows) == 1:
        return rows[0], rates[0]
    return np.vstack(rows), np.concatenate(rates)


def rate_bounds(task: SetBasedTask, value: float, dt: float) -> tuple[float, float]:
    """Bounds on J zeta keeping the next-step value within the safety thresholds.

    Args:
        task: the set-based task.
        value: its value sigma now [task units].
        dt: the control period [s].

    Returns:
        (lower, upper) [task units/s]; -inf/inf for an absent side.
    """
    th = task.thresholds
    lower = -np.inf if th.lower_safety is None else (th.lower_safety - value) / dt
    upper = np.inf if th.upper_safety is None else (th.upper_safety - value) / dt
    return lower, upper


@dataclass(frozen=True)
class _LevelPlan:
    """One enabled level as the evaluator walks it: (task, is set-based) in order, and the
    names of its equality and set-based tasks (fixed until the hierarchy changes)."""

    index: int
    entries: tuple[tuple[Any, bool], ...]
    equality_names: tuple[str, ...]
    set_names: tuple[str, ...]

    @classmethod
    def of(cls, index: int, tasks) -> _LevelPlan:
        entries = tuple((task, isinstance(task, SetBasedTask)) for task in tasks)
        return cls(
            index,
            entries,
            tuple(task.name for task, set_based in entries if not set_based),
            tuple(task.name for task, set_based in entries if set_based),
        )


class Evaluator:
    """``Evaluator(hierarchy, set_based=..., dt=...).evaluate(state, t) -> Evaluation``; the list
    of enabled tasks is re-read when the hierarchy's version changes."""

    def __init__(self, hierarchy: Hierarchy, *, set_based: str = "bounds", dt: float | None = None) -> None:
        if set_based not in SET_BASED_MODES:
            raise TaskqpError(f"set_based must be one of {SET_BASED_MODES}, got {set_based!r}")
        if set_based == "bounds" and (dt is None or not dt > 0):
            raise TaskqpError(f"set_based='bounds' needs the control period dt > 0 [s], got {dt!r}")
        self.hierarchy = hierarchy
        self.nv = hierarchy.robot.nv
        self.dt = dt
        self._dt = math.nan if dt is None else float(dt)
        self._bounds = set_based == "bounds"
        self._version = -1
        self._plan: list[_LevelPlan] = []
        self._empty = np.zeros((0, self.nv))
        self._none = np.zeros(0)

    def plan(self) -> list[_LevelPlan]:
        """Per enabled level, its tasks and their names, rebuilt when the hierarchy changes.

        Returns:
            One :class:`_LevelPlan` per enabled level.
        """
        if self._version != self.hierarchy.version:
            self._plan = [
                _LevelPlan.of(index, level) for index, level in enumerate(self.hierarchy.enabled_levels())
            ]
            self._version = self.hierarchy.version
        return self._plan

    def evaluate(self, state, t: float) -> Evaluation:
        """Evaluate every enabled task once.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.

        Returns:
            The :class:`Evaluation`.

        Raises:
            SolverError: a Jacobian has the wrong shape, or a Jacobian, value or reference is
                NaN/inf (the message names the task and level).
        """
        nv, bounds, empty, none = self.nv, self._bounds, self._empty, self._none
        levels: list[LevelRows] = []
        errors: dict[str, float] = {}
        active: list[tuple[str, str]] = []
        active_rows: list[ActiveRow] = []
        equality: list[tuple[np.ndarray, np.ndarray] | None] = []
        checksum = 0.0
        for plan in self.plan():
            index = plan.index
            eq_rows: list[np.ndarray] = []
            eq_rates: list[np.ndarray] = []
            if bounds:
                set_rows: list[np.ndarray] = []
                bounds_lo: list[float] = []
                bounds_hi: list[float] = []
            for task, set_based in plan.entries:
                if not set_based:
                    J = checked_jacobian(task, state, nv, index)
                    rate, errors[task.name] = clik_reference(task, state, t)
                    eq_rows.append(J)
                    eq_rates.append(rate)
                    continue
                value = float(task.value(state)[0])
                side, errors[task.name] = task.thresholds.classify(value)
                if bounds:
                    lo, hi = rate_bounds(task, value, self._dt)
                    set_rows.append(checked_jacobian(task, state, nv, index)[0])
                    bounds_lo.append(lo)
                    bounds_hi.append(hi)
                    if value != value:  # NaN: the bounds would be NaN
                        checksum = math.nan
                    if side is not None:
                        active.append((task.name, side.value))
                elif side is not None:  # the Jacobian is needed only when active
                    active.append((task.name, side.value))
                    row = checked_jacobian(task, state, nv, index)[0]
                    activated = task.activated_rate(value, side)
                    active_rows.append(ActiveRow(index, task.name, row, activated, side))
                    checksum += row.sum() + activated
            if not eq_rows:
                A, r = empty, none
                equality.append(None)
            else:
                A, r = stacked_equality(eq_rows, eq_rates)
                checksum += A.sum() + r.sum()
                equality.append((A, r))
            if bounds and set_rows:
                C = np.array(set_rows)
                checksum += C.sum()
                levels.append(
                    LevelRows(
                        index,
                        plan.equality_names,
                        A,
                        r,
                        plan.set_names,
                        C,
                        np.array(bounds_lo),
                        np.array(bounds_hi),
                    )
                )
            else:
                levels.append(LevelRows(index, plan.equality_names, A, r, (), empty, none, none))
        if not math.isfinite(checksum):
            self._raise_non_finite(state, t)
        return Evaluation(tuple(levels), errors, tuple(active), tuple(active_rows), equality)

    def _raise_non_finite(self, state, t: float) -> None:
        """Name the first task whose value, Jacobian or reference rate is NaN/inf."""
        for level, tasks in enumerate(self.hierarchy.enabled_levels()):
            for task in tasks:
                parts = {"Jacobian": task.jacobian(state), "value": task.value(state)}
                if isinstance(task, EqualityTask):
                    parts["reference rate"] = task.reference_rate(state, t)
                for what, array in parts.items():
                    if not np.all(np.isfinite(array)):
                        raise SolverError(
                            f"task {task.name!r} (level {level}) has a non-finite {what}: {array}",
                            level=level,
                        )
        raise SolverError("the task values overflowed when summed (a value is too large to be finite)")


def evaluate(hierarchy: Hierarchy, state, t: float, dt: float) -> Evaluation:
    """One-off :meth:`Evaluator.evaluate` with rate bounds for every set-based task.

    Args:
        hierarchy: the hierarchy.
        state: the robot state.
        t: time [s] on the references' clock.
        dt: the control period [s] of the rate bounds.

    Returns:
        The :class:`Evaluation`.
    """
    return Evaluator(hierarchy, set_based="bounds", dt=dt).evaluate(state, t)


__all__ = [
    "ActiveRow",
    "Evaluation",
    "Evaluator",
    "LevelRows",
    "checked_jacobian",
    "clik_reference",
    "evaluate",
    "rate_bounds",
    "stacked_equality",
]
