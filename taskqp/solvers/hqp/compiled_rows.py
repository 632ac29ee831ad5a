"""HQP's lean evaluation compiled: one numba call per step (:func:`tasks.compiled.evaluate_bounds`).

:class:`CompiledBindingRows` gives what :class:`taskqp.solvers.hqp.rows.BindingRowsEvaluator`'s
Python path gives: every equality row and CLIK rate (Eq. 2.43), every task's error, the
set-based tasks past an activation threshold (Eq. 4.1), and the set-based rows
lo <= c zeta <= hi that can bind within the velocity limits (the others dropped, module doc of
:mod:`taskqp.solvers.hqp.rows`), for a hierarchy whose every enabled task
:func:`tasks.compiled.task_row` covers, on a robot whose joints :class:`robots.chain.KinematicChain`
covers. It returns None, and the Python path runs (the reference; it raises the error naming
the task), for anything else: an uncovered task or joint type, another robot's state, a
reference or shape that cannot be written, a non-finite value, row or rate, the Euler angles'
singularity.

:meth:`CompiledBindingRows.step` leaves the step in the table's buffers (:class:`BoundsTable`:
the equality rows stacked, the kept set-based rows stacked in table order, their table
indices, and the kept rows as the bits of an int, the key of the DAQP layout); daqp-hierarchical
writes them into its problem in one call (:func:`evaluate_and_fill`, or
:meth:`taskqp.solvers.hqp.daqp_native.DAQPHierarchy.fill_kept`).
:meth:`CompiledBindingRows.evaluation` turns the same buffers into an
:class:`~taskqp.solvers.evaluation.Evaluation` (views of the buffers, overwritten by the next
step: copy what must outlive a step) for the cascade backends.
"""

from __future__ import annotations

import numpy as np

from robots.chain import KinematicChain
from robots.jit import njit
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.evaluation import Evaluation, LevelRows
from taskqp.solvers.hqp.daqp_native import fill_packed
from taskqp.solvers.joint_limits import is_joint_limit
from taskqp.solvers.stpik.packed import SIDE_NAMES
from taskqp.solvers.task_table import CompiledTasks, TaskTable
from tasks import SetBasedTask
from tasks.compiled import KEY_BITS, OK, evaluate_bounds

#: A step of the compiled evaluation: (table, n_active, n_kept, key) (:meth:`CompiledBindingRows.step`).
Step = tuple["BoundsTable", int, int, int]
#: :func:`evaluate_and_fill`'s ``expected`` when no template is expected (no key is negative but -1).
NO_TEMPLATE = -2


def _same_bits(a: float, b: float) -> bool:
    """a and b are the same float64: equal, with the same sign (+0.0 vs -0.0 differ; a NaN is
    never the same), so a template is reused only for the numbers it was built from."""
    return a == b and np.signbit(a) == np.signbit(b)


same_bits = njit(_same_bits)


def _evaluate_and_fill(
    configuration: np.ndarray,
    dt: float,
    limits: np.ndarray,
    margin: float,
    joints: np.ndarray,
    geometry: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    references: np.ndarray,
    weights: np.ndarray,
    A: np.ndarray,
    r: np.ndarray,
    rows: np.ndarray,
    rates: np.ndarray,
    levels: np.ndarray,
    sides: np.ndarray,
    errors: np.ndarray,
    active: np.ndarray,
    C: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    kept: np.ndarray,
    qp_weights: np.ndarray,
    expected: int,
    template_A: np.ndarray,
    template_upper: np.ndarray,
    template_lower: np.ndarray,
    equality_rows: np.ndarray,
    set_rows: np.ndarray,
    template_key: np.ndarray,
) -> tuple[int, int, int, int, bool]:
    """:func:`tasks.compiled.evaluate_bounds` and, when the kept rows' key is ``expected`` (the
    layout of the template given) and the template was built for these weights and velocity
    limits, the step written into that DAQP template
    (:func:`taskqp.solvers.hqp.daqp_native.fill_packed`) in the same call.

    Args:
        configuration ... kept: evaluate_bounds' arguments (``limits``: the velocity limits
            b (nv,); ``weights``: the evaluation's column weights, not W).
        qp_weights: W (nv,) of the minimum-norm level, as the solver has it now.
        expected: the key of the template's layout (:data:`NO_TEMPLATE`: none).
        template_A, template_upper, template_lower, equality_rows, set_rows: the template's
            arrays (``_Template.fill_arguments``).
        template_key: the (W, b) (2 nv,) the template was built for (``_Template.key``); the
            template is filled only when W and b are these, bit for bit (:func:`same_bits`).

    Returns:
        (n_active, n_kept, key, status, filled): evaluate_bounds' four, and whether the
        template now holds the step (else the caller fills the layout's template).
    """
    n_active, n_kept, key, status = evaluate_bounds(
        configuration,
        dt,
        limits,
        margin,
        joints,
        geometry,
        ints,
        floats,
        references,
        weights,
        A,
        r,
        rows,
        rates,
        levels,
        sides,
        errors,
        active,
        C,
        lower,
        upper,
        kept,
    )
    if status != OK or key < 0 or key != expected:
        return n_active, n_kept, key, status, False
    nv = limits.shape[0]
    for i in range(nv):
        if not (same_bits(qp_weights[i], template_key[i]) and same_bits(limits[i], template_key[nv + i])):
            return n_active, n_kept, key, status, False
    fill_packed(template_A, template_upper, template_lower, equality_rows, set_rows, A, r, C, lower, upper)
    return n_active, n_kept, key, status, True


evaluate_and_fill = njit(_evaluate_and_fill)


class BoundsTable(TaskTable):
    """The shared task table with HQP's buffers: the kept set-based rows ``C`` (unweighted),
    their rate bounds ``lower``, ``upper`` and table indices ``kept``, their slacks and binding
    flags at the solution (:func:`taskqp.solvers.hqp.compiled_outcome.finish`); per level, the
    LevelRows of a step with no set-based row kept (views of the buffers: the same objects
    every such step); the DAQP layout of each key met (:meth:`layout`)."""

    def __init__(self, levels: list[list], nv: int) -> None:
        super().__init__(levels, nv)
        if not self.supported:
            return
        n_set = len(self.set_based)
        self.kept = np.zeros(n_set, dtype=np.int64)
        self.C = np.zeros((n_set, nv))
        self.lower, self.upper = np.zeros(n_set), np.zeros(n_set)
        self.slack = np.zeros(n_set)
        self.binding = np.zeros(n_set, dtype=np.int64)
        empty, none = np.zeros((0, nv)), np.zeros(0)
        idle: list[LevelRows] = []
        equality: list[tuple[np.ndarray, np.ndarray] | None] = []
        start = 0
        for index, level in enumerate(levels):
            names = tuple(t.name for t in level if not isinstance(t, SetBasedTask))
            size = self.equality_sizes[index]
            if size:
                A, r = self.A[start : start + size], self.r[start : start + size]
                equality.append((A, r))
            else:
                A, r = empty, none
                equality.append(None)
            idle.append(LevelRows(index, names, A, r, (), empty, none, none))
            start += size
        #: per level, its rows with no set-based row kept
        self.idle = tuple(idle)
        #: per level, its equality (A, r) or None (Evaluation.equality)
        self.equality_blocks = equality
        #: whether every set-based task is a joint limit (tasks.JointLimit itself)
        self.joint_limits_only = all(is_joint_limit(t) for t in self.set_based)
        #: {name: 0.0} of every set-based task, in table order (the dropped rows' slacks)
        self.zero_slacks = dict.fromkeys((t.name for t in self.set_based), 0.0)
        #: whether the kept rows fit the bits of evaluate_bounds' key
        self.keyed = n_set <= KEY_BITS
        self._layouts: dict[int | tuple[int, ...], tuple[tuple[int, int], ...]] = {}

    def bind(self, chain: KinematicChain, weights: np.ndarray) -> None:
        """Set :attr:`arguments` (evaluate_bounds' after configuration, dt, limits, margin):
        evaluate_activated's (``rows``, ``rates``, ``levels``: its activated rows, scratch
        here), then the kept rows' buffers."""
        super().bind(chain, weights)
        self.arguments += (self.C, self.lower, self.upper, self.kept)

    def key(self, n_kept: int, key: int) -> int | tuple[int, ...]:
        """The kept rows' key: evaluate_bounds' bits, or the kept indices when they overflow."""
        return key if self.keyed else tuple(self.kept[:n_kept].tolist())

    def layout(self, n_kept: int, key: int | tuple[int, ...]) -> tuple[tuple[int, int], ...]:
        """(equality rows, kept set-based rows) of each level that has any, in order, for the
        step's kept rows (``key``: :meth:`key`; computed once per key)."""
        layout = self._layouts.get(key)
        if layout is None:
            counts = [0] * len(self.equality_sizes)
            for i in self.kept[:n_kept].tolist():
                counts[self.task_levels[i]] += 1
            layout = tuple((m, k) for m, k in zip(self.equality_sizes, counts) if m or k)
            self._layouts[key] = layout
        return layout

    def levels_with(self, n_kept: int) -> tuple[LevelRows, ...]:
        """Every level's rows with the step's first ``n_kept`` kept set-based rows (slot j of
        C, lower, upper is table index kept[j], in table order)."""
        levels = list(self.idle)
        kept = self.kept[:n_kept].tolist()
        names, task_levels = self.names, self.task_levels
        start = 0
        while start < len(kept):
            index = task_levels[kept[start]]
            stop = start + 1
            while stop < len(kept) and task_levels[kept[stop]] == index:
                stop += 1
            base = levels[index]
            levels[index] = LevelRows(
                index,
                base.equality_names,
                base.A,
                base.r,
                tuple(names[i] for i in kept[start:stop]),
                self.C[start:stop],
                self.lower[start:stop],
                self.upper[start:stop],
            )
            start = stop
        return tuple(levels)

    def task_errors(self) -> dict[str, float]:
        """The step's task errors by name (Evaluation.task_errors)."""
        return dict(zip(self.names, self.errors.tolist()))

    def active_tasks(self, n_active: int) -> tuple[tuple[str, str], ...]:
        """The step's active tasks as (name, side) (Evaluation.active)."""
        if not n_active:
            return ()
        names, active, sides = self.names, self.active.tolist(), self.sides.tolist()
        return tuple([(names[active[j]], SIDE_NAMES[sides[j]]) for j in range(n_active)])


class CompiledBindingRows(CompiledTasks[BoundsTable]):
    """``CompiledBindingRows(hierarchy, dt, margin, joints_exact).step(state, t, limits)``: the
    compiled evaluation of a step into the table's buffers, or None where the Python path must
    run (module doc); :meth:`evaluation` gives it as ``BindingRowsEvaluator.evaluate_rows`` does.

    Args (constructor):
        hierarchy: the hierarchy (its enabled tasks are re-read when its version changes).
        dt: the control period [s] of the rate bounds.
        margin: a row is dropped only when it holds with this much to spare [task units/s].
        joints_exact: whether the exact integration moves each arm joint q_i by zeta_i dt
            (:func:`taskqp.solvers.joint_limits.one_coordinate_joints`).
    """

    def __init__(self, hierarchy: Hierarchy, dt: float, margin: float, joints_exact: bool) -> None:
        super().__init__(hierarchy)
        self.dt = float(dt)
        self.margin = float(margin)
        self.joints_exact = bool(joints_exact)
        self._ones = np.ones(self.nv)

    def _build(self, levels: list[list], chain: KinematicChain) -> BoundsTable:
        table = BoundsTable(levels, self.nv)
        if table.supported:
            table.bind(chain, self._ones)
        return table

    def step(self, state, t: float, limits: np.ndarray) -> Step | None:
        """Every enabled task at a state, compiled, into the table's buffers.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.
            limits: the velocity limits b (nv,) float64 every QP keeps (inf: none).

        Returns:
            (table, n_active, n_kept, key): the table whose buffers hold the step, the number
            of active tasks and of kept set-based rows, and evaluate_bounds' key of the kept
            rows; or None: run the Python path.
        """
        table = self.prepare(state, t)
        if table is None:
            return None
        if type(limits) is not np.ndarray or limits.dtype != np.float64 or limits.shape != (self.nv,):
            return None
        n_active, n_kept, key, status = evaluate_bounds(
            state.configuration, self.dt, limits, self.margin, *table.arguments
        )
        if status != OK:
            return None
        return table, n_active, n_kept, key

    def clear(self, table: BoundsTable, n_kept: int) -> bool:
        """Whether no velocity within the limits takes a set-based task past its safety
        threshold in one step (``BindingRowsEvaluator.evaluate_rows``' ``clear``)."""
        return self.joints_exact and table.joint_limits_only and not n_kept

    def evaluation(self, step: Step) -> tuple[Evaluation, bool]:
        """A :meth:`step` as ``BindingRowsEvaluator.evaluate_rows`` returns it (its arrays are
        the table's buffers)."""
        table, n_active, n_kept, _ = step
        levels = table.levels_with(n_kept) if n_kept else table.idle
        evaluation = Evaluation(
            levels, table.task_errors(), table.active_tasks(n_active), (), list(table.equality_blocks)
        )
        return evaluation, self.clear(table, n_kept)

    def evaluate_rows(self, state, t: float, limits: np.ndarray) -> tuple[Evaluation, bool] | None:
        """:meth:`step` then :meth:`evaluation`; None where the Python path must run."""
        step = self.step(state, t, limits)
        return None if step is None else self.evaluation(step)


__all__ = ["NO_TEMPLATE", "BoundsTable", "CompiledBindingRows", "Step", "evaluate_and_fill"]
