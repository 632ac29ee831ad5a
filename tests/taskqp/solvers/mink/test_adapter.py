"""MinkIK: mink's weighted QP behind STPIK's interface (used by compare-solvers)."""

import numpy as np
import pytest

import taskqp
import tasks
from taskqp import Hierarchy
from taskqp.solvers.mink.adapter import MinkIK

NOMINAL_Q = [0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0]


def test_small_position_error_gives_the_clik_rate_on_the_uvms(uvms):
    """A 1 mm offset, same orientation: J zeta = K (p_d - p) to first order (checks the free-joint
    velocity conversion world -> body)."""
    state = uvms.state(position=[0.3, -0.2, 5.0], rpy=[0.1, -0.05, 0.7], q=NOMINAL_Q)
    p, R = uvms.frame_pose(state)
    offset = np.array([1e-3, -5e-4, 2e-4])
    pose = tasks.EndEffectorPose(uvms, (p + offset, R), gain=2.0)
    report = MinkIK(Hierarchy([pose])).solve(state)
    J = uvms.frame_jacobian(state)
    np.testing.assert_allclose(J @ report.zeta, np.r_[2.0 * offset, np.zeros(3)], atol=1e-6)


def test_runs_in_simulate_and_keeps_joint_limits(jaco2):
    """taskqp.simulate runs it unchanged; a joint limit the target pulls against holds."""
    state = jaco2.state(q=NOMINAL_Q)
    q = np.array(NOMINAL_Q)
    q[3] = 2.2
    limit = tasks.JointLimit(jaco2, 3, None, 1.7)
    pose = tasks.EndEffectorPose(jaco2, jaco2.frame_pose(jaco2.state(q=q)))
    log = taskqp.simulate(MinkIK(Hierarchy([limit, pose])), state, 0.5)
    assert log.values["joint_limit_3"].max() <= 1.7 + 1e-9
    assert log.errors["ee_pose"][-1] < log.errors["ee_pose"][0]


def test_unmapped_task_raises_naming_it(jaco2):
    """A task mink has no counterpart for raises TaskqpError naming the task and what is mapped."""
    wall = tasks.VirtualWall(jaco2, [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0])
    with pytest.raises(taskqp.TaskqpError, match="cannot map task .* it maps EndEffectorPose"):
        MinkIK(Hierarchy([tasks.EndEffectorPose(jaco2, jaco2.frame_pose(jaco2.state())), wall]))
