"""One STPIK step in one compiled call: the task evaluation, the activation-tree search and the
velocity-limit saturation (numba).

:func:`evaluate_and_solve` runs the compiled task table (:func:`tasks.compiled.evaluate_activated`,
Eq. 2.43 / 4.1) and then the compiled search + saturation
(:func:`taskqp.solvers.stpik.tree_kernel.solve_packed`'s kernel, Algorithm 1, Eq. 2.48) on its
outputs, without coming back to Python in between: the same two kernels STPIK otherwise calls
one after the other (and, with no set-based task active, the same level kernel the recursion
calls level by level), so the results are bitwise theirs (tested). What it saves is the
interpreter's share of a step: a dozen compiled calls with their argument checks, the packed
step's objects and the per-level nodes (docs/performance.md).

The outputs go to preallocated buffers (:class:`FusedStep`); the call returns scalars only.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robots.jit import borrow, njit
from taskqp.solvers.stpik import tree_kernel
from taskqp.solvers.stpik.tree_kernel import CompiledConfig
from taskqp.solvers.task_table import TaskTable
from tasks.compiled import OK, evaluate_activated

#: ``step_status`` of :func:`evaluate_and_solve` besides tree_kernel's STATUS_OK / NOT_FINITE:
#: the evaluation did not give a step (its status says why) / too many active tasks for the
#: compiled search's bit flags (the caller runs the Python search on the evaluation's rows).
STATUS_NOT_EVALUATED, STATUS_TOO_MANY_ACTIVE = 2, 3
#: |zeta_i| / b_i at or above this counts as at the limit (``STPIKReport.at_limit``).
AT_LIMIT = 1.0 - 1e-9


class FusedStep:
    """The fused kernel bound to one task table and one search configuration, with its output
    buffers: ``FusedStep(table, config)(configuration)`` -> the step's scalars.

    The outputs besides the scalars: ``zeta`` (nv,) [m/s, rad/s] saturated and scaled,
    ``damping`` (L,) lambda per level solved, ``held`` (nv,) and ``at_limit`` (nv,) component
    indices (the first ``n_damping``, ``n_held``, ``n_at_limit`` valid), and the table's
    evaluation buffers (``table.errors``; the active tasks' table indices ``table.active`` and
    sides ``table.sides``, the first ``n_active``). Valid until the next call.

    Args (constructor):
        table: the compiled evaluation's task table
            (:meth:`~taskqp.solvers.stpik.compiled_evaluation.CompiledEvaluation.prepare`
            readies it for each step).
        config: the search's configuration (:func:`tree_kernel.make_config`), a mode per level.
    """

    def __init__(self, table: TaskTable, config: CompiledConfig) -> None:
        nv = table.A.shape[1]
        self.table = table
        self.config = config
        self.zeta = np.zeros(nv)
        self.damping = np.zeros(max(table.eq_start.shape[0] - 1, 1))
        self.held = np.zeros(nv, dtype=np.int64)
        self.at_limit = np.zeros(nv, dtype=np.int64)
        self._arguments = (
            *table.arguments,
            table.eq_start,
            config.modes,
            config.limits_y,
            config.inverse_limits,
            config.w_inv_sqrt,
            config.weighted,
            tree_kernel._RULES[config.admissibility],
            tree_kernel._SEARCHES[config.search],
            tree_kernel._SATURATIONS[config.saturation],
            self.zeta,
            self.damping,
            self.held,
            self.at_limit,
        )

    def __call__(
        self, configuration: np.ndarray
    ) -> tuple[int, int, int, int, int, bool, int, int, int, float]:
        """One step at a configuration.

        Args:
            configuration: the robot's Pinocchio configuration (nq,); the table readied for
                this step (its references refreshed for the step's t).

        Returns:
            (n_active, status, step_status, mask, evaluated, admissible, n_damping, n_held,
            n_at_limit, scale): the active set-based tasks, the evaluation's status
            (:data:`tasks.compiled.OK` ...), the step's (tree_kernel.STATUS_OK / NOT_FINITE,
            :data:`STATUS_NOT_EVALUATED`, :data:`STATUS_TOO_MANY_ACTIVE`), the branch (bit k:
            active task k kept on), the branches evaluated, whether it is admissible, the
            buffers' valid counts and the uniform scale.
        """
        return _KERNEL(configuration, *self._arguments)


def _evaluate_and_solve(
    configuration,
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
    eq_start,
    modes,
    limits_y,
    inverse_limits,
    w_inv_sqrt,
    weighted,
    rule,
    search,
    saturation,
    zeta_out,
    damping_out,
    held_out,
    at_limit_out,
):
    """evaluate_activated, then tree_kernel._solve_step on its outputs, into the buffers. Every
    array argument is borrowed (robots.jit.borrow: the caller holds them for the call, and only
    scalars are returned), so the kernels' views of them cost no atomic reference counts."""
    configuration, joints, geometry, ints, floats = (
        borrow(configuration),
        borrow(joints),
        borrow(geometry),
        borrow(ints),
        borrow(floats),
    )
    references, weights, A, r, rows, rates = (
        borrow(references),
        borrow(weights),
        borrow(A),
        borrow(r),
        borrow(rows),
        borrow(rates),
    )
    levels, sides, errors, active, eq_start, modes = (
        borrow(levels),
        borrow(sides),
        borrow(errors),
        borrow(active),
        borrow(eq_start),
        borrow(modes),
    )
    limits_y, inverse_limits, w_inv_sqrt = borrow(limits_y), borrow(inverse_limits), borrow(w_inv_sqrt)
    zeta_out, damping_out, held_out, at_limit_out = (
        borrow(zeta_out),
        borrow(damping_out),
        borrow(held_out),
        borrow(at_limit_out),
    )
    n_active, status = evaluate_activated(
        configuration,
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
    )
    if status != OK:
        return n_active, status, STATUS_NOT_EVALUATED, 0, 0, False, 0, 0, 0, 1.0
    if n_active > tree_kernel.MAX_ACTIVE:
        return n_active, status, STATUS_TOO_MANY_ACTIVE, 0, 0, False, 0, 0, 0, 1.0
    zeta, _, mask, evaluated, admissible, damping, n_damping, held, scale, step_status = (
        tree_kernel._solve_step(
            A,
            r,
            eq_start,
            rows[:n_active],
            rates[:n_active],
            levels[:n_active],
            sides[:n_active],
            modes,
            limits_y,
            inverse_limits,
            w_inv_sqrt,
            weighted,
            rule,
            search,
            saturation,
            0,
        )
    )
    nv = zeta_out.shape[0]
    for c in range(nv):
        zeta_out[c] = zeta[c]
    for i in range(n_damping):
        damping_out[i] = damping[i]
    for i in range(held.shape[0]):
        held_out[i] = held[i]
    n_at_limit = 0
    for c in range(nv):
        if abs(zeta[c]) * inverse_limits[c] >= _AT_LIMIT:
            at_limit_out[n_at_limit] = c
            n_at_limit += 1
    return (
        n_active,
        status,
        step_status,
        mask,
        evaluated,
        admissible,
        n_damping,
        held.shape[0],
        n_at_limit,
        scale,
    )


_AT_LIMIT = AT_LIMIT

#: the compiled kernel (its arguments: the table's, then the configuration's and the buffers)
_KERNEL: Callable[..., tuple] = njit(_evaluate_and_solve)


__all__ = ["AT_LIMIT", "STATUS_NOT_EVALUATED", "STATUS_TOO_MANY_ACTIVE", "FusedStep"]
