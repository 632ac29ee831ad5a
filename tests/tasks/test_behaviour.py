"""What the tasks' values mean and how a solver uses them (velocity commands, gradient step, moving points)."""

import subprocess
import sys

import numpy as np
import pytest
from helpers import FD_STEP, FD_TOL, seeded_states

import tasks
from robots import TaskqpError


def test_end_effector_position_in_the_body_frame_is_moved_by_the_arm_only(uvms):
    """relative_to='vehicle' gives R_IB^T (p_ee - eta1), with zero vehicle columns in its Jacobian."""
    task = tasks.EndEffectorPosition(uvms, np.zeros(3), relative_to="vehicle")
    for state in seeded_states(uvms, 5, seed=11):
        p_ee = uvms.point_position(state, "ee")
        np.testing.assert_allclose(task.value(state), state.R_IB.T @ (p_ee - state.position), atol=1e-14)
        np.testing.assert_allclose(task.jacobian(state)[:, :6], 0.0, atol=1e-14)


def test_obstacle_distance_reads_the_obstacle_where_it_is_now(jaco2):
    """Moving an obstacle (move_to, or its provider) changes the task's value at the next evaluation."""
    state = jaco2.state(q=np.full(7, 0.2))
    p_ee = jaco2.point_position(state, "ee")
    obstacle = tasks.Obstacle(p_ee + [1.0, 0.0, 0.0])
    task = tasks.ObstacleDistance(jaco2, obstacle)
    assert task.value(state) == pytest.approx([1.0])
    obstacle.move_to(p_ee + [0.0, 0.3, 0.0])
    assert task.value(state) == pytest.approx([0.3])
    where = {"centre": p_ee + [0.0, 0.0, 0.5]}
    obstacle.move_to(lambda: where["centre"])
    assert task.value(state) == pytest.approx([0.5])
    where["centre"] = p_ee + [0.0, 0.0, 0.7]
    assert task.value(state) == pytest.approx([0.7])


@pytest.mark.parametrize("frame", ["inertial", "body", "yaw_inertial"])
def test_velocity_command_is_the_reference_rate_and_is_achieved(uvms, frame):
    """reference_rate is the command, error is zero, and J zeta = command for zeta = J^+ command."""
    command = np.array([0.3, -0.1, 0.05, 0.02, -0.04, 0.2])
    task = tasks.VehicleVelocity(uvms, command, frame=frame)
    state = uvms.state([1.0, 2.0, 3.0], [0.1, -0.2, 0.5], np.zeros(7))
    np.testing.assert_array_equal(task.reference_rate(state, 3.0), command)
    np.testing.assert_array_equal(task.error(state), np.zeros(6))
    J = task.jacobian(state)
    zeta = np.linalg.pinv(J) @ task.reference_rate(state)
    np.testing.assert_allclose(J @ zeta, command, atol=1e-12)
    np.testing.assert_allclose(zeta[6:], 0.0, atol=1e-12)


def test_inertial_velocity_command_moves_the_vehicle_in_the_inertial_frame(uvms):
    """An inertial command [x_dot, y_dot, z_dot, omega_I] gives R_IB nu1 = x_dot and R_IB nu2 = omega_I."""
    command = np.array([0.3, -0.1, 0.05, 0.0, 0.0, 0.2])
    task = tasks.VehicleVelocity(uvms, command, frame="inertial")
    state = uvms.state([0.0, 0.0, 3.0], [0.2, -0.3, 1.0], np.zeros(7))
    zeta = np.linalg.pinv(task.jacobian(state)) @ task.reference_rate(state)
    np.testing.assert_allclose(state.R_IB @ zeta[:3], command[:3], atol=1e-12)
    np.testing.assert_allclose(state.R_IB @ zeta[3:6], command[3:], atol=1e-12)


def test_yaw_inertial_command_sets_the_yaw_rate(uvms):
    """In the yaw_inertial frame the last row of J maps zeta to psi_dot (checked by finite differences)."""
    task = tasks.VehicleVelocity(uvms, frame="yaw_inertial")
    for state in seeded_states(uvms, 5, seed=5):
        row = task.jacobian(state)[5]
        for k in range(uvms.nv):
            e = np.eye(uvms.nv)[k]
            yaw_plus, yaw_minus = (
                uvms.integrate(state, e, FD_STEP).rpy[2],
                uvms.integrate(state, e, -FD_STEP).rpy[2],
            )
            rate = tasks.vehicle.wrap_angle(yaw_plus - yaw_minus) / (2 * FD_STEP)
            assert row[k] == pytest.approx(rate, abs=FD_TOL)


def test_body_velocity_command_has_no_position_value(uvms):
    """A body-frame command is not integrable: value raises a TaskqpError, jacobian selects nu."""
    task = tasks.VehicleVelocity(uvms, frame="body")
    state = uvms.state()
    assert not task.integrable
    with pytest.raises(TaskqpError, match="no position-level value"):
        task.value(state)
    np.testing.assert_array_equal(task.jacobian(state)[:, :6], np.eye(6))


def test_velocity_command_can_follow_a_callable_and_be_changed(uvms):
    """A command given as t -> velocity is read at t; set_command replaces it."""
    task = tasks.VehicleVelocity(uvms, lambda t: np.full(6, t))
    state = uvms.state()
    np.testing.assert_array_equal(task.reference_rate(state, 2.5), np.full(6, 2.5))
    task.set_command(np.arange(6.0))
    np.testing.assert_array_equal(task.reference_rate(state, 2.5), np.arange(6.0))


def test_manipulability_gradient_step_is_the_gradient(jaco2):
    """The pseudo-inverse step J^+ reference_rate of the gradient task equals K dw/dq (Eq. 2.43)."""
    task = tasks.ManipulabilityGradient(jaco2, gain=0.7)
    for state in seeded_states(jaco2, 5, seed=2):
        zeta = np.linalg.pinv(task.jacobian(state)) @ task.reference_rate(state)
        np.testing.assert_allclose(zeta, 0.7 * jaco2.manipulability_gradient(state), atol=1e-12)


def test_manipulability_rises_along_the_gradient_task(jaco2):
    """A small step along the gradient task's solution increases the manipulability."""
    task = tasks.ManipulabilityGradient(jaco2)
    state = seeded_states(jaco2, 1, seed=4)[0]
    zeta = np.linalg.pinv(task.jacobian(state)) @ task.reference_rate(state)
    assert jaco2.manipulability(jaco2.integrate(state, zeta, 1e-2)) > jaco2.manipulability(state)


def test_heading_error_takes_the_short_way_round(uvms):
    """A yaw target of 3.1 rad seen from -3.1 rad gives an error of 2 pi - 6.2, not 6.2."""
    task = tasks.VehicleHeading(uvms, (0.0, 3.1))
    state = uvms.state(rpy=[0.0, 0.0, -3.1])
    np.testing.assert_allclose(task.error(state), [0.0, 3.1 - (-3.1) - 2 * np.pi], atol=1e-12)


def test_altitude_over_flat_seabed_is_depth_minus_z(uvms):
    """Over a flat seabed the altitude is the seabed depth minus the vehicle's z, J = -third row of J_pos."""
    task = tasks.Altitude(uvms, tasks.FlatSeabed(10.0), 2.0)
    state = uvms.state([0.5, -0.5, 7.0], [0.1, 0.2, 0.3])
    assert task.value(state) == pytest.approx([3.0])
    np.testing.assert_allclose(task.jacobian(state)[0], -uvms.point_jacobian(state, "vehicle")[2])


def test_height_map_interpolates_bilinearly(uvms):
    """The height map returns its grid values at the nodes and is exact on a plane (with its slope)."""
    x, y = np.linspace(-1.0, 1.0, 5), np.linspace(0.0, 2.0, 3)
    plane = 4.0 + 0.5 * x[:, None] - 0.25 * y[None, :]
    seabed = tasks.HeightMap(x, y, plane)
    assert seabed.depth(x[1], y[2]) == pytest.approx(plane[1, 2])
    assert seabed.depth(0.13, 1.37) == pytest.approx(4.0 + 0.5 * 0.13 - 0.25 * 1.37)
    np.testing.assert_allclose(seabed.gradient(0.13, 1.37), [0.5, -0.25])


def test_virtual_wall_distance_is_signed(jaco2):
    """The wall distance is positive on the normal's side and negative beyond the plane (Eq. 4.37)."""
    state = jaco2.state(q=np.zeros(7))  # ee straight up at z = 1.26
    below = tasks.VirtualWall(jaco2, [0, 0, 1.0], [1, 0, 1.0], [0, 1, 1.0])  # normal +z
    above = tasks.VirtualWall(jaco2, [0, 0, 1.5], [0, 1, 1.5], [1, 0, 1.5])  # normal -z
    assert below.value(state) == pytest.approx([0.2604])
    assert above.value(state) == pytest.approx([0.2396])
    assert tasks.VirtualWall(jaco2, [0, 0, 1.5], [1, 0, 1.5], [0, 1, 1.5]).value(state) == pytest.approx(
        [-0.2396]
    )


def test_field_of_view_aim_and_desired_angle_can_change(uvms):
    """aim_at moves the target point; set_target changes the desired angle."""
    task = tasks.FieldOfView(uvms, [2.0, 0.0, 0.0])
    state = uvms.state()
    assert task.value(state) == pytest.approx([0.0])
    task.aim_at([0.0, 2.0, 0.0])
    assert task.value(state) == pytest.approx([np.pi / 2])
    task.set_target(0.3)
    assert task.error(state) == pytest.approx([0.3 - np.pi / 2])


def test_tasks_import_without_any_solver():
    """Importing the task library loads no module of the solver package (taskqp)."""
    code = "import sys, tasks; sys.exit(any(m == 'taskqp' or m.startswith('taskqp.') for m in sys.modules))"
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0


def test_a_solver_step_evaluates_the_pose_reference_once(uvms):
    """The evaluation passes reference(t)'s desired value to error_from: one call per step,
    and the error equals error(state, t)."""
    from taskqp import STPIK, Hierarchy

    calls = []
    state = uvms.state(q=np.full(uvms.n_joints, 0.3))
    p, _ = uvms.frame_pose(state)

    def target(t):
        calls.append(t)
        return np.concatenate((p + [0.1 * t, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0])), np.zeros(6)

    task = tasks.EndEffectorPose(uvms, target)
    solver = STPIK(Hierarchy([task]))
    calls.clear()  # construction checks the reference once
    report = solver.solve(state, 0.5)
    assert calls == [0.5]
    desired, _ = task.reference(0.5)
    np.testing.assert_allclose(task.error_from(desired, state, 0.5), task.error(state, 0.5), atol=0)
    assert report.task_errors[task.name] == pytest.approx(np.linalg.norm(task.error(state, 0.5)))


def test_a_task_overriding_only_error_keeps_its_error(uvms):
    """A subclass written against error() alone: error_from (what solvers call) defers to it."""

    class Offset(tasks.VehicleAttitude):
        def error(self, state, t=0.0):
            return np.array([0.25, -0.5])

    task = Offset(uvms)
    state = uvms.state()
    np.testing.assert_array_equal(task.error_from(np.zeros(2), state, 0.0), [0.25, -0.5])
    np.testing.assert_array_equal(task.reference_rate(state, 0.0), task.gain * np.array([0.25, -0.5]))
