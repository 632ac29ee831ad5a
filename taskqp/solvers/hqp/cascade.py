"""Hierarchical quadratic programming (thesis §2.4.6): strict priority by a cascade of QPs.

The baseline STPIK is compared with (Kanoun et al. 2011, Escande et al. 2014 style). Each step:

1. every enabled task is evaluated once (:class:`taskqp.solvers.evaluation.Evaluator`): an equality
   task gives its Jacobian and CLIK reference r = sigma_dot_d + K sigma_tilde (Eq. 2.43); a
   set-based task gives the inequality on its next-step value,
   sigma_s,l <= sigma + J zeta dt <= sigma_s,u (its safety thresholds, Fig. 4.1);
2. level by level, one QP (:func:`taskqp.solvers.hqp.problem.assemble`): the level's equality tasks
   are the least-squares objective ||A zeta - r||^2, its set-based tasks inequalities relaxed
   by slacks v minimised in the same objective; the task rates A zeta of the equality levels
   above and the set-based rows of the levels above, with their optimal slacks v*, are
   constraints, and so are the constraints that bind with a nonzero multiplier (frozen as
   equalities); velocity limits are hard bounds; rho ||zeta||^2 (rho tiny) keeps every QP
   strictly convex; a last QP, min ||zeta||_W^2 under all the levels' constraints, picks the
   minimum-norm solution among the optima (what STPIK's pseudo-inverses give). Every QP is
   feasible by construction (the previous level's solution satisfies it), so an infeasible
   set-based level gives its least-violating solution, never an exception;
3. a level of set-based tasks only that the solution so far already satisfies changes nothing
   (its slacks are zero and that solution stays the minimum-norm one): it is not solved;
4. every QP's KKT residuals are checked (they decide, not the backend's status); a
   warm-started solve that fails the check is redone cold, then once on the fallback backend
   (``fallback``, default :data:`FALLBACK_BACKENDS`; listed in the report's ``fallbacks``), so
   one level hitting an iteration limit does not end a long run; a level that still fails
   raises :class:`SolverError` with the level and its status.

``backend="daqp-hierarchical"`` solves the whole cascade in one call to DAQP's native
hierarchical least squares instead (:mod:`taskqp.solvers.hqp.daqp_native`).

Report (same fields as STPIK's): ``active`` the set-based tasks past an activation threshold
(Eq. 4.1, a property of the state, for comparison with STPIK); ``branch`` the set-based tasks
whose inequality is binding at the solution; ``admissible`` False when some set-based task had
to be relaxed (nonzero slack: its next-step value leaves its safety thresholds); ``damping``
sqrt(rho) per solved level (the Tikhonov term is damped least squares, Eq. 2.44);
and, typed in :class:`~taskqp.solvers.report.HQPReport`, ``slacks`` each set-based task's slack v
(rate units), ``qps`` the number of QPs solved, ``iterations`` and ``status`` per solved QP.
"""

from __future__ import annotations

import time

import numpy as np

from robots.validation import as_scalar, as_vector
from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.base import DEFAULT_DT, velocity_bounds
from taskqp.solvers.evaluation import Evaluation, Evaluator, LevelRows
from taskqp.solvers.hqp.backends import BACKENDS, make_backend, require
from taskqp.solvers.hqp.compiled_step import CompiledStep
from taskqp.solvers.hqp.daqp_native import DAQPHierarchy
from taskqp.solvers.hqp.problem import (
    Constraints,
    LevelQP,
    QPResult,
    assemble,
    kkt_residuals,
    minimum_norm_rows,
    slack_of,
    strictly_active,
)
from taskqp.solvers.hqp.rows import BindingRowsEvaluator
from taskqp.solvers.report import HQPReport
from taskqp.solvers.safety import OneStepSafety

#: rho of the Tikhonov term: it only has to make every QP strictly convex (the minimum-norm
#: level does the selection); it biases a level's task rates by ~rho / s_min^2 (< 1e-7 on the
#: arms of robots.arms away from singularities). Below ~1e-9 DAQP's factorisations fail near
#: singular configurations (compare-solvers).
DEFAULT_REGULARIZATION = 1e-9
#: Accepted KKT residuals (infinity norm) of a level's QP, relative to 1 + ||g||_inf.
RESIDUAL_TOLERANCE = 1e-6
#: A set-based row closer than this to a bound (rate units) counts as binding.
BINDING_TOLERANCE = 1e-7
#: The backend a level's QP is solved on, cold, when the configured backend fails it twice
#: (warm, then cold): an interior-point method for the active-set/ADMM ones, and the other
#: way round. daqp-hierarchical falls back to the cascade on this backend.
FALLBACK_BACKENDS = {
    "proxqp": "clarabel",
    "osqp": "clarabel",
    "daqp": "clarabel",
    "clarabel": "proxqp",
    "daqp-hierarchical": "proxqp",
}


class HQP:
    """``HQP(hierarchy, backend="proxqp", ...).solve(state, t) -> SolverReport`` (``report.zeta``).

    ``backend``: "proxqp" (proxsuite dense, warm-started; default), "osqp", "clarabel",
    "daqp" (through qpsolvers) or "daqp-hierarchical" (DAQP's native hierarchy). ``dt`` [s]:
    the control period of the next-step constraints of set-based tasks (use the simulation's).
    ``regularization``: rho of the Tikhonov term (> 0). ``weights``: diagonal W (nv,) of the
    regularisation rho zeta^T W zeta (it picks the minimum-W-norm solution, as Eq. 2.41 does
    in STPIK). ``velocity_limits``: bounds on |zeta| (nv,) (default: vehicle unbounded,
    joints from the arm; np.inf disables). ``fallback``: the backend a failing level is
    re-solved on ("auto": :data:`FALLBACK_BACKENDS`; None: none, the failure raises).
    ``backend_options``: keyword arguments of the backend (e.g. ``{"max_iter": 200}`` for
    proxqp). :func:`taskqp.simulate` sets ``dt`` to its control period
    (:meth:`use_control_period`). ``safety_check``: the one-step check of
    :mod:`taskqp.solvers.safety` on the exactly integrated step (default on). ``prune_rows``:
    leave out the set-based rows that cannot bind within the velocity limits
    (:mod:`taskqp.solvers.hqp.rows`; the solution is the same; False: every row, as before).
    ``compiled``: with ``prune_rows``, evaluate the tasks in one numba call where
    :mod:`tasks.compiled` covers them (:mod:`taskqp.solvers.hqp.compiled_rows`; None: on unless
    ``TASKQP_COMPILED=0`` or ``kernels.use_compiled(False)``; False: the Python path).
    """

    name = "hqp"

    def __init__(
        self,
        hierarchy: Hierarchy,
        backend: str = "proxqp",
        *,
        dt: float = DEFAULT_DT,
        regularization: float = DEFAULT_REGULARIZATION,
        weights=None,
        velocity_limits=None,
        fallback: str | None = "auto",
        backend_options: dict | None = None,
        safety_check: bool = True,
        prune_rows: bool = True,
        compiled: bool | None = None,
    ) -> None:
        if not isinstance(hierarchy, Hierarchy):
            raise TaskqpError(f"HQP needs a taskqp.Hierarchy, got {type(hierarchy).__name__}")
        if backend not in BACKENDS:
            raise TaskqpError(f"unknown HQP backend {backend!r}; valid backends: {', '.join(BACKENDS)}")
        require(backend)
        if fallback == "auto":
            fallback = FALLBACK_BACKENDS[backend]
        if fallback is not None and (fallback not in BACKENDS or fallback == "daqp-hierarchical"):
            valid = ", ".join(b for b in BACKENDS if b != "daqp-hierarchical")
            raise TaskqpError(f"fallback must be 'auto', None or one of {valid}; got {fallback!r}")
        if backend_options is not None and not isinstance(backend_options, dict):
            raise TaskqpError(f"backend_options must be a dict of keyword arguments, got {backend_options!r}")
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        self.backend = backend
        self.dt = as_scalar(dt, "dt", positive=True)
        rho = as_scalar(regularization, "regularization", positive=True)
        nv = self.robot.nv
        w = np.ones(nv) if weights is None else as_vector(weights, nv, "weights")
        if np.any(w <= 0) or not np.all(np.isfinite(w)):
            raise TaskqpError(f"weights must be finite and > 0, got {w}")
        self.weights = w
        self.regularization = rho * w
        self._damping = (float(np.sqrt(self.regularization.min())),)  # sqrt(rho), reported per level
        self.velocity_limits = velocity_bounds(self.robot, velocity_limits)
        self._native = DAQPHierarchy() if backend == "daqp-hierarchical" else None
        self._qp_backend = (
            None if self._native is not None else make_backend(backend, **(backend_options or {}))
        )
        self.fallback = fallback
        self._fallback_backend = None  # built on first use
        self._fallbacks: list[str] = []  # this step's fallbacks, for the report
        self._version = hierarchy.version
        self.prune_rows = bool(prune_rows)
        self.compiled = compiled
        self._label = f"{self.name}-{backend}"
        self._set_evaluator()
        self._safety = OneStepSafety(hierarchy) if safety_check else None  # taskqp.solvers.safety

    def use_control_period(self, dt: float) -> None:
        """Take the control period of the loop running this solver (the next-step constraints
        of set-based tasks assume it; a mismatch lets a task cross its safety threshold).

        Args:
            dt: the control period [s] (> 0).
        """
        dt = as_scalar(dt, "dt", positive=True)
        if dt != self.dt:
            self.dt = dt
            self._set_evaluator()

    def _set_evaluator(self) -> None:
        """The evaluator for dt, and daqp-hierarchical's compiled step where it is compiled."""
        self._evaluator: BindingRowsEvaluator | Evaluator
        self._compiled_step: CompiledStep | None = None
        if self.prune_rows:
            self._evaluator = BindingRowsEvaluator(self.hierarchy, self.dt, self.compiled)
            if self._native is not None and self._evaluator.compiled is not None:
                self._compiled_step = CompiledStep(self._evaluator.compiled, self._native)
        else:
            self._evaluator = Evaluator(self.hierarchy, set_based="bounds", dt=self.dt)

    def evaluate(self, state, t: float = 0.0) -> Evaluation:
        """The tasks' rows this solver's QPs are built from (the set-based rows that can bind,
        or all of them with ``prune_rows=False``).

        Args:
            state: the robot state.
            t: time [s] on the references' clock.

        Returns:
            The :class:`~taskqp.solvers.evaluation.Evaluation`.
        """
        evaluator = self._evaluator
        if isinstance(evaluator, BindingRowsEvaluator):
            return evaluator.evaluate(state, t, self.velocity_limits)
        return evaluator.evaluate(state, t)

    def _attempts(self):
        """(name, backend, cold) in the order a level's QP is tried (module doc, point 4)."""
        if self._qp_backend is not None:
            yield self.backend, self._qp_backend, False
            yield self.backend, self._qp_backend, True
        if self.fallback is not None:
            if self._fallback_backend is None:
                self._fallback_backend = make_backend(self.fallback)
            yield self.fallback, self._fallback_backend, True

    # ------------------------------------------------------------------ the cascade
    def _solve_level(self, rows: LevelRows, qp: LevelQP) -> QPResult:
        """One QP with the KKT residual check, which decides: a finite answer within
        RESIDUAL_TOLERANCE is accepted whatever the backend's status (e.g. an iteration limit
        reached a hair above its own tolerance); a failed warm-started solve is redone cold,
        then on the fallback backend (recorded for the report)."""
        tolerance = RESIDUAL_TOLERANCE * (1.0 + float(np.max(np.abs(qp.g), initial=0.0)))
        result = None
        for attempt, (name, backend, cold) in enumerate(self._attempts()):
            result = backend.solve(qp, rows.index, cold=cold)
            if np.all(np.isfinite(result.x)):
                primal, dual = kkt_residuals(qp, result)
                if primal <= tolerance and dual <= tolerance:
                    if attempt:
                        how = "cold" if name == self.backend else f"fallback {name}"
                        self._fallbacks.append(f"level {rows.index}: {how} (after {self.backend})")
                    return result
        if result is None:
            raise SolverError(f"HQP backend {self.backend!r} solves no level QPs", level=rows.index)
        names = ", ".join(rows.equality_names + rows.set_names)
        detail = f"status {result.status}"
        if np.all(np.isfinite(result.x)):
            primal, dual = kkt_residuals(qp, result)
            detail += f", KKT residuals primal {primal:.2e} dual {dual:.2e} above {tolerance:.1e}"
        tried = self.backend if self.fallback is None else f"{self.backend} and fallback {self.fallback}"
        raise SolverError(
            f"HQP level {rows.index} ({names}): backend {tried} failed: {detail}",
            level=rows.index,
            status=result.status,
        )

    def _cascade(self, levels: tuple[LevelRows, ...]) -> tuple[np.ndarray, dict]:
        nv = self.robot.nv
        zeta = np.zeros(nv)
        above = Constraints(nv, float(np.sqrt(self.regularization.min())))
        bounds = self.velocity_limits.copy()  # a frozen variable's bound is held by E instead
        statuses, iterations, damping = [], [], []
        for rows in levels:
            if not rows.m and not rows.k:
                continue
            slack = slack_of(rows.C, rows.lower, rows.upper, zeta)
            needs_qp = above.rank < nv and (rows.m or np.any(slack != 0.0))
            frozen_rows, frozen_variables = np.zeros(0, dtype=int), np.zeros(0, dtype=int)
            if needs_qp:
                qp = assemble(rows, above, zeta, self.regularization, bounds)
                result = self._solve_level(rows, qp)
                zeta = np.clip(result.x[:nv], -self.velocity_limits, self.velocity_limits)
                slack = slack_of(rows.C, rows.lower, rows.upper, zeta)
                frozen_rows, frozen_variables = strictly_active(qp, result, nv)
                statuses.append(result.status)
                iterations.append(result.iterations)
                damping.append(self._damping[0])
            above.add_equality(rows.A)
            above.add_inequality(rows.C, rows.lower, rows.upper, slack)  # rows as indexed in qp.C
            if frozen_rows.size or frozen_variables.size:
                above.freeze(np.vstack((above.C[frozen_rows], np.eye(nv)[frozen_variables])), frozen_rows)
                bounds[frozen_variables] = np.inf
        if above.rank < nv:  # the minimum-norm level
            rows = minimum_norm_rows(nv, len(levels))
            result = self._solve_level(rows, assemble(rows, above, zeta, self.weights, bounds))
            zeta = np.clip(result.x[:nv], -self.velocity_limits, self.velocity_limits)
            statuses.append(result.status)
            iterations.append(result.iterations)
        return zeta, {"status": statuses, "iterations": iterations, "damping": tuple(damping)}

    def _hierarchical(self, levels: tuple[LevelRows, ...]) -> tuple[np.ndarray, dict]:
        if self._native is None:
            raise SolverError(f"HQP backend {self.backend!r} is not DAQP's native hierarchy")
        zeta, status, ok, iterations = self._native.solve(levels, self.weights, self.velocity_limits)
        if not ok or not np.all(np.isfinite(zeta)):
            return self._after_hierarchy_failed(levels, status)
        zeta = np.clip(zeta, -self.velocity_limits, self.velocity_limits)
        return zeta, {
            "status": [status],
            "iterations": [iterations],
            "damping": self._damping,
        }

    def _after_hierarchy_failed(self, levels: tuple[LevelRows, ...], status: str) -> tuple[np.ndarray, dict]:
        """daqp-hierarchical failed (status, or a non-finite answer): the cascade on the
        fallback backend, or SolverError without one."""
        if self.fallback is None:
            raise SolverError(f"HQP: backend 'daqp-hierarchical' failed: status {status}", status=status)
        self._fallbacks.append(f"hierarchy: cascade on {self.fallback} (daqp-hierarchical: {status})")
        return self._cascade(levels)

    # ------------------------------------------------------------------ public
    def solve(self, state, t: float = 0.0) -> HQPReport:
        """One step of the cascade.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.

        Returns:
            The :class:`~taskqp.solvers.report.HQPReport` (``zeta`` (nv,) [m/s, rad/s]).

        Raises:
            SolverError: a backend failed (level and status named) or a task is malformed.
        """
        start = time.perf_counter()
        if self.hierarchy.version != self._version:
            self._version = self.hierarchy.version
            if self._qp_backend is not None:
                self._qp_backend.reset()
        self._fallbacks = []
        if self._compiled_step is not None:
            report = self._compiled_step(self, state, t, start, BINDING_TOLERANCE)
            if report is not None:
                return report
        evaluator = self._evaluator
        if isinstance(evaluator, BindingRowsEvaluator):
            evaluation, clear = evaluator.evaluate_rows(state, t, self.velocity_limits)
        else:
            evaluation, clear = evaluator.evaluate(state, t), False
        solve = self._hierarchical if self._native is not None else self._cascade
        zeta, info = solve(evaluation.levels)
        if not np.all(np.isfinite(zeta)):
            raise SolverError(
                f"HQP ({self.backend}) produced a non-finite solution; check the tasks' Jacobians and gains"
            )
        return self._report(state, evaluation, clear, zeta, info, start)

    def _report(
        self, state, evaluation: Evaluation, clear: bool, zeta: np.ndarray, info: dict, start: float
    ) -> HQPReport:
        """The step's report from its evaluation and solution: the one-step safety check
        (skipped when ``clear``: every set-based task a joint limit no velocity within the
        limits takes past its safety threshold in one step, taskqp.solvers.hqp.rows, so it
        would pass as is), the slacks and binding tasks at the checked zeta."""
        checker = None if clear else self._safety
        safety = checker.check(state, zeta, self.dt) if checker is not None else None
        if safety is not None:
            zeta = safety.zeta
        slacks, binding, admissible = self._set_based_outcome(evaluation, zeta)
        return self.report(
            zeta,
            evaluation.active,
            binding,
            admissible,
            evaluation.task_errors,
            info,
            slacks,
            1.0 if safety is None else safety.factor,
            () if safety is None else safety.deepened,
            start,
        )

    def report_constants(self) -> dict:
        """The report fields a daqp-hierarchical step on the fast path always has the same
        values for (the compiled path's report starts from a copy; it sets every other field)."""
        return {
            "solver": self._label,
            "branches_evaluated": 1,
            "damping": self._damping,
            "scale": 1.0,
            "safety_factor": 1.0,
            "safety_deepened": (),
            "qps": 1,
            "fallbacks": (),
        }

    def report(
        self,
        zeta: np.ndarray,
        active: tuple,
        binding: tuple[str, ...],
        admissible: bool,
        task_errors: dict[str, float],
        info: dict,
        slacks: dict[str, float],
        safety_factor: float,
        safety_deepened: tuple[str, ...],
        start: float,
    ) -> HQPReport:
        """The :class:`HQPReport` of a step (every field; ``info``: the solve's status,
        iterations and damping; ``start``: the step's perf_counter start [s])."""
        return HQPReport.trusted(  # every field of HQPReport (tests/taskqp/solvers/hqp/test_compiled_rows.py)
            {
                "zeta": zeta,
                "solver": self._label,
                "active": active,
                "branch": binding,
                "branches_evaluated": 1,
                "admissible": admissible,
                "task_errors": task_errors,
                "damping": info["damping"],
                "scale": 1.0,
                "time_s": time.perf_counter() - start,
                "safety_factor": safety_factor,
                "safety_deepened": safety_deepened,
                "slacks": slacks,
                "qps": len(info["status"]),
                "iterations": tuple(info["iterations"]),
                "status": tuple(info["status"]),
                "fallbacks": tuple(self._fallbacks),
            }
        )

    def _set_based_outcome(
        self, evaluation: Evaluation, zeta: np.ndarray
    ) -> tuple[dict[str, float], tuple[str, ...], bool]:
        """Each set-based task's slack at the solution, the tasks whose inequality binds (a
        dropped row's slack is 0 and it does not bind: :mod:`taskqp.solvers.hqp.rows`), and
        whether every slack is within BINDING_TOLERANCE (admissible)."""
        evaluator = self._evaluator
        slacks = evaluator.zero_slacks() if isinstance(evaluator, BindingRowsEvaluator) else {}
        binding: list[str] = []
        admissible = True
        for rows in evaluation.levels:
            if not rows.k:
                continue
            rate = rows.C @ zeta
            slack = rate - np.clip(rate, rows.lower, rows.upper)
            tight = (np.abs(rate - rows.upper) <= BINDING_TOLERANCE) | (
                np.abs(rate - rows.lower) <= BINDING_TOLERANCE
            )
            for name, v, is_tight in zip(rows.set_names, slack.tolist(), tight.tolist()):
                slacks[name] = v
                if abs(v) > BINDING_TOLERANCE:
                    admissible = False
                    binding.append(name)
                elif is_tight:
                    binding.append(name)
        return slacks, tuple(binding), admissible


__all__ = [
    "DEFAULT_REGULARIZATION",
    "FALLBACK_BACKENDS",
    "HQP",
    "velocity_bounds",
]  # velocity_bounds: re-exported
