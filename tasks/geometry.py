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
        """Set a new centre.

        Args:
            centre: a 3-vector [m], or a zero-argument callable returning one, read at every evaluation.
        """
        self._source = point_source(centre, f"{self.name} centre")

    def clearance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances ||p - c|| - r from the surface (:func:`sphere_clearance`).

        Args:
            points: (N, 3) points [m].

        Returns:
            (N,) clearances [m], negative inside.
        """
        return sphere_clearance(points, self.centre, self.radius)

    def clearance_gradient(self, p: np.ndarray) -> tuple[float, np.ndarray]:
        """Clearance and unit gradient at one point (:func:`sphere_clearance_gradient`).

        Args:
            p: a point (3,) [m].

        Returns:
            (||p - c|| - r [m], unit gradient).
        """
        return sphere_clearance_gradient(p, self.centre, self.radius)

    def __repr__(self) -> str:
        return f"Obstacle({self.name!r}, centre={self.centre.tolist()}, radius={self.radius})"


def point_source(point, name: str) -> Callable[[], np.ndarray]:
    """A zero-argument callable giving a point's current inertial position (module doc).

    Args:
        point: a 3-vector [m], a zero-argument callable returning one, or an :class:`Obstacle`.
        name: what the point is, for error messages.

    Returns:
        The callable; a callable ``point`` is read once here so that bad input fails at construction.
    """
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
    """A vector's direction and length.

    Args:
        v: a 3-vector.

    Returns:
        (v / |v|, |v|), with :data:`FALLBACK_DIRECTION` when |v| is below DIRECTION_TOLERANCE.
    """
    norm = float(np.linalg.norm(v))
    if norm < DIRECTION_TOLERANCE:
        return FALLBACK_DIRECTION, norm
    return v / norm, norm


def sphere_clearance(points: np.ndarray, centre: np.ndarray, radius: float) -> np.ndarray:
    """Signed distances of points from a sphere's surface.

    Args:
        points: (N, 3) points [m].
        centre: the centre (3,) [m].
        radius: the radius [m].

    Returns:
        (N,) ||p - c|| - r [m], negative inside.
    """
    return np.linalg.norm(points - centre, axis=1) - radius


def sphere_clearance_gradient(p: np.ndarray, centre: np.ndarray, radius: float) -> tuple[float, np.ndarray]:
    """A sphere's clearance and unit gradient at one point (Eq. 4.29-4.30).

    Args:
        p: a point (3,) [m].
        centre: the centre (3,) [m].
        radius: the radius [m].

    Returns:
        (||p - c|| - r [m], (p - c) / ||p - c||); at the centre the gradient is
        :data:`FALLBACK_DIRECTION`.
    """
    u, norm = unit_direction(p - centre)
    return norm - radius, u


def plane_normal(p1, p2, p3, name: str = "plane") -> tuple[np.ndarray, np.ndarray]:
    """The plane through three points (Eq. 4.38).

    Args:
        p1, p2, p3: three points [m], not collinear.
        name: the plane's name, for the error message.

    Returns:
        (n_hat, p1): the unit normal (p2 - p1) x (p3 - p1) normalised, and p1 [m].
    """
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
    """Validate a ``relative_to`` / ``attached_to`` frame name.

    Args:
        robot: the robot model.
        relative_to: :data:`INERTIAL` or a frame of ``robot`` ("vehicle" only if it floats).
        name: the task's name, for the error message.

    Returns:
        None for the inertial frame, else the validated frame name.
    """
    if relative_to == INERTIAL:
        return None
    if relative_to == "vehicle" and not robot.floating:
        raise TaskqpError(
            f"{name}: a fixed-base robot has no vehicle frame; use relative_to='inertial' or 'base'"
        )
    robot.frame_id(relative_to)
    return relative_to


def relative_position(robot: UVMS, state, frame: str, point, relative_to: str | None) -> np.ndarray:
    """Position of a point fixed on ``frame`` in another frame's coordinates.

    Args:
        robot: the robot model.
        state: the robot state.
        frame: the frame the point is fixed on.
        point: its offset (3,) [m] in ``frame``, or None (the origin).
        relative_to: a robot frame F, or None for the inertial frame.

    Returns:
        r = R_F^T (p - p_F) (3,) [m].
    """
    p, _ = robot.frame_pose(state, frame, point)
    if relative_to is None:
        return p
    p_F, R_F = robot.frame_pose(state, relative_to)
    return R_F.T @ (p - p_F)


def relative_position_jacobian(robot: UVMS, state, frame: str, point, relative_to: str | None) -> np.ndarray:
    """Jacobian of :func:`relative_position`.

    Args:
        robot: the robot model.
        state: the robot state.
        frame: the frame the point is fixed on.
        point: its offset (3,) [m], or None.
        relative_to: a robot frame F, or None for the inertial frame.

    Returns:
        (3, nv): r_dot = R_F^T (J_p - J_pF + S(p - p_F) J_oF) zeta.
    """
    J = robot.point_jacobian(state, frame, point)
    if relative_to is None:
        return J
    p, _ = robot.frame_pose(state, frame, point)
    p_F, R_F = robot.frame_pose(state, relative_to)
    J_F = robot.frame_jacobian(state, relative_to)
    return R_F.T @ (J - J_F[:3] + skew(p - p_F) @ J_F[3:])


def relative_rotation(robot: UVMS, state, frame: str, relative_to: str | None) -> np.ndarray:
    """Orientation of ``frame`` relative to another frame.

    Args:
        robot: the robot model.
        state: the robot state.
        frame: the frame.
        relative_to: a robot frame F, or None for the inertial frame.

    Returns:
        R_F^T R (3, 3).
    """
    _, R = robot.frame_pose(state, frame)
    if relative_to is None:
        return R
    _, R_F = robot.frame_pose(state, relative_to)
    return R_F.T @ R


def relative_rotation_jacobian(robot: UVMS, state, frame: str, relative_to: str | None) -> np.ndarray:
    """Jacobian of the relative angular velocity of :func:`relative_rotation`.

    Args:
        robot: the robot model.
        state: the robot state.
        frame: the frame.
        relative_to: a robot frame F, or None for the inertial frame.

    Returns:
        (3, nv): omega_rel = R_F^T (J_o - J_oF) zeta [rad/s per unit zeta], in F coordinates.
    """
    J = robot.frame_jacobian(state, frame)[3:]
    if relative_to is None:
        return J
    _, R_F = robot.frame_pose(state, relative_to)
    return R_F.T @ (J - robot.frame_jacobian(state, relative_to)[3:])
