"""Each DLS strategy at the boundaries of its singular region (thesis §4.2), with known answers.

The level matrix is diag(1, s_min) on the first two joints (U = I, V = [e1 e2]), so every
threshold and damping factor of Eq. (4.9)-(4.22) can be computed by hand.
"""

import numpy as np
import pytest

from taskqp.solvers.damping.base import (
    RANK_TOLERANCE,
    ConstantDamping,
    DampingInput,
    NoDamping,
    SingularRegionDamping,
    damping_factors,
    remaining_norm,
)
from taskqp.solvers.damping.strategies import (
    BaerlocherDamping,
    DeoWalkerDamping,
    IterativeBaerlocherDamping,
    MaciejewskiDamping,
    PerJointLimitDamping,
    SugiharaDamping,
)

NV = 7


def _input(s_min, residual=(0.0, 1.0), s_max=1.0, **kwargs) -> DampingInput:
    """A level with singular values (s_max, s_min) along joints 1 and 2."""
    return DampingInput(
        np.eye(2), np.array([s_max, s_min]), np.eye(2, NV), np.asarray(residual, float), **kwargs
    )


# ---------------------------------------------------------------- the undamped pseudo-inverse
def test_a_singular_value_exactly_at_the_rank_tolerance_counts_as_zero():
    """s = RANK_TOLERANCE max(1, s_max) is truncated (filter 0); twice that is inverted."""
    assert damping_factors(np.array([1.0, RANK_TOLERANCE]), 0.0).tolist() == [1.0, 0.0]
    assert damping_factors(np.array([1.0, 2 * RANK_TOLERANCE]), 0.0)[1] == pytest.approx(0.5 / RANK_TOLERANCE)


def test_the_rank_tolerance_is_relative_to_a_large_singular_value():
    """With s_max = 10 the tolerance is 10 RANK_TOLERANCE: 5 RANK_TOLERANCE is truncated."""
    assert damping_factors(np.array([10.0, 5 * RANK_TOLERANCE]), 0.0).tolist() == [0.1, 0.0]


def test_a_level_without_singular_values_is_singular():
    """No singular values (an empty level): s_min = 0, so the singular-region damping is lambda_max."""
    empty = DampingInput(np.zeros((0, 0)), np.zeros(0), np.zeros((0, NV)), np.zeros(0))
    assert empty.s_min == 0.0
    assert SingularRegionDamping(0.04, 0.04).damping_factor(empty) == 0.04


def test_no_damping_and_constant_damping_steps():
    """NoDamping: step = residual / s per direction; ConstantDamping(0.5): s / (s^2 + 0.25) per direction."""
    inp = _input(0.5, residual=(2.0, 1.0))
    np.testing.assert_allclose(NoDamping().solve(inp).step[:2], [2.0, 2.0])
    step = ConstantDamping(0.5).solve(inp)
    assert step.damping == 0.5
    np.testing.assert_allclose(step.step[:2], [2.0 * 1.0 / 1.25, 1.0 * 0.5 / 0.5])


def test_the_norm_budget_left_by_the_levels_above():
    """sqrt(5^2 - 3^2) = 4 left; nothing left when the base already exceeds the bound."""
    assert remaining_norm(5.0, np.array([3.0, 0.0])) == pytest.approx(4.0)
    assert remaining_norm(5.0, np.array([6.0, 0.0])) == 0.0
    assert remaining_norm(np.inf, np.array([6.0])) == np.inf


# ---------------------------------------------------------------- singular-region (Eq. 4.17)
@pytest.mark.parametrize(
    ("s_min", "expected"),
    [(0.04, 0.0), (0.05, 0.0), (0.02, np.sqrt(0.75) * 0.04), (0.0, 0.04)],
    ids=["at-epsilon", "outside", "halfway", "singular"],
)
def test_singular_region_damping_boundaries(s_min, expected):
    """lambda = 0 from s_min = epsilon = 0.04 on, sqrt(1 - (s/eps)^2) lambda_max inside, lambda_max at 0."""
    assert SingularRegionDamping(0.04, 0.04).damping_factor(_input(s_min)) == pytest.approx(
        expected, abs=1e-15
    )


def test_singular_region_damping_starts_just_inside_epsilon():
    """A hair inside epsilon the damping is already positive (and tiny)."""
    lam = SingularRegionDamping(0.04, 0.04).damping_factor(_input(0.04 * (1 - 1e-6)))
    assert 0.0 < lam < 1e-4


# ---------------------------------------------------------------- Maciejewski (Eq. 4.9-4.11)
@pytest.mark.parametrize(
    ("s_min", "expected"),
    [(0.25, 0.0), (0.3, 0.0), (0.125, 0.125), (0.0625, np.sqrt(0.0625 * 0.1875)), (0.0, 0.0)],
    ids=["at-threshold", "outside", "half", "quarter", "singular"],
)
def test_maciejewski_boundaries(s_min, expected):
    """Budget sqrt(5^2 - 3^2) = 4 gives s_d1 = 1/4; lambda = sqrt(s (s_d1 - s)) inside, 0 at and
    beyond s_d1 and at the singularity itself."""
    inp = _input(s_min, base=np.r_[0.0, 0.0, 3.0, np.zeros(NV - 3)])
    assert MaciejewskiDamping(max_norm=5.0).damping_factor(inp) == pytest.approx(expected, abs=1e-15)


# ---------------------------------------------------------------- Baerlocher (Eq. 4.18-4.19)
@pytest.mark.parametrize(
    ("s_min", "expected"),
    [(0.5, 0.0), (0.6, 0.0), (0.375, np.sqrt(0.375 * 0.125)), (0.25, 0.25), (0.1, 0.25), (0.0, 0.25)],
    ids=["at-threshold", "outside", "upper-half", "at-half", "lower-half", "singular"],
)
def test_baerlocher_boundaries(s_min, expected):
    """||x_r|| = 5 and ||qdot||_max = 10 give s_d3 = 0.5: lambda = 0 from s_d3 on,
    sqrt(s (s_d3 - s)) on [s_d3/2, s_d3), s_d3/2 below."""
    inp = _input(s_min, residual=(3.0, 4.0))
    assert BaerlocherDamping(max_norm=10.0).damping_factor(inp) == pytest.approx(expected, abs=1e-15)


def test_iterative_baerlocher_outside_the_region_does_not_iterate():
    """At s_min = s_d3 (undamped): lambda 0 and no iteration."""
    step = IterativeBaerlocherDamping(max_norm=10.0).solve(_input(0.5, residual=(3.0, 4.0)))
    assert step.damping == 0.0 and step.iterations == 0


def test_iterative_baerlocher_converges_to_the_norm_bound():
    """s_min = 0.1, gamma_r = 1, bound 2: lambda_k -> 0.2, where 0.1 / (0.01 + lambda^2) = 2."""
    strategy = IterativeBaerlocherDamping(max_norm=2.0, gain=1e-2, iterations=500, tolerance=1e-9)
    step = strategy.solve(_input(0.1))
    assert step.damping == pytest.approx(0.2, rel=1e-6)
    assert np.linalg.norm(step.step) == pytest.approx(2.0, rel=1e-8)
    assert 0 < step.iterations < 500


# ---------------------------------------------------------------- Deo-Walker (Eq. 4.12-4.16)
def test_deo_walker_at_the_bound_does_not_damp():
    """Undamped norm 1/0.5 = 2 exactly at the bound 2: lambda 0, no iteration."""
    step = DeoWalkerDamping(max_norm=2.0).solve(_input(0.5))
    assert step.damping == 0.0 and step.iterations == 0
    np.testing.assert_allclose(step.step[:2], [0.0, 2.0])


def test_deo_walker_finds_the_damping_that_meets_the_bound():
    """Undamped norm 2, bound 1: 0.5 / (0.25 + mu) = 1 gives mu = 0.25, lambda = 0.5."""
    step = DeoWalkerDamping(max_norm=1.0).solve(_input(0.5))
    assert step.damping == pytest.approx(0.5, rel=1e-8)
    assert np.linalg.norm(step.step) == pytest.approx(1.0, rel=1e-9)
    assert np.linalg.norm(step.step) >= 1.0 - 1e-15  # Hebden-More rises to the root from below mu


# ---------------------------------------------------------------- Sugihara (Eq. 4.21-4.22)
def test_sugihara_damps_even_with_no_residual():
    """lambda^2 = (E + bias) / w_E with E = 0: lambda = sqrt(bias) = 0.1, never 0."""
    assert SugiharaDamping(bias=1e-2).damping_factor(_input(1.0, residual=(0.0, 0.0))) == pytest.approx(0.1)
    assert SugiharaDamping(bias=1e-2, task_weight=4.0).damping_factor(
        _input(1.0, residual=(3.0, 4.0))
    ) == pytest.approx(np.sqrt((0.5 * 4.0 * 25.0 + 1e-2) / 4.0))


# ---------------------------------------------------------------- per-joint (beyond §4.2)
@pytest.mark.parametrize(
    ("s_min", "floor", "speed"),
    [(0.3, 0.0, 0.2 / 0.3), (0.2, 0.0, 1.0), (0.15, np.sqrt(0.15 * 0.05), 1.0), (0.05, 0.1, 0.8)],
    ids=["outside", "at-threshold", "inside", "below-half"],
)
def test_per_joint_singular_floor_boundaries(s_min, floor, speed):
    """gamma_r = 0.2 and |qdot_j| <= 1 give s_c = 0.2: undamped from s_c on, the v_r speed held at
    exactly 1 on [s_c/2, s_c], then s_c/2 damping (speed 0.2 * 0.05 / (0.0025 + 0.01) = 0.8)."""
    step = PerJointLimitDamping(max_abs=np.ones(NV)).solve(_input(s_min, residual=(0.0, 0.2)))
    assert step.damping == pytest.approx(floor, abs=1e-15)
    assert step.step[1] == pytest.approx(speed, rel=1e-12)
    assert step.iterations == 0


def test_per_joint_meets_the_binding_bound_exactly():
    """Asked for 3 along the well-conditioned joint 1 (s = 1) with |qdot_1| <= 1, nothing along the
    least singular one: no floor, then lambda^2 = 2 puts qdot_1 = 3 / (1 + 2) exactly at 1."""
    step = PerJointLimitDamping(max_abs=np.ones(NV), tolerance=1e-9).solve(_input(0.9, residual=(3.0, 0.0)))
    assert step.step[0] == pytest.approx(1.0, abs=1e-9) and step.step[0] <= 1.0
    assert step.damping == pytest.approx(np.sqrt(2.0), rel=1e-6)
    assert step.iterations > 0


def test_the_default_singular_region_is_s_min_below_0_04():
    """SingularRegionDamping(): undamped from s_min = 0.04 on, lambda_max = 0.04 at the singularity."""
    default = SingularRegionDamping()
    assert default.damping_factor(_input(0.04)) == 0.0
    assert default.damping_factor(_input(0.0)) == 0.04
    assert default.damping_factor(_input(0.02)) == pytest.approx(np.sqrt(0.75) * 0.04)


def test_per_joint_with_a_joint_already_at_its_bound_scales_the_step():
    """Joint 2 already at its bound 1 (the least singular direction may not move: no floor), 2 asked
    along joint 1 (bound 1): the step is scaled into the bounds, qdot_1 = 1, joint 2 unchanged."""
    base = np.r_[0.0, 1.0, np.zeros(NV - 2)]
    step = PerJointLimitDamping(max_abs=np.ones(NV)).solve(_input(0.5, residual=(2.0, 0.0), base=base))
    assert step.damping == 0.0
    np.testing.assert_allclose(step.step, np.r_[1.0, np.zeros(NV - 1)], atol=1e-15)
