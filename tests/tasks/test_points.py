"""Batched point kinematics: the robot's one-call positions and Jacobians equal the per-point
API, shared watched points are evaluated once per state, bad names are clear errors."""

import numpy as np
import pytest
from helpers import numerical_frame_jacobian, seeded_states

import tasks
from robots.errors import TaskqpError

FRAMES = ("ee", "joint6", "joint3", "link2")
OFFSETS = (None, [0.0, 0.05, 0.1], [0.0, 0.0, -0.205], None)


def test_points_kinematics_equal_the_per_point_positions_and_jacobians(robot):
    """UVMS.points_kinematics gives point_position / point_jacobian of every point in one call."""
    for state in seeded_states(robot, 5, seed=4):
        positions, jacobians = robot.points_kinematics(state, FRAMES, OFFSETS)
        assert positions.shape == (4, 3) and jacobians.shape == (4, 3, robot.nv)
        for i, (frame, offset) in enumerate(zip(FRAMES, OFFSETS)):
            # to round-off: the batch and the per-point call may order the sums differently (numpy's
            # SIMD dispatch differs between CPUs: 1 ulp apart on one machine, equal on another)
            np.testing.assert_allclose(
                positions[i], robot.point_position(state, frame, offset), rtol=0, atol=1e-15
            )
            np.testing.assert_allclose(jacobians[i], robot.point_jacobian(state, frame, offset), atol=1e-15)


def test_points_kinematics_jacobian_matches_finite_differences(robot):
    """Each batched Jacobian equals central differences of the point's position on the manifold."""
    state = seeded_states(robot, 1, seed=8)[0]
    _, jacobians = robot.points_kinematics(state, FRAMES, OFFSETS)
    for i, (frame, offset) in enumerate(zip(FRAMES, OFFSETS)):
        numeric = numerical_frame_jacobian(robot, state, frame, offset)[:3]
        np.testing.assert_allclose(jacobians[i], numeric, atol=1e-6)


def test_watched_points_share_one_evaluation_per_state(jaco2):
    """Two tasks on one PointKinematics read the same arrays; a new state recomputes them."""
    kinematics = tasks.PointKinematics(
        jaco2, (tasks.RobotPoint("ee", "ee"), tasks.RobotPoint("wrist", "joint6"))
    )
    a, b = seeded_states(jaco2, 2, seed=1)
    first = kinematics.evaluate(a)[0]
    assert kinematics.evaluate(a)[0] is first
    np.testing.assert_array_equal(kinematics.watch("wrist").evaluate(b)[0], jaco2.point_position(b, "joint6"))


def test_unknown_points_and_frames_are_named(jaco2):
    """An unknown watched point, a repeated name or a bad offset count raise a TaskqpError."""
    kinematics = tasks.PointKinematics(jaco2, (tasks.RobotPoint("ee", "ee"),))
    with pytest.raises(TaskqpError, match="unknown robot point 'elbow'"):
        kinematics.watch("elbow")
    with pytest.raises(TaskqpError, match="unique"):
        tasks.PointKinematics(jaco2, (tasks.RobotPoint("p", "ee"), tasks.RobotPoint("p", "joint2")))
    with pytest.raises(TaskqpError, match="one entry per frame"):
        jaco2.points_kinematics(jaco2.neutral_state(), ("ee", "joint2"), [None])
    with pytest.raises(TaskqpError, match="unknown frame"):
        jaco2.points_kinematics(jaco2.neutral_state(), ("nowhere",))


def test_scene_obstacle_absent_gives_nan_and_a_zero_jacobian(jaco2):
    """An obstacle the scene does not hold (not perceived) gives NaN and a zero row, never an error."""

    class Empty:
        def obstacle(self, name):
            return None

    task = tasks.ObstacleDistance(jaco2, "ghost", "ee", scene=Empty())
    state = jaco2.neutral_state()
    assert np.isnan(task.value(state)[0]) and not task.jacobian(state).any()
    with pytest.raises(TaskqpError, match="obstacle's name"):
        tasks.ObstacleDistance(jaco2, [0, 0, 1], "ee", scene=Empty())
