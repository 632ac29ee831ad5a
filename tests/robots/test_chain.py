"""The compiled kinematics (robots.chain) against Pinocchio through robots.UVMS, and by finite differences."""

import numpy as np
import pinocchio as pin
import pytest

import robots
from robots.chain import KinematicChain, _joint_kind
from robots.rotations import rotation_to_quaternion

TOLERANCE = 1e-12
FRAMES = ("ee", "joint1", "joint4", "link6", "base")


def _robots():
    mount = robots.mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0])
    prismatic = robots.Arm.from_dh(
        [[0.0, -np.pi / 2, 0.3, 0.0], [0.0, np.pi / 2, 0.2, 0.0], [0.4, 0.0, 0.0, 0.0], [0.0, 0.0, 0.1, 0.0]],
        [(-2.0, 2.0), (0.0, 0.5), (-2.0, 2.0), None],
        joint_types=["revolute", "prismatic", "revolute", "revolute"],
    )
    return {
        "uvms-jaco2": robots.UVMS(robots.arms.jaco2_7dof_spherical(), mount=mount),
        "fixed-jaco2": robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical(), mount=mount),
        "uvms-gen3-urdf": robots.UVMS(robots.arms.kinova_gen3_7dof_urdf()),
        "uvms-prismatic": robots.UVMS(prismatic, mount=mount),
    }


ROBOTS = _robots()


def _frames(robot):
    return [f for f in (*FRAMES, "vehicle") if f in robot.frame_names]


@pytest.mark.parametrize("name", ROBOTS)
def test_poses_and_jacobians_equal_pinocchio(name):
    """Frame poses and world-aligned Jacobians (points on frames too) equal robots.UVMS's to 1e-12."""
    robot = ROBOTS[name]
    chain = KinematicChain.of(robot)
    rng = np.random.default_rng(1)
    for _ in range(10):
        state = robot.random_state(rng)
        for frame in _frames(robot):
            point = rng.normal(size=3) * 0.2
            p, R = robot.frame_pose(state, frame, point)
            p_c, R_c = chain.frame_pose(state, frame, point)
            np.testing.assert_allclose(p_c, p, atol=TOLERANCE, rtol=0)
            np.testing.assert_allclose(R_c, R, atol=TOLERANCE, rtol=0)
            np.testing.assert_allclose(
                chain.frame_jacobian(state, frame, point),
                robot.frame_jacobian(state, frame, point),
                atol=TOLERANCE,
                rtol=0,
            )


def _rotation_vector(R):
    q = rotation_to_quaternion(R)
    sine = np.linalg.norm(q[1:])
    return 2.0 * np.arctan2(sine, q[0]) / sine * q[1:] if sine > 1e-14 else 2.0 * q[1:]


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_matches_finite_differences(name):
    """J zeta equals central differences of the pose along zeta (on the manifold, robots.UVMS.integrate)."""
    robot = ROBOTS[name]
    chain = KinematicChain.of(robot)
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(5):
        state = robot.random_state(rng)
        zeta = rng.normal(size=robot.nv)
        plus, minus = robot.integrate(state, zeta, h), robot.integrate(state, zeta, -h)
        for frame in _frames(robot):
            J = chain.frame_jacobian(state, frame, [0.05, -0.02, 0.1])
            (p_plus, R_plus), (p_minus, R_minus) = (
                chain.frame_pose(plus, frame, [0.05, -0.02, 0.1]),
                chain.frame_pose(minus, frame, [0.05, -0.02, 0.1]),
            )
            np.testing.assert_allclose(J[:3] @ zeta, (p_plus - p_minus) / (2 * h), atol=1e-7)
            np.testing.assert_allclose(
                J[3:] @ zeta, _rotation_vector(R_plus @ R_minus.T) / (2 * h), atol=1e-7
            )


def test_unsupported_joint_raises():
    """A joint type the chain does not cover (a spherical joint) raises a TaskqpError naming it."""
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(robots.TaskqpError, match="JointModelSpherical"):
        _joint_kind(model.joints[1])
