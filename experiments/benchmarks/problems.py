"""The solver benchmark problems of ``taskqp bench hqp``.

(a), (b): the STPIK bench problems exactly as ``taskqp bench stpik`` builds them
(experiments.benchmarks.stpik: (a) the fixed-base Jaco2, 7 joint limits + end-effector pose; (b)
the 13-DOF UVMS, 7 joint limits + end-effector pose + vehicle attitude; limits inactive, as in
normal operation).

(a'), (b'): the same hierarchies' structure with a joint limit at work: a sequence of states
along a closed-loop run (STPIK, 10 ms steps) towards a target that drives the elbow (joint 4)
into its limit, so consecutive calls see consecutive control steps (what a warm start sees in
a control loop) and the limit is active on the run. A bench cycles through the states, so no
call hits a cache.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import robots
import tasks
from taskqp import STPIK, Hierarchy
from taskqp.solvers.base import DEFAULT_DT

#: Joint limits [rad] given to the Jaco2's continuous joints (1, 3, 5, 7) so that every joint
#: has a set-based limit task, as in the problems' names.
CONTINUOUS_JOINT_LIMIT = np.deg2rad(175.0)
#: Safety thresholds sit this far inside the physical limits, activation thresholds this much
#: further in [rad].
SAFETY_MARGIN = 0.05
ACTIVATION_MARGIN = 0.1
#: Nominal arm configuration [rad]; joint 4 starts just past its activation threshold.
START_Q = (0.0, 0.8, 0.0, 2.5, 0.0, 0.8, 0.0)
#: The target is the end-effector pose with joint 4 at this angle [rad] (past its limit).
TARGET_JOINT_4 = 2.75
STEPS = 64


@dataclass(frozen=True)
class BenchProblem:
    """A hierarchy on its robot and the states a bench calls ``solve`` on, in order."""

    name: str
    robot: robots.UVMS
    hierarchy: Hierarchy
    states: tuple

    def cycling(self, solver):
        """A zero-argument callable solving at the next state each call (wrapping around)."""
        states, count = self.states, [0]

        def step():
            state = states[count[0] % len(states)]
            count[0] += 1
            return solver.solve(state)

        return step


def seven_joint_limits(robot: robots.UVMS) -> list[tasks.JointLimit]:
    """One JointLimit per arm joint: the arm's limits, or +-CONTINUOUS_JOINT_LIMIT where it has none."""
    limits = []
    for j, (lo, hi) in enumerate(zip(robot.arm.lower, robot.arm.upper)):
        lo = lo if np.isfinite(lo) else -CONTINUOUS_JOINT_LIMIT
        hi = hi if np.isfinite(hi) else CONTINUOUS_JOINT_LIMIT
        limits.append(
            tasks.JointLimit(
                robot,
                j,
                lo + SAFETY_MARGIN,
                hi - SAFETY_MARGIN,
                activation_margin=ACTIVATION_MARGIN,
                physical_margin=SAFETY_MARGIN,
            )
        )
    return limits


def _target(robot: robots.UVMS, start) -> tuple[np.ndarray, np.ndarray]:
    q = np.array(START_Q)
    q[3] = TARGET_JOINT_4
    if robot.floating:
        return robot.frame_pose(robot.state(position=start.position, quaternion=start.quaternion, q=q))
    return robot.frame_pose(robot.state(q=q))


def _run(hierarchy: Hierarchy, state, steps: int) -> tuple:
    solver = STPIK(hierarchy)
    states = [state]
    for _ in range(steps - 1):
        state = hierarchy.robot.integrate(state, solver.solve(state).zeta, DEFAULT_DT)
        states.append(state)
    return tuple(states)


def stpik_problems() -> list[BenchProblem]:
    """(a) and (b) of ``taskqp bench stpik``."""
    from experiments.benchmarks.stpik import problem_a, problem_b

    problems = []
    for name, (hierarchy, states) in (
        ("(a) Jaco2 7 limits + EE pose", problem_a()),
        ("(b) UVMS 7 limits + EE pose + attitude", problem_b()),
    ):
        problems.append(BenchProblem(name, hierarchy.robot, hierarchy, tuple(states)))
    return problems


def jaco2_problem(steps: int = STEPS) -> BenchProblem:
    """(a') fixed-base Jaco2: 7 joint limits (joint 4's at work), then the end-effector pose."""
    robot = robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical())
    start = robot.state(q=START_Q)
    hierarchy = Hierarchy([seven_joint_limits(robot), tasks.EndEffectorPose(robot, _target(robot, start))])
    return BenchProblem("(a') Jaco2, joint 4 at its limit", robot, hierarchy, _run(hierarchy, start, steps))


def uvms_problem(steps: int = STEPS) -> BenchProblem:
    """(b') 13-DOF UVMS: 7 joint limits (joint 4's at work), end-effector pose, vehicle attitude."""
    robot = robots.UVMS(
        robots.arms.jaco2_7dof_spherical(), mount=robots.mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0])
    )
    start = robot.state(position=[0.0, 0.0, 5.0], rpy=[0.1, -0.05, 0.3], q=START_Q)
    hierarchy = Hierarchy(
        [
            seven_joint_limits(robot),
            tasks.EndEffectorPose(robot, _target(robot, start)),
            tasks.VehicleAttitude(robot),
        ]
    )
    return BenchProblem("(b') UVMS, joint 4 at its limit", robot, hierarchy, _run(hierarchy, start, steps))


def bench_problems(steps: int = STEPS) -> list[BenchProblem]:
    """(a), (b), (a'), (b')."""
    return stpik_problems() + [jaco2_problem(steps), uvms_problem(steps)]


__all__ = [
    "BenchProblem",
    "bench_problems",
    "jaco2_problem",
    "seven_joint_limits",
    "stpik_problems",
    "uvms_problem",
]
