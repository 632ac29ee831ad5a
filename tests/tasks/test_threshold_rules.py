"""Set-based thresholds exactly at their limits (thesis Fig. 4.1, Eq. 4.1-4.3), with known answers."""

import numpy as np
import pytest
from linear_tasks import LinearSetTask, LinearTask

from robots import TaskqpError
from tasks import SetBasedTask, Side, Thresholds

#: lower: physical 0.8, safety 1.0, activation 1.1; upper: activation 1.9, safety 2.0, physical 2.2.
BOTH = Thresholds.from_safety(1.0, 2.0, activation_margin=0.1, physical_margin=0.2)


def _inside(x: float, towards: float) -> float:
    """The float next to ``x`` in the direction of ``towards``."""
    return float(np.nextafter(x, towards))


def test_from_safety_places_every_threshold():
    """Activation 0.1 inside safety, physical 0.2 outside; explicit values override the margins."""
    assert (BOTH.lower_physical, BOTH.lower_safety, BOTH.lower_activation) == pytest.approx((0.8, 1.0, 1.1))
    assert (BOTH.upper_activation, BOTH.upper_safety, BOTH.upper_physical) == pytest.approx((1.9, 2.0, 2.2))
    explicit = Thresholds.from_safety(
        1.0, 2.0, activation_margin=0.1, lower_physical=0.5, upper_activation=1.5, upper_physical=3.0
    )
    assert (explicit.lower_physical, explicit.lower_activation) == pytest.approx((0.5, 1.1))
    assert (explicit.upper_activation, explicit.upper_physical) == pytest.approx((1.5, 3.0))


@pytest.mark.parametrize(
    ("value", "side"),
    [
        (BOTH.upper_activation, Side.UPPER),
        (_inside(BOTH.upper_activation, 0.0), None),
        (BOTH.lower_activation, Side.LOWER),
        (_inside(BOTH.lower_activation, 3.0), None),
        (1.5, None),
        (5.0, Side.UPPER),
        (-5.0, Side.LOWER),
    ],
    ids=["at-upper", "below-upper", "at-lower", "above-lower", "middle", "far-up", "far-down"],
)
def test_activation_exactly_at_the_threshold(value, side):
    """A value equal to an activation threshold has crossed it (Eq. 4.1); one float inside has not."""
    assert BOTH.crossed(value) is side
    assert BOTH.classify(value)[0] is side


def test_an_absent_side_is_never_crossed():
    """Only an upper side: any value below it is inside, however low."""
    upper_only = Thresholds.from_safety(None, 2.0, activation_margin=0.1)
    assert upper_only.crossed(-1e9) is None and upper_only.depth_past_safety(-1e9) == 0.0
    lower_only = Thresholds.from_safety(1.0, None, activation_margin=0.1)
    assert lower_only.crossed(1e9) is None and lower_only.depth_past_safety(1e9) == 0.0


@pytest.mark.parametrize(
    ("value", "safety_depth", "physical_depth"),
    [(2.0, 0.0, 0.0), (2.1, 0.1, 0.0), (2.2, 0.2, 0.0), (2.5, 0.5, 0.3), (1.0, 0.0, 0.0), (0.7, 0.3, 0.1)],
    ids=[
        "at-upper-safety",
        "past-upper-safety",
        "at-upper-physical",
        "past-physical",
        "at-lower-safety",
        "low",
    ],
)
def test_depths_are_zero_at_the_threshold_and_grow_past_it(value, safety_depth, physical_depth):
    """depth_past_safety / _physical: 0 exactly at the threshold, the distance beyond it after."""
    assert BOTH.depth_past_safety(value) == pytest.approx(safety_depth, abs=1e-12)
    assert BOTH.depth_past_physical(value) == pytest.approx(physical_depth, abs=1e-12)
    _, depth = BOTH.classify(value)
    assert depth == pytest.approx(safety_depth, abs=1e-12)


def test_thresholds_may_coincide_on_one_side():
    """physical = safety = activation is a valid (zero-margin) side on either bound."""
    th = Thresholds(0.0, 0.0, 0.0, 1.0, 1.0, 1.0)
    assert th.crossed(0.0) is Side.LOWER and th.crossed(1.0) is Side.UPPER and th.crossed(0.5) is None


def test_lower_and_upper_activation_may_not_coincide():
    """Activation thresholds must be strictly ordered (lower < upper); one float apart is enough."""
    with pytest.raises(TaskqpError, match="lower side must lie below the upper side"):
        Thresholds(0.0, 0.5, 1.0, 1.0, 1.5, 2.0)
    th = Thresholds(0.0, 0.5, _inside(1.0, 0.0), 1.0, 1.5, 2.0)
    assert th.crossed(1.0) is Side.UPPER


@pytest.mark.parametrize(
    ("kwargs", "valid"),
    [
        (dict(lower_physical=0.0, lower_safety=0.0, lower_activation=0.1), True),
        (dict(lower_physical=_inside(0.0, 1.0), lower_safety=0.0, lower_activation=0.1), False),
        (dict(lower_physical=0.0, lower_safety=0.1, lower_activation=0.1), True),
        (dict(lower_physical=0.0, lower_safety=_inside(0.1, 1.0), lower_activation=0.1), False),
        (dict(upper_activation=0.9, upper_safety=0.9, upper_physical=1.0), True),
        (dict(upper_activation=_inside(0.9, 1.0), upper_safety=0.9, upper_physical=1.0), False),
        (dict(upper_activation=0.8, upper_safety=1.0, upper_physical=1.0), True),
        (dict(upper_activation=0.8, upper_safety=_inside(1.0, 2.0), upper_physical=1.0), False),
    ],
    ids=[
        "l-phys=safe",
        "l-phys>safe",
        "l-safe=act",
        "l-safe>act",
        "u-act=safe",
        "u-act>safe",
        "u-safe=phys",
        "u-safe>phys",
    ],
)
def test_orderings_hold_with_equality_and_fail_one_float_beyond(kwargs, valid):
    """physical <= safety <= activation (inwards) holds with equality; one float out of order is rejected."""
    if valid:
        Thresholds(**kwargs)
    else:
        with pytest.raises(TaskqpError, match="must satisfy"):
            Thresholds(**kwargs)


@pytest.mark.parametrize(
    ("side", "rate", "tolerance", "inside"),
    [
        (Side.UPPER, 0.0, 0.0, True),
        (Side.UPPER, -1e-300, 0.0, True),
        (Side.UPPER, 1e-300, 0.0, False),
        (Side.UPPER, 0.1, 0.1, True),
        (Side.UPPER, _inside(0.1, 1.0), 0.1, False),
        (Side.LOWER, 0.0, 0.0, True),
        (Side.LOWER, 1e-300, 0.0, True),
        (Side.LOWER, -1e-300, 0.0, False),
        (Side.LOWER, -0.1, 0.1, True),
        (Side.LOWER, _inside(-0.1, -1.0), 0.1, False),
    ],
)
def test_pushes_inside_at_zero_rate_and_at_the_tolerance(side, rate, tolerance, inside):
    """Eq. (4.2)/(4.3): a zero rate (or one exactly at the tolerance) keeps the task admissible;
    any rate towards the crossed bound beyond that does not."""
    assert SetBasedTask.pushes_inside(side, rate, tolerance) is inside


def test_activated_rate_drives_to_the_crossed_safety_threshold(jaco2):
    """K (sigma_s - sigma) with K = 2: from 2.1 past the upper safety 2.0, rate -0.2; from 1.05
    inside the lower activation zone, rate 2 (1.0 - 1.05) = -0.1 (towards the safety value)."""
    task = LinearSetTask(jaco2, np.eye(7)[0], BOTH, gain=2.0)
    assert task.activated_rate(2.1, Side.UPPER) == pytest.approx(-0.2)
    assert task.activated_rate(1.05, Side.LOWER) == pytest.approx(-0.1)
    assert task.crossed(jaco2.state(q=np.r_[1.9, np.zeros(6)])) is Side.UPPER
    assert task.crossed(jaco2.state(q=np.r_[1.5, np.zeros(6)])) is None


def test_a_zero_gain_is_allowed_and_a_negative_one_is_not(jaco2):
    """K = 0 (feed-forward only) is valid: the reference rate is then the desired rate; K < 0 raises."""
    task = LinearTask(jaco2, np.eye(7)[:1], [1.0], gain=0.0)
    assert task.reference_rate(jaco2.state(q=np.zeros(7))) == pytest.approx([0.0])
    assert LinearTask(jaco2, np.eye(7)[:1], [1.0], gain=3.0).reference_rate(jaco2.state()) == pytest.approx(
        [3.0]
    )
    with pytest.raises(TaskqpError, match="gain must be >= 0"):
        LinearTask(jaco2, np.eye(7)[:1], [1.0], gain=-1e-12)
    with pytest.raises(TaskqpError, match="gain must be >= 0"):
        LinearSetTask(jaco2, np.eye(7)[0], BOTH, gain=-1.0)
