"""The planner's model of the environment (thesis §5.1.3): obstacles, virtual walls, workspace.

Obstacles are spheres and axis-aligned boxes; walls are planes whose normal points to the
allowed side (the Cartesian virtual walls of §5.2, Eq. 4.36-4.38). Every shape gives a signed
clearance (negative inside) and its unit gradient, one point at a time for the tasks and
vectorised for dense path checks that are independent of OMPL's own validity checking.

A :class:`Scene` is an immutable snapshot (picklable: it travels between the local loop and
the background planner process); moving obstacles are new snapshots (:meth:`Scene.moved`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from robots.validation import as_scalar, as_vector
from taskqp.errors import TaskqpError

#: Direction used where a gradient is undefined (a point at a sphere's centre): up (+z).
FALLBACK_GRADIENT = np.array([0.0, 0.0, 1.0])


def _frozen(vector, size: int, name: str) -> np.ndarray:
    array = as_vector(vector, size, name).copy()
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Sphere:
    """A spherical obstacle: centre [m], radius [m]."""

    name: str
    centre: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _frozen(self.centre, 3, f"{self.name} centre"))
        object.__setattr__(self, "radius", as_scalar(self.radius, f"{self.name} radius", positive=True))

    def moved_to(self, centre) -> Sphere:
        return replace(self, centre=centre)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of each row of ``points`` (N, 3) from the surface [m]."""
        return np.linalg.norm(points - self.centre, axis=1) - self.radius

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """(signed distance, unit gradient) at one point."""
        d = p - self.centre
        norm = float(np.sqrt(d @ d))
        if norm < 1e-12:
            return -self.radius, FALLBACK_GRADIENT
        return norm - self.radius, d / norm


@dataclass(frozen=True)
class Box:
    """An axis-aligned box obstacle: centre [m] and half extents [m] along x, y, z."""

    name: str
    centre: np.ndarray
    half_extents: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _frozen(self.centre, 3, f"{self.name} centre"))
        half = _frozen(self.half_extents, 3, f"{self.name} half_extents")
        if np.any(half <= 0):
            raise TaskqpError(f"{self.name}: half_extents must be > 0, got {half}")
        object.__setattr__(self, "half_extents", half)

    def moved_to(self, centre) -> Box:
        return replace(self, centre=centre)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance of each row of ``points`` (N, 3) from the box surface [m]."""
        q = np.abs(points - self.centre) - self.half_extents
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """(signed distance, unit gradient) at one point: outside, towards the point from its
        closest point on the box; inside, the normal of the nearest face."""
        local = p - self.centre
        q = np.abs(local) - self.half_extents
        outer = np.maximum(q, 0.0)
        outside = float(np.sqrt(outer @ outer))
        if outside > 0.0:
            return outside, np.sign(local) * outer / outside
        axis = int(np.argmax(q))
        gradient = np.zeros(3)
        gradient[axis] = 1.0 if local[axis] >= 0 else -1.0
        return float(q[axis]), gradient


Obstacle = Sphere | Box


@dataclass(frozen=True)
class Plane:
    """A virtual wall: the plane through ``point`` with unit ``normal`` towards the allowed side.

    clearance = n^T (p - point) (Eq. 4.37); :meth:`through` builds it from three points with
    n = (p2 - p1) x (p3 - p1) normalised (Eq. 4.38).
    """

    name: str
    point: np.ndarray
    normal: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", _frozen(self.point, 3, f"{self.name} point"))
        normal = as_vector(self.normal, 3, f"{self.name} normal")
        norm = float(np.linalg.norm(normal))
        if norm < 1e-12:
            raise TaskqpError(f"{self.name}: the normal must be non-zero")
        object.__setattr__(self, "normal", _frozen(normal / norm, 3, f"{self.name} normal"))

    @classmethod
    def through(cls, name: str, p1, p2, p3) -> Plane:
        p1, p2, p3 = (as_vector(p, 3, f"{name} point") for p in (p1, p2, p3))
        normal = np.cross(p2 - p1, p3 - p1)
        if np.linalg.norm(normal) < 1e-9:
            raise TaskqpError(f"{name}: the three points are collinear, they do not define a plane")
        return cls(name, p1, normal)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        return (points - self.point) @ self.normal

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        return float((p - self.point) @ self.normal), self.normal


@dataclass(frozen=True)
class Workspace:
    """Axis-aligned bounds [m] of the end-effector's sampling space (the OMPL state space)."""

    low: np.ndarray
    high: np.ndarray

    def __post_init__(self) -> None:
        low, high = _frozen(self.low, 3, "workspace low"), _frozen(self.high, 3, "workspace high")
        if np.any(low >= high):
            raise TaskqpError(f"workspace low must be below high on every axis, got {low} and {high}")
        object.__setattr__(self, "low", low)
        object.__setattr__(self, "high", high)

    def contains(self, points: np.ndarray) -> np.ndarray:
        return np.all((points >= self.low) & (points <= self.high), axis=-1)


@dataclass(frozen=True)
class Scene:
    """A snapshot of the environment: obstacles, virtual walls and the workspace bounds."""

    workspace: Workspace
    obstacles: tuple[Obstacle, ...] = ()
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

    def obstacle(self, name: str) -> Obstacle | None:
        """The obstacle called ``name``, or None when it is not in this snapshot (not perceived)."""
        return self._by_name.get(name)

    def moved(self, name: str, centre) -> Scene:
        """The same scene with obstacle ``name`` moved to ``centre``."""
        if name not in self._by_name:
            raise TaskqpError(
                f"no obstacle named {name!r}; obstacles: {', '.join(self.obstacle_names) or '(none)'}"
            )
        return replace(
            self, obstacles=tuple(o.moved_to(centre) if o.name == name else o for o in self.obstacles)
        )

    def obstacle_clearances(self, points) -> np.ndarray:
        """(N, n_obstacles) signed clearances of ``points`` (N, 3) [m]."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.obstacles:
            return np.full((points.shape[0], 0), np.inf)
        return np.stack([o.clearance(points) for o in self.obstacles], axis=1)

    def wall_clearances(self, points) -> np.ndarray:
        """(N, n_walls) signed clearances of ``points`` (N, 3) from the walls [m]."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if not self.walls:
            return np.full((points.shape[0], 0), np.inf)
        return np.stack([w.clearance(points) for w in self.walls], axis=1)


def densify(points, step: float) -> np.ndarray:
    """The polyline through ``points`` (N, 3) resampled so that consecutive points are at most
    ``step`` apart (vertices kept): the input of dense, OMPL-independent path checks."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    step = as_scalar(step, "step", positive=True)
    pieces = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        count = max(int(np.ceil(np.linalg.norm(b - a) / step)), 1)
        s = np.arange(1, count + 1)[:, None] / count
        pieces.append(a + s * (b - a))
    return np.concatenate(pieces)
