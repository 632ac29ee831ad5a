"""Fig. 4.1 threshold validation, the set-based constructors' defaults, and Eq. (4.1)."""

import numpy as np
import pytest

import tasks
from robots import TaskqpError
from tasks import Side, Thresholds

BAD_ORDERINGS = [
    pytest.param(
        dict(lower_physical=0.3, lower_safety=0.2, lower_activation=0.4),
        "lower_physical > lower_safety",
        id="lower-physical-above-safety",
    ),
    pytest.param(
        dict(lower_physical=0.1, lower_safety=0.5, lower_activation=0.4),
        "lower_safety > lower_activation",
        id="lower-safety-above-activation",
    ),
    pytest.param(
        dict(upper_activation=0.9, upper_safety=0.8, upper_physical=1.0),
        "upper_activation > upper_safety",
        id="upper-activation-above-safety",
    ),
    pytest.param(
        dict(upper_activation=0.7, upper_safety=1.1, upper_physical=1.0),
        "upper_safety > upper_physical",
        id="upper-safety-above-physical",
    ),
    pytest.param(
        dict(
            lower_physical=0.0,
            lower_safety=0.1,
            lower_activation=0.6,
            upper_activation=0.5,
            upper_safety=0.8,
            upper_physical=0.9,
        ),
        "the lower side must lie below the upper side",
        id="lower-side-above-upper-side",
    ),
    pytest.param(
        dict(lower_physical=0.0, lower_safety=0.1), "must all be given or all be None", id="incomplete-side"
    ),
    pytest.param(
        dict(upper_activation=0.5, upper_safety=np.inf, upper_physical=np.inf),
        "must be finite",
        id="infinite",
    ),
    pytest.param(dict(), "at least one bound", id="no-bound"),
]


@pytest.mark.parametrize(("thresholds", "message"), BAD_ORDERINGS)
def test_inconsistent_thresholds_are_rejected_naming_the_ordering(thresholds, message):
    """Each inconsistent ordering of Fig. 4.1 raises a TaskqpError whose message names it."""
    with pytest.raises(TaskqpError, match=message):
        Thresholds(**thresholds)


@pytest.mark.parametrize(
    ("make", "message"),
    [
        pytest.param(
            lambda r: tasks.ObstacleDistance(r, [1, 0, 0], minimum=0.1, physical=0.2),
            "lower_physical > lower_safety",
            id="obstacle",
        ),
        pytest.param(
            lambda r: tasks.SelfHit(r, minimum=0.1, activation_margin=-0.05),
            "lower_safety > lower_activation",
            id="self-hit",
        ),
        pytest.param(
            lambda r: tasks.FieldOfViewCone(r, [1, 0, 0], 0.4, physical_margin=-0.1),
            "upper_safety > upper_physical",
            id="fov-cone",
        ),
        pytest.param(
            lambda r: tasks.JointLimit(r, 1, 0.5, 0.4), "lower side must lie below the upper side", id="joint"
        ),
        pytest.param(
            lambda r: tasks.MinimumAltitude(r, tasks.FlatSeabed(5.0), minimum=-1.0),
            "lower_physical > lower_safety",
            id="altitude",
        ),
    ],
)
def test_task_constructors_reject_inconsistent_thresholds(jaco2, make, message):
    """A set-based task built with inconsistent bounds or margins raises the threshold error."""
    with pytest.raises(TaskqpError, match=message):
        make(jaco2)


def test_roll_limit_rejects_crossed_bounds(uvms):
    """A roll limit whose lower bound is above its upper bound is rejected."""
    with pytest.raises(TaskqpError, match="lower side must lie below the upper side"):
        tasks.RollLimit(uvms, 0.3, 0.2)


def test_distance_defaults_put_physical_at_contact(jaco2):
    """Distance tasks default to physical 0 (contact) <= minimum <= minimum + activation margin."""
    task = tasks.ObstacleDistance(jaco2, tasks.Obstacle([1, 0, 0], 0.1), minimum=0.2)
    t = task.thresholds
    assert (t.lower_physical, t.lower_safety, t.lower_activation) == pytest.approx((0.0, 0.2, 0.25))
    assert t.upper_activation is None


def test_manipulability_limit_defaults_scale_with_the_minimum(jaco2):
    """The manipulability limit activates a quarter of its minimum above it, physical at w = 0."""
    t = tasks.ManipulabilityLimit(jaco2, 0.02).thresholds
    assert (t.lower_physical, t.lower_safety, t.lower_activation) == pytest.approx((0.0, 0.02, 0.025))


def test_activated_task_tracks_its_safety_threshold(jaco2):
    """Crossing the activation threshold gives the side and the rate K (sigma_s - sigma) (Eq. 4.1)."""
    state = jaco2.state(q=np.zeros(7))
    p_ee = jaco2.point_position(state, "ee")
    task = tasks.ObstacleDistance(
        jaco2, tasks.Obstacle(p_ee + [0.12, 0, 0], radius=0.02), minimum=0.15, gain=2.0
    )
    value = float(task.value(state)[0])
    assert value == pytest.approx(0.1)
    assert task.crossed(state) is Side.LOWER
    assert task.activated_rate(value, Side.LOWER) == pytest.approx(2.0 * (0.15 - 0.1))


def test_every_task_has_a_default_name(jaco2, uvms):
    """Tasks built without a name get a descriptive default."""
    assert tasks.SelfHit(jaco2, "ee", "joint2").name == "self_hit_ee_joint2"
    assert (
        tasks.ObstacleDistance(jaco2, tasks.Obstacle([1, 0, 0], name="rock"), "joint4").name
        == "joint4_rock_distance"
    )
    assert (
        tasks.EndEffectorPosition(uvms, np.zeros(3), relative_to="vehicle").name == "ee_position_in_vehicle"
    )
    assert tasks.YawLimit(uvms, -1.0, 1.0).name == "vehicle_yaw_limit"
    assert tasks.VehicleVelocity(uvms, frame="yaw_inertial").name == "vehicle_velocity_yaw_inertial"


def test_classify_agrees_with_crossed_and_depth():
    """Thresholds.classify returns crossed() and depth_past_safety() for values on both sides."""
    import numpy as np

    from tasks import Thresholds

    th = Thresholds.from_safety(-1.0, 1.0, activation_margin=0.1, physical_margin=0.1)
    for value in np.linspace(-1.5, 1.5, 61):
        side, depth = th.classify(float(value))
        assert side == th.crossed(float(value)) and depth == th.depth_past_safety(float(value))


def test_a_side_without_thresholds_has_no_safety_or_physical_value():
    """safety(side) / physical(side) of a one-sided task raise for the missing side."""
    th = tasks.Thresholds.from_safety(lower=0.1, activation_margin=0.05)
    assert th.safety(tasks.Side.LOWER) == pytest.approx(0.1)
    with pytest.raises(TaskqpError, match="no upper safety threshold"):
        th.safety(tasks.Side.UPPER)
    with pytest.raises(TaskqpError, match="no upper physical threshold"):
        th.physical(tasks.Side.UPPER)
