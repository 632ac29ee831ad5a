"""Degenerate geometry: each case is well-defined (finite, documented) or a clear TaskqpError, never NaN."""

import numpy as np
import pytest

import tasks
from robots import TaskqpError
from tasks.geometry import FALLBACK_DIRECTION


def _finite(array) -> bool:
    return bool(np.all(np.isfinite(array)))


@pytest.fixture
def level_uvms_state(uvms):
    """The UVMS at the origin, level, facing north (camera axis = inertial x)."""
    return uvms.state(np.zeros(3), np.zeros(3), np.zeros(uvms.n_joints))


def test_obstacle_at_zero_distance_uses_the_fallback_direction(jaco2):
    """A robot point at an obstacle's centre has clearance -radius and the fallback-direction Jacobian."""
    state = jaco2.state(q=np.full(7, 0.3))
    p_ee = jaco2.point_position(state, "ee")
    task = tasks.ObstacleDistance(jaco2, tasks.Obstacle(lambda: p_ee, radius=0.05))
    assert task.value(state) == pytest.approx([-0.05])
    J = task.jacobian(state)
    assert _finite(J)
    np.testing.assert_allclose(J[0], FALLBACK_DIRECTION @ jaco2.point_jacobian(state, "ee"))


def test_coincident_structure_points_have_zero_distance_and_finite_jacobian(jaco2):
    """The Jaco2's joint2 and joint3 origins coincide: distance 0, Jacobian finite (fallback direction)."""
    state = jaco2.state(q=np.linspace(-1.0, 1.0, 7))
    task = tasks.SelfHit(jaco2, "joint2", "joint3")
    assert task.value(state)[0] < 1e-12
    J = task.jacobian(state)
    assert _finite(J)
    expected = FALLBACK_DIRECTION @ (
        jaco2.point_jacobian(state, "joint2") - jaco2.point_jacobian(state, "joint3")
    )
    np.testing.assert_allclose(J[0], expected, atol=1e-12)


def test_self_hit_of_a_point_with_itself_is_rejected(jaco2):
    """A self-hit between the same point of the same frame is an error (its distance is always 0)."""
    with pytest.raises(TaskqpError, match="same point"):
        tasks.SelfHit(jaco2, "ee", "ee")


def test_field_of_view_target_on_the_axis_gives_angle_zero_and_zero_jacobian(uvms, level_uvms_state):
    """A target straight ahead has angle 0 and the zero subgradient (the minimum)."""
    task = tasks.FieldOfView(uvms, [3.0, 0.0, 0.0])
    assert task.value(level_uvms_state) == pytest.approx([0.0], abs=1e-15)
    np.testing.assert_array_equal(task.jacobian(level_uvms_state), np.zeros((1, uvms.nv)))


def test_field_of_view_jacobian_stays_bounded_next_to_the_axis(uvms, level_uvms_state):
    """A target 1e-10 rad off the axis gives a Jacobian bounded by |J_pos| / d + |J_or|."""
    distance = 3.0
    task = tasks.FieldOfView(uvms, [distance, distance * 1e-10, 0.0])
    assert task.value(level_uvms_state)[0] == pytest.approx(1e-10, rel=1e-6)
    J = task.jacobian(level_uvms_state)
    J_frame = uvms.frame_jacobian(level_uvms_state, "vehicle")
    bound = np.linalg.norm(J_frame[:3], 2) / distance + np.linalg.norm(J_frame[3:], 2)
    assert _finite(J) and np.linalg.norm(J) <= bound + 1e-12


def test_field_of_view_target_behind_gives_angle_pi_and_a_turning_jacobian(uvms, level_uvms_state):
    """A target straight behind has angle pi and a non-zero Jacobian whose descent direction turns the camera."""
    task = tasks.FieldOfView(uvms, [-3.0, 0.0, 0.0])
    assert task.value(level_uvms_state) == pytest.approx([np.pi])
    J = task.jacobian(level_uvms_state)
    assert _finite(J) and np.linalg.norm(J) > 0.5
    step = uvms.integrate(level_uvms_state, -J[0] / np.linalg.norm(J), 1e-3)
    assert task.value(step)[0] < np.pi - 5e-4


def test_field_of_view_target_at_the_camera_is_an_error(uvms, level_uvms_state):
    """A target at the camera point has no line of sight: a TaskqpError naming the task."""
    task = tasks.FieldOfView(uvms, [0.0, 0.0, 0.0], name="camera")
    with pytest.raises(TaskqpError, match="camera: the target is at the camera point"):
        task.value(level_uvms_state)


def test_manipulability_tasks_are_finite_at_a_singular_configuration(jaco2):
    """At the Jaco2's stretched-out q = 0 (w ~ 0) both manipulability tasks give finite values and rows."""
    state = jaco2.state(q=np.zeros(7))
    limit = tasks.ManipulabilityLimit(jaco2, 0.01)
    gradient = tasks.ManipulabilityGradient(jaco2)
    assert 0.0 <= limit.value(state)[0] < 1e-12
    assert limit.crossed(state) is tasks.Side.LOWER
    for task in (limit, gradient):
        assert _finite(task.value(state)) and _finite(task.jacobian(state))
    assert _finite(gradient.error(state)) and _finite(gradient.reference_rate(state))


def test_altitude_outside_the_height_map_is_an_error_naming_the_extent(uvms):
    """By default a point outside the grid raises a TaskqpError giving the point and the grid's extent."""
    seabed = tasks.HeightMap([0.0, 1.0, 2.0], [0.0, 1.0], np.full((3, 2), 5.0))
    task = tasks.Altitude(uvms, seabed, 2.0)
    with pytest.raises(TaskqpError, match=r"outside the height map: x in \[0, 2\], y in \[0, 1\]"):
        task.value(uvms.state([3.0, 0.5, 1.0]))


def test_clamped_height_map_extends_the_edge_with_zero_slope_across(uvms):
    """With outside='clamp' the depth beyond the grid is the edge's, and the slope across the edge is 0."""
    x, y = np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0])
    seabed = tasks.HeightMap(x, y, 5.0 + 0.5 * x[:, None] + 0.25 * y[None, :], outside="clamp")
    assert seabed.depth(3.0, 0.5) == pytest.approx(seabed.depth(2.0, 0.5))
    np.testing.assert_allclose(seabed.gradient(3.0, 0.5), [0.0, 0.25])
    task = tasks.Altitude(uvms, seabed, 2.0)
    state = uvms.state([3.0, 0.5, 1.0])
    assert task.value(state) == pytest.approx([seabed.depth(2.0, 0.5) - 1.0])
    assert _finite(task.jacobian(state))


def test_collinear_wall_points_are_rejected(jaco2):
    """Three collinear points do not define a plane: a TaskqpError."""
    with pytest.raises(TaskqpError, match="collinear"):
        tasks.VirtualWall(jaco2, [0, 0, 0], [1, 0, 0], [2, 0, 0])


def test_euler_angle_tasks_raise_at_the_pitch_singularity(uvms):
    """Roll/pitch/yaw tasks raise a TaskqpError at pitch = pi/2, where T(eta2) is singular."""
    state = uvms.state(rpy=[0.0, np.pi / 2, 0.0])
    for task in (
        tasks.VehicleAttitude(uvms),
        tasks.VehicleHeading(uvms, (0, 0)),
        tasks.YawLimit(uvms, -1, 1),
    ):
        with pytest.raises(TaskqpError, match="singular"):
            task.jacobian(state)


@pytest.mark.parametrize(
    "make",
    [
        lambda r: tasks.VehiclePosition(r, np.zeros(3)),
        lambda r: tasks.VehicleDepth(r, 1.0),
        lambda r: tasks.PitchLimit(r, -0.2, 0.2),
        lambda r: tasks.VehicleVelocity(r),
    ],
    ids=["position", "depth", "pitch-limit", "velocity"],
)
def test_vehicle_tasks_on_a_fixed_base_are_rejected(jaco2, make):
    """A vehicle task on the fixed-base arm raises a TaskqpError saying it needs a floating UVMS."""
    with pytest.raises(TaskqpError, match="fixed-base robot has no vehicle"):
        make(jaco2)


def test_bad_obstacles_are_rejected_at_construction():
    """A negative radius or a centre provider of the wrong shape fails when the obstacle is built."""
    with pytest.raises(TaskqpError, match="radius must be >= 0"):
        tasks.Obstacle([0, 0, 0], radius=-0.1)
    with pytest.raises(TaskqpError, match="must have length 3"):
        tasks.Obstacle(lambda: [0.0, 1.0])


@pytest.mark.parametrize("half_angle", [0.0, -0.1, np.pi])
def test_field_of_view_cone_needs_a_half_angle_below_pi(jaco2, half_angle):
    """A cone half-angle outside (0, pi) is rejected."""
    with pytest.raises(TaskqpError, match="half_angle must be"):
        tasks.FieldOfViewCone(jaco2, [1.0, 0.0, 0.0], half_angle)
