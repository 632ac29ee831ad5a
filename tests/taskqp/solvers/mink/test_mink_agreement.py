"""The outside check: a single-level end-effector pose with configuration limits gives the same
step in taskqp's HQP and in mink.solve_ik, the arm going to MuJoCo as an MJCF from its DH table."""

import mink
import numpy as np
import pinocchio as pin
import pytest

import tasks
from taskqp import HQP, Hierarchy
from taskqp.solvers.mink.mujoco_model import qpos_of, robot_model
from tasks import EqualityTask

#: The issue's bar for the two steps.
STEP_TOL = 1e-6
#: Kinematics of the generated MJCF against Pinocchio's model (machine precision, with margin).
KINEMATICS_TOL = 1e-12
DT = 0.01
ALPHA = 0.5  # mink's task gain: the fraction of the error removed in one step
DAMPING = 1e-10  # mink's Tikhonov term = HQP's regularisation (same units, see _MinkFramePose)


class _MinkFramePose(EqualityTask):
    """mink's FrameTask error on taskqp's kinematics: e = log(T_bt) = -log(T_tb), de/dzeta =
    -Jlog6(T_tb) J_b (J_b the body-frame Jacobian). mink minimises ||J dq + alpha e||^2 with
    dq = zeta dt; as a CLIK task with target 0 and gain alpha/dt it is the same objective / dt^2."""

    def __init__(self, robot, target: pin.SE3, alpha: float, dt: float):
        self.target = target
        super().__init__(robot, 6, "mink_pose", np.zeros(6), alpha / dt)

    def _T_tb(self, state) -> pin.SE3:
        p, R = self.robot.frame_pose(state)
        return self.target.actInv(pin.SE3(R, p))

    def value(self, state):
        return -pin.log6(self._T_tb(state)).vector

    def jacobian(self, state):
        R = self.robot.frame_pose(state)[1]
        J_body = np.vstack(
            (R.T @ self.robot.frame_jacobian(state)[:3], R.T @ self.robot.frame_jacobian(state)[3:])
        )
        return -pin.Jlog6(self._T_tb(state)) @ J_body


@pytest.fixture(scope="module")
def mujoco_jaco2(jaco2):
    return robot_model(jaco2)


def test_mjcf_from_the_dh_table_has_the_same_kinematics(jaco2, mujoco_jaco2):
    """The MjSpec-built model's end-effector site and Jacobian equal Pinocchio's at random states."""
    configuration = mink.Configuration(mujoco_jaco2)
    rng = np.random.default_rng(0)
    for _ in range(10):
        state = jaco2.random_state(rng)
        configuration.update(qpos_of(jaco2, state))
        p, R = jaco2.frame_pose(state)
        T = configuration.get_transform_frame_to_world("ee", "site")
        np.testing.assert_allclose(T.translation(), p, atol=KINEMATICS_TOL)
        np.testing.assert_allclose(T.rotation().as_matrix(), R, atol=KINEMATICS_TOL)
        J_body = configuration.get_frame_jacobian("ee", "site")
        J = jaco2.frame_jacobian(state)
        np.testing.assert_allclose(J_body, np.vstack((R.T @ J[:3], R.T @ J[3:])), atol=KINEMATICS_TOL)


@pytest.mark.parametrize("seed", range(5))
def test_hqp_step_equals_mink_step(jaco2, mujoco_jaco2, seed):
    """Pose task + joint limits (some binding) + velocity limits: HQP's zeta equals mink's v."""
    rng = np.random.default_rng(seed)
    q = np.array([0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0]) + rng.uniform(-0.3, 0.3, 7)
    state = jaco2.state(q=q)
    # limits just beyond the start on joints 2, 4, 6 (the arm's limited joints), so the step hits them
    ranges = [
        None if not np.isfinite(lo) else (q[j] - 0.004, q[j] + 0.004) for j, lo in enumerate(jaco2.arm.lower)
    ]
    model = robot_model(jaco2, joint_ranges=ranges)
    p, R = jaco2.frame_pose(state)
    target = pin.SE3(R @ pin.exp3(rng.normal(size=3) * 0.3), p + rng.normal(size=3) * 0.1)

    configuration = mink.Configuration(model, qpos_of(jaco2, state))
    frame_task = mink.FrameTask("ee", "site", position_cost=1.0, orientation_cost=1.0, gain=ALPHA)
    frame_task.set_target(mink.SE3.from_matrix(target.homogeneous))
    names = [f"joint{j + 1}" for j in range(7)]
    limits = [
        mink.ConfigurationLimit(model, gain=1.0),
        mink.VelocityLimit(model, dict(zip(names, jaco2.arm.velocity_limits))),
    ]
    v_mink = mink.solve_ik(configuration, [frame_task], DT, "daqp", damping=DAMPING, limits=limits)

    joint_limits = [
        tasks.JointLimit(jaco2, j, lo, hi, activation_margin=0.001)
        for j, r in enumerate(ranges)
        if r is not None
        for lo, hi in [r]
    ]
    hierarchy = Hierarchy([joint_limits, _MinkFramePose(jaco2, target, ALPHA, DT)])
    report = HQP(hierarchy, dt=DT, regularization=DAMPING).solve(state)
    assert report.branch  # some limit binds, so the test exercises the constraints
    np.testing.assert_allclose(report.zeta, v_mink, atol=STEP_TOL)
