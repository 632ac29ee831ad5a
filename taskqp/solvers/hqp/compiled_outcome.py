"""What daqp-hierarchical's compiled step does after DAQP's solve, in one numba call.

:func:`finish` takes DAQP's primal x and the compiled evaluation's kept set-based rows
(:mod:`taskqp.solvers.hqp.compiled_rows`) and gives, as the Python path does
(``HQP._hierarchical`` and ``HQP._set_based_outcome``):

- zeta = clip(x[:nv], -b, b) (the velocity limits b; DAQP meets its bounds to its tolerance)
  and whether x[:nv] is finite (alone: :func:`clip_velocities`, a step with no kept row);
- each kept row's slack v = c zeta - clip(c zeta, lo, hi) [task units/s] and whether it binds
  (|v| > tol, or c zeta within tol of a bound; tol = ``BINDING_TOLERANCE``), and whether every
  |v| <= tol (admissible);
- when asked, the one-step safety check of :mod:`taskqp.solvers.safety` for a hierarchy whose
  set-based tasks are all joint limits on one-coordinate joints: the step moves q_i by exactly
  zeta_i dt (Pinocchio's integration, bitwise), and it passes as is when no limit ends deeper
  past safety than max(d0 + ROUND_OFF, DEPTH_TOLERANCE), d(v) = max(v - s_u, s_l - v, 0) with
  the same floating-point operations as :class:`taskqp.solvers.joint_limits.JointLimitArrays`.
  A step that does not pass goes to :class:`taskqp.solvers.safety.OneStepSafety` (the
  bisection), so the factor and the deepened tasks are always the Python check's.

The c zeta products are sums in column order (numpy's matrix product may sum in another
order: the slacks agree to round-off, ~1e-16 of |c| |zeta|).
"""

from __future__ import annotations

import numpy as np

from robots.jit import njit
from tasks.compiled import JOINT_LIMIT


def _depth(value: float, lower: float, upper: float) -> float:
    """max(value - upper, lower - value, 0) (an absent side NaN)."""
    depth = 0.0
    if not np.isnan(upper) and value - upper > depth:
        depth = value - upper
    if not np.isnan(lower) and lower - value > depth:
        depth = lower - value
    return depth


def _clip_velocities(x: np.ndarray, limits: np.ndarray, zeta: np.ndarray) -> bool:
    """zeta = clip(x[:nv], -b, b) (the velocity limits b (nv,)), into ``zeta`` (nv,); whether
    x[:nv] is finite. All of :func:`finish` a step with no kept row and no check needs."""
    finite = True
    for i in range(zeta.shape[0]):
        v = x[i]
        if not np.isfinite(v):
            finite = False
        if v < -limits[i]:
            v = -limits[i]
        if v > limits[i]:
            v = limits[i]
        zeta[i] = v
    return finite


def _finish(
    x: np.ndarray,
    limits: np.ndarray,
    C: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    n_kept: int,
    tolerance: float,
    check: bool,
    configuration: np.ndarray,
    dt: float,
    ints: np.ndarray,
    floats: np.ndarray,
    round_off: float,
    depth_tolerance: float,
    zeta: np.ndarray,
    slack: np.ndarray,
    binding: np.ndarray,
) -> tuple[bool, bool, bool]:
    """The step's outcome (module doc).

    Args:
        x: DAQP's primal solution (its first nv entries: zeta).
        limits: the velocity limits b (nv,).
        C, lower, upper: the kept set-based rows and their rate bounds (first ``n_kept``).
        n_kept: how many rows were kept.
        tolerance: the binding tolerance [task units/s].
        check: whether to run the joint-limit safety check.
        configuration: the configuration the step starts from (nq,).
        dt: the control period [s].
        ints, floats: the task table (:mod:`tasks.compiled`); only joint limits are read.
        round_off, depth_tolerance: the safety check's ROUND_OFF and DEPTH_TOLERANCE [rad or m].
        zeta: (nv,) output [m/s, rad/s].
        slack: (n,) output, the first ``n_kept`` written [task units/s].
        binding: (n,) int64 output, 1 where the kept row binds (first ``n_kept``).

    Returns:
        (finite, admissible, passes): x[:nv] finite; every slack within tolerance; the
        safety check passed as is (True when not asked).
    """
    finite = clip_velocities(x, limits, zeta)
    nv = zeta.shape[0]
    admissible = True
    for j in range(n_kept):
        rate = 0.0
        for c in range(nv):
            rate += C[j, c] * zeta[c]
        clipped = rate
        if clipped < lower[j]:
            clipped = lower[j]
        if clipped > upper[j]:
            clipped = upper[j]
        v = rate - clipped
        slack[j] = v
        tight = abs(rate - upper[j]) <= tolerance or abs(rate - lower[j]) <= tolerance
        if abs(v) > tolerance:
            admissible = False
            binding[j] = 1
        else:
            binding[j] = 1 if tight else 0
    passes = True
    if check:
        for i in range(ints.shape[0]):
            if ints[i, 0] != JOINT_LIMIT:
                continue
            f = floats[i]
            start = configuration[ints[i, 6]]
            limit = _depth(start, f[0], f[3]) + round_off
            if limit < depth_tolerance:
                limit = depth_tolerance
            end = start + zeta[ints[i, 7]] * dt
            if _depth(end, f[0], f[3]) - limit > 0.0:
                passes = False
    return finite, admissible, passes


_depth = njit(_depth)
clip_velocities = njit(_clip_velocities)
finish = njit(_finish)

__all__ = ["clip_velocities", "finish"]
