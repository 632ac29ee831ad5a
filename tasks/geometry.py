"""Geometry shared by the tasks: points that may move, obstacles, unit directions, relative frames.

A *point source* is where a task reads a point of the environment (an obstacle centre, a
camera target) each time it is evaluated: a fixed 3-vector, a zero-argument callable returning
the current position [m] in the inertial frame (a tracker, a perception node), or an
:class:`Obstacle`. Tasks never cache it, so a moving obstacle is seen at its current pose at
every control step; ``value`` and ``jacobian`` called between two moves see the same pose.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.rotations import skew
from robots.validation import as_scalar, as_vector

#: Inertial frame name accepted wherever a task takes ``relative_to`` / ``attached_to``.
INERTIAL = "inertial"

#: Direction used when a distance's gradient direction is undefined (two coincident points):
#: NED "up", i.e. away from the seabed. Documented fallback, never NaN.
FALLBACK_DIRECTION = np.array([0.0, 0.0, -1.0])
FALLBACK_DIRECTION.setflags(write=False)

#: Norm below which a difference vector counts as zero (its direction is undefined).
DIRECTION_TOLERANCE = 1e-12


class Obstacle:
    """A sphere in the inertial frame that may move: centre [m] and radius [m].

    ``centre`` is a 3-vector or a zero-argument callable returning the current centre (read at
    every evaluation). :meth:`move_to` replaces it with a new fixed centre.
    """

    def __init__(self, centre, radius: float = 0.0, *, name: str = "obstacle") -> None:
        self.name = str(name)
        self.radius = radius
        self.move_to(centre)

    @property
    def radius(self) -> float:
        return self._radius

    @radius.setter
    def radius(self, radius: float) -> None:
        self._radius = as_scalar(radius, f"{self.name} radius", nonnegative=True)

    @property
    def centre(self) -> np.ndarray:
        """The current centre [m], inertial frame."""
        return self._source()

    def move_to(self, centre) -> None:
        """Set a new centre: a 3-vector, or a zero-argument callable read at every evaluation."""
        self._source = point_source(centre, f"{self.name} centre")

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances [m] of the rows of ``points`` (N, 3) [m] from the surface, (N,)."""
        return np.linalg.norm(points - self.centre, axis=1) - self.radius

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """(||p - c|| - r [m], unit gradient) at one point ``p`` [m] (Eq. 4.29-4.30); at the
        centre the gradient is :data:`FALLBACK_DIRECTION`."""
        u, norm = unit_direction(p - self.centre)
        return norm - self.radius, u

    def __repr__(self) -> str:
        return f"Obstacle({self.name!r}, centre={self.centre.tolist()}, radius={self.radius})"


def point_source(point, name: str) -> Callable[[], np.ndarray]:
    """A zero-argument callable giving the point's current inertial position [m] (see module doc)."""
    if isinstance(point, Obstacle):
        return lambda: point.centre
    if callable(point):

        def read() -> np.ndarray:
            return as_vector(point(), 3, name)

        read()  # fail at construction, not at the first control step
        return read
    fixed = as_vector(point, 3, name).copy()
    fixed.setflags(write=False)
    return lambda: fixed


def unit_direction(v: np.ndarray) -> tuple[np.ndarray, float]:
    """(v / |v|, |v|), with :data:`FALLBACK_DIRECTION` when |v| is below DIRECTION_TOLERANCE."""
    norm = float(np.linalg.norm(v))
    if norm < DIRECTION_TOLERANCE:
        return FALLBACK_DIRECTION, norm
    return v / norm, norm


def plane_normal(p1, p2, p3, name: str = "plane") -> tuple[np.ndarray, np.ndarray]:
    """(n_hat, p1) of the plane through three points, n_hat = (p2-p1) x (p3-p1) normalised (Eq. 4.38)."""
    p1, p2, p3 = (as_vector(p, 3, f"{name} point {i}") for i, p in enumerate((p1, p2, p3), start=1))
    normal = np.cross(p2 - p1, p3 - p1)
    norm = float(np.linalg.norm(normal))
    scale = max(float(np.linalg.norm(p2 - p1) * np.linalg.norm(p3 - p1)), 1e-300)
    if norm <= 1e-9 * scale:
        raise TaskqpError(
            f"{name}: the three points are collinear (or coincide), they do not define a plane: {p1}, {p2}, {p3}"
        )
    return normal / norm, p1


def check_reference_frame(robot: UVMS, relative_to: str, name: str) -> str | None:
    """None for the inertial frame, else the validated robot frame name."""
    if relative_to == INERTIAL:
        return None
    if relative_to == "vehicle" and not robot.floating:
        raise TaskqpError(
            f"{name}: a fixed-base robot has no vehicle frame; use relative_to='inertial' or 'base'"
        )
    robot.frame_id(relative_to)
    return relative_to


def relative_position(robot: UVMS, state, frame: str, point, relative_to: str | None) -> np.ndarray:
    """Position of a point fixed on ``frame`` in the coordinates of ``relative_to`` (a robot
    frame F, or None for the inertial frame): r = R_F^T (p - p_F)."""
    p, _ = robot.frame_pose(state, frame, point)
    if relative_to is None:
        return p
    p_F, R_F = robot.frame_pose(state, relative_to)
    return R_F.T @ (p - p_F)


def relative_position_jacobian(robot: UVMS, state, frame: str, point, relative_to: str | None) -> np.ndarray:
    """3 x nv Jacobian of :func:`relative_position`: r_dot = R_F^T (J_p - J_pF + S(p - p_F) J_oF) zeta."""
    J = robot.point_jacobian(state, frame, point)
    if relative_to is None:
        return J
    p, _ = robot.frame_pose(state, frame, point)
    p_F, R_F = robot.frame_pose(state, relative_to)
    J_F = robot.frame_jacobian(state, relative_to)
    return R_F.T @ (J - J_F[:3] + skew(p - p_F) @ J_F[3:])


def relative_rotation(robot: UVMS, state, frame: str, relative_to: str | None) -> np.ndarray:
    """Orientation of ``frame`` relative to ``relative_to`` (None: inertial): R_F^T R."""
    _, R = robot.frame_pose(state, frame)
    if relative_to is None:
        return R
    _, R_F = robot.frame_pose(state, relative_to)
    return R_F.T @ R


def relative_rotation_jacobian(robot: UVMS, state, frame: str, relative_to: str | None) -> np.ndarray:
    """3 x nv Jacobian of the angular velocity of :func:`relative_rotation` in F coordinates:
    omega_rel = R_F^T (J_o - J_oF) zeta."""
    J = robot.frame_jacobian(state, frame)[3:]
    if relative_to is None:
        return J
    _, R_F = robot.frame_pose(state, relative_to)
    return R_F.T @ (J - robot.frame_jacobian(state, relative_to)[3:])
