"""The planner's model of the environment (thesis §5.1.3): obstacles, virtual walls, workspace.

Obstacles are the spheres and axis-aligned boxes of :mod:`tasks.shapes`, walls its planes
(normal towards the allowed side, Eq. 4.36-4.38). A :class:`Scene` is an immutable snapshot
(picklable: it travels between the local loop and the background planner process); moving
obstacles are new snapshots (:meth:`Scene.moved`); a :class:`SceneView` is the snapshot the
distance tasks read, replaced after each perception update.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from robots.validation import as_scalar
from taskqp.errors import TaskqpError
from tasks.shapes import Box, Plane, Solid, Sphere, frozen_vector

__all__ = ["Box", "Plane", "Scene", "SceneView", "Solid", "Sphere", "Workspace", "densify"]


@dataclass(frozen=True)
class Workspace:
    """Axis-aligned bounds [m] of the end-effector's sampling space (the OMPL state space)."""

    low: np.ndarray
    high: np.ndarray

    def __post_init__(self) -> None:
        low, high = frozen_vector(self.low, 3, "workspace low"), frozen_vector(self.high, 3, "workspace high")
        if np.any(low >= high):
            raise TaskqpError(f"workspace low must be below high on every axis, got {low} and {high}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Which points lie inside the bounds.

        Args:
            points: (..., 3) points [m].

        Returns:
            Booleans shaped like ``points`` without its last axis.
        """
        return np.all((points >= self.low) & (points <= self.high), axis=-1)


@dataclass(frozen=True)
class Scene:
    """A snapshot of the environment: obstacles, virtual walls and the workspace bounds."""

    workspace: Workspace
    obstacles: tuple[Solid, ...] = ()
    walls: tuple[Plane, ...] = ()
    _by_name: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        object.__setattr__(self, "walls", tuple(self.walls))
        names = [o.name for o in self.obstacles] + [w.name for w in self.walls]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise TaskqpError(f"scene names must be unique; repeated: {', '.join(repeated)}")
        object.__setattr__(self, "_by_name", {o.name: o for o in self.obstacles})

    @cached_property
    def obstacle_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.obstacles)

    def obstacle(self, name: str) -> Solid | None:
        """An obstacle by name.

        Args:
            name: the obstacle's name.

        Returns:
            The shape, or None when it is not in this snapshot (not perceived).
        """
        return self._by_name.get(name)

    def moved(self, name: str, centre) -> Scene:
        """The same scene with one obstacle moved.

        Args:
            name: the obstacle's name (an unknown one raises a TaskqpError).
            centre: its new centre (3,) [m].

        Returns:
            The new :class:`Scene` (this one is unchanged).
        """
        if name not in self._by_name:
            raise TaskqpError(
                f"no obstacle named {name!r}; obstacles: {', '.join(self.obstacle_names) or '(none)'}"
            )
        return replace(
            self, obstacles=tuple(o.moved_to(centre) if o.name == name else o for o in self.obstacles)
        )

    def obstacle_clearances(self, points) -> np.ndarray:
        """Signed clearances of points from every obstacle.

        Args:
            points: (N, 3) points [m].

        Returns:
            (N, n_obstacles) clearances [m] ((N, 0) of inf without obstacles).
        """
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.obstacles:
            return np.full((points.shape[0], 0), np.inf)
        return np.stack([o.clearance(points) for o in self.obstacles], axis=1)

    def wall_clearances(self, points) -> np.ndarray:
        """Signed clearances of points from every wall.

        Args:
            points: (N, 3) points [m].

        Returns:
            (N, n_walls) clearances [m] ((N, 0) of inf without walls).
        """
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.walls:
            return np.full((points.shape[0], 0), np.inf)
        return np.stack([w.clearance(points) for w in self.walls], axis=1)


class SceneView:
    """The scene the distance tasks read: a fixed snapshot (IK-check) or one the local loop
    replaces after every perception update (:meth:`update`)."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene

    def update(self, scene: Scene) -> None:
        """Show the tasks another snapshot from the next evaluation on.

        Args:
            scene: the new perceived scene.
        """
        self.scene = scene

    def obstacle(self, name: str) -> Solid | None:
        """An obstacle of the current snapshot.

        Args:
            name: the obstacle's name.

        Returns:
            The shape, or None (not perceived).
        """
        return self.scene.obstacle(name)


def densify(points, step: float) -> np.ndarray:
    """A polyline resampled for dense, OMPL-independent path checks.

    Args:
        points: (N, 3) vertices [m].
        step: the largest spacing [m].

    Returns:
        (M, 3) points, vertices kept, consecutive points at most ``step`` apart.
    """
    points = np.atleast_2d(np.asarray(points, dtype=float))
    step = as_scalar(step, "step", positive=True)
    pieces = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        count = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
        s = np.arange(1, count + 1)[:, None] / count
        pieces.append(a + s * (b - a))
    return np.concatenate(pieces)
