"""URDF arms: the shipped files, continuous joints, locked fingers, the end-effector frame,
geometry; FK checked against MuJoCo's own URDF parser on the same file."""

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from robots import UVMS, Arm, TaskqpError, arms

JACO2_FINGERS = [f"j2s7s300_joint_finger_{i}" for i in (1, 2, 3)] + [
    f"j2s7s300_joint_finger_tip_{i}" for i in (1, 2, 3)
]


@pytest.mark.parametrize("name", sorted(arms.SHIPPED_URDF_ARMS))
def test_shipped_arm_fk_matches_mujoco_urdf_parser(name, tmp_path, monkeypatch):
    """Every link of the shipped arm sits where MuJoCo's URDF import of the same file puts it
    (1e-9 m, 1e-9 on rotation entries), locked joints held at their lock value (0)."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its parser warnings to ./MUJOCO_LOG.TXT
    arm = arms.shipped_arm(name)
    spec = mujoco.MjSpec.from_file(arm.source)
    spec.compiler.fusestatic = False  # keep every link a body
    model = spec.compile()
    data = mujoco.MjData(model)
    pin_data = arm.model.createData()
    rng = np.random.default_rng(1)
    links = [f.name for f in arm.model.frames if f.type == pin.FrameType.BODY]
    assert arm.ee_source in links and len(links) >= arm.n_joints
    for _ in range(5):
        q = rng.uniform(np.maximum(arm.lower, -np.pi), np.minimum(arm.upper, np.pi))
        data.qpos[:] = 0.0
        for j in range(1, arm.model.njoints):
            data.qpos[model.joint(arm.model.names[j]).qposadr[0]] = q[j - 1]
        mujoco.mj_kinematics(model, data)
        pin.framesForwardKinematics(arm.model, pin_data, q)
        for link in links:
            body = model.body(link).id
            placement = pin_data.oMf[arm.model.getFrameId(link)]
            np.testing.assert_allclose(data.xpos[body], placement.translation, atol=1e-9, err_msg=link)
            np.testing.assert_allclose(
                data.xmat[body].reshape(3, 3), placement.rotation, atol=1e-9, err_msg=link
            )


def test_continuous_joints_have_one_coordinate_and_no_limits():
    """Gen3's joints 1, 3, 5, 7 are continuous: 7 coordinates, 7 rates, those four unbounded,
    and q = 2 pi is the same pose as q = 0."""
    arm = arms.kinova_gen3_7dof_urdf()
    assert arm.model.nq == arm.model.nv == arm.n_joints == 7
    assert np.all(np.isinf(arm.lower[[0, 2, 4, 6]])) and np.all(np.isfinite(arm.lower[[1, 3, 5]]))
    robot = UVMS.fixed_base(arm)
    q = np.array([0.3, 0.5, -0.2, 1.0, 0.4, -0.6, 0.9])
    p0, R0 = robot.frame_pose(robot.state(q=q))
    p1, R1 = robot.frame_pose(robot.state(q=q + np.array([2 * np.pi, 0, 2 * np.pi, 0, 0, 0, -2 * np.pi])))
    np.testing.assert_allclose(p0, p1, atol=1e-12)
    np.testing.assert_allclose(R0, R1, atol=1e-12)


def test_locked_fingers_leave_the_arm_joints():
    """Jaco2: 13 URDF joints, 6 of them fingers; locked, nv is 7, and a UVMS has nv 6 + 7."""
    full = Arm.from_urdf(arms.DATA / "j2s7s300.urdf", ee_frame="j2s7s300_end_effector")
    assert full.n_joints == 13
    locked = arms.jaco2_j2s7s300_urdf()
    assert locked.n_joints == 7 and locked.model.nq == 7
    assert UVMS(locked).nv == 13
    assert [locked.model.names[j] for j in range(1, 8)] == [f"j2s7s300_joint_{i}" for i in range(1, 8)]
    # a finger locked at 0.5 rad moves its fingertip but not the tool frame
    bent = Arm.from_urdf(
        arms.DATA / "j2s7s300.urdf",
        ee_frame="j2s7s300_end_effector",
        lock={**dict.fromkeys(JACO2_FINGERS, 0.0), JACO2_FINGERS[0]: 0.5},
    )
    q = np.array(arms.JACO2_URDF_HOME)

    def positions(arm_):
        data = arm_.model.createData()
        pin.framesForwardKinematics(arm_.model, data, q)
        return [
            data.oMf[arm_.model.getFrameId(f)].translation.copy()
            for f in ("j2s7s300_link_finger_tip_1", "ee")
        ]

    (tip_open, ee_open), (tip_bent, ee_bent) = positions(locked), positions(bent)
    np.testing.assert_allclose(ee_open, ee_bent, atol=1e-12)
    assert np.linalg.norm(tip_open - tip_bent) > 0.01


def test_ambiguous_end_effector_names_the_candidate_frames():
    with pytest.raises(TaskqpError) as error:
        Arm.from_urdf(arms.DATA / "j2s7s300.urdf", lock=JACO2_FINGERS)
    message = str(error.value)
    assert "ambiguous" in message
    for frame in ("j2s7s300_end_effector", "j2s7s300_link_finger_tip_1", "j2s7s300_link_finger_tip_3"):
        assert frame in message


def test_unknown_lock_and_ee_frame_are_named():
    with pytest.raises(TaskqpError, match="finger_9"):
        Arm.from_urdf(arms.DATA / "j2s7s300.urdf", lock=["finger_9"])
    with pytest.raises(TaskqpError, match="no_such_frame"):
        Arm.from_urdf(arms.DATA / "gen3_7dof.urdf", ee_frame="no_such_frame")


def test_single_tip_arm_needs_no_ee_frame_and_keeps_geometry():
    """Gen3 has one tip link: it becomes ee; visual and collision shapes stay on the joints."""
    arm = Arm.from_urdf(arms.DATA / "gen3_7dof.urdf")
    assert arm.ee_source == "end_effector_link"
    assert arm.visual_model.ngeoms > 7 and arm.collision_model.ngeoms == arm.visual_model.ngeoms
    assert {g.parentJoint for g in arm.visual_model.geometryObjects} >= set(range(1, 8))


def test_from_model_takes_a_pinocchio_model():
    """A model built in code (here Pinocchio's URDF parser output) gives the same arm."""
    model = pin.buildModelFromUrdf(str(arms.DATA / "oberon7.urdf"))
    arm = Arm.from_model(
        model,
        ee_frame="oberon7_end_effector",
        lock=[
            "oberon7_finger_left_joint",
            "oberon7_finger_tip_left_joint",
            "oberon7_finger_right_joint",
            "oberon7_finger_tip_right_joint",
        ],
    )
    shipped = arms.oberon7_urdf()
    assert arm.n_joints == shipped.n_joints == 6 and model.nv == 10  # the input is not modified
    q = np.array([0.2, -0.3, 0.4, 0.5, -0.6, 2.0])
    a, b = UVMS.fixed_base(arm), UVMS.fixed_base(shipped)
    np.testing.assert_allclose(a.frame_pose(a.state(q=q))[0], b.frame_pose(b.state(q=q))[0], atol=1e-14)
    with pytest.raises(TaskqpError, match="pinocchio.Model"):
        Arm.from_model("not a model")
