"""The comparison's statistics against scipy's independent implementations."""

import pytest
from scipy import stats

from experiments.kinematic.solver_statistics import mcnemar_exact, paired_comparison, wilson_interval
from taskqp.errors import TaskqpError


@pytest.mark.parametrize(("k", "n"), [(0, 10), (5, 10), (10, 10), (37, 52), (1, 3)])
def test_wilson_interval_matches_scipy(k, n):
    expected = stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert wilson_interval(k, n) == pytest.approx((expected.low, expected.high), abs=1e-12)


@pytest.mark.parametrize(("a", "b"), [(0, 5), (3, 9), (7, 7), (1, 0), (12, 30)])
def test_mcnemar_exact_is_the_two_sided_binomial_test_on_discordant_pairs(a, b):
    assert mcnemar_exact(a, b) == pytest.approx(stats.binomtest(a, a + b, 0.5).pvalue, rel=1e-12)


def test_paired_comparison_counts_and_rejects_bad_input():
    out = paired_comparison([True, True, False, False, True], [True, False, True, False, False])
    assert (out["both"], out["only_a"], out["only_b"], out["neither"]) == (1, 2, 1, 1)
    assert mcnemar_exact(0, 0) == 1.0 and wilson_interval(0, 0) == (0.0, 1.0)
    with pytest.raises(TaskqpError):
        paired_comparison([True], [])
    with pytest.raises(TaskqpError):
        wilson_interval(4, 3)
