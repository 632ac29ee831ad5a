"""daqp-hierarchical's step on the compiled path: three numba calls around DAQP's solve.

:func:`compiled_step` does what ``HQP.solve`` does on the Python path, for a hierarchy the
compiled evaluation covers (:mod:`taskqp.solvers.hqp.compiled_rows`):

1. the tasks evaluated and the rows that can bind kept, into the table's buffers
   (:func:`tasks.compiled.evaluate_bounds`);
2. the rows written into the template of their layout and DAQP's workspace updated and solved
   (:meth:`taskqp.solvers.hqp.daqp_native.DAQPHierarchy.solve_kept`);
3. zeta clipped to the velocity limits, the kept rows' slacks and binding flags, and the
   one-step safety check of a hierarchy of joint limits (:func:`taskqp.solvers.hqp.compiled_outcome.finish`);
4. the report, from the buffers, without an :class:`~taskqp.solvers.evaluation.Evaluation`.

It returns None when the compiled evaluation declines the step (the Python path then runs and
names the failing task). Where the step leaves the fast path it continues on the Python code
with an Evaluation made from the same buffers: DAQP failing or a non-finite zeta (the cascade
on the fallback backend, ``HQP._after_hierarchy_failed``), and the one-step safety check when
it has to shrink the step or when a set-based task other than a joint limit needs the
integrated state (``HQP._report``: :class:`taskqp.solvers.safety.OneStepSafety`, then the
slacks at the checked zeta). So the report is the Python path's (to the round-off of the
compiled evaluation: tests/taskqp/solvers/hqp/test_compiled_rows.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from taskqp.errors import SolverError
from taskqp.solvers.hqp.compiled_outcome import finish
from taskqp.solvers.hqp.daqp_native import exit_status
from taskqp.solvers.report import HQPReport
from taskqp.solvers.safety import DEPTH_TOLERANCE, ROUND_OFF

if TYPE_CHECKING:
    from taskqp.solvers.hqp.cascade import HQP


def compiled_step(solver: HQP, state, t: float, start: float, tolerance: float) -> HQPReport | None:
    """One daqp-hierarchical step on the compiled path (module doc).

    Args:
        solver: the HQP (backend daqp-hierarchical, rows pruned, compiled evaluation).
        state: the robot state.
        t: time [s] on the references' clock.
        start: the step's ``time.perf_counter()`` at its start [s] (the report's time_s).
        tolerance: the binding tolerance [task units/s] (``BINDING_TOLERANCE``).

    Returns:
        The report, or None: run the Python path.

    Raises:
        SolverError: DAQP and the fallback cascade failed, or its solution is not finite.
    """
    compiled = getattr(solver._evaluator, "compiled", None)
    native = solver._native
    if compiled is None or native is None:
        return None
    limits = solver.velocity_limits
    step = compiled.step(state, t, limits)
    if step is None:
        return None
    table, n_active, n_kept, key = step
    x, _, flag, info = native.solve_kept(table, n_kept, key, solver.weights, limits)
    safety = solver._safety
    clear = compiled.clear(table, n_kept)
    check_joints = safety is not None and not clear and compiled.joints_exact and table.joint_limits_only
    zeta = np.empty(limits.shape[0])
    finite, admissible, passes = finish(
        x,
        limits,
        table.C,
        table.lower,
        table.upper,
        n_kept,
        tolerance,
        check_joints,
        state.configuration,
        solver.dt,
        table.ints,
        table.floats,
        ROUND_OFF,
        DEPTH_TOLERANCE,
        zeta,
        table.slack,
        table.binding,
    )
    status = exit_status(int(flag))
    if flag <= 0 or not finite:
        evaluation, clear = compiled.evaluation(step)
        zeta, solved = solver._after_hierarchy_failed(evaluation.levels, status)
        if not np.all(np.isfinite(zeta)):
            raise SolverError(
                "HQP (daqp-hierarchical) produced a non-finite solution; check the tasks' Jacobians and gains"
            )
        return solver._report(state, evaluation, clear, zeta, solved, start)
    solved = {"status": [status], "iterations": [int(info["iterations"])], "damping": solver._damping}
    if safety is not None and not clear and not (check_joints and passes):
        evaluation, clear = compiled.evaluation(step)  # the Python check (and slacks after it)
        return solver._report(state, evaluation, clear, zeta, solved, start)
    slacks = dict(table.zero_slacks)
    binding: tuple[str, ...] = ()
    if n_kept:
        names = table.names
        kept = table.kept[:n_kept].tolist()
        for i, v in zip(kept, table.slack[:n_kept].tolist()):
            slacks[names[i]] = v
        flags = table.binding[:n_kept].tolist()
        if any(flags):
            binding = tuple(names[i] for i, b in zip(kept, flags) if b)
    return solver.report(
        zeta,
        table.active_tasks(n_active),
        binding,
        admissible,
        table.task_errors(),
        solved,
        slacks,
        1.0,
        (),
        start,
    )


__all__ = ["compiled_step"]
