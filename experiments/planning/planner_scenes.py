"""Scenes of the planner experiments: the Jaco2 of Table 5.1, the §5.2 scene and its scripted
perception, and the ready pose the arm starts from.

The arm stands on a table (the plane z = 0, a virtual wall) with its base at the origin; the
end-effector moves about 1 m across its front at table height, as in §5.2 ("an average
distance of start to target point of 100 cm").
"""

from __future__ import annotations

import numpy as np

import robots
from taskqp.planning import (
    Box,
    ObstacleTrack,
    Plane,
    Scene,
    ScriptedPerception,
    Sphere,
    Trajectory,
    Workspace,
)

#: Elbow-up pose facing +x (q1 = -90°): shoulder tilted forward, elbow bent, wrist down.
READY_POSE = np.array([-np.pi / 2, -0.4, 0.0, 2.0, 0.0, 0.6, 0.0])
#: The §5.2 start turns the ready pose 0.85 rad to the right; the goal mirrors it (0.95 m apart).
START_TURN = 0.85
WORKSPACE = Workspace([-0.2, -0.9, 0.02], [0.9, 0.9, 1.0])
TABLE = Plane("table", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])


def jaco2() -> robots.UVMS:
    """The fixed-base Jaco2 7-DOF with spherical wrist (Table 5.1); module-level, so the
    background planner's process can rebuild it."""
    return robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical())


def start_pose(turn: float = START_TURN) -> np.ndarray:
    """The ready pose turned by ``turn`` [rad] about the base axis (negative: to the right)."""
    q = READY_POSE.copy()
    q[0] -= turn
    return q


def end_effector(robot: robots.UVMS, q) -> np.ndarray:
    return robot.frame_pose(robot.state(q=q))[0].copy()


def jaco2_scene(robot: robots.UVMS) -> tuple[np.ndarray, np.ndarray, Scene]:
    """(q_start, goal, base scene) of §5.2: the table and the two obstacles that stay put, one
    on the start-goal line and one above the start."""
    q0 = start_pose()
    start = end_effector(robot, q0)
    goal = np.array([start[0], -start[1], start[2]])
    static = (Sphere("obstacle1", [0.42, 0.0, 0.36], 0.07), Sphere("obstacle2", [0.30, -0.25, 0.62], 0.06))
    return q0, goal, Scene(WORKSPACE, static, (TABLE,))


def moved_onto(
    trajectory: Trajectory,
    name: str,
    fraction: float,
    *,
    radius: float = 0.06,
    offset=(0.3, 0.0, 0.15),
    start_position=None,
    speed: float = 0.1,
    lead: float = 3.0,
    appears_at: float = 0.0,
    earliest: float = 1.0,
) -> ObstacleTrack:
    """An obstacle moved onto the planned end-effector path (the thesis' experiment: obstacles
    "moved in real-time along the manipulator path"): it moves at ``speed`` [m/s] onto r(t*),
    t* = t0 + fraction * duration, and gets there ``lead`` s before the robot would. It starts
    at ``start_position`` (default: ``offset`` [m] from that point, in front of the arm)."""
    t_star = trajectory.t0 + fraction * trajectory.duration
    target = trajectory(t_star)[0]
    begin = (
        target + np.asarray(offset, float) if start_position is None else np.asarray(start_position, float)
    )
    travel = float(np.linalg.norm(target - begin)) / speed
    arrive = max(t_star - lead, appears_at + earliest + travel)
    obstacle = Sphere(name, begin, radius)
    return ObstacleTrack(
        obstacle, ((arrive - travel, tuple(begin)), (arrive, tuple(target))), appears_at=appears_at
    )


def jaco2_perception(robot: robots.UVMS, plan) -> tuple[np.ndarray, np.ndarray, ScriptedPerception]:
    """(q_start, goal, perception) of §5.2, four obstacles: 1 and 2 stay; 3, known from the
    start, and 4, unknown until t = 3 s, are moved onto the path during the motion.

    ``plan(q, goal, scene) -> Trajectory`` is the planner the run will use (same seed): the
    tracks aim at the trajectory it plans on the scene perceived at t = 0, so the obstacles
    do land on the current path.
    """
    q0, goal, base = jaco2_scene(robot)
    first = plan(q0, goal, base)
    third = moved_onto(first, "obstacle3", 0.35)
    fourth = moved_onto(first, "obstacle4", 0.65, appears_at=3.0)
    known = Scene(base.workspace, base.obstacles + (third.obstacle,), base.walls)
    initial = plan(q0, goal, known)
    tracks = (
        moved_onto(initial, "obstacle3", 0.35, start_position=third.obstacle.centre),
        moved_onto(initial, "obstacle4", 0.65, start_position=fourth.obstacle.centre, appears_at=3.0),
    )
    return q0, goal, ScriptedPerception(base, tracks)


def bowl(name: str, centre, opening, *, radius: float = 0.12, ball: float = 0.05) -> tuple[Sphere, ...]:
    """A concave obstacle: a closed cap of spheres (radius ``ball``) on a sphere of ``radius``
    about ``centre``, open towards ``opening`` (a direction): a trap for a local planner whose
    target lies behind it."""
    axis = -np.asarray(opening, float) / np.linalg.norm(opening)
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    centres = [np.asarray(centre, float) + radius * axis]
    for theta, count in ((np.radians(35), 6), (np.radians(70), 8)):
        for phi in np.linspace(0.0, 2 * np.pi, count, endpoint=False):
            centres.append(
                np.asarray(centre, float)
                + radius * (np.cos(theta) * axis + np.sin(theta) * (np.cos(phi) * e1 + np.sin(phi) * e2))
            )
    return tuple(Sphere(f"{name}_{k}", c, ball) for k, c in enumerate(centres))


def trap_problem(robot: robots.UVMS) -> tuple[np.ndarray, np.ndarray, Scene]:
    """(q_start, goal, scene): a bowl between start and goal, open towards the start."""
    q0 = start_pose(0.75)
    start = end_effector(robot, q0)
    goal = end_effector(robot, start_pose(-0.75))
    centre = start + 0.5 * (goal - start)
    return q0, goal, Scene(WORKSPACE, bowl("bowl", centre, start - goal), (TABLE,))


def _watched(robot: robots.UVMS, q) -> np.ndarray:
    state = robot.state(q=q)
    return np.array([robot.frame_pose(state, f)[0] for f in ("ee", "joint6", "joint4", "joint2")])


def random_problem(robot: robots.UVMS, rng: np.random.Generator, *, trap_probability: float = 0.3):
    """A campaign scene: (q_start, goal, scene, has_trap). Start and goal are end-effector
    positions of perturbed ready poses 0.7-1.2 m apart; 2-5 spheres and boxes, most of them
    near the start-goal segment, and with ``trap_probability`` a bowl across it. Obstacles
    keep clear of the start and goal configurations."""

    def pose() -> np.ndarray:
        q = READY_POSE + np.array(
            [
                rng.uniform(-1.1, 1.1),
                rng.normal(0, 0.15),
                0.0,
                rng.normal(0, 0.2),
                0.0,
                rng.normal(0, 0.2),
                0.0,
            ]
        )
        return np.clip(q, robot.arm.lower + 0.2, robot.arm.upper - 0.2)

    while True:
        q0, q_goal = pose(), pose()
        start, goal = end_effector(robot, q0), end_effector(robot, q_goal)
        if 0.7 <= np.linalg.norm(goal - start) <= 1.2 and min(start[2], goal[2]) > 0.15:
            break
    keep_clear = np.vstack((_watched(robot, q0), _watched(robot, q_goal)))
    obstacles: list = []
    has_trap = rng.random() < trap_probability
    if has_trap:
        obstacles += bowl("bowl", start + rng.uniform(0.5, 0.65) * (goal - start), start - goal)
    for k in range(int(rng.integers(2, 6))):
        for _ in range(50):
            if rng.random() < 0.75:
                centre = start + rng.uniform(0.25, 0.75) * (goal - start) + rng.normal(0, 0.08, 3)
            else:
                centre = rng.uniform([0.0, -0.7, 0.1], [0.8, 0.7, 0.8])
            shape = (
                Sphere(f"obstacle{k}", centre, rng.uniform(0.04, 0.08))
                if rng.random() < 0.6
                else Box(f"obstacle{k}", centre, rng.uniform(0.03, 0.07, 3))
            )
            clear = shape.clearance(keep_clear).min() > 0.2 and centre[2] > 0.05
            if clear and all(np.linalg.norm(shape.centre - o.centre) > 0.15 for o in obstacles):
                obstacles.append(shape)
                break
    return q0, goal, Scene(WORKSPACE, tuple(obstacles), (TABLE,)), has_trap
