"""Property: in 10 s of closed-loop CLIK no set-based task passes its physical threshold,
and it passes its safety threshold by at most SAFETY_TOLERANCE.

Random joint limits around a random start, a random target (often unreachable), and two
spherical obstacles near the straight line to the target, kept away from the end-effector,
the elbow (joint4 frame) and the wrist (joint6 frame) of the Jaco2 (Table 5.1 geometry).
Safety first, as in §4.4.3: joint limits, then obstacle distances, then the end-effector."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import taskqp
import tasks

#: How far past a safety threshold a set-based task may go [rad or m]: discrete time, and the
#: damping of a safety level whose projected Jacobian turns singular when most joints are
#: already held at their limits (seen up to 0.011 over 50+ seeds; 0 past physical thresholds).
SAFETY_TOLERANCE = 0.02
DURATION = 10.0


def _scenario(robot, seed):
    rng = np.random.default_rng(seed)
    state = robot.random_state(rng, joint_range=2.0, position_range=0.5)
    limits = []
    for joint in range(robot.n_joints):
        lower = state.q[joint] - rng.uniform(0.08, 1.5)
        upper = state.q[joint] + rng.uniform(0.08, 1.5)
        limits.append(
            tasks.JointLimit(
                robot, joint, lower, upper, activation_margin=0.05, physical_margin=0.05, gain=1.0
            )
        )
    start = robot.frame_pose(state)[0]
    target = start + rng.normal(size=3) * 0.5
    points = ("ee", "joint4", "joint6")
    distances = []
    for k in range(2):
        for _ in range(100):  # an obstacle near the path, clear of the structure at the start
            centre = start + rng.uniform(0.3, 0.8) * (target - start) + rng.normal(size=3) * 0.1
            radius = rng.uniform(0.03, 0.1)
            if min(np.linalg.norm(robot.frame_pose(state, f)[0] - centre) - radius for f in points) > 0.25:
                break
        else:
            continue
        obstacle = tasks.Obstacle(centre, radius, name=f"obstacle{k}")
        distances += [
            tasks.ObstacleDistance(
                robot, obstacle, f, minimum=0.1, activation_margin=0.05, name=f"{f}_obstacle{k}"
            )
            for f in points
        ]
    hierarchy = taskqp.Hierarchy(
        [limits, distances, tasks.EndEffectorPosition(robot, target)]
        if distances
        else [limits, tasks.EndEffectorPosition(robot, target)]
    )
    return hierarchy, state, limits + distances


def _violations(robot, seed) -> list[str]:
    """Every set-based task that passed its physical threshold, or its safety one by more
    than SAFETY_TOLERANCE, in 10 s of closed loop."""
    hierarchy, state, limits = _scenario(robot, seed)
    log = taskqp.simulate(taskqp.STPIK(hierarchy), state, DURATION)
    found = []
    for task in limits:
        values = log.values[task.name][:, 0]
        past_physical = max(task.thresholds.depth_past_physical(v) for v in values)
        past_safety = max(task.thresholds.depth_past_safety(v) for v in values)
        if past_physical > 0.0:
            found.append(f"{task.name} passed its physical threshold by {past_physical}")
        if past_safety > SAFETY_TOLERANCE:
            found.append(f"{task.name} passed its safety threshold by {past_safety}")
    return found


@settings(
    max_examples=12,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(seed=st.integers(0, 2**31 - 1))
def test_jaco2_limits_hold_under_random_targets(jaco2, seed):
    """Jaco2: random joint limits and targets never drive a joint past its thresholds."""
    assert _violations(jaco2, seed) == []


@settings(
    max_examples=8,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(seed=st.integers(0, 2**31 - 1))
def test_uvms_limits_hold_under_random_targets(uvms, seed):
    """13-DOF UVMS: random joint limits and targets never drive a joint past its thresholds."""
    assert _violations(uvms, seed) == []
