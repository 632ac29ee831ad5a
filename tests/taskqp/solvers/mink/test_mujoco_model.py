"""The MjSpec-built MuJoCo model of a UVMS: any arm (URDF or DH) on a free-floating vehicle."""

import mujoco
import numpy as np
import pytest

from robots import UVMS, arms, bluerov2_heavy, mount_from
from taskqp.solvers.mink.mujoco_model import CollisionSphere, qpos_of, robot_model


@pytest.mark.parametrize("name", sorted(arms.SHIPPED_URDF_ARMS))
def test_urdf_arm_on_a_vehicle_matches_pinocchio(name):
    """The ee site and a collision sphere on joint 3 are where the UVMS puts them (1e-9), and
    the model carries the URDF's shapes and the hull."""
    arm = arms.shipped_arm(name)
    robot = UVMS(arm, vehicle=bluerov2_heavy(), mount=mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0]))
    point = np.array([0.01, 0.02, 0.03])
    model = robot_model(robot, spheres=[CollisionSphere("probe", 0.01, point, "joint3")])
    assert model.nv == robot.nv and model.ngeom == arm.visual_model.ngeoms + 2  # + hull + probe
    data = mujoco.MjData(model)
    rng = np.random.default_rng(2)
    for _ in range(5):
        state = robot.random_state(rng)
        data.qpos[:] = qpos_of(robot, state)
        mujoco.mj_kinematics(model, data)
        p, R = robot.frame_pose(state)
        np.testing.assert_allclose(data.site("ee").xpos, p, atol=1e-9)
        np.testing.assert_allclose(data.site("ee").xmat.reshape(3, 3), R, atol=1e-9)
        np.testing.assert_allclose(
            data.geom("probe").xpos, robot.point_position(state, "joint3", point), atol=1e-9
        )


def test_dh_arm_gets_link_capsules():
    robot = UVMS(arms.jaco2_7dof_spherical())
    model = robot_model(robot)
    capsules = [i for i in range(model.ngeom) if model.geom_type[i] == mujoco.mjtGeom.mjGEOM_CAPSULE]
    assert len(capsules) >= 4 and model.nv == 13
