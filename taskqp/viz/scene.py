"""What a 3-D view of a run shows besides the robot: obstacles, the planned end-effector path,
and which robot point each set-based task watches (to colour it by threshold status)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from tasks import EndEffectorPose, EndEffectorPosition, JointLimit, ObstacleDistance


@dataclass(frozen=True)
class SceneObstacle:
    """A sphere obstacle [m] and the set-based task that keeps the robot off it (if any)."""

    name: str
    centre: np.ndarray
    radius: float
    task: str | None = None


@dataclass(frozen=True)
class Watched:
    """A robot point a set-based task watches: on ``frame`` at ``point`` (frame coordinates)."""

    task: str
    frame: str
    point: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass
class Scene:
    """Obstacles, the planned path (N x 3, inertial frame [m]) and the watched points."""

    obstacles: list[SceneObstacle] = field(default_factory=list)
    path: np.ndarray | None = None
    watched: list[Watched] = field(default_factory=list)


def scene_of(hierarchy, times=None) -> Scene:
    """The scene of a hierarchy: ObstacleDistance obstacles (their centre now), the
    end-effector task's reference sampled at ``times`` [s] as the planned path, and the points
    of ObstacleDistance and JointLimit tasks."""
    scene = Scene()
    for task in hierarchy.tasks():
        if isinstance(task, ObstacleDistance):
            obstacle = task.obstacle
            scene.obstacles.append(
                SceneObstacle(
                    obstacle.name, np.array(obstacle.centre, dtype=float), float(obstacle.radius), task.name
                )
            )
            point = np.zeros(3) if task.point is None else np.asarray(task.point, dtype=float)
            scene.watched.append(Watched(task.name, task.frame, point))
        elif isinstance(task, JointLimit):
            scene.watched.append(Watched(task.name, f"joint{task.joint + 1}"))
        elif (
            isinstance(task, (EndEffectorPose, EndEffectorPosition))
            and times is not None
            and scene.path is None
        ):
            scene.path = np.array([np.asarray(task.reference(float(t))[0], dtype=float)[:3] for t in times])
    return scene
