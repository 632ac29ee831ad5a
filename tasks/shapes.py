"""Shapes the distance tasks measure against: spheres, axis-aligned boxes and planes.

Every shape gives a signed clearance (negative inside) of many points at once and, at one point,
the clearance with its unit gradient (the direction J is projected on, Eq. 4.30 and 4.39). The
shapes are immutable snapshots (picklable, they travel between processes); a moving obstacle is
a new snapshot (:meth:`Sphere.moved_to`) or a :class:`tasks.Obstacle` read at every evaluation.
Where a gradient is undefined (a point at a sphere's centre) it is
:data:`tasks.geometry.FALLBACK_DIRECTION`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_scalar, as_vector
from tasks.geometry import sphere_clearance, sphere_clearance_gradient


class Shape(Protocol):
    """What a distance task needs of an obstacle: its name and signed clearances [m]."""

    @property
    def name(self) -> str: ...

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances of many points.

        Args:
            points: (N, 3) points [m], inertial frame.

        Returns:
            (N,) signed clearances [m], negative inside.
        """
        ...

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """Clearance and its direction at one point.

        Args:
            p: a point (3,) [m], inertial frame.

        Returns:
            (signed clearance [m], unit gradient (3,)).
        """
        ...


class ShapeLookup(Protocol):
    """A collection of obstacles looked up by name at every evaluation (a perceived scene)."""

    def obstacle(self, name: str) -> Shape | None:
        """The obstacle called ``name`` now.

        Args:
            name: the obstacle's name.

        Returns:
            Its shape, or None while it is absent (not perceived).
        """
        ...


def frozen_vector(vector, size: int, name: str) -> np.ndarray:
    """A read-only float copy of a validated vector.

    Args:
        vector: ``size`` finite numbers.
        size: the expected length.
        name: what the vector is, for the error message.

    Returns:
        The read-only float64 array; bad input raises a TaskqpError.
    """
    array = as_vector(vector, size, name).copy()
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class Sphere:
    """A spherical obstacle: centre [m] (inertial frame), radius [m] > 0."""

    name: str
    centre: np.ndarray
    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", frozen_vector(self.centre, 3, f"{self.name} centre"))
        object.__setattr__(self, "radius", as_scalar(self.radius, f"{self.name} radius", positive=True))

    def moved_to(self, centre) -> Sphere:
        """The same sphere elsewhere.

        Args:
            centre: the new centre (3,) [m].

        Returns:
            A new :class:`Sphere`.
        """
        return replace(self, centre=centre)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances ||p - c|| - r from the surface (:func:`tasks.geometry.sphere_clearance`).

        Args:
            points: (N, 3) points [m].

        Returns:
            (N,) clearances [m], negative inside.
        """
        return sphere_clearance(points, self.centre, self.radius)

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """Clearance and unit gradient at one point (:func:`tasks.geometry.sphere_clearance_gradient`).

        Args:
            p: a point (3,) [m].

        Returns:
            (||p - c|| - r [m], unit gradient); at the centre the fallback direction.
        """
        return sphere_clearance_gradient(p, self.centre, self.radius)


@dataclass(frozen=True)
class Box:
    """An axis-aligned box obstacle: centre [m] and half extents [m] > 0 along x, y, z."""

    name: str
    centre: np.ndarray
    half_extents: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", frozen_vector(self.centre, 3, f"{self.name} centre"))
        half = frozen_vector(self.half_extents, 3, f"{self.name} half_extents")
        if np.any(half <= 0):
            raise TaskqpError(f"{self.name}: half_extents must be > 0, got {half}")
        object.__setattr__(self, "half_extents", half)

    def moved_to(self, centre) -> Box:
        """The same box elsewhere.

        Args:
            centre: the new centre (3,) [m].

        Returns:
            A new :class:`Box`.
        """
        return replace(self, centre=centre)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances from the box surface.

        Args:
            points: (N, 3) points [m].

        Returns:
            (N,) clearances [m], negative inside (minus the distance to the nearest face).
        """
        q = np.abs(points - self.centre) - self.half_extents
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """Clearance and unit gradient at one point.

        Args:
            p: a point (3,) [m].

        Returns:
            (signed clearance [m], unit gradient): outside, from the box's closest point towards
            ``p``; inside, the normal of the nearest face.
        """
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


#: The solid obstacle shapes (a :class:`Plane` is a wall, not an obstacle of the scene).
Solid = Sphere | Box


@dataclass(frozen=True)
class Plane:
    """A virtual wall: the plane through ``point`` [m] with unit ``normal`` towards the allowed side.

    clearance = n^T (p - point) (Eq. 4.37); :meth:`through` builds it from three points with
    n = (p2 - p1) x (p3 - p1) normalised (Eq. 4.38).
    """

    name: str
    point: np.ndarray
    normal: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", frozen_vector(self.point, 3, f"{self.name} point"))
        normal = as_vector(self.normal, 3, f"{self.name} normal")
        norm = float(np.linalg.norm(normal))
        if norm < 1e-12:
            raise TaskqpError(f"{self.name}: the normal must be non-zero")
        object.__setattr__(self, "normal", frozen_vector(normal / norm, 3, f"{self.name} normal"))

    @classmethod
    def through(cls, name: str, p1, p2, p3) -> Plane:
        """The plane through three points [m], normal (p2 - p1) x (p3 - p1) (Eq. 4.38).

        Args:
            name: the wall's name.
            p1, p2, p3: three non-collinear points [m], inertial frame.

        Returns:
            The plane; collinear points raise a TaskqpError.
        """
        p1, p2, p3 = (as_vector(p, 3, f"{name} point") for p in (p1, p2, p3))
        normal = np.cross(p2 - p1, p3 - p1)
        if np.linalg.norm(normal) < 1e-9:
            raise TaskqpError(f"{name}: the three points are collinear, they do not define a plane")
        return cls(name, p1, normal)

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances n^T (p - point) (Eq. 4.37).

        Args:
            points: (N, 3) points [m].

        Returns:
            (N,) signed distances [m], positive on the allowed side.
        """
        return (points - self.point) @ self.normal

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """Signed distance and gradient at one point (Eq. 4.37).

        Args:
            p: a point (3,) [m].

        Returns:
            (n^T (p - point) [m], the unit normal n).
        """
        return float((p - self.point) @ self.normal), self.normal
