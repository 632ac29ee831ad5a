"""Seeded random scenes for the solver comparison (``taskqp run compare-solvers``).

Scene i (seeded by (seed, i)) is on the fixed-base arm (even i) or the arm on its vehicle (odd
i); the arm is the thesis' DH Jaco2 by default, or any shipped URDF arm (``arm=``, robots.arms.
SHIPPED_URDF_ARMS):

- random joint limits: each joint's safety thresholds 0.05..1 rad inside its physical limits
  (the arm's, or +-175 deg for the continuous joints; at most a quarter of the joint's range),
  activation 0.1 rad further in;
- a start inside the safety thresholds or, in START_OUTSIDE_FRACTION of the scenes, with one
  joint between its safety and physical thresholds;
- a target: reachable (the end-effector pose at a random configuration within the limits, for
  the UVMS with the vehicle moved and level) or unreachable (the Jaco2: 1.4-1.8 m from its
  base, beyond its reach; another arm: that range scaled by its reach over the Jaco2's; the
  UVMS: below the seabed, which its minimum-altitude task forbids);
- 0-2 spherical obstacles near the straight end-effector path, watched by the end-effector
  and the wrist (ObstacleDistance, clearance CLEARANCE).

Hierarchy: [joint limits (+ vehicle minimum altitude)], [obstacle distances], end-effector
pose, (vehicle attitude).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import robots
import tasks
from robots.rotations import rotation_to_quaternion
from taskqp import Hierarchy

CONTINUOUS_JOINT_LIMIT = np.deg2rad(175.0)
ACTIVATION_MARGIN = 0.1  # [rad]
SAFETY_MARGIN_RANGE = (0.05, 1.0)  # safety thresholds this far inside the physical ones [rad]
START_OUTSIDE_FRACTION = 0.25
UNREACHABLE_FRACTION = 0.3
CLEARANCE = 0.05  # obstacle safety distance [m]
OBSTACLE_ACTIVATION_MARGIN = 0.05  # [m]
OBSTACLE_RADIUS_RANGE = (0.04, 0.1)  # [m]
JACO2_UNREACHABLE_RANGE = (1.4, 1.8)  # distance of an unreachable target from the base [m]
VEHICLE_DEPTH = 5.0  # start depth of the UVMS [m], NED
ALTITUDE_RANGE = (1.6, 2.2)  # start altitude of the UVMS above the flat seabed [m]
MINIMUM_ALTITUDE = 1.0  # [m]
EE_GAIN = 2.0  # CLIK gain of the end-effector pose task [1/s]
WATCHED_FRAMES = ("ee", "joint6")  # robot points kept clear of the obstacles (end-effector, wrist)
DEFAULT_ARM = "jaco2_dh"  # the thesis' Table 5.1 arm; else a key of robots.arms.SHIPPED_URDF_ARMS


@dataclass(frozen=True)
class Scene:
    """Everything a scene is, as plain numbers (so it pickles to worker processes and JSON)."""

    index: int
    robot: str  # "jaco2" or "uvms"
    q0: tuple[float, ...]
    position0: tuple[float, ...]
    rpy0: tuple[float, ...]
    physical: tuple[tuple[float, float], ...]
    safety: tuple[tuple[float, float], ...]
    target_position: tuple[float, ...]
    target_quaternion: tuple[float, ...]
    reachable: bool
    start_outside: bool
    obstacles: tuple[tuple[tuple[float, float, float], float], ...]
    seabed_depth: float | None
    arm: str = DEFAULT_ARM

    def describe(self) -> dict:
        return {
            "index": self.index,
            "robot": self.robot,
            "arm": self.arm,
            "reachable": self.reachable,
            "start_outside": self.start_outside,
            "obstacles": len(self.obstacles),
        }


def make_arm(name: str = DEFAULT_ARM) -> robots.Arm:
    """The scenes' arm: "jaco2_dh" (thesis Table 5.1) or a shipped URDF arm's short name."""
    return robots.arms.jaco2_7dof_spherical() if name == DEFAULT_ARM else robots.arms.shipped_arm(name)


def _reach(arm: robots.Arm) -> float:
    """Sum of the link lengths after the first joint [m] (an upper bound of the reach)."""
    model = arm.model
    lengths = [np.linalg.norm(model.jointPlacements[j].translation) for j in range(2, model.njoints)]
    return float(sum(lengths) + np.linalg.norm(model.frames[model.getFrameId("ee")].placement.translation))


def make_robot(kind: str, arm: str = DEFAULT_ARM) -> robots.UVMS:
    """The fixed-base arm (kind "jaco2", the name kept for the default arm) or the arm on its vehicle."""
    arm = make_arm(arm)
    if kind == "jaco2":
        return robots.UVMS.fixed_base(arm)
    return robots.UVMS(arm, mount=robots.mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0]))


def _limits(robot: robots.UVMS, rng: np.random.Generator):
    physical, safety = [], []
    for lo, hi in zip(robot.arm.lower, robot.arm.upper):
        lo = lo if np.isfinite(lo) else -CONTINUOUS_JOINT_LIMIT
        hi = hi if np.isfinite(hi) else CONTINUOUS_JOINT_LIMIT
        m_lo, m_hi = np.minimum(rng.uniform(*SAFETY_MARGIN_RANGE, size=2), 0.25 * (hi - lo))
        physical.append((float(lo), float(hi)))
        safety.append((float(lo + m_lo), float(hi - m_hi)))
    return tuple(physical), tuple(safety)


def _inside(safety, rng: np.random.Generator) -> np.ndarray:
    lows = np.array([lo for lo, _ in safety]) + ACTIVATION_MARGIN
    highs = np.array([hi for _, hi in safety]) - ACTIVATION_MARGIN
    return rng.uniform(lows, np.maximum(highs, lows))


def make_scene(index: int, seed: int, arm: str = DEFAULT_ARM) -> Scene:
    """Scene ``index`` of the campaign seeded by ``seed`` (module docstring), on ``arm``."""
    rng = np.random.default_rng([seed, index])
    kind = "jaco2" if index % 2 == 0 else "uvms"
    robot = make_robot(kind, arm)
    physical, safety = _limits(robot, rng)
    q0 = _inside(safety, rng)
    start_outside = bool(rng.random() < START_OUTSIDE_FRACTION)
    if start_outside:
        j = int(rng.integers(robot.n_joints))
        gap = safety[j][1] - physical[j][1]  # negative: the physical limit lies beyond the safety one
        q0[j] = safety[j][1] + rng.uniform(0.2, 0.8) * -gap
    position0 = (0.0, 0.0, VEHICLE_DEPTH) if kind == "uvms" else (0.0, 0.0, 0.0)
    rpy0 = (
        (float(rng.uniform(-0.15, 0.15)), float(rng.uniform(-0.15, 0.15)), float(rng.uniform(-np.pi, np.pi)))
        if kind == "uvms"
        else (0.0, 0.0, 0.0)
    )
    seabed = VEHICLE_DEPTH + float(rng.uniform(*ALTITUDE_RANGE)) if kind == "uvms" else None
    start = _state(robot, q0, position0, rpy0)

    reachable = bool(rng.random() >= UNREACHABLE_FRACTION)
    q_target = _inside(safety, rng)
    if kind == "uvms":
        shift = rng.uniform(-0.5, 0.5, 3)
        shift[2] = min(shift[2], seabed - MINIMUM_ALTITUDE - ACTIVATION_MARGIN - VEHICLE_DEPTH)
        target_state = _state(robot, q_target, np.array(position0) + shift, (0.0, 0.0, rpy0[2]))
    else:
        target_state = _state(robot, q_target, position0, rpy0)
    p_target, R_target = robot.frame_pose(target_state)
    if not reachable and kind == "jaco2":
        direction = rng.normal(size=3)
        scale = 1.0 if arm == DEFAULT_ARM else _reach(robot.arm) / _reach(make_arm())
        p_target = direction / np.linalg.norm(direction) * rng.uniform(*JACO2_UNREACHABLE_RANGE) * scale
    elif not reachable:
        p_target = np.array([p_target[0], p_target[1], seabed + rng.uniform(0.6, 1.0)])

    obstacles = _obstacles(robot.frame_pose(start)[0], p_target, rng)
    return Scene(
        index=index,
        robot=kind,
        q0=tuple(map(float, q0)),
        position0=tuple(map(float, position0)),
        rpy0=rpy0,
        physical=physical,
        safety=safety,
        target_position=tuple(map(float, p_target)),
        target_quaternion=tuple(map(float, rotation_to_quaternion(R_target))),
        reachable=reachable,
        start_outside=start_outside,
        obstacles=obstacles,
        seabed_depth=seabed,
        arm=arm,
    )


def _obstacles(p_start: np.ndarray, p_target: np.ndarray, rng: np.random.Generator):
    """0-2 spheres near the segment start -> target, clear of both ends by more than the clearance."""
    found = []
    for _ in range(int(rng.integers(0, 3))):
        radius = float(rng.uniform(*OBSTACLE_RADIUS_RANGE))
        centre = p_start + rng.uniform(0.3, 0.7) * (p_target - p_start) + rng.normal(size=3) * 0.05
        margin = radius + CLEARANCE + OBSTACLE_ACTIVATION_MARGIN + 0.02
        if np.linalg.norm(centre - p_start) > margin and np.linalg.norm(centre - p_target) > margin:
            found.append((tuple(map(float, centre)), radius))
    return tuple(found)


def _state(robot: robots.UVMS, q, position, rpy):
    if robot.floating:
        return robot.state(position=position, rpy=rpy, q=q)
    return robot.state(q=q)


def start_state(scene: Scene, robot: robots.UVMS):
    return _state(robot, scene.q0, scene.position0, scene.rpy0)


def joint_limit_tasks(scene: Scene, robot: robots.UVMS) -> list:
    """The scene's joint limits (safety and physical thresholds), plus the vehicle's minimum altitude."""
    limits: list = [
        tasks.JointLimit(
            robot,
            j,
            s_lo,
            s_hi,
            activation_margin=ACTIVATION_MARGIN,
            lower_physical=p_lo,
            upper_physical=p_hi,
        )
        for j, ((p_lo, p_hi), (s_lo, s_hi)) in enumerate(zip(scene.physical, scene.safety))
    ]
    if robot.floating:
        limits.append(tasks.MinimumAltitude(robot, tasks.FlatSeabed(scene.seabed_depth), MINIMUM_ALTITUDE))
    return limits


def obstacle_tasks(scene: Scene, robot: robots.UVMS) -> list:
    """Distances of the watched frames from each of the scene's obstacles."""
    distances = []
    for k, (centre, radius) in enumerate(scene.obstacles):
        obstacle = tasks.Obstacle(centre, radius, name=f"obstacle{k}")
        for frame in WATCHED_FRAMES:
            distances.append(
                tasks.ObstacleDistance(
                    robot, obstacle, frame, minimum=CLEARANCE, activation_margin=OBSTACLE_ACTIVATION_MARGIN
                )
            )
    return distances


def build_hierarchy(scene: Scene, robot: robots.UVMS) -> Hierarchy:
    """The scene's hierarchy (module docstring), fresh tasks on ``robot``."""
    levels: list = [joint_limit_tasks(scene, robot)]
    distances = obstacle_tasks(scene, robot)
    if distances:
        levels.append(distances)
    levels.append(
        tasks.EndEffectorPose(
            robot, (np.array(scene.target_position), np.array(scene.target_quaternion)), gain=EE_GAIN
        )
    )
    if robot.floating:
        levels.append(tasks.VehicleAttitude(robot))
    return Hierarchy(levels)


class SlerpOrientation:
    """R(t) = exp(s(t) theta a) R_0 from R_0 to R_1 (theta a = log(R_1 R_0^T), inertial axes) with
    the trapezoidal s(t) over ``duration`` [s]: ``(quaternion [w, x, y, z], omega [rad/s])``."""

    def __init__(self, R0: np.ndarray, R1: np.ndarray, duration: float) -> None:
        import pinocchio as pin

        self._exp3 = pin.exp3
        self.R0 = np.array(R0, dtype=float)
        self.rotation = pin.log3(np.asarray(R1, dtype=float) @ self.R0.T)
        self.duration = float(duration)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        from taskqp.trajectories import trapezoidal

        s, sdot = trapezoidal(t, self.duration)
        return rotation_to_quaternion(self._exp3(s * self.rotation) @ self.R0), sdot * self.rotation


def tracking_reference(scene: Scene, robot: robots.UVMS, move_duration: float):
    """The tracking protocol's reference: from the start pose of the end-effector to the scene's
    target along a straight line with a trapezoidal profile and a slerp of the orientation over
    ``move_duration`` [s], then held (taskqp.trajectories.Segment / PoseTrajectory).

    Args:
        scene: the scene.
        robot: its robot.
        move_duration: the time of the motion [s] (> 0).

    Returns:
        A callable t -> ([p, quaternion], [p_dot, omega]) for EndEffectorPose.set_target.
    """
    from robots.rotations import quaternion_to_rotation
    from taskqp.trajectories import PoseTrajectory, Segment

    p0, R0 = robot.frame_pose(start_state(scene, robot))
    R1 = quaternion_to_rotation(np.array(scene.target_quaternion))
    return PoseTrajectory(
        Segment(p0, np.array(scene.target_position), move_duration),
        SlerpOrientation(R0, R1, move_duration),
    )


def protocol_hierarchy(scene: Scene, robot: robots.UVMS, protocol: str, move_duration: float) -> Hierarchy:
    """The scene's hierarchy under a compare-solvers protocol: "reach" (the target held) or
    "tracking" (the end-effector target is :func:`tracking_reference`).

    Args:
        scene: the scene.
        robot: its robot.
        protocol: "reach" or "tracking".
        move_duration: the tracking motion's duration [s] (read for "tracking" only).

    Returns:
        A fresh hierarchy.
    """
    hierarchy = build_hierarchy(scene, robot)
    if protocol == "tracking":
        hierarchy.task("ee_pose").set_target(tracking_reference(scene, robot, move_duration))
    return hierarchy


__all__ = [
    "Scene",
    "SlerpOrientation",
    "build_hierarchy",
    "joint_limit_tasks",
    "make_robot",
    "make_scene",
    "obstacle_tasks",
    "protocol_hierarchy",
    "start_state",
    "tracking_reference",
]
