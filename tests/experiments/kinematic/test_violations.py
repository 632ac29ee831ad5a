"""Depths past thresholds and their growth (experiments.kinematic.violations)."""

import numpy as np
import pytest

from experiments.kinematic.violations import depth_past, growth


def test_depth_past_both_sides():
    thresholds = {"lower_safety": -1.0, "upper_safety": 1.0}
    np.testing.assert_allclose(
        depth_past(np.array([-1.5, 0.0, 1.25]), thresholds, "safety"), [0.5, 0.0, 0.25]
    )
    assert not depth_past(np.array([5.0]), thresholds, "physical").any()  # no physical thresholds given


@pytest.mark.parametrize(
    "depth,expected",
    [
        ([0.3], 0.0),  # one step: nothing to grow from
        ([0.3, 0.2, 0.1], 0.0),  # coming out
        ([0.3, 0.3, 0.3], 0.0),  # staying as deep as at the start
        ([0.3, 0.35], 0.05),  # deeper than at the start
        ([0.3, 0.0, 0.2], 0.2),  # out, then in again less deep than at the start
        ([0.0, 0.1, 0.05, 0.12], 0.12),  # from the shallowest before, not the previous step
    ],
)
def test_growth_counts_from_the_shallowest_depth_before(depth, expected):
    assert growth(np.array(depth)) == pytest.approx(expected, abs=1e-15)
