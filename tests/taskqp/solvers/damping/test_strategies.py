"""The DLS strategies of thesis §4.2 (taskqp.solvers.damping.strategies) and the registry."""

import numpy as np
import pytest
from scipy.optimize import brentq

from taskqp import TaskqpError
from taskqp.solvers.damping.base import DampingInput, SingularRegionDamping, damped_step
from taskqp.solvers.damping.strategies import (
    SATURATED_DAMPING,
    STRATEGIES,
    BaerlocherDamping,
    DeoWalkerDamping,
    IterativeBaerlocherDamping,
    MaciejewskiDamping,
    PerJointLimitDamping,
    SingularFloorDamping,
    SugiharaDamping,
    make_damping,
    step_norm,
)

#: Random Jacobians for the bound checks, and the relative tolerance of the iterative methods.
N_RANDOM = 1000
ITERATION_TOLERANCE = 1e-9
JACO2_LIMITS = np.array([0.6283] * 4 + [0.8378] * 3)


def _input(J, r, **kwargs) -> DampingInput:
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    return DampingInput(U, s, Vt, np.asarray(r, float), **kwargs)


def _with_singular_values(s, seed=0, n=7) -> np.ndarray:
    """A 3 x n matrix with singular values s and random singular vectors."""
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    V, _ = np.linalg.qr(rng.normal(size=(n, 3)))
    return U @ np.diag(s) @ V.T


def _random_inputs(count=N_RANDOM, seed=1, **kwargs):
    """Random 3 x 7 Jacobians spanning well-conditioned to exactly singular, residuals up to 3 m/s."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        s = np.sort(rng.uniform(0.05, 1.2, 3))[::-1]
        s[-1] *= 10.0 ** rng.uniform(-9, 0) if rng.random() < 0.8 else 0.0
        J = _with_singular_values(s, seed=int(rng.integers(1 << 30)))
        yield _input(J, rng.normal(size=3) * rng.uniform(0.01, 3.0), **kwargs)


FAR = _input(
    np.diag([1.0, 0.8, 0.6]) @ np.eye(3, 7), [0.01, 0.02, -0.01], max_norm=10.0, max_abs=np.full(7, 10.0)
)


@pytest.mark.parametrize(
    "strategy",
    [
        MaciejewskiDamping(),
        DeoWalkerDamping(),
        BaerlocherDamping(),
        IterativeBaerlocherDamping(),
        SingularRegionDamping(),
        PerJointLimitDamping(),
        SingularFloorDamping(),
    ],
    ids=lambda s: s.name,
)
def test_no_damping_far_from_singularity(strategy):
    """Far from a singularity with a small reference rate, the methods with a singular region return lambda = 0."""
    result = strategy.solve(FAR)
    assert result.damping == 0.0
    np.testing.assert_allclose(result.step, damped_step(FAR, 0.0), atol=1e-15)


def test_sugihara_always_damps_with_equation_4_21():
    """Sugihara's step equals (J^T W_E J + W_N)^-1 J^T W_E x_r with W_N = (E + bias) I, lambda never 0."""
    rng = np.random.default_rng(2)
    J, r = rng.normal(size=(3, 7)), rng.normal(size=3)
    strategy = SugiharaDamping(bias=1e-2, task_weight=2.0)
    result = strategy.solve(_input(J, r))
    W_E = 2.0 * np.eye(3)
    W_N = (0.5 * r @ W_E @ r + 1e-2) * np.eye(7)
    np.testing.assert_allclose(result.step, np.linalg.solve(J.T @ W_E @ J + W_N, J.T @ W_E @ r), atol=1e-12)
    assert strategy.solve(FAR).damping > 0.0


def test_maciejewski_lambda_vanishes_at_the_singularity():
    """Eq. (4.9): lambda = sqrt(s_min (1/bound - s_min)) inside the region, 0 at s_min = 0."""
    strategy = MaciejewskiDamping(max_norm=0.5)
    J = _with_singular_values([1.0, 0.5, 0.3])
    assert strategy.damping_factor(_input(J, [1.0, 0, 0])) == pytest.approx(np.sqrt(0.3 * (2.0 - 0.3)))
    assert strategy.damping_factor(
        _input(_with_singular_values([1.0, 0.5, 0.0]), [1.0, 0, 0])
    ) == pytest.approx(0.0, abs=1e-7)


def test_baerlocher_lambda_is_half_the_threshold_near_the_singularity():
    """Eq. (4.18)-(4.19): lambda = s_d3 / 2 with s_d3 = ||x_r|| / bound when s_min < s_d3 / 2."""
    r = np.array([0.3, 0.4, 0.0])
    inp = _input(_with_singular_values([1.0, 0.5, 1e-6]), r, max_norm=0.5)
    assert BaerlocherDamping().damping_factor(inp) == pytest.approx(0.5 * np.linalg.norm(r) / 0.5)


@pytest.mark.parametrize("name", ["baerlocher", "deo-walker"])
def test_norm_never_exceeds_the_bound(name):
    """Baerlocher and Deo-Walker keep ||qdot|| <= ||qdot||_max on 1000 random (near-)singular Jacobians."""
    strategy = make_damping(name)
    for inp in _random_inputs(max_norm=0.6283):
        assert np.linalg.norm(strategy.solve(inp).step) <= 0.6283 * (1.0 + ITERATION_TOLERANCE)


def test_maciejewski_bounds_the_least_singular_direction():
    """Maciejewski keeps the v_r speed within ||qdot||_max |gamma_r|, its filter factor at most 1 / s_d1."""
    strategy = MaciejewskiDamping()
    for inp in _random_inputs(max_norm=0.6283):
        speed = abs(inp.Vt[-1] @ strategy.solve(inp).step)
        assert speed <= 0.6283 * abs(inp.gamma[-1]) * (1.0 + 1e-9)


def test_norm_bound_counts_the_levels_above():
    """With a base orthogonal to the step's row space, ||base + step|| stays within max_norm."""
    J = np.hstack((_with_singular_values([1.0, 0.4, 1e-7], n=5), np.zeros((3, 2))))
    base = np.array([0, 0, 0, 0, 0, 0.3, 0.4])  # in the null space of J's rows
    inp = _input(J, [1.0, -1.0, 2.0], max_norm=0.6, base=base)
    for strategy in (BaerlocherDamping(), DeoWalkerDamping()):
        assert np.linalg.norm(base + strategy.solve(inp).step) <= 0.6 * (1.0 + ITERATION_TOLERANCE)


def test_exhausted_budget_gives_a_zero_step():
    """When the levels above use the whole bound, the step is zero (lambda reported as SATURATED_DAMPING)."""
    inp = _input(np.eye(3, 7), [1.0, 0.0, 0.0], max_norm=0.5, base=np.array([0, 0, 0, 0.5, 0, 0, 0]))
    result = DeoWalkerDamping().solve(inp)
    assert not result.step.any() and result.damping == SATURATED_DAMPING


def _optimal_damping(inp, bound):
    return brentq(lambda lam: step_norm(inp, lam) - bound, 1e-12, 1e3, xtol=1e-15)


def test_deo_walker_converges_on_a_singular_jacobian():
    """On s = (1, 0.5, 1e-9) the Eq. (4.12) iteration reaches ||qdot|| = bound well before max_iterations."""
    inp = _input(_with_singular_values([1.0, 0.5, 1e-9]), [0.4, -0.3, 0.5], max_norm=0.6283)
    strategy = DeoWalkerDamping(tolerance=1e-12)
    result = strategy.solve(inp)
    assert 0 < result.iterations < strategy.max_iterations
    assert np.linalg.norm(result.step) == pytest.approx(0.6283, rel=1e-11)
    assert result.damping == pytest.approx(_optimal_damping(inp, 0.6283), rel=1e-8)


def test_iterative_baerlocher_converges_on_a_singular_jacobian():
    """On an exactly singular Jacobian, Eq. (4.20) with a suitable gain converges to ||qdot|| = bound."""
    inp = _input(_with_singular_values([1.0, 0.5, 0.0]), [0.5, 0.5, 0.3], max_norm=0.8)
    strategy = IterativeBaerlocherDamping(gain=0.5, iterations=500, tolerance=1e-12)
    result = strategy.solve(inp)
    assert 0 < result.iterations < 500
    assert np.linalg.norm(result.step) == pytest.approx(0.8, rel=1e-11)
    assert result.damping == pytest.approx(_optimal_damping(inp, 0.8), rel=1e-8)


def test_iterative_baerlocher_thesis_gain_moves_towards_the_bound():
    """With the thesis' 40 iterations of gain 1e-2 the norm rises from Baerlocher's towards the bound."""
    inp = _input(_with_singular_values([1.0, 0.5, 0.0]), [0.5, 0.5, 0.3], max_norm=0.8)
    start = np.linalg.norm(BaerlocherDamping().solve(inp).step)
    reached = np.linalg.norm(IterativeBaerlocherDamping().solve(inp).step)
    assert start < reached < 0.8


def test_per_joint_never_exceeds_a_joint_limit():
    """On 1000 random Jacobians every |qdot_j| <= limit_j; the binding joint is at its limit when lambda > floor."""
    strategy = PerJointLimitDamping()
    for inp in _random_inputs(max_abs=JACO2_LIMITS):
        result = strategy.solve(inp)
        ratio = np.max(np.abs(result.step) / JACO2_LIMITS)
        assert ratio <= 1.0 + 1e-12
        floor = PerJointLimitDamping.singular_floor(inp, JACO2_LIMITS)
        if result.damping > floor:
            assert ratio >= 1.0 - 2 * strategy.tolerance


def test_per_joint_respects_the_levels_above():
    """With a base, |base_j + step_j| <= max(limit_j, |base_j|) for every joint."""
    rng = np.random.default_rng(3)
    strategy = PerJointLimitDamping()
    for inp in _random_inputs(count=200, seed=4):
        base = rng.uniform(-0.7, 0.7, 7)
        shifted = DampingInput(inp.U, inp.s, inp.Vt, inp.residual, base=base, max_abs=JACO2_LIMITS)
        total = base + strategy.solve(shifted).step
        assert np.all(np.abs(total) <= np.maximum(JACO2_LIMITS, np.abs(base)) * (1.0 + 1e-12))


def test_per_joint_settles_at_a_stretched_singularity():
    """Facing an unreachable target along the lost direction, the per-joint step vanishes as s_min -> 0."""
    speeds = []
    for s_min in (1e-2, 1e-4, 1e-6):
        J = _with_singular_values([1.0, 0.5, s_min])
        U = np.linalg.svd(J)[0]
        speeds.append(
            np.max(np.abs(PerJointLimitDamping().solve(_input(J, 1.5 * U[:, 2], max_abs=JACO2_LIMITS)).step))
        )
    assert speeds[0] > speeds[1] > speeds[2] and speeds[2] < 1e-3


def test_singular_floor_caps_the_least_singular_speed_and_is_equation_4_17_where_the_demand_fits():
    """On random inputs: lambda >= Eq. (4.17)'s, equal to it where |gamma_r| / s_min fits the
    speed L_r the bounds allow along v_r, the v_r speed never above L_r; Eq. (4.17) alone
    without bounds."""
    floor, caccavale = SingularFloorDamping(), SingularRegionDamping()
    fits = capped = 0
    for inp in _random_inputs(seed=5, max_abs=JACO2_LIMITS):
        damping, reference = floor.damping_factor(inp), caccavale.damping_factor(inp)
        assert damping >= reference
        top = float(np.min(JACO2_LIMITS / np.maximum(np.abs(inp.Vt[-1]), 1e-300)))
        demand = abs(float(inp.gamma[-1]))
        speed = inp.s_min / (inp.s_min**2 + damping**2) * demand if inp.s_min > 0 or damping > 0 else 0.0
        assert speed <= top * (1.0 + 1e-9)
        if inp.s_min > 0 and demand / inp.s_min <= top:
            fits += 1
            assert damping == reference
        elif damping > reference:
            capped += 1
        plain = DampingInput(inp.U, inp.s, inp.Vt, inp.residual)
        assert floor.damping_factor(plain) == reference
    assert fits >= 10 and capped >= 100, (fits, capped)


def test_singular_floor_settles_at_a_stretched_singularity():
    """Facing an unreachable target along the lost direction, the step vanishes as s_min -> 0
    (Eq. 4.17 alone keeps a v_r speed of s_min / lambda_max^2 |gamma_r|, ~940 times larger at
    s_min = 1e-2 here)."""
    speeds = []
    for s_min in (1e-2, 1e-4, 1e-6):
        J = _with_singular_values([1.0, 0.5, s_min])
        U = np.linalg.svd(J)[0]
        inp = _input(J, 1.5 * U[:, 2], max_abs=JACO2_LIMITS)
        speeds.append(np.max(np.abs(SingularFloorDamping().solve(inp).step)))
    assert speeds[0] > speeds[1] > speeds[2] and speeds[2] < 1e-3


@pytest.mark.parametrize("name", sorted(STRATEGIES))
def test_every_strategy_is_finite_on_degenerate_input(name):
    """A zero matrix, a zero residual and an exactly singular matrix give finite steps."""
    strategy = make_damping(name)
    for J, r in (
        (np.zeros((3, 7)), [1.0, 0, 0]),
        (np.eye(3, 7), np.zeros(3)),
        (_with_singular_values([1, 0.5, 0.0]), [0, 0, 1.0]),
    ):
        result = strategy.solve(_input(J, r, max_norm=0.6283, max_abs=JACO2_LIMITS))
        assert np.all(np.isfinite(result.step)) and np.isfinite(result.damping)


def test_bounds_are_required():
    """Norm-bounded strategies without any bound, and the per-joint one without limits, raise naming what is missing."""
    inp = _input(np.eye(3, 7), [1.0, 0, 0])
    with pytest.raises(TaskqpError, match="max_norm"):
        MaciejewskiDamping().solve(inp)
    with pytest.raises(TaskqpError, match="max_abs"):
        PerJointLimitDamping().solve(inp)


@pytest.mark.parametrize(
    ("name", "params", "field"),
    [
        ("maciejewski", {"max_norm": -1.0}, "max_norm"),
        ("deo-walker", {"tolerance": 0.0}, "tolerance"),
        ("deo-walker", {"max_iterations": 0}, "max_iterations"),
        ("iterative-baerlocher", {"gain": float("nan")}, "gain"),
        ("iterative-baerlocher", {"iterations": 2.5}, "iterations"),
        ("sugihara", {"bias": 0.0}, "bias"),
        ("sugihara", {"task_weight": -2.0}, "task_weight"),
        ("per-joint", {"max_abs": [0.5, -1.0]}, "max_abs"),
    ],
)
def test_invalid_parameters_name_the_parameter(name, params, field):
    """Bad parameters raise TaskqpError naming the parameter."""
    with pytest.raises(TaskqpError, match=field):
        make_damping(name, **params)


def test_registry_errors_list_the_choices():
    """Unknown names and parameters raise TaskqpError listing what is valid."""
    with pytest.raises(TaskqpError, match="available: .*maciejewski"):
        make_damping("levenberg")
    with pytest.raises(TaskqpError, match="its parameters: max_norm, gain, iterations, tolerance"):
        make_damping("iterative-baerlocher", alpha=0.1)
    assert isinstance(make_damping("caccavale", epsilon=0.1, lambda_max=0.05), SingularRegionDamping)
