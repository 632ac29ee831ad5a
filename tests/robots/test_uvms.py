"""UVMS kinematics: Jacobians by finite differences, Eq. (2.33)-(2.35), integration, errors."""

import numpy as np
import pytest
from helpers import FD_TOL, N_RANDOM_CONFIGURATIONS, numerical_frame_jacobian, seeded_states

import robots
from robots import TaskqpError
from robots.rotations import quaternion_to_rotation, rpy_to_rotation, skew


@pytest.mark.parametrize("frame", ["ee", "joint1", "joint4", "link3", "link6"])
def test_frame_jacobian_matches_finite_differences(robot, frame):
    """Each frame's 6 x nv Jacobian equals central differences on SE(3) x R^n, 20 seeded states."""
    for state in seeded_states(robot, N_RANDOM_CONFIGURATIONS, seed=hash(frame) % 1000):
        np.testing.assert_allclose(
            robot.frame_jacobian(state, frame), numerical_frame_jacobian(robot, state, frame), atol=FD_TOL
        )


def test_point_jacobian_matches_finite_differences(robot):
    """The Jacobian of a point fixed on a link (an offset in its frame) matches finite differences."""
    point = np.array([0.05, -0.02, 0.1])
    for state in seeded_states(robot, N_RANDOM_CONFIGURATIONS, seed=7):
        np.testing.assert_allclose(
            robot.frame_jacobian(state, "link4", point),
            numerical_frame_jacobian(robot, state, "link4", point),
            atol=FD_TOL,
        )
        p_frame, R = robot.frame_pose(state, "link4")
        np.testing.assert_allclose(
            robot.point_position(state, "link4", point), p_frame + R @ point, atol=1e-14
        )


def test_vehicle_frame_jacobian_matches_finite_differences(uvms):
    """The body frame's Jacobian is [R_IB 0 0; 0 R_IB 0] (Eq. 2.16 without T) and matches FD."""
    for state in seeded_states(uvms, 5, seed=3):
        J = uvms.frame_jacobian(state, "vehicle")
        np.testing.assert_allclose(J, numerical_frame_jacobian(uvms, state, "vehicle"), atol=FD_TOL)
        np.testing.assert_allclose(J[:3, :3], state.R_IB, atol=1e-14)
        np.testing.assert_allclose(J[3:, 3:6], state.R_IB, atol=1e-14)
        np.testing.assert_allclose(J[:, 6:], 0.0, atol=1e-14)


def test_uvms_jacobian_is_equation_2_33_to_2_35(uvms, jaco2):
    """J = [[R_IB, -(S(R_IB r_B0) + S(R_I0 eta_0ee)) R_IB, R_I0 J_pos,man], [0, R_IB, R_I0 J_or,man]]."""
    R_B0 = uvms.mount.rotation
    r_B0 = uvms.mount.translation
    for state in seeded_states(uvms, N_RANDOM_CONFIGURATIONS, seed=11):
        R_IB = state.R_IB
        R_I0 = R_IB @ R_B0
        arm_state = jaco2.state(q=state.q)
        eta_0ee = jaco2.frame_pose(arm_state)[0]
        J_man = jaco2.frame_jacobian(arm_state)
        expected = np.zeros((6, 13))
        expected[:3, :3] = R_IB
        expected[:3, 3:6] = -(skew(R_IB @ r_B0) + skew(R_I0 @ eta_0ee)) @ R_IB
        expected[:3, 6:] = R_I0 @ J_man[:3]
        expected[3:, 3:6] = R_IB
        expected[3:, 6:] = R_I0 @ J_man[3:]
        np.testing.assert_allclose(uvms.frame_jacobian(state), expected, atol=1e-12)


def _se3_exp(v, w, dt):
    """Closed-form SE(3) exponential of the body twist (v, w) over dt: (R, p) increments."""
    theta = np.linalg.norm(w) * dt
    K = skew(w * dt)
    if theta < 1e-12:
        return np.eye(3), v * dt
    R = np.eye(3) + np.sin(theta) / theta * K + (1 - np.cos(theta)) / theta**2 * K @ K
    V = np.eye(3) + (1 - np.cos(theta)) / theta**2 * K + (theta - np.sin(theta)) / theta**3 * K @ K
    return R, V @ (v * dt)


def test_integrate_constant_twist_equals_se3_exponential(uvms):
    """robot.integrate of a constant body twist equals the closed-form SE(3) exponential."""
    rng = np.random.default_rng(5)
    for state in seeded_states(uvms, 10, seed=5):
        zeta = rng.normal(size=13)
        dt = 0.37
        after = uvms.integrate(state, zeta, dt)
        dR, dp = _se3_exp(zeta[:3], zeta[3:6], dt)
        np.testing.assert_allclose(after.R_IB, state.R_IB @ dR, atol=1e-12)
        np.testing.assert_allclose(after.position, state.position + state.R_IB @ dp, atol=1e-12)
        np.testing.assert_allclose(after.q, state.q + zeta[6:] * dt, atol=1e-12)
        assert after.quaternion[0] >= 0.0


def test_state_constructors_and_configuration_round_trip(uvms, jaco2):
    """robot.state from RPY, the Pinocchio configuration and back give the same state."""
    state = uvms.state(position=[1, 2, 3], rpy=[0.1, -0.2, 0.3], q=np.arange(7) * 0.1)
    np.testing.assert_allclose(state.R_IB, rpy_to_rotation([0.1, -0.2, 0.3]), atol=1e-14)
    np.testing.assert_allclose(state.rpy, [0.1, -0.2, 0.3], atol=1e-12)
    back = uvms.state_from_configuration(uvms.configuration(state))
    np.testing.assert_allclose(back.quaternion, state.quaternion, atol=1e-15)
    np.testing.assert_allclose(back.position, state.position)
    np.testing.assert_allclose(quaternion_to_rotation(back.quaternion), state.R_IB, atol=1e-14)
    assert jaco2.state().q.shape == (7,) and uvms.nv == 13 and jaco2.nv == 7


def test_state_is_immutable(uvms):
    """State arrays cannot be written in place."""
    state = uvms.state()
    with pytest.raises(ValueError):
        state.q[0] = 1.0


def test_arm_jacobian_derivative_matches_finite_differences(jaco2, uvms):
    """H[k] = dJ_arm/dq_k (the kinematic Hessian behind the manipulability gradient) matches central differences."""
    h = 1e-6
    for robot in (jaco2, uvms):
        for state in seeded_states(robot, N_RANDOM_CONFIGURATIONS, seed=17):
            H = robot.arm_jacobian_derivative(state)
            for k in range(robot.n_joints):
                e = np.zeros(robot.nv)
                e[robot.nv - robot.n_joints + k] = 1.0
                numeric = (
                    robot.arm_jacobian(robot.integrate(state, e, h))
                    - robot.arm_jacobian(robot.integrate(state, e, -h))
                ) / (2 * h)
                np.testing.assert_allclose(H[k], numeric, atol=FD_TOL)


def test_manipulability_gradient_matches_finite_differences(jaco2, uvms):
    """dw/dq (Eq. 4.34) matches central differences; the vehicle pose does not change w."""
    h = 1e-6
    for robot in (jaco2, uvms):
        for state in seeded_states(robot, N_RANDOM_CONFIGURATIONS, seed=13):
            numeric = []
            for k in range(robot.n_joints):
                e = np.zeros(robot.nv)
                e[robot.nv - robot.n_joints + k] = 1.0
                numeric.append(
                    (
                        robot.manipulability(robot.integrate(state, e, h))
                        - robot.manipulability(robot.integrate(state, e, -h))
                    )
                    / (2 * h)
                )
            np.testing.assert_allclose(robot.manipulability_gradient(state), numeric, atol=FD_TOL)
    state = uvms.random_state(np.random.default_rng(0))
    moved = uvms.integrate(state, np.r_[np.ones(6), np.zeros(7)], 0.5)
    assert uvms.manipulability(moved) == pytest.approx(uvms.manipulability(state), rel=1e-12)


def test_manipulability_at_singular_configuration_is_finite(jaco2):
    """At the stretched pose (q = 0, a boundary singularity) w = 0 and the gradient is finite."""
    state = jaco2.state()
    assert jaco2.manipulability(state) == pytest.approx(0.0, abs=1e-12)
    assert np.all(np.isfinite(jaco2.manipulability_gradient(state)))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"q": np.zeros(6)}, "q must have length 7"),
        ({"q": [np.nan] * 7}, "finite"),
        ({"position": [0, 0]}, "position must have length 3"),
        ({"quaternion": [1.0, 0.2, 0.0, 0.0]}, "unit quaternion"),
        ({"rpy": [0, 0, 0], "quaternion": [1, 0, 0, 0]}, "not both"),
    ],
)
def test_bad_state_input_raises(uvms, kwargs, message):
    """Bad state input raises TaskqpError naming the field."""
    with pytest.raises(TaskqpError, match=message):
        uvms.state(**kwargs)


def test_fixed_base_rejects_vehicle_pose_and_unknown_frames(jaco2, uvms):
    """A fixed base refuses a vehicle pose; an unknown frame lists the valid ones; states do not mix."""
    with pytest.raises(TaskqpError, match="fixed-base robot has no vehicle pose"):
        jaco2.state(position=[1, 0, 0])
    with pytest.raises(TaskqpError, match="unknown frame 'wrist'.*valid frames: .*ee"):
        jaco2.frame_pose(jaco2.state(), "wrist")
    with pytest.raises(TaskqpError, match="does not belong to this robot"):
        uvms.frame_jacobian(jaco2.state())
    with pytest.raises(TaskqpError, match="zeta must have length 13"):
        uvms.integrate(uvms.state(), np.zeros(7), 0.01)


def test_fixed_base_mount_moves_the_arm():
    """A fixed-base mount places the arm base frame in the inertial frame."""
    arm = robots.arms.jaco2_7dof_spherical()
    mounted = robots.UVMS.fixed_base(arm, robots.mount_from([1.0, 2.0, 3.0]))
    plain = robots.UVMS.fixed_base(arm)
    q = np.full(7, 0.3)
    np.testing.assert_allclose(
        mounted.frame_pose(mounted.state(q=q))[0],
        plain.frame_pose(plain.state(q=q))[0] + [1, 2, 3],
        atol=1e-12,
    )
