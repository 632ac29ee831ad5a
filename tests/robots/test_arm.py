"""Arms from DH tables and URDF files; the presets."""

from pathlib import Path

import numpy as np
import pytest

import robots
from robots import Arm, TaskqpError

URDF = Path(robots.__file__).parent / "data" / "planar_rrr.urdf"


def numpy_dh_chain(rows, q, joint_types=None):
    """Independent forward kinematics: product of standard DH matrices (4x4, numpy only)."""
    T = np.eye(4)
    frames = []
    for i, (a, alpha, d, offset) in enumerate(rows):
        prismatic = joint_types is not None and joint_types[i] == "prismatic"
        theta = offset + (0.0 if prismatic else q[i])
        d = d + (q[i] if prismatic else 0.0)
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        A = np.array(
            [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
        )
        T = T @ A
        frames.append(T.copy())
    return frames


def test_jaco2_forward_kinematics_matches_numpy_dh_chain(jaco2):
    """Every DH frame of the Jaco2 preset equals the independent numpy chain of Table 5.1."""
    rows = jaco2.arm.dh_rows
    rng = np.random.default_rng(0)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 7)
        state = jaco2.state(q=q)
        expected = numpy_dh_chain(rows, q)
        for i, T in enumerate(expected, start=1):
            p, R = jaco2.frame_pose(state, f"link{i}")
            np.testing.assert_allclose(p, T[:3, 3], atol=1e-12)
            np.testing.assert_allclose(R, T[:3, :3], atol=1e-12)
        np.testing.assert_allclose(jaco2.frame_pose(state, "ee")[0], expected[-1][:3, 3], atol=1e-12)


def test_jaco2_table_is_thesis_table_5_1():
    """The preset's DH table is Table 5.1, in radians."""
    deg = np.pi / 180
    expected = np.array(
        [
            [0, 90, 0.2755, 90],
            [0, 90, 0, 0],
            [0, 90, -0.410, 0],
            [0, 90, -0.0098, 180],
            [0, 90, -0.3111, 0],
            [0, 90, 0, 0],
            [0, 0, 0.2638, 0],
        ],
        dtype=float,
    )
    expected[:, [1, 3]] *= deg
    np.testing.assert_allclose(robots.arms.jaco2_7dof_spherical().dh_rows, expected, atol=1e-15)


def test_jaco2_continuous_joints_are_1_3_5_7():
    """q1, q3, q5, q7 are unrestricted (§5.2); q2, q4, q6 have finite symmetric limits."""
    arm = robots.arms.jaco2_7dof_spherical()
    assert np.all(np.isinf(arm.upper[[0, 2, 4, 6]]))
    assert np.all(np.isfinite(arm.upper[[1, 3, 5]]))
    np.testing.assert_allclose(arm.lower[[1, 3, 5]], -arm.upper[[1, 3, 5]])


def test_prismatic_joint_adds_to_d():
    """A prismatic DH joint translates along z of the previous frame."""
    rows = [(0.0, 0.0, 0.1, 0.0), (0.2, 0.0, 0.0, 0.0)]
    arm = Arm.from_dh(rows, joint_types=["prismatic", "revolute"])
    robot = robots.UVMS.fixed_base(arm)
    q = np.array([0.35, 0.7])
    np.testing.assert_allclose(
        robot.frame_pose(robot.state(q=q))[0], numpy_dh_chain(rows, q, arm.joint_types)[-1][:3, 3], atol=1e-12
    )


@pytest.mark.parametrize("preset", [robots.arms.intervention_6dof, robots.arms.kinova_gen3_7dof])
def test_other_presets_match_numpy_dh_chain(preset):
    """The 6-DOF and 7-DOF presets' end-effector equals the numpy chain of their tables."""
    arm = preset()
    robot = robots.UVMS.fixed_base(arm)
    q = np.random.default_rng(1).uniform(-1, 1, arm.n_joints)
    np.testing.assert_allclose(
        robot.frame_pose(robot.state(q=q))[0], numpy_dh_chain(arm.dh_rows, q)[-1][:3, 3], atol=1e-12
    )


def test_urdf_arm_matches_its_dh_twin():
    """The shipped planar URDF gives the same end-effector pose as its DH table, and its limits."""
    urdf_arm = Arm.from_urdf(URDF)
    dh_arm = Arm.from_dh([(0.30, 0, 0, 0), (0.25, 0, 0, 0), (0.15, 0, 0, 0)])
    a, b = robots.UVMS.fixed_base(urdf_arm), robots.UVMS.fixed_base(dh_arm)
    q = np.array([0.3, -0.8, 1.1])
    for pa, pb in zip(a.frame_pose(a.state(q=q)), b.frame_pose(b.state(q=q))):
        np.testing.assert_allclose(pa, pb, atol=1e-12)
    np.testing.assert_allclose(urdf_arm.upper, [2.5, 2.5, 2.0])
    np.testing.assert_allclose(urdf_arm.velocity_limits, [1.0, 1.2, 1.5])


@pytest.mark.parametrize(
    "rows, message",
    [
        ([(0.1, 0.0, 0.0)], "DH row 0 must have 4 entries"),
        ([], "at least one row"),
        ([(0.1, 0.0, float("nan"), 0.0)], "finite"),
    ],
)
def test_bad_dh_rows_raise(rows, message):
    """A malformed DH table raises TaskqpError naming the row."""
    with pytest.raises(TaskqpError, match=message):
        Arm.from_dh(rows)


def test_bad_limits_raise():
    """Inverted limits and wrong counts raise, naming the field."""
    rows = [(0.1, 0, 0, 0), (0.1, 0, 0, 0)]
    with pytest.raises(TaskqpError, match=r"joint_limits\[1\] must satisfy lower < upper"):
        Arm.from_dh(rows, joint_limits=[(-1, 1), (1, -1)])
    with pytest.raises(TaskqpError, match="2 .lower, upper. pairs"):
        Arm.from_dh(rows, joint_limits=[(-1, 1)])
    with pytest.raises(TaskqpError, match="velocity_limits"):
        Arm.from_dh(rows, velocity_limits=[1.0, -2.0])


def test_missing_urdf_and_bad_ee_frame_raise(tmp_path):
    """A missing URDF file or an unknown ee frame is a clear error."""
    with pytest.raises(TaskqpError, match="not found"):
        Arm.from_urdf(tmp_path / "nope.urdf")
    with pytest.raises(TaskqpError, match="ee_frame 'gripper' is not a frame"):
        Arm.from_urdf(URDF, ee_frame="gripper")
