"""The IK-check's loop compiled (numba): every step of :meth:`taskqp.planning.ik_check.IKCheck.run`
in one call (thesis §5.1.3, Fig. 5.2; docs/performance.md).

Each step, as the Python loop does it: the §5.2 hierarchy evaluated at the state
(:func:`tasks.compiled.evaluate_activated`, Eq. 2.43 and 4.1), the activation-tree search and
the velocity-limit saturation (:mod:`taskqp.solvers.stpik.tree_kernel`, Algorithm 1), the
logs (joint positions, watched points), the failure checks of ``IKCheck._failure`` (depth past
a safety threshold with the ``allowed`` rule, mechanical joint limits, tracking error) and the
fixed-base integration q + qdot dt (what :meth:`robots.UVMS.integrate` does for a fixed base:
``pin.integrate`` of revolute joints). r(t) is sampled beforehand (vectorised, the same
formula as :meth:`~taskqp.planning.trajectory.Trajectory.__call__`).

The task table holds every task of the hierarchy: ``SuiteTasks.refresh`` enables exactly the
set-based tasks past an activation threshold, which are those :func:`evaluate_activated`
activates, so the rows, their order and the enabled tasks' errors are the same; a disabled
task's margin and ``allowed`` entry are not touched, as in the Python loop.

Covered (:func:`compile_check`): an :class:`~taskqp.solvers.stpik.solver.STPIK` without the
one-step safety check (the thesis' "stpik-thesis"; the Python loop runs the others), a
fixed-base robot whose configuration is its joint vector, a hierarchy :class:`CompiledEvaluation`
covers with its damping covered by the tree kernel. Anything else, numba missing or the
compiled paths off (``TASKQP_COMPILED=0``, ``kernels.use_compiled(False)``) runs the Python
loop, the reference; so does a step the kernel cannot finish (a non-finite row or solution).

numba caches the loop with its callees' code inlined; its cache key holds every kernel file's
digest (:data:`robots.jit.SOURCES_DIGEST`), so an edit of a callee recompiles it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.chain import joint_poses
from robots.jit import njit
from taskqp.solvers.damping.base import RANK_TOLERANCE
from taskqp.solvers.stpik import kernels, tree_kernel
from taskqp.solvers.stpik.compiled_evaluation import CompiledEvaluation
from taskqp.solvers.stpik.solver import STPIK
from tasks.base import SetBasedTask
from tasks.compiled import (
    COLUMNS_FLOAT,
    REFERENCE_RATE,
    _point,
    _set_based_value,
    evaluate_activated,
)

#: ``outcome[0]`` of the loop: the check ran through / failed / a step it cannot finish (a
#: non-finite row or solution, more active tasks than the tree kernel's MAX_ACTIVE).
DONE, FAILED, NOT_FINITE = 0, 1, 2
#: ``outcome[1]`` of a failure: the kind, as IKCheck._failure reports them.
PAST_SAFETY, JOINT_LIMIT, TRACKING = 1, 2, 3


@dataclass
class CompiledCheck:
    """The arrays of one IK-check's compiled loop (:func:`compile_check`)."""

    arguments: tuple
    ee_index: int
    names: list[str]
    safety_index: dict[str, int]
    margins: np.ndarray
    point_joints: np.ndarray
    point_offsets: np.ndarray


def compile_check(robot, built, solver) -> CompiledCheck | None:
    """The compiled loop's tables for one IK-check, or None when the Python loop must run.

    Args:
        robot: the robot model (fixed base).
        built: the :class:`taskqp.planning.suite.SuiteTasks` (every task still enabled).
        solver: the solver the check simulates.

    Returns:
        The :class:`CompiledCheck`, or None (module doc: what is covered).
    """
    if not (kernels.enabled() and type(solver) is STPIK) or solver._safety is not None:
        return None
    if robot.floating or robot.model.nq != robot.n_joints or solver._weighted:
        return None
    hierarchy = built.hierarchy
    if not all(hierarchy.is_enabled(task.name) for task in hierarchy.tasks()):
        return None
    evaluation = CompiledEvaluation(hierarchy)
    table = evaluation.table()
    if table is None or set(table.moving) != {table.tasks.index(built.ee)} or not table.refresh(0.0):
        return None
    n_levels = len(table.eq_start) - 1
    config = solver._compiled_config(n_levels)
    if config is None or not tree_kernel.covers(n_levels, 0, config):
        return None
    chain = evaluation.chain
    scratch = np.zeros(COLUMNS_FLOAT)
    frames = [
        (_point(robot, p.frame, p.offset, scratch, 0), scratch[:3].copy()) for p in built.kinematics.points
    ]
    point_joints = np.array([joint for joint, _ in frames], dtype=np.int64)
    point_offsets = np.array([offset for _, offset in frames]).reshape(-1, 3)
    safety = {task.name: i for i, task in enumerate(table.tasks) if isinstance(task, SetBasedTask)}
    arguments: tuple = (chain.joints, chain.geometry, table.ints, table.floats, table.references)  # type: ignore[union-attr]
    arguments += (evaluation.weights, table.A, table.r, table.eq_start, table.rows, table.rates)
    arguments += (table.levels, table.sides, table.errors, table.active)
    # the tree kernel's configuration, one tuple in the order _solve_step takes it
    step_config = (
        config.modes,
        config.limits_y,
        config.inverse_limits,
        config.w_inv_sqrt,
        config.weighted,
        tree_kernel._RULES[config.admissibility],
        tree_kernel._SEARCHES[config.search],
        tree_kernel._SATURATIONS[config.saturation],
    )
    arguments += (step_config,)
    return CompiledCheck(
        arguments,
        table.tasks.index(built.ee),
        table.names,
        safety,
        np.full(len(table.tasks), np.inf),
        point_joints,
        point_offsets,
    )


def run_loop(
    check: CompiledCheck,
    q_start: np.ndarray,
    times: np.ndarray,
    desired: np.ndarray,
    rates: np.ndarray,
    end_time: float,
    lower: np.ndarray,
    upper: np.ndarray,
    dt: float,
    tracking_tolerance: float,
    violation_tolerance: float,
    q_log: np.ndarray,
    points_log: np.ndarray,
) -> tuple[int, int, int, float, int, float, np.ndarray]:
    """The whole loop, one numba call (module doc).

    Args:
        check: the tables (:func:`compile_check`); its ``margins`` are filled.
        q_start: start joint positions (n,) [rad].
        times: the steps' times (N,) [s].
        desired, rates: r(t) and its rate at those times (N, 3) [m], [m/s].
        end_time: the time r(t) ends [s] (tracking is checked until then).
        lower, upper: the joints' mechanical limits (n,) [rad].
        dt: the step [s].
        tracking_tolerance: [m]; violation_tolerance: depth past safety allowed [task units].
        q_log, points_log: (N, n), (N, k, 3) outputs.

    Returns:
        (outcome, kind, index, value, steps logged, max tracking error [m], final q (n,)):
        outcome DONE / FAILED / NOT_FINITE; for FAILED the kind (PAST_SAFETY: ``index`` the
        table index of the task, ``value`` its depth; JOINT_LIMIT: the joint and its position;
        TRACKING: the error); NOT_FINITE: the Python loop must run the check.
    """
    check.margins[:] = np.inf
    return _loop(
        np.ascontiguousarray(q_start, dtype=float),
        times,
        desired,
        rates,
        float(end_time),
        lower,
        upper,
        float(dt),
        float(tracking_tolerance),
        float(violation_tolerance),
        check.ee_index,
        check.point_joints,
        check.point_offsets,
        check.margins,
        q_log,
        points_log,
        *check.arguments,
    )


def _loop(
    q_start,
    times,
    desired,
    reference_rates,
    end_time,
    lower,
    upper,
    dt,
    tracking_tolerance,
    violation_tolerance,
    ee_index,
    point_joints,
    point_offsets,
    margins,
    q_log,
    points_log,
    joints,
    geometry,
    ints,
    floats,
    references,
    weights,
    A,
    r,
    eq_start,
    rows,
    rates,
    levels,
    sides,
    errors,
    active,
    step_config,
):
    modes, limits_y, inverse_limits, w_inv_sqrt, weighted, rule, search, saturation = step_config
    n = q_start.shape[0]
    nj = joints.shape[0]
    R = np.empty((nj, 3, 3))
    p = np.empty((nj, 3))
    point, point_b, gradient = np.empty(3), np.empty(3), np.empty(3)
    rpy = np.zeros(3)
    allowed = np.full(ints.shape[0], np.nan)
    q = q_start.copy()
    max_error = 0.0
    for k in range(times.shape[0]):
        t = times[k]
        for a in range(3):
            references[ee_index, a] = desired[k, a]
            references[ee_index, REFERENCE_RATE + a] = reference_rates[k, a]
        n_active, status = evaluate_activated(
            q,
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
        if status != 0 or n_active > tree_kernel.MAX_ACTIVE:
            return NOT_FINITE, 0, 0, 0.0, k, max_error, q
        solved = -1
        if n_active == 0:  # no tree: the recursion alone, as STPIK runs it (LevelRecursion.solve)
            zeta, solved = _equality_only(
                A, r, eq_start, modes, w_inv_sqrt, weighted, inverse_limits, saturation
            )
        if solved == -1:
            zeta, _, _, _, _, _, _, _, _, solved = tree_kernel._solve_step(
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
        if solved != 0:
            return NOT_FINITE, 0, 0, 0.0, k, max_error, q
        joint_poses(q, joints, geometry, R, p)
        for c in range(n):
            q_log[k, c] = q[c]
        for m in range(point_joints.shape[0]):
            j = point_joints[m]
            for a in range(3):
                points_log[k, m, a] = (
                    p[j, a]
                    + R[j, a, 0] * point_offsets[m, 0]
                    + R[j, a, 1] * point_offsets[m, 1]
                    + R[j, a, 2] * point_offsets[m, 2]
                )
        error = errors[ee_index]
        if t <= end_time and error > max_error:
            max_error = error
        # IKCheck._failure: the enabled (= active) set-based tasks in order, then joints, tracking
        for m in range(n_active):
            i = active[m]
            f = floats[i]
            value = _set_based_value(ints[i, 0], ints[i], f, q, R, p, rpy, point, point_b, gradient)
            margin = np.inf
            if not np.isnan(f[0]):
                margin = value - f[0]
            if not np.isnan(f[3]):
                margin = min(margin, f[3] - value)
            margins[i] = min(margins[i], margin)
            depth = errors[i]
            limit = allowed[i]
            if np.isnan(limit):
                limit = depth + violation_tolerance if k == 0 else violation_tolerance
            allowed[i] = max(violation_tolerance, min(limit, depth + violation_tolerance))
            if depth > max(limit, violation_tolerance):
                return FAILED, PAST_SAFETY, i, depth, k + 1, max_error, q
        for c in range(n):
            if q[c] < lower[c] or q[c] > upper[c]:
                return FAILED, JOINT_LIMIT, c, q[c], k + 1, max_error, q
        if t <= end_time and error > tracking_tolerance:
            return FAILED, TRACKING, 0, error, k + 1, max_error, q
        for c in range(n):
            q[c] = q[c] + zeta[c] * dt
    return DONE, 0, 0, 0.0, times.shape[0], max_error, q


def _equality_only(A, r, eq_start, modes, w_inv_sqrt, weighted, inverse_limits, saturation):
    """A step with no active set-based task: the levels' recursion (Eq. 2.48) through the level
    kernel as :meth:`LevelRecursion.solve` calls it, then the uniform scaling. Returns (zeta,
    status): status 0, 1 when not finite, -1 when the null-space saturation would act (the
    caller runs the tree kernel's step)."""
    nv = A.shape[1]
    n_levels = eq_start.shape[0] - 1
    last = -1
    for level in range(n_levels):
        if eq_start[level + 1] > eq_start[level]:
            last = level
    y = np.zeros(nv)
    N = np.eye(nv)
    has_projector = False
    for level in range(n_levels):
        begin, end = eq_start[level], eq_start[level + 1]
        if end == begin:
            continue
        need_projector = level != last
        y_k, N_k, _, path = kernels._level_step(
            A[begin:end],
            r[begin:end],
            y,
            N,
            has_projector,
            int(modes[level, 0]),
            modes[level, 1],
            modes[level, 2],
            need_projector,
            RANK_TOLERANCE,
            kernels.FAST_PATH_CONDITION,
            kernels.FAST_PATH_MARGIN,
        )
        if path != 0:
            y = y_k
            if need_projector:
                N = N_k
                has_projector = True
    zeta = y * w_inv_sqrt if weighted else y.copy()
    if not np.isfinite(zeta.sum()):
        return zeta, 1
    ratio = 0.0
    for c in range(nv):
        ratio = max(ratio, abs(zeta[c]) * inverse_limits[c])
    if ratio > 1.0 and saturation == 1:
        return zeta, -1
    if ratio > 1.0:
        zeta = zeta * (1.0 / ratio)
    return zeta, 0


_equality_only = njit(_equality_only)
_loop = njit(_loop)

__all__ = ["DONE", "FAILED", "NOT_FINITE", "CompiledCheck", "compile_check", "run_loop"]
