"""The compiled level kernel equals the Python reference path (taskqp.solvers.stpik.kernels)."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.benchmarks.stpik import problem_b, problem_c
from taskqp import STPIK
from taskqp.solvers.damping.base import ConstantDamping, NoDamping, SingularRegionDamping
from taskqp.solvers.stpik import kernels
from taskqp.solvers.stpik.levels import LevelRecursion

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba is not installed")

EPS = np.finfo(float).eps


def _situation(rng: np.random.Generator, near_singular: bool):
    """A level's rows and rates under a random parent (projector of k rows, solution y)."""
    nv, m, k = 13, int(rng.integers(1, 8)), int(rng.integers(0, 5))
    rows = rng.normal(size=(m, nv)) * rng.uniform(0.01, 2.0)
    if near_singular and m > 1:  # two almost parallel rows: s_min from 1e-12 to 1e-1 of s_max
        rows[-1] = rows[0] * (1.0 + 10 ** rng.uniform(-12, -1))
    J0 = rng.normal(size=(k, nv))
    N = np.eye(nv) - np.linalg.pinv(J0) @ J0 if k else None
    y = rng.normal(size=nv) * 0.1 if k else np.zeros(nv)
    return rows, rng.normal(size=m), y, N


def _kernel_path(strategy, rows, rates, y, N, need_projector: bool) -> int:
    """The level kernel's path on a level (1 one row, 2 Cholesky, 3 SVD, 4 damped last level)."""
    has = N is not None
    eye = np.eye(rows.shape[1])
    mode = kernels.damping_mode(strategy)
    return kernels.level_step(rows, rates, y, N if has else eye, has, mode, need_projector)[3]


@pytest.mark.parametrize("strategy", [SingularRegionDamping(), NoDamping(), ConstantDamping(0.02)])
def test_compiled_level_equals_python(strategy):
    """y and N after one level agree to 1e-10 where cond(A) < 1e3 (the Cholesky fast path's
    domain) and otherwise to 100 cond(A) eps (the SVD of an ill-conditioned A itself is only
    that accurate); near-singular levels (parallel rows, s_min down to 1e-12 s_max) included."""
    rng = np.random.default_rng(7)
    nv = 13
    paths = set()
    for trial in range(150):
        rows, rates, y, N = _situation(rng, near_singular=trial % 3 == 0)
        nodes = []
        for compiled in (False, True):
            recursion = LevelRecursion(strategy, nv, np.inf, np.full(nv, np.inf), compiled=compiled)
            nodes.append(recursion.step(0, rows, rates, recursion.root(y, N), True))
        python, fast = nodes
        A = rows if N is None else rows @ N
        s = np.linalg.svd(A, compute_uv=False)
        cond = s[0] / max(s[-1], 1e-300)
        tolerance = 1e-10 if cond < 1e3 else 100 * cond * EPS
        scale = max(1.0, np.abs(python.y).max())
        assert np.abs(fast.y - python.y).max() <= tolerance * scale, (trial, cond)
        assert np.abs(fast.N - python.N).max() <= tolerance, (trial, cond)
        assert fast.damping == pytest.approx(python.damping, abs=1e-12)
        paths.add(_kernel_path(strategy, rows, rates, y, N, True))
    assert {1, 2, 3} <= paths  # one row, Cholesky and SVD paths all exercised


def test_compiled_stpik_equals_python_on_bench_problems():
    """Whole STPIK steps (13-DOF UVMS, limits inactive and j = 6 active set-based tasks)."""
    hierarchy, states = problem_b()
    with kernels.use_compiled(False):
        python = STPIK(hierarchy)
    with kernels.use_compiled(True):
        compiled = STPIK(hierarchy)
    assert compiled._recursion.compiled and not python._recursion.compiled
    for state in states[:16]:
        np.testing.assert_allclose(compiled.solve(state).zeta, python.solve(state).zeta, rtol=0, atol=1e-10)
    hierarchy, state = problem_c(6)
    for search in ("fast", "exhaustive"):
        with kernels.use_compiled(False):
            a = STPIK(hierarchy, search=search).solve(state)
        with kernels.use_compiled(True):
            b = STPIK(hierarchy, search=search).solve(state)
        assert a.branch == b.branch
        np.testing.assert_allclose(b.zeta, a.zeta, rtol=0, atol=1e-10)


def test_uncovered_strategy_takes_the_python_path():
    from taskqp.solvers.damping.strategies import make_damping

    assert kernels.damping_mode(make_damping("deo-walker")) is None
    recursion = LevelRecursion(make_damping("deo-walker"), 3, 1.0, np.full(3, np.inf), compiled=True)
    assert recursion._kernel_mode(0) is None


@pytest.mark.parametrize("strategy", [SingularRegionDamping(), ConstantDamping(0.02)])
def test_compiled_last_level_in_the_singular_region_equals_python(strategy):
    """The last level (no projector needed) inside the singular region takes the damped
    Cholesky path (path 4: A^T (G + lambda^2 I)^-1 r, lambda from the smallest eigenvalue of
    G, cond(G + lambda^2 I) < 1e6) instead of the SVD: y and lambda equal the Python path's
    (scipy's SVD) to 1e-10."""
    rng = np.random.default_rng(3)
    nv = 13
    paths = []
    for _ in range(100):
        rows, rates, y, N = _situation(rng, near_singular=True)
        if rows.shape[0] == 1:
            continue
        nodes = []
        for compiled in (False, True):
            recursion = LevelRecursion(strategy, nv, np.inf, np.full(nv, np.inf), compiled=compiled)
            nodes.append(recursion.step(0, rows, rates, recursion.root(y, N), False))
        python, fast = nodes
        scale = max(1.0, np.abs(python.y).max())
        assert np.abs(fast.y - python.y).max() <= 1e-10 * scale
        assert fast.damping == pytest.approx(python.damping, abs=1e-10)
        paths.append(_kernel_path(strategy, rows, rates, y, N, False))
    assert paths.count(4) >= 20


def test_min_eigenvalue_equals_lapack():
    """The damped last level's smallest eigenvalue of G = A A^T (Householder + Sturm
    Laguerre certified by Sturm counts) equals LAPACK's eigvalsh to ~eps ||G||, near-singular,
    (nearly) multiple and badly scaled G included, and G = 0 gives 0."""
    rng = np.random.default_rng(3)
    worst = 0.0
    for trial in range(600):
        m = int(rng.integers(1, 9))
        A = rng.normal(size=(m, 13))
        if trial % 3 == 0 and m > 1:  # two nearly equal rows: lambda_min ~ 1e-18 ||G||
            A[1] = A[0] * (1.0 + 1e-9 * rng.normal())
        elif trial % 3 == 1:  # orthogonal rows, equal or nearly equal norms: a (near) multiple root
            A = np.linalg.qr(A.T)[0].T * (1.0 + (trial % 2) * 1e-7 * rng.normal(size=(m, 1)))
        A *= 10.0 ** rng.uniform(-6, 3)
        G = A @ A.T
        error = abs(kernels._min_eigenvalue(G) - np.linalg.eigvalsh(G)[0]) / np.linalg.norm(G, 2)
        worst = max(worst, error)
    assert worst < 1e-14
    assert kernels._min_eigenvalue(np.zeros((3, 3))) == 0.0


@pytest.mark.parametrize("strategy", [SingularRegionDamping(), NoDamping(), ConstantDamping(0.02)])
def test_level_step_into_writes_only_its_outputs(strategy):
    """The in-place kernel (the search's memo passes its slots and a shared scratch) gives
    level_step's y_i and N_i bit for bit, never writes N_out on a last level (the wrapper
    passes the caller's N there) nor either output on a zero-rank level, and leaves the inputs
    as they were; on every path (one row, Cholesky, SVD, damped last level, zero rank)."""
    rng = np.random.default_rng(31)
    nv = 13
    mode = kernels.damping_mode(strategy)
    paths = set()
    for trial in range(120):
        rows, rates, y, N = _situation(rng, near_singular=trial % 3 == 0)
        if trial % 10 == 9:
            rows[:] = 0.0  # zero rank: path 0
        has = N is not None
        N = N if has else np.eye(nv)
        need = trial % 2 == 0
        expected = kernels.level_step(rows, rates, y, N, has, mode, need)
        inputs = [a.copy() for a in (rows, rates, y, N)]
        y_out, N_out = np.full(nv, np.nan), np.full((nv, nv), np.nan)
        m = rows.shape[0]
        scratch = np.full(kernels.scratch_size(m, nv) + 5, np.nan)  # larger than needed: fine
        lam, path = kernels._level_step_into(
            rows,
            rates,
            y,
            N,
            has,
            *mode,
            need,
            kernels.RANK_TOLERANCE,
            kernels.FAST_PATH_CONDITION,
            kernels.FAST_PATH_MARGIN,
            y_out,
            N_out,
            scratch,
        )
        assert (lam, path) == (expected[2], expected[3])
        paths.add(path)
        for before, after in zip(inputs, (rows, rates, y, N), strict=True):
            assert np.array_equal(before, after)
        if path == 0:
            assert np.isnan(y_out).all() and np.isnan(N_out).all()
            continue
        assert np.array_equal(y_out, expected[0])
        if need:
            assert np.array_equal(N_out, expected[1])
        else:
            assert np.isnan(N_out).all()
    assert {0, 1, 2, 3} <= paths
