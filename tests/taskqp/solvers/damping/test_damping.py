"""The damping interface and its basic strategies."""

import numpy as np
import pytest

from taskqp import TaskqpError
from taskqp.solvers.damping.base import (
    ConstantDamping,
    DampingInput,
    NoDamping,
    SingularRegionDamping,
    damped_step,
)


def _input(J, r):
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    return DampingInput(U, s, Vt, r)


def test_undamped_step_is_the_pseudo_inverse():
    """With lambda = 0 the step equals numpy's pinv applied to the residual."""
    rng = np.random.default_rng(0)
    J, r = rng.normal(size=(3, 7)), rng.normal(size=3)
    np.testing.assert_allclose(NoDamping().solve(_input(J, r)).step, np.linalg.pinv(J) @ r, atol=1e-12)


def test_damped_step_is_equation_2_44():
    """The filtered SVD step equals J^T (J J^T + lambda^2 I)^-1 r."""
    rng = np.random.default_rng(1)
    J, r = rng.normal(size=(4, 9)), rng.normal(size=4)
    lam = 0.3
    expected = J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(4), r)
    np.testing.assert_allclose(damped_step(_input(J, r), lam), expected, atol=1e-12)
    assert ConstantDamping(lam).solve(_input(J, r)).damping == lam


def test_rank_deficient_undamped_step_is_finite():
    """A rank-deficient matrix gives the minimum-norm least-squares step, not inf."""
    J = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    step = NoDamping().solve(_input(J, np.array([1.0, 1.0]))).step
    np.testing.assert_allclose(step, np.linalg.pinv(J) @ [1.0, 1.0], atol=1e-12)


def test_singular_region_damping_is_zero_outside_and_lambda_max_at_singularity():
    """lambda = 0 for s_min >= epsilon and lambda_max at s_min = 0."""
    strategy = SingularRegionDamping(epsilon=0.1, lambda_max=0.05)
    far = _input(np.diag([1.0, 0.5]), np.ones(2))
    singular = _input(np.diag([1.0, 0.0]), np.ones(2))
    assert strategy.damping_factor(far) == 0.0
    assert strategy.damping_factor(singular) == pytest.approx(0.05)


def test_invalid_parameters_raise():
    """Negative or non-finite parameters raise TaskqpError naming the strategy."""
    with pytest.raises(TaskqpError, match="ConstantDamping"):
        ConstantDamping(-1.0)
    with pytest.raises(TaskqpError, match="SingularRegionDamping"):
        SingularRegionDamping(epsilon=0.0)
