"""PinkIK: pink's QP on the project's Pinocchio model behind STPIK's interface, checked against
mink (an independent model: MuJoCo's) on the same single-level problem."""

import numpy as np
import pinocchio as pin
import pytest

import taskqp
import tasks
from robots import UVMS, arms, bluerov2_heavy, mount_from
from taskqp import Hierarchy
from taskqp.solvers.mink.adapter import MinkIK
from taskqp.solvers.pink import PinkIK

MOUNT = mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0])


@pytest.mark.parametrize("arm_name", ["oberon7", "gen3"])
def test_pink_step_equals_mink_step_on_an_unconstrained_pose_task(arm_name):
    """One pose task on a URDF arm carried by a BlueROV2 Heavy, no binding limit: both QPs give
    the same zeta (1e-6) at random states and targets; and the step reduces the error as CLIK does."""
    robot = UVMS(arms.shipped_arm(arm_name), vehicle=bluerov2_heavy(), mount=MOUNT)
    rng = np.random.default_rng(3)
    for _ in range(3):
        state = robot.random_state(rng, joint_range=1.0)
        p, R = robot.frame_pose(state)
        target = (p + rng.normal(size=3) * 0.02, R @ pin.exp3(rng.normal(size=3) * 0.02))
        hierarchy = Hierarchy([tasks.EndEffectorPose(robot, target, gain=1.0)])
        zeta_pink = PinkIK(hierarchy).solve(state).zeta
        zeta_mink = MinkIK(hierarchy).solve(state).zeta
        np.testing.assert_allclose(zeta_pink, zeta_mink, atol=1e-6)
        J = robot.frame_jacobian(state)
        assert np.linalg.norm(J[:3] @ zeta_pink - (target[0] - p)) < 0.2 * np.linalg.norm(target[0] - p)


def test_runs_in_simulate_and_keeps_a_joint_limit(jaco2):
    q = np.array([0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    goal = q.copy()
    goal[3] = 2.2
    limit = tasks.JointLimit(jaco2, 3, None, 1.7)
    pose = tasks.EndEffectorPose(jaco2, jaco2.frame_pose(jaco2.state(q=goal)))
    log = taskqp.simulate(PinkIK(Hierarchy([limit, pose])), jaco2.state(q=q), 0.5)
    assert log.values["joint_limit_3"].max() <= 1.7 + 1e-9
    assert log.errors["ee_pose"][-1] < log.errors["ee_pose"][0]


def test_unmapped_task_raises_naming_it(jaco2):
    """A task pink has no counterpart for raises TaskqpError naming the task and what is mapped."""
    wall = tasks.VirtualWall(jaco2, [0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0])
    with pytest.raises(taskqp.TaskqpError, match="cannot map task .* it maps EndEffectorPose"):
        PinkIK(Hierarchy([tasks.EndEffectorPose(jaco2, jaco2.frame_pose(jaco2.state())), wall]))


def test_obstacle_and_altitude_limits_hold_in_closed_loop(uvms):
    """A target behind an obstacle and below the minimum altitude: the end-effector stops at its
    safety distance (the limit is linearised: within 1 mm) and the vehicle keeps its altitude."""
    state = uvms.state(position=[0.0, 0.0, 5.0], q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    p = uvms.frame_pose(state)[0]
    rock = tasks.Obstacle(p + [0.25, 0.0, 0.0], radius=0.05, name="rock")
    safety = [
        tasks.ObstacleDistance(uvms, rock, "ee", minimum=0.1),
        tasks.MinimumAltitude(uvms, tasks.FlatSeabed(6.6), 1.5),
    ]
    goal = tasks.EndEffectorPosition(uvms, p + [0.4, 0.0, 0.8], gain=1.0)
    log = taskqp.simulate(PinkIK(Hierarchy([safety, goal])), state, 3.0)
    assert log.values["ee_rock_distance"][1:].min() >= 0.1 - 1e-3
    assert log.values["vehicle_minimum_altitude"][1:].min() >= 1.5 - 1e-3
    assert log.active["ee_rock_distance"].any() and log.active["vehicle_minimum_altitude"].any()
