"""The task list of thesis §5.2 as a configurable suite, and the hierarchy built from it: joint
limits, obstacle distances, virtual walls, self-hits, then the end-effector tracking r(t), the
same in the IK-check and the local loop; the Jaco2's watched points (docs/planning.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots import UVMS
from taskqp.errors import TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.planning.scene import Scene, SceneView
from tasks import EndEffectorPosition, ObstacleDistance, SelfHit, joint_limits
from tasks.points import PointKinematics, RobotPoint
from tasks.shapes import Box, Sphere

JACO2_POINTS = (
    RobotPoint("ee", "ee"),
    RobotPoint("wrist", "joint6"),
    RobotPoint("elbow", "joint4"),
    RobotPoint("joint2", "joint2"),
    RobotPoint("joint3", "joint3", (0.0, 0.0, -0.205)),
)


@dataclass(frozen=True)
class Limits:
    """Thresholds of one family of distance tasks [m]: safety, activation margin beyond it,
    physical (contact) threshold, and the gain K of the activated task."""

    safety: float
    activation_margin: float
    physical: float
    gain: float = 1.0

    def options(self) -> dict:
        """Keyword arguments of the distance tasks (:class:`tasks.ObstacleDistance`, ...).

        Returns:
            ``minimum``, ``activation_margin``, ``physical`` [m] and ``gain`` [1/s].
        """
        return {
            "minimum": self.safety,
            "activation_margin": self.activation_margin,
            "physical": self.physical,
            "gain": self.gain,
        }


@dataclass(frozen=True)
class TaskSuite:
    """Which tasks of §5.2 the hierarchy holds and their thresholds.

    ``obstacle_points`` / ``wall_points``: watched points that get one task per obstacle / wall
    (empty: no such tasks); ``self_hits``: pairs of watched points; ``joint_limits``: one task
    per bounded joint, safety ``joint_margin`` [rad] inside the mechanical limit.
    """

    points: tuple[RobotPoint, ...] = JACO2_POINTS
    joint_limits: bool = True
    obstacle_points: tuple[str, ...] = ("ee", "wrist", "elbow")
    wall_points: tuple[str, ...] = ("ee", "wrist", "elbow")
    self_hits: tuple[tuple[str, str], ...] = (
        ("ee", "joint2"),
        ("wrist", "joint2"),
        ("ee", "joint3"),
        ("wrist", "joint3"),
    )
    obstacle_limits: Limits = field(default_factory=lambda: Limits(0.10, 0.05, 0.04, 5.0))
    wall_limits: Limits = field(default_factory=lambda: Limits(0.05, 0.05, 0.0, 2.0))
    self_hit_limits: Limits = field(default_factory=lambda: Limits(0.15, 0.05, 0.08, 2.0))
    joint_margin: float = 0.1
    joint_activation_margin: float = 0.05
    ee_gain: float = 2.0

    @classmethod
    def named(cls, name: str) -> TaskSuite:
        """The campaign's task sets, from the end-effector alone to the whole §5.2 suite.

        Args:
            name: one of :data:`SUITES` ("ee", "ee+joints", "ee+joints+obstacles", "full").

        Returns:
            The :class:`TaskSuite`.
        """
        try:
            return SUITES[name]
        except KeyError:
            raise TaskqpError(f"unknown task suite {name!r}; available: {', '.join(SUITES)}") from None

    def point_names(self) -> tuple[str, ...]:
        """The watched points' names.

        Returns:
            The names, in the order of ``points``.
        """
        return tuple(p.name for p in self.points)


SUITES = {
    "ee": TaskSuite(joint_limits=False, obstacle_points=(), wall_points=(), self_hits=()),
    "ee+joints": TaskSuite(obstacle_points=(), wall_points=(), self_hits=()),
    "ee+joints+obstacles": TaskSuite(wall_points=(), self_hits=()),
    "full": TaskSuite(),
}


@dataclass
class SuiteTasks:
    """The hierarchy and its tasks grouped for the checks and figures: ``obstacle[(point,
    obstacle)]``, ``wall[(point, wall)]``, ``self_hit[(a, b)]``, ``joints`` (JointLimit list)."""

    hierarchy: Hierarchy
    ee: EndEffectorPosition
    kinematics: PointKinematics
    view: SceneView
    obstacle: dict = field(default_factory=dict)
    wall: dict = field(default_factory=dict)
    self_hit: dict = field(default_factory=dict)
    joints: list = field(default_factory=list)

    def __post_init__(self) -> None:
        index = self.kinematics.index
        self._obstacle_rows = np.array([index[p] for p, _ in self.obstacle], dtype=int)
        self._wall_rows = np.array([index[p] for p, _ in self.wall], dtype=int)
        self._wall_normals = np.array(
            [np.concatenate((t.obstacle.point, t.obstacle.normal)) for t in self.wall.values()]
        ).reshape(-1, 6)
        self._pairs = np.array([(index[a], index[b]) for a, b in self.self_hit], dtype=int).reshape(-1, 2)
        self._joint_index = np.array([task.joint for task in self.joints], dtype=int)
        self._joint_low = np.array([_or(task.thresholds.lower_activation, -np.inf) for task in self.joints])
        self._joint_high = np.array([_or(task.thresholds.upper_activation, np.inf) for task in self.joints])
        distance_tasks = [*self.obstacle.values(), *self.wall.values(), *self.self_hit.values()]
        self._distance_activation = np.array([task.thresholds.lower_activation for task in distance_tasks])
        self._culled = [*self.joints, *distance_tasks]
        self._enabled = np.ones(len(self._culled), dtype=bool)
        self._shapes: _ShapeTable | None = None

    def set_based(self):
        """Every set-based task of the suite.

        Returns:
            The joint limits, then the obstacle, wall and self-hit tasks.
        """
        return list(self._culled)

    def set_scene(self, scene: Scene) -> None:
        """Show the tasks a new perceived scene (obstacles not in it are left out by :meth:`refresh`).

        Args:
            scene: the perceived scene.
        """
        if scene is self.view.scene and self._shapes is not None:
            return
        self.view.update(scene)
        self._shapes = _ShapeTable(scene, [name for _, name in self.obstacle])

    def refresh(self, state) -> None:
        """Enable exactly the set-based tasks at or past their activation threshold (Eq. 4.1) and
        disable the others (§4.3.2).

        STPIK leaves an inactive set-based task out of every branch, so this changes no solution; it
        only spares the solver evaluating tasks that cannot act (the distances are computed here for
        all tasks at once).

        Args:
            state: the robot state.
        """
        if self._shapes is None:
            raise TaskqpError("SuiteTasks.refresh: show the tasks a scene first (set_scene)")
        positions = self.kinematics.evaluate(state)[0]
        q = state.q[self._joint_index]
        joints_on = (q <= self._joint_low) | (q >= self._joint_high)
        obstacle = self._shapes.clearances(positions[self._obstacle_rows])
        walls = self._wall_normals
        wall = (
            np.einsum("ij,ij->i", positions[self._wall_rows] - walls[:, :3], walls[:, 3:])
            if len(walls)
            else np.zeros(0)
        )
        pairs = np.linalg.norm(positions[self._pairs[:, 0]] - positions[self._pairs[:, 1]], axis=1)
        enabled = np.concatenate(
            (joints_on, np.concatenate((obstacle, wall, pairs)) <= self._distance_activation)
        )
        changed = enabled != self._enabled
        if changed.any():
            for k in np.flatnonzero(changed):
                (self.hierarchy.enable if enabled[k] else self.hierarchy.disable)(self._culled[k].name)
            self._enabled = enabled


class _ShapeTable:
    """Clearances of many (point, obstacle) pairs at once; NaN for obstacles not in the scene."""

    def __init__(self, scene: Scene, names: list[str]) -> None:
        shapes = [scene.obstacle(name) for name in names]
        self.sphere = np.array([isinstance(o, Sphere) for o in shapes], dtype=bool)
        self.box = np.array([isinstance(o, Box) for o in shapes], dtype=bool)
        self.centres = np.array([o.centre if o is not None else np.zeros(3) for o in shapes]).reshape(-1, 3)
        self.radii = np.array([o.radius if isinstance(o, Sphere) else 0.0 for o in shapes])
        self.halves = np.array(
            [o.half_extents if isinstance(o, Box) else np.ones(3) for o in shapes]
        ).reshape(-1, 3)
        self.count = len(shapes)

    def clearances(self, points: np.ndarray) -> np.ndarray:
        """Row i: clearance of points[i] from obstacle i."""
        out = np.full(self.count, np.nan)
        d = points - self.centres
        out[self.sphere] = (
            np.sqrt(np.einsum("ij,ij->i", d[self.sphere], d[self.sphere])) - self.radii[self.sphere]
        )
        if self.box.any():
            q = np.abs(d[self.box]) - self.halves[self.box]
            out[self.box] = np.linalg.norm(np.maximum(q, 0.0), axis=1) + np.minimum(q.max(axis=1), 0.0)
        return out


def _or(value, default: float) -> float:
    return default if value is None else value


def build_suite(robot: UVMS, suite: TaskSuite, scene: Scene, reference, *, obstacle_names=None) -> SuiteTasks:
    """The §5.2 hierarchy for a scene.

    Args:
        robot: the robot model.
        suite: which tasks and thresholds.
        scene: the perceived scene (its walls are fixed; its obstacles are read at every step).
        reference: what the end-effector tracks: a callable t -> (p_d [m], pdot_d [m/s]), e.g. a
            planned trajectory, or a fixed goal (3,) [m].
        obstacle_names: every obstacle that may ever be perceived (default: those of ``scene``).

    Returns:
        The :class:`SuiteTasks`: the hierarchy and its tasks grouped by family.
    """
    kinematics = PointKinematics(robot, suite.points)
    view = SceneView(scene)
    names = scene.obstacle_names if obstacle_names is None else tuple(obstacle_names)
    joints = (
        joint_limits(robot, suite.joint_margin, activation_margin=suite.joint_activation_margin)
        if suite.joint_limits
        else []
    )
    ob, wl, sh = suite.obstacle_limits, suite.wall_limits, suite.self_hit_limits
    watched = {p.name: kinematics.watch(p.name) for p in suite.points}

    def point(name: str):
        if name not in watched:
            kinematics.watch(name)  # raises: unknown robot point
        return watched[name]

    obstacle = {
        (p, name): ObstacleDistance(robot, name, point(p), scene=view, name=f"{p}_{name}", **ob.options())
        for p in suite.obstacle_points
        for name in names
    }
    wall = {
        (p, w.name): ObstacleDistance(robot, w, point(p), name=f"{p}_{w.name}", **wl.options())
        for p in suite.wall_points
        for w in scene.walls
    }
    self_hit = {
        (a, b): SelfHit(robot, point(a), point(b), name=f"self_hit_{a}_{b}", **sh.options())
        for a, b in suite.self_hits
    }
    ee = EndEffectorPosition(robot, reference, gain=suite.ee_gain)
    levels = [
        level
        for level in (joints, list(obstacle.values()), list(wall.values()), list(self_hit.values()))
        if level
    ]
    built = SuiteTasks(Hierarchy([*levels, ee]), ee, kinematics, view, obstacle, wall, self_hit, joints)
    built.set_scene(scene)
    return built
