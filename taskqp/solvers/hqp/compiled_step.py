"""daqp-hierarchical's step on the compiled path: two numba calls around DAQP's solve.

:class:`CompiledStep` does what ``HQP.solve`` does on the Python path, for a hierarchy the
compiled evaluation covers (:mod:`taskqp.solvers.hqp.compiled_rows`):

1. the tasks evaluated and the rows that can bind kept, into the table's buffers
   (:func:`tasks.compiled.evaluate_bounds`);
2. the rows written into the template of their layout (in the same call when the layout is
   the last one met: :func:`taskqp.solvers.hqp.compiled_rows.evaluate_and_fill`, else by
   :meth:`taskqp.solvers.hqp.daqp_native.DAQPHierarchy.fill_kept`), and DAQP's workspace
   updated and solved;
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

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from taskqp.errors import SolverError
from taskqp.solvers.hqp.compiled_outcome import clip_velocities, finish
from taskqp.solvers.hqp.compiled_rows import NO_TEMPLATE, BoundsTable, CompiledBindingRows, evaluate_and_fill
from taskqp.solvers.hqp.daqp_native import STATUS_TEXTS, DAQPHierarchy, exit_status
from taskqp.solvers.report import HQPReport
from taskqp.solvers.safety import DEPTH_TOLERANCE, ROUND_OFF
from tasks.compiled import OK

if TYPE_CHECKING:
    from taskqp.solvers.hqp.cascade import HQP

#: The template arrays evaluate_and_fill takes when none is expected (never written).
_NO_ARRAYS = (
    np.zeros((0, 0)),
    np.zeros(0),
    np.zeros(0),
    np.zeros(0, dtype=np.int64),
    np.zeros(0, dtype=np.int64),
    np.zeros(0),
)


def _is_vector(value, nv: int) -> bool:
    """Whether value is a float64 ndarray of shape (nv,) (what the numba calls take)."""
    return type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (nv,)


class CompiledStep:
    """``CompiledStep(compiled, native)(solver, state, t, start, tolerance)``: one
    daqp-hierarchical step on the compiled path (module doc), or None.

    It keeps the DAQP template of the last layout met (``_Template``: its arrays, its
    ``daqp.Model``), which the evaluation call fills when the next step has that layout again
    (one numba call and the template look-up fewer). The kept template is used only while it is
    still the right problem: it is forgotten when the task table changes (a hierarchy change:
    another table, whose keys name other layouts), and the evaluation call fills it only when
    the step's kept rows have its layout's key and the weights W and velocity limits b are
    bit for bit the ones it was built with (its ``key``; W or b changed in place or replaced:
    the layout's template is then looked up again, :meth:`DAQPHierarchy.template_for`, which
    builds it afresh for the new W, b). The damping (sqrt(rho)) is not part of DAQP's problem
    (its H is fixed, ``DAQP_REGULARIZATION``): it is only a report field, read from the solver
    with the other constant fields (:meth:`HQP.report_constants`, kept while the solver's
    damping and label are the same objects). A change of dt makes a new CompiledStep
    (``HQP.use_control_period``).

    Args (constructor):
        compiled: the solver's compiled evaluation.
        native: the solver's DAQP hierarchy.
    """

    def __init__(self, compiled: CompiledBindingRows, native: DAQPHierarchy) -> None:
        self.compiled, self.native = compiled, native
        self._table: BoundsTable | None = None  # the table the kept template's key is for
        self._expected = NO_TEMPLATE  # the kept template's layout key
        self._template: Any = None
        self._template_arrays: tuple = _NO_ARRAYS
        self._vectors: tuple[Any, Any] = (None, None)  # the (W, b) arrays last checked
        self._constant: dict = {}

    def _keep(self, table: BoundsTable | None, key: int, template: Any) -> None:
        """Keep ``template`` as the one of ``key``'s layout in ``table`` (None: keep none)."""
        self._table, self._expected, self._template = table, key, template
        self._template_arrays = _NO_ARRAYS if template is None else template.fill_arguments

    def __call__(self, solver: HQP, state, t: float, start: float, tolerance: float) -> HQPReport | None:
        """One step (module doc).

        Args:
            solver: the HQP whose evaluation and DAQP hierarchy these are.
            state: the robot state.
            t: time [s] on the references' clock.
            start: the step's ``time.perf_counter()`` at its start [s] (the report's time_s).
            tolerance: the binding tolerance [task units/s] (``BINDING_TOLERANCE``).

        Returns:
            The report, or None: run the Python path.

        Raises:
            SolverError: DAQP and the fallback cascade failed, or its solution is not finite.
        """
        compiled = self.compiled
        table = compiled.prepare(state, t)
        if table is None:
            return None
        limits, weights = solver.velocity_limits, solver.weights
        vectors = self._vectors
        if limits is not vectors[1] or weights is not vectors[0]:  # new arrays: check them once
            if not (_is_vector(limits, compiled.nv) and _is_vector(weights, compiled.nv)):
                return None
            self._vectors = (weights, limits)
        if table is not self._table:
            self._keep(None, NO_TEMPLATE, None)
        n_active, n_kept, key, status, filled = evaluate_and_fill(  # type: ignore[call-arg]
            state.configuration,
            compiled.dt,
            limits,
            compiled.margin,
            *table.arguments,
            weights,
            self._expected,
            *self._template_arrays,
        )
        if status != OK:
            return None
        native = self.native
        if filled:
            template = self._template
        else:
            template = native.template_for(table.layout(n_kept, table.key(n_kept, key)), weights, limits)
            native.fill_kept(template, table)
            if key >= 0:  # the next step with this layout is filled by the evaluation call
                self._keep(table, key, template)
        x, _, flag, info = native.solve_template(template)
        safety = solver._safety
        # clear (BindingRowsEvaluator.evaluate_rows): every set-based task a joint limit and
        # none kept, so no velocity within the limits takes one past safety in one step
        joints = compiled.joints_exact and table.joint_limits_only
        clear = joints and not n_kept
        check_joints = safety is not None and joints and n_kept > 0
        zeta = np.empty(compiled.nv)
        if n_kept:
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
        else:  # no row to take the slack of, no check (check_joints needs a kept row)
            finite, admissible, passes = clip_velocities(x, limits, zeta), True, True
        status_text = STATUS_TEXTS.get(flag) or exit_status(flag)
        if flag <= 0 or not finite:
            evaluation, clear = compiled.evaluation((table, n_active, n_kept, key))
            zeta, solved = solver._after_hierarchy_failed(evaluation.levels, status_text)
            if not np.all(np.isfinite(zeta)):
                raise SolverError(
                    "HQP (daqp-hierarchical) produced a non-finite solution; check the tasks' Jacobians and gains"
                )
            return solver._report(state, evaluation, clear, zeta, solved, start)
        iterations = info["iterations"]
        if safety is not None and not clear and not (check_joints and passes):
            # the Python check (it shrinks the step, or needs the integrated state), the slacks after it
            evaluation, clear = compiled.evaluation((table, n_active, n_kept, key))
            solved = {"status": [status_text], "iterations": [iterations], "damping": solver._damping}
            return solver._report(state, evaluation, clear, zeta, solved, start)
        names = table.names
        slacks = table.zero_slacks.copy()
        binding: tuple[str, ...] = ()
        if n_kept:
            kept = table.kept[:n_kept].tolist()
            for i, v in zip(kept, table.slack[:n_kept].tolist()):
                slacks[names[i]] = v
            flags = table.binding[:n_kept].tolist()
            if any(flags):
                binding = tuple([names[i] for i, b in zip(kept, flags) if b])
        constant = self._constant
        if constant.get("damping") is not solver._damping or constant.get("solver") is not solver._label:
            constant = self._constant = solver.report_constants()
        fields = constant.copy()
        fields["zeta"] = zeta
        fields["active"] = table.active_tasks(n_active) if n_active else ()
        fields["branch"] = binding
        fields["admissible"] = admissible
        fields["task_errors"] = dict(zip(names, table.errors.tolist()))
        fields["slacks"] = slacks
        fields["iterations"] = (iterations,)
        fields["status"] = (status_text,)
        fields["time_s"] = time.perf_counter() - start
        return HQPReport.trusted(fields)


__all__ = ["CompiledStep"]
