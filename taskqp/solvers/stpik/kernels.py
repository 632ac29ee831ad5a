"""The compiled per-level kernel of STPIK (numba): one level of Eq. (2.48) with its damping.

The same formulas as the Python reference in :mod:`taskqp.solvers.stpik.levels`, for the
damping strategies whose factor depends on the level's singular values alone (``none``,
``constant``, ``singular-region``, the default). With A = J_i N_{i-1}, m rows, G = A A^T:

- *fast path* (Cholesky, explicit loops), when G - delta^2 I is positive definite, i.e. s_min > delta with
  delta = max(epsilon (1 + 1e-6), 1e-3 sqrt(tr G)): A has full row rank, the singular-region
  damping is 0 (s_min >= epsilon), and the damped pseudo-inverse of Eq. (4.8) is
  A^T (G + lambda^2 I)^-1 and the projector update V_r V_r^T = A^T G^-1 A. The 1e-3 bound
  keeps cond(A) < 1e3, so the normal equations lose at most ~cond(A)^2 eps ~ 1e-10;
- *damped last level* (Cholesky), when the fast path does not apply, the level is the last
  (no projector needed) and lambda > 0: lambda from s_min = sqrt(smallest eigenvalue of G)
  (tridiagonalisation + Laguerre's iteration certified by Sturm counts, absolute accuracy
  ~eps ||G||), the step A^T (G + lambda^2 I)^-1 r (the
  filter s_i / (s_i^2 + lambda^2) of Eq. 4.8 over every singular value, as the SVD path
  applies it when lambda > 0), taken when cond(G + lambda^2 I) < 1 / FAST_PATH_CONDITION^2;
- *SVD path* otherwise (inside the singular region, rank-deficient, m > nv): the thin SVD and
  the filter s_i / (s_i^2 + lambda^2) (Eq. 4.8), the rank decided by RANK_TOLERANCE, exactly
  as the Python path; one row is the closed form s = ||a||, v = a / s.

Caching: ``cache=True``; the compiled code is written next to this module (``__pycache__``)
or, when ``$TASKQP_CACHE_DIR`` is set, under ``$TASKQP_CACHE_DIR/numba`` (numba's
``NUMBA_CACHE_DIR``, set by :mod:`robots.jit` before numba is imported unless already set),
keyed also on every kernel file's content (:data:`robots.jit.SOURCES_DIGEST`: an edit of this
file recompiles the kernels that inline it). A cold start compiles once per machine (see
docs/performance.md for the measured cost), later runs load the cache.

Selection: :func:`enabled` (default on when numba imports; ``TASKQP_COMPILED=0`` in the
environment turns it off) and the :func:`use_compiled` context manager; a
:class:`~taskqp.solvers.stpik.levels.LevelRecursion` reads it when it is built.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator

import numpy as np

import robots.jit  # noqa: F401  (the cache folder and the cache keys, before numba compiles)
from taskqp.solvers.damping.base import (
    RANK_TOLERANCE,
    ConstantDamping,
    DampingStrategy,
    NoDamping,
    SingularRegionDamping,
)

#: Damping modes of the kernel: (mode, parameter 1, parameter 2) per strategy type.
MODE_NONE, MODE_CONSTANT, MODE_SINGULAR_REGION = 0, 1, 2
#: The Cholesky fast path needs s_min > FAST_PATH_CONDITION * sqrt(tr G) (cond(A) below ~1e3).
FAST_PATH_CONDITION = 1e-3
#: ... and, with the singular-region damping, s_min > epsilon (1 + FAST_PATH_MARGIN).
FAST_PATH_MARGIN = 1e-6

try:
    import numba
except ImportError:  # pragma: no cover - numba is a dependency; the Python path stays usable
    numba = None  # type: ignore[assignment]

_state = {"enabled": numba is not None and os.environ.get("TASKQP_COMPILED", "1") != "0"}


def available() -> bool:
    """Whether numba imports (the compiled path can run at all)."""
    return numba is not None


def enabled() -> bool:
    """Whether new level recursions use the compiled kernel."""
    return bool(_state["enabled"])


@contextlib.contextmanager
def use_compiled(flag: bool) -> Iterator[None]:
    """Within the block, solvers built use the compiled kernel (``True``) or the Python path.

    Args:
        flag: True for the compiled kernel (ignored when numba is missing), False for Python.
    """
    saved = _state["enabled"]
    _state["enabled"] = bool(flag) and numba is not None
    try:
        yield
    finally:
        _state["enabled"] = saved


def damping_mode(strategy: DampingStrategy) -> tuple[int, float, float] | None:
    """(mode, p1, p2) of a strategy the kernel covers, None for the others (Python path).

    Args:
        strategy: a damping strategy.

    Returns:
        The kernel's mode and parameters, or None.
    """
    kind = type(strategy)
    if kind is NoDamping:
        return MODE_NONE, 0.0, 0.0
    if kind is ConstantDamping:
        return MODE_CONSTANT, strategy.damping, 0.0  # type: ignore[attr-defined]
    if kind is SingularRegionDamping:
        return MODE_SINGULAR_REGION, strategy.epsilon, strategy.lambda_max  # type: ignore[attr-defined]
    return None


_EPSILON, _SAFE_MINIMUM = float(np.finfo(np.float64).eps), float(np.finfo(np.float64).tiny)
#: Laguerre steps before the smallest eigenvalue falls back to bisection (cubic: ~3-5 suffice)
_LAGUERRE_ITERATIONS = 30


def _damping(mode: int, p1: float, p2: float, s_min: float) -> float:
    """lambda of the covered strategies (NoDamping, ConstantDamping, SingularRegionDamping)."""
    if mode == MODE_CONSTANT:
        return p1
    if mode == MODE_SINGULAR_REGION:
        if s_min >= p1:
            return 0.0
        return np.sqrt(1.0 - (s_min / p1) ** 2) * p2
    return 0.0


def _cholesky_lower(G: np.ndarray, shift: float, L: np.ndarray) -> bool:
    """L (m, m, overwritten) with L L^T = G - shift I; whether G - shift I is positive definite."""
    m = G.shape[0]
    L[:, :] = 0.0
    for j in range(m):
        d = G[j, j] - shift
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if d <= 0.0:
            return False
        L[j, j] = np.sqrt(d)
        for i in range(j + 1, m):
            v = G[i, j]
            for k in range(j):
                v -= L[i, k] * L[j, k]
            L[i, j] = v / L[j, j]
    return True


def _forward(L: np.ndarray, B: np.ndarray, Z: np.ndarray) -> None:
    """Z (m, k, overwritten) with L Z = B (L lower triangular (m, m), B (m, k)); row by row
    (each element's operations in the order of the textbook loop, so the same bits, only
    vectorised)."""
    m, k = B.shape
    for i in range(m):
        for c in range(k):
            Z[i, c] = B[i, c]
        for j in range(i):
            f = L[i, j]
            for c in range(k):
                Z[i, c] -= f * Z[j, c]
        d = L[i, i]
        for c in range(k):
            Z[i, c] = Z[i, c] / d


def _cholesky_step(L, A, residual, y, y_out, Z, w) -> None:
    """Z = L^-1 A and w = L^-1 residual (m, 1) into ``Z`` / ``w``, y + Z^T w into ``y_out``:
    with L L^T = A A^T + lambda^2 I the damped step A^T (A A^T + lambda^2 I)^-1 residual of
    Eq. (4.8)."""
    m, nv = A.shape
    _forward(L, A, Z)
    _forward(L, residual.reshape(m, 1), w)
    for c in range(nv):
        v = 0.0
        for i in range(m):
            v += Z[i, c] * w[i, 0]
        y_out[c] = y[c] + v


def scratch_size(m: int, nv: int) -> int:
    """The floats :func:`_level_step_into` needs as scratch for m rows of nv columns."""
    return 2 * m * nv + 3 * m * m + 6 * m


def _min_eigenvalue(G: np.ndarray) -> float:
    """The smallest eigenvalue of a symmetric G (m, m) (:func:`_min_eigenvalue_into` with its
    own scratch)."""
    m = G.shape[0]
    return _min_eigenvalue_into(G, np.empty(m * m + 4 * m))


def _min_eigenvalue_into(G: np.ndarray, work: np.ndarray) -> float:
    """The smallest eigenvalue of a symmetric G (m, m): Householder tridiagonalisation
    T = Q^T G Q (backward stable), then Laguerre's iteration on det(T - x I) from below,
    certified by T's Sturm sequence (the LDL^T inertia of T - x I: no eigenvalue below x, one
    below x + 4 eps ||T||_1), bisection on the Sturm sequence where it cannot be certified:
    absolute accuracy ~eps ||G||, as the symmetric eigensolvers give (Golub & Van Loan,
    Alg. 8.3.1 and §8.4.1; Laguerre's method on a real-rooted polynomial: Wilkinson, The
    Algebraic Eigenvalue Problem, §7.10). ``work``: at least m^2 + 4 m floats of scratch."""
    m = G.shape[0]
    S = work[: m * m].reshape((m, m))
    for i in range(m):
        for j in range(m):
            S[i, j] = G[i, j]
    v, p = work[m * m : m * m + m], work[m * m + m : m * m + 2 * m]
    for k in range(m - 2):  # zero column k below the subdiagonal: S <- H S H, H = I - beta v v^T
        alpha = 0.0
        for i in range(k + 1, m):
            alpha += S[i, k] * S[i, k]
        alpha = np.sqrt(alpha)
        if alpha == 0.0:
            continue
        if S[k + 1, k] > 0.0:
            alpha = -alpha
        v_norm2 = 0.0
        for i in range(m):
            v[i] = 0.0 if i <= k else S[i, k]
        v[k + 1] -= alpha
        for i in range(k + 1, m):
            v_norm2 += v[i] * v[i]
        if v_norm2 == 0.0:
            continue
        beta = 2.0 / v_norm2
        vp = 0.0
        for i in range(m):  # p = beta S v
            acc = 0.0
            for j in range(k + 1, m):
                acc += S[i, j] * v[j]
            p[i] = beta * acc
            vp += v[i] * p[i]
        half = 0.5 * beta * vp
        for i in range(m):  # w = p - (beta v^T p / 2) v; S <- S - v w^T - w v^T
            p[i] -= half * v[i]
        for i in range(m):
            for j in range(m):
                S[i, j] -= v[i] * p[j] + p[i] * v[j]
    d = work[m * m + 2 * m : m * m + 3 * m]
    e2 = work[m * m + 3 * m : m * m + 4 * m]  # e2[i] = T[i, i - 1]^2
    if m > 0:
        e2[0] = 0.0
    lo, hi, norm = np.inf, -np.inf, 0.0
    for i in range(m):
        d[i] = S[i, i]
        if i > 0:
            e2[i] = S[i, i - 1] * S[i, i - 1]
    for i in range(m):  # Gershgorin bounds of T
        radius = np.sqrt(e2[i]) + (np.sqrt(e2[i + 1]) if i + 1 < m else 0.0)
        lo, hi = min(lo, d[i] - radius), max(hi, d[i] + radius)
        norm = max(norm, abs(d[i]) + radius)
    if norm == 0.0:
        return 0.0
    pivot_floor = _SAFE_MINIMUM * max(1.0, np.max(e2))  # LAPACK dstebz's pivmin
    tolerance = 4.0 * _EPSILON * norm
    # Laguerre's iteration on det(T - x I) from below the smallest eigenvalue: monotone, cubic
    # near a simple root, exact in one step on a multiple one. G is a Gram matrix, so x = 0
    # (less the tolerance) is below every eigenvalue but round-off; else Gershgorin's bound.
    x = max(lo, -tolerance)
    if _count_below(d, e2, x, pivot_floor) > 0:
        x = lo
    for _ in range(_LAGUERRE_ITERATIONS):
        # the LDL^T pivots q_i of T - x I and their x-derivatives: p'/p = sum q_i'/q_i = g,
        # -(p'/p)' = h (Laguerre's G and H)
        q, dq, ddq = d[0] - x, -1.0, 0.0
        if abs(q) < pivot_floor:
            break  # x is an eigenvalue to round-off
        ratio = dq / q
        g, h = ratio, ratio * ratio - ddq / q
        for i in range(1, m):
            t = e2[i] / q
            u, w = dq / q, ddq / q
            q = d[i] - x - t
            if abs(q) < pivot_floor:
                break
            dq = -1.0 + t * u
            ddq = t * (w - 2.0 * u * u)
            ratio = dq / q
            g += ratio
            h += ratio * ratio - ddq / q
        if abs(q) < pivot_floor:
            break
        denominator = g - np.sqrt(max((m - 1) * (m * h - g * g), 0.0))  # g < 0 below the roots
        if not denominator < 0.0:
            break
        step = -m / denominator
        if not np.isfinite(step):
            break
        if _count_below(d, e2, x + step, pivot_floor) > 0:  # round-off overshot the root
            if step <= tolerance:
                return x + 0.5 * step  # certified: the root is in [x, x + step)
            break
        x += step
        if step <= tolerance:
            break
    if _count_below(d, e2, x, pivot_floor) == 0 and _count_below(d, e2, x + tolerance, pivot_floor) > 0:
        return x  # certified: the smallest eigenvalue is in [x, x + tolerance)
    while hi - lo > tolerance:  # bisection (invariant: no eigenvalue below lo, one at or below hi)
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        if _count_below(d, e2, mid, pivot_floor) >= 1:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


def _count_below(d: np.ndarray, e2: np.ndarray, x: float, pivot_floor: float) -> int:
    """The eigenvalues of the tridiagonal T (diagonal d, squared off-diagonal e2) below x: the
    negative pivots of LDL^T(T - x I) (Sturm; pivots floored at ``pivot_floor`` as dstebz)."""
    below = 0
    q = 1.0
    for i in range(d.shape[0]):
        q = d[i] - x - (e2[i] / q if i > 0 else 0.0)
        if abs(q) < pivot_floor:
            q = -pivot_floor
        if q < 0.0:
            below += 1
    return below


def _level_step_py(
    rows, rates, y, N, has_projector, mode, p1, p2, need_projector, rank_tol, condition, margin
):
    """One level: (y_i, N_i, lambda, path) with path 0 = no rank (unchanged), 1 = closed-form
    one row, 2 = Cholesky, 3 = SVD, 4 = damped last level. ``N`` is read only when
    ``has_projector``; N_i is only meaningful when ``need_projector``
    (:func:`_level_step_into` with fresh outputs)."""
    m, nv = rows.shape
    y_new = np.empty(nv)
    scratch = np.empty(scratch_size(m, nv))
    if need_projector:
        N_new = np.empty((nv, nv))
        lam, path = _level_step_into(
            rows,
            rates,
            y,
            N,
            has_projector,
            mode,
            p1,
            p2,
            True,
            rank_tol,
            condition,
            margin,
            y_new,
            N_new,
            scratch,
        )
        if path != 0:
            return y_new, N_new, lam, path
    else:  # N_i is not computed: N itself is returned, as the output is never written
        lam, path = _level_step_into(
            rows,
            rates,
            y,
            N,
            has_projector,
            mode,
            p1,
            p2,
            False,
            rank_tol,
            condition,
            margin,
            y_new,
            N,
            scratch,
        )
        if path != 0:
            return y_new, N, lam, path
    return y.copy(), N.copy(), lam, 0


def _level_step_into(
    rows,
    rates,
    y,
    N,
    has_projector,
    mode,
    p1,
    p2,
    need_projector,
    rank_tol,
    condition,
    margin,
    y_out,
    N_out,
    scratch,
):
    """One level into ``y_out`` (nv,) and, when ``need_projector``, ``N_out`` (nv, nv) (both
    written only when the path is not 0; neither may alias ``y`` / ``N``): (lambda, path) as
    :func:`_level_step_py`'s. ``N`` is read only when ``has_projector``. ``scratch``: at least
    :func:`scratch_size` (m, nv) floats, for J N, r - J y, the Gram matrix, its Cholesky factor
    and the forward substitutions (the SVD and eigenvalue fallbacks allocate their own)."""
    m, nv = rows.shape
    at = m * nv
    A = scratch[:at].reshape((m, nv))
    residual = scratch[at : at + m]
    G = scratch[at + m : at + m + m * m].reshape((m, m))
    at += m + m * m
    L = scratch[at : at + m * m].reshape((m, m))
    Z = scratch[at + m * m : at + m * m + m * nv].reshape((m, nv))
    at += m * m + m * nv
    w = scratch[at : at + m].reshape((m, 1))
    eigen_work = scratch[at + m : at + 5 * m + m * m]
    for i in range(m):
        residual[i] = rates[i]
    if has_projector:  # A = J N, residual = r - J y
        A[:, :] = 0.0
        for i in range(m):
            for k in range(nv):
                a = rows[i, k]
                if a != 0.0:
                    residual[i] -= a * y[k]
                    for c in range(nv):
                        A[i, c] += a * N[k, c]
    else:
        for i in range(m):
            for c in range(nv):
                A[i, c] = rows[i, c]
    if m == 1:
        s0 = np.sqrt(np.dot(A[0], A[0]))
        if s0 <= rank_tol:
            return 0.0, 0
        lam = _damping(mode, p1, p2, s0)
        gain = s0 / (s0 * s0 + lam * lam) * residual[0]
        v = A[0]  # the row's direction, in place; y + v gain and N - v v^T without temporaries
        for c in range(nv):
            v[c] = A[0, c] / s0
            y_out[c] = y[c] + v[c] * gain
        if need_projector:
            for a in range(nv):
                for b in range(nv):
                    N_out[a, b] = N[a, b] - v[a] * v[b]
        return lam, 1
    if m <= nv:
        trace = 0.0
        for i in range(m):
            for j in range(i + 1):
                v = 0.0
                for c in range(nv):
                    v += A[i, c] * A[j, c]
                G[i, j] = v
                G[j, i] = v
            trace += G[i, i]
        delta = condition * np.sqrt(trace)
        if mode == MODE_SINGULAR_REGION:
            delta = max(delta, p1 * (1.0 + margin))
        # s_min > delta: full row rank, no singular-region damping
        if rank_tol * max(1.0, np.sqrt(trace)) < delta and _cholesky_lower(G, delta * delta, L):
            lam = p1 if mode == MODE_CONSTANT else 0.0
            # G = L L^T; Z = L^-1 A, w = L^-1 r: A^+ r = Z^T w, A^+ A = Z^T Z
            _cholesky_lower(G if lam == 0.0 else G + lam * lam * np.eye(m), 0.0, L)
            _cholesky_step(L, A, residual, y, y_out, Z, w)
            if not need_projector:
                return lam, 2
            if lam > 0.0:  # the projector takes the undamped G
                _cholesky_lower(G, 0.0, L)
                _forward(L, A, Z)
            for a in range(nv):
                for b in range(nv):
                    N_out[a, b] = N[a, b]
            for a in range(nv):
                for b in range(a, nv):
                    v = 0.0
                    for i in range(m):
                        v += Z[i, a] * Z[i, b]
                    N_out[a, b] -= v
                    if b != a:
                        N_out[b, a] -= v
            return lam, 2
        if not need_projector and mode != MODE_NONE:  # the last level, damped: no SVD needed
            lam = (
                p1
                if mode == MODE_CONSTANT
                else _damping(mode, p1, p2, np.sqrt(max(_min_eigenvalue_into(G, eigen_work), 0.0)))
            )
            if lam > 0.0:
                damped = G + lam * lam * np.eye(m)
                if _cholesky_lower(damped, condition * condition * (trace + m * lam * lam), L):
                    # cond(G + lambda^2 I) < 1 / condition^2: A^T (G + lambda^2 I)^-1 r
                    _cholesky_lower(damped, 0.0, L)
                    _cholesky_step(L, A, residual, y, y_out, Z, w)
                    return lam, 4
    U, s, Vt = np.linalg.svd(A, full_matrices=False)
    lam = _damping(mode, p1, p2, s[s.size - 1])
    gamma = U.T @ residual
    threshold = rank_tol * max(1.0, s[0])
    f = np.zeros(s.size)
    for i in range(s.size):
        if lam > 0.0:
            f[i] = s[i] / (s[i] * s[i] + lam * lam)
        elif s[i] > threshold:
            f[i] = 1.0 / s[i]
    y_out[:] = y + Vt.T @ (f * gamma)
    if not need_projector:
        return lam, 3
    rank = 0
    for i in range(s.size):
        if s[i] > threshold:
            rank += 1
    Vr = np.ascontiguousarray(Vt[:rank])
    N_out[:, :] = N - np.ascontiguousarray(Vr.T) @ Vr
    return lam, 3


if numba is not None:
    _njit = numba.njit(cache=True, fastmath=False, nogil=True)
    # the helpers rebound to their compiled versions: the kernel calls them by these names
    _damping = _njit(_damping)
    _cholesky_lower = _njit(_cholesky_lower)
    _forward = _njit(_forward)
    _count_below = _njit(_count_below)
    _min_eigenvalue_into = _njit(_min_eigenvalue_into)
    _min_eigenvalue = _njit(_min_eigenvalue)
    _cholesky_step = _njit(_cholesky_step)
    scratch_size = _njit(scratch_size)
    _level_step_into = _njit(_level_step_into)
    _level_step = _njit(_level_step_py)
else:  # pragma: no cover
    _level_step = _level_step_py


def level_step(
    rows: np.ndarray,
    rates: np.ndarray,
    y: np.ndarray,
    N: np.ndarray,
    has_projector: bool,
    mode: tuple[int, float, float],
    need_projector: bool,
) -> tuple[np.ndarray, np.ndarray, float, int]:
    """One level of Eq. (2.48), compiled (module docstring).

    Args:
        rows: J_i (m, nv) in y coordinates (C-contiguous float64).
        rates: r_i (m,) [task units/s].
        y: the solution above (nv,).
        N: the projector above (nv, nv); the identity when ``has_projector`` is False.
        has_projector: False at the top (N = I, and y taken as 0 in the residual, as the
            Python path does).
        mode: the strategy's (mode, p1, p2) from :func:`damping_mode`.
        need_projector: False for the last level.

    Returns:
        (y_i (nv,), N_i (nv, nv), lambda, path) with path 0 = zero-rank level (unchanged),
        1 = one row, 2 = Cholesky, 3 = SVD, 4 = damped last level (Cholesky).
    """
    return _level_step(
        rows,
        rates,
        y,
        N,
        has_projector,
        mode[0],
        mode[1],
        mode[2],
        need_projector,
        RANK_TOLERANCE,
        FAST_PATH_CONDITION,
        FAST_PATH_MARGIN,
    )


def warm_up() -> None:
    """Compile (or load from the cache) the kernel's specialisations: float64 arrays, the rows
    writable or read-only (a task's constant Jacobian, e.g. a joint limit's, is read-only)."""
    nv = 3
    eye = np.eye(nv)
    for read_only in (False, True):
        rows = np.ones((2, nv)) + eye[:2]
        rows.setflags(write=not read_only)
        level_step(rows, np.ones(2), np.zeros(nv), eye, True, (2, 0.04, 0.04), True)


__all__ = [
    "FAST_PATH_CONDITION",
    "MODE_CONSTANT",
    "MODE_NONE",
    "MODE_SINGULAR_REGION",
    "available",
    "damping_mode",
    "enabled",
    "level_step",
    "use_compiled",
    "warm_up",
]
