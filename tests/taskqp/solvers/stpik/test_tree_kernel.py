"""The compiled search + saturation (tree_kernel) equals the Python path on random steps."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.benchmarks.stpik import problem_c
from taskqp import STPIK
from taskqp.solvers.damping.base import ConstantDamping, NoDamping, SingularRegionDamping
from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik import kernels, tree_kernel
from taskqp.solvers.stpik.levels import LevelRecursion
from taskqp.solvers.stpik.packed import pack
from taskqp.solvers.stpik.solver import search_and_saturate
from tasks import Side

pytestmark = pytest.mark.skipif(not kernels.available(), reason="numba is not installed")

OPTIONS = [
    (search, rule, saturation)
    for search in ("fast", "exhaustive")
    for rule in ("barrier", "thesis", "barrier-residual")
    for saturation in ("null-space", "scale")
]
STRATEGIES = (SingularRegionDamping(), NoDamping(), ConstantDamping(0.02))


def _situation(rng: np.random.Generator, j: int):
    """A random step: 1-12 levels, some with equality rows, j active rows at random levels (in
    level order), each in its band (rate outward) or past safety (rate inward); tight limits
    half of the time (the null-space saturation runs); weights a third of the time."""
    nv = int(rng.choice([7, 13]))
    n_levels = int(rng.integers(1, 13))
    equality = []
    for _ in range(n_levels):
        m = int(rng.choice([0, 0, 1, 3, 6]))
        equality.append(None if m == 0 else (rng.normal(size=(m, nv)), rng.normal(size=m) * 0.3))
    equality[-1] = (rng.normal(size=(6, nv)), rng.normal(size=6) * 0.5)  # an EE-pose-like last level
    if rng.random() < 0.3:  # a rank-deficient level: two equal rows
        A = equality[-1][0]
        A[1] = A[0]
    levels = np.sort(rng.integers(0, n_levels, size=j))
    active = []
    for k, level in enumerate(levels):
        side = Side.UPPER if rng.random() < 0.5 else Side.LOWER
        outward = 1.0 if side is Side.UPPER else -1.0
        rate = outward * rng.uniform(-0.05, 0.05)  # > 0 outward: in the band; < 0: past safety
        active.append(ActiveRow(int(level), f"set{k}", rng.normal(size=nv), rate, side))
    limits = np.full(nv, np.inf) if rng.random() < 0.5 else rng.uniform(0.02, 0.3, size=nv)
    w = rng.uniform(0.5, 4.0, size=nv) if rng.random() < 0.3 else None
    strategies = [STRATEGIES[int(rng.integers(0, 3))] for _ in range(n_levels)]
    return nv, equality, active, limits, w, strategies


def _both(
    nv, equality, active, limits, w, strategies, search, rule, saturation, compiled_levels=True, capacity=0
):
    """(compiled result, Python path's tuple) of one step."""
    w_inv_sqrt = np.ones(nv) if w is None else 1.0 / np.sqrt(w)
    limits_y = limits / w_inv_sqrt
    inverse = 1.0 / limits
    if w is not None:  # the rows in y coordinates, as STPIK._weigh does
        equality = [None if b is None else (b[0] * w_inv_sqrt, b[1]) for b in equality]
        active = [ActiveRow(a.level, a.name, a.row * w_inv_sqrt, a.rate, a.side) for a in active]
    modes = [kernels.damping_mode(s) for s in strategies]
    config = tree_kernel.make_config(
        modes, limits_y, inverse, w_inv_sqrt, w is not None, rule, search, saturation
    )
    compiled = tree_kernel.solve_packed(pack(equality, active, nv), config, capacity)
    recursion = LevelRecursion(strategies, nv, np.inf, limits_y, compiled=compiled_levels)
    python = search_and_saturate(
        recursion,
        equality,
        active,
        search=search,
        admissibility=rule,
        saturation=saturation,
        inverse_limits=inverse,
        w_inv_sqrt=None if w is None else w_inv_sqrt,
    )
    return compiled, python


def _agree(compiled, python, tolerance):
    flags, damping, evaluated, admissible, zeta, held, scale = python
    assert compiled.finite
    assert compiled.flags == tuple(flags)
    assert compiled.evaluated == evaluated
    assert compiled.admissible == admissible
    assert compiled.held == tuple(held)
    assert compiled.damping == pytest.approx(damping, abs=tolerance)
    scale_zeta = max(1.0, float(np.abs(zeta).max()))
    assert np.abs(compiled.zeta - zeta).max() <= tolerance * scale_zeta
    assert compiled.scale == pytest.approx(scale, abs=tolerance)


@pytest.mark.parametrize("search,rule,saturation", OPTIONS)
def test_compiled_step_equals_python_path(search, rule, saturation):
    """60 random steps per option (j = 0..10 active): the same flags, evaluated count,
    admissibility and held joints as the Python tree on the same level kernel, zeta and the
    damping to 1e-12 (the same floating-point operations up to summation order)."""
    rng = np.random.default_rng(11)
    saturated = 0
    for trial in range(60):
        situation = _situation(rng, j=trial % 11)
        compiled, python = _both(*situation, search, rule, saturation)
        _agree(compiled, python, 1e-12)
        saturated += bool(compiled.held)
    if saturation == "null-space":
        assert saturated >= 5  # the null-space saturation ran and held components


@pytest.mark.parametrize("search", ["fast", "exhaustive"])
def test_residual_rule_changes_some_picks(search):
    """On 200 random steps (those of the equality test first) the "barrier-residual" preference
    picks another branch than "barrier" in some (so the equality under it covers the residual ordering), and
    the compiled search agrees with the Python one on those too."""
    rng = np.random.default_rng(11)
    differ = 0
    for trial in range(200):
        situation = _situation(rng, j=trial % 11)
        barrier, _ = _both(*situation, search, "barrier", "scale")
        residual, python = _both(*situation, search, "barrier-residual", "scale")
        _agree(residual, python, 1e-12)
        differ += residual.flags != barrier.flags
    assert differ >= 3


def test_compiled_step_with_a_small_tree_memo():
    """With room for only 3 remembered nodes the searches recompute (the scratch slots) and
    still equal the Python path."""
    rng = np.random.default_rng(19)
    overflowed = 0
    for trial in range(40):
        situation = _situation(rng, j=4 + trial % 7)
        rule = ("barrier", "thesis", "barrier-residual")[trial % 3]
        search = ("fast", "fast", "exhaustive", "exhaustive")[trial % 4]
        compiled, python = _both(*situation, search, rule, "null-space", capacity=3)
        _agree(compiled, python, 1e-12)  # asserts flags, counts, held joints, zeta, damping
        overflowed += compiled.evaluated > 3  # more leaves than remembered nodes: slots reused
    assert overflowed >= 10


def test_compiled_step_returns_arrays_it_owns():
    """The search runs on borrowed arrays (robots.jit.borrow, no owner); every array the step
    returns must still own its memory (a numba MemInfo as its base: a borrowed one has none and
    would dangle once the step's memo is freed), on every path: no set-based task, fast and
    exhaustive search, found or the all-on fallback, a small memo, either saturation."""
    rng = np.random.default_rng(41)
    paths = set()
    for trial in range(120):
        j = trial % 9
        situation = _situation(rng, j)
        nv, equality, active, limits, w, strategies = situation
        search, rule, saturation = OPTIONS[trial % len(OPTIONS)]
        w_inv_sqrt = np.ones(nv) if w is None else 1.0 / np.sqrt(w)
        modes = [kernels.damping_mode(s) for s in strategies]
        config = tree_kernel.make_config(
            modes, limits / w_inv_sqrt, 1.0 / limits, w_inv_sqrt, w is not None, rule, search, saturation
        )
        arguments = tree_kernel.kernel_arguments(pack(equality, active, nv), config, 3 * (trial % 2))
        zeta, y, _, _, admissible, damping, n_damping, held, _, _ = tree_kernel._solve_step(*arguments)
        for name, array in (("zeta", zeta), ("y", y), ("damping", damping), ("held", held)):
            assert array.base is not None, f"trial {trial}: {name} has no owner"
        expected = tree_kernel.solve_packed(pack(equality, active, nv), config, 3 * (trial % 2))
        np.testing.assert_array_equal(zeta, expected.zeta)
        assert tuple(damping[:n_damping].tolist()) == expected.damping
        paths.add((j > 0, search, bool(admissible)))
    assert {
        (True, "fast", False),
        (True, "exhaustive", False),
        (True, "fast", True),
        (False, "fast", True),
    } <= paths


def test_read_only_packed_step():
    """A packed step of read-only arrays (a producer's constant Jacobians) gives the same result."""
    rng = np.random.default_rng(23)
    nv, equality, active, limits, _, strategies = _situation(rng, j=5)
    modes = [kernels.damping_mode(s) for s in strategies]
    config = tree_kernel.make_config(
        modes, limits, 1.0 / limits, np.ones(nv), False, "barrier", "fast", "null-space"
    )
    step = pack(equality, active, nv)
    writable = tree_kernel.solve_packed(step, config)
    for name in ("A", "r", "eq_start", "rows", "rates", "levels", "sides"):
        getattr(step, name).setflags(write=False)
    read_only = tree_kernel.solve_packed(step, config)
    assert read_only.flags == writable.flags and read_only.evaluated == writable.evaluated
    assert np.array_equal(read_only.zeta, writable.zeta)


def _perturbed(equality, active, rng, relative=1e-15):
    """The rows and rates times (1 + relative * N(0, 1)): the problem's own round-off."""

    def wiggle(x):
        return x * (1.0 + relative * rng.normal(size=np.shape(x)))

    blocks = [None if b is None else (wiggle(b[0]), wiggle(b[1])) for b in equality]
    rows = [ActiveRow(a.level, a.name, wiggle(a.row), float(wiggle(a.rate)), a.side) for a in active]
    return blocks, rows


def test_compiled_step_equals_pure_python_path():
    """Against the pure Python path (levels through scipy's SVD, kernels off): the same
    choices, and zeta within 1e-10 + 100 x the problem's own round-off (how far the pure
    Python zeta moves when every row and rate is perturbed by 1e-15 relative: stacked random
    levels can be ill-conditioned, and the SVD of an ill-conditioned level is only that
    accurate; the level kernel's tolerance, test_kernels.py, measured per step)."""
    rng = np.random.default_rng(5)
    checked = 0
    for trial in range(80):
        nv, equality, active, limits, w, strategies = _situation(rng, j=trial % 8)
        search, rule, saturation = OPTIONS[trial % len(OPTIONS)]
        compiled, python = _both(
            nv, equality, active, limits, w, strategies, search, rule, saturation, compiled_levels=False
        )
        blocks, rows = _perturbed(equality, active, rng)
        _, wiggled = _both(nv, blocks, rows, limits, w, strategies, search, rule, saturation, False)
        if tuple(wiggled[0]) != tuple(python[0]):  # a knife-edge step: round-off decides the branch
            continue
        sensitivity = float(np.abs(wiggled[4] - python[4]).max()) / max(1.0, float(np.abs(python[4]).max()))
        _agree(compiled, python, 1e-10 + 100 * sensitivity)
        checked += 1
    assert checked >= 70


@pytest.mark.parametrize("search", ["fast", "exhaustive"])
def test_stpik_compiled_on_bench_problem_c(search):
    """STPIK with the compiled step equals its Python path (same level kernel) on the bench's
    (c) problems, j = 0..10, under both rules; the compiled path is the one taken."""
    for j in range(11):
        hierarchy, state = problem_c(j)
        for rule in ("barrier", "thesis", "barrier-residual"):
            solver = STPIK(hierarchy, search=search, admissibility=rule)
            report = solver.solve(state)
            # the evaluation STPIK itself uses (compiled where covered: a zero rate there may be
            # 1e-16 in the Python evaluator's, which the thesis rule does not tolerate)
            equality, active_rows, *_ = solver._evaluate(state, 0.0)
            assert solver._compiled_config(len(equality)) is not None
            python = search_and_saturate(
                solver._recursion,
                equality,
                active_rows,
                search=search,
                admissibility=rule,
                saturation=solver.saturation,
                inverse_limits=solver._inverse_limits,
                w_inv_sqrt=None,
            )
            names = tuple(a.name for a, on in zip(active_rows, python[0]) if on)
            assert report.branch == names
            assert report.branches_evaluated == python[2]
            assert report.held_at_limit == python[5]
            np.testing.assert_allclose(report.zeta, python[4], rtol=0, atol=1e-12)


def test_python_path_when_not_covered():
    """A damping strategy the kernel does not cover, or kernels off: no compiled configuration."""
    hierarchy, state = problem_c(3)
    assert STPIK(hierarchy, damping="deo-walker")._compiled_config(4) is None
    with kernels.use_compiled(False):
        python = STPIK(hierarchy)
    assert python._compiled_config(4) is None
    compiled = STPIK(hierarchy)
    assert compiled._compiled_config(4) is not None
    a, b = compiled.solve(state), python.solve(state)
    assert a.branch == b.branch and a.branches_evaluated == b.branches_evaluated
    np.testing.assert_allclose(a.zeta, b.zeta, rtol=0, atol=1e-10)
