"""End-effector (or any frame) position, orientation and pose tasks (Eq. 2.32-2.35).

Each is expressed in the inertial frame (``relative_to="inertial"``, the default) or relative
to a frame of the robot, e.g. the vehicle body frame (``relative_to="vehicle"``): then the value
is the pose in that frame's coordinates and the Jacobian maps zeta to the relative velocity in
those coordinates (for the vehicle frame its vehicle columns vanish: only the arm moves the
end-effector relative to the body). Orientation errors use the quaternion error, never
Euler-angle differences.
"""

from __future__ import annotations

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.rotations import (
    quaternion_error_unchecked,
    quaternion_to_rotation,
    rotation_to_quaternion,
    rotation_to_quaternion_unchecked,
)
from robots.validation import as_unit_quaternion, as_vector
from tasks.base import EqualityTask
from tasks.geometry import (
    INERTIAL,
    check_reference_frame,
    relative_position,
    relative_position_jacobian,
    relative_rotation,
    relative_rotation_jacobian,
)


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """Axis-angle vector of a rotation matrix (log map of SO(3)), angle in [0, pi].

    Through the unit quaternion (Shepperd's method) and angle = 2 atan2(|eps|, eta), which stays
    accurate near 0 and near pi (where the trace formula loses half the digits).

    Args:
        R: a rotation matrix (3, 3).

    Returns:
        The rotation vector (3,) [rad].
    """
    quaternion = rotation_to_quaternion_unchecked(np.asarray(R, dtype=float))
    eta, eps = quaternion[0], quaternion[1:]
    sine = float(np.linalg.norm(eps))
    if sine < 1e-12:
        return 2.0 * eps / eta  # eta ~ 1 here
    return 2.0 * np.arctan2(sine, eta) / sine * eps


def _rotation_from_vector(w: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(w))
    if angle < 1e-12:
        return np.eye(3)
    k = w / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def rotation_difference(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Difference of two rotation vectors on SO(3), inertial-side.

    Args:
        a, b: rotation vectors (3,) [rad].

    Returns:
        log(R(a) R(b)^T) (3,) [rad].
    """
    return rotation_vector(_rotation_from_vector(a) @ _rotation_from_vector(b).T)


def _as_quaternion(target) -> np.ndarray:
    array = np.asarray(target, dtype=float)
    if array.shape == (3, 3):
        if not np.allclose(array.T @ array, np.eye(3), atol=1e-6) or np.linalg.det(array) < 0:
            raise TaskqpError("orientation target must be a rotation matrix (orthonormal, det +1)")
        return rotation_to_quaternion(array)
    return as_unit_quaternion(array, "orientation target")


def _frame_name(robot: UVMS, frame: str, relative_to: str, kind: str) -> str:
    robot.frame_id(frame)
    return f"{frame}_{kind}" if relative_to == INERTIAL else f"{frame}_{kind}_in_{relative_to}"


class FramePosition(EqualityTask):
    """Position of a frame (or a point on it) [m], m = 3; J = J_pos (Eq. 2.34).

    In the inertial frame by default, or in the coordinates of the robot frame ``relative_to``.
    """

    def __init__(
        self,
        robot: UVMS,
        target,
        frame: str = "ee",
        *,
        point=None,
        relative_to: str = INERTIAL,
        gain=1.0,
        name: str | None = None,
    ) -> None:
        self.frame = frame
        self.point = None if point is None else as_vector(point, 3, "point")
        default_name = _frame_name(robot, frame, relative_to, "position")
        self.relative_to = check_reference_frame(robot, relative_to, name or default_name)
        super().__init__(robot, 3, name or default_name, target, gain)

    def value(self, state) -> np.ndarray:
        return relative_position(self.robot, state, self.frame, self.point, self.relative_to)

    def jacobian(self, state) -> np.ndarray:
        return relative_position_jacobian(self.robot, state, self.frame, self.point, self.relative_to)


class FrameOrientation(EqualityTask):
    """Orientation of a frame, m = 3; J = J_or (Eq. 2.35).

    ``target`` is a unit quaternion [eta, eps], a rotation matrix, or a callable
    t -> (quaternion, angular velocity [rad/s]). ``value`` is the rotation vector of the frame's
    rotation matrix (for logging and finite differences); ``error`` is the quaternion error.
    Relative to a robot frame F (``relative_to``), the rotation is R_F^T R and the angular
    velocity is expressed in F.
    """

    def __init__(
        self,
        robot: UVMS,
        target,
        frame: str = "ee",
        *,
        relative_to: str = INERTIAL,
        gain=1.0,
        name: str | None = None,
    ) -> None:
        self.frame = frame
        default_name = _frame_name(robot, frame, relative_to, "orientation")
        self.relative_to = check_reference_frame(robot, relative_to, name or default_name)
        super().__init__(robot, 3, name or default_name, target, gain, value_dim=4)

    def _normalise_target(self, target) -> np.ndarray:
        return _as_quaternion(target)

    def value(self, state) -> np.ndarray:
        return rotation_vector(relative_rotation(self.robot, state, self.frame, self.relative_to))

    def value_difference(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return rotation_difference(a, b)

    def error_from(self, desired: np.ndarray, state, t: float = 0.0) -> np.ndarray:
        return quaternion_error_unchecked(
            desired,
            rotation_to_quaternion_unchecked(
                relative_rotation(self.robot, state, self.frame, self.relative_to)
            ),
        )

    def jacobian(self, state) -> np.ndarray:
        return relative_rotation_jacobian(self.robot, state, self.frame, self.relative_to)


class FramePose(EqualityTask):
    """Position and orientation of a frame, m = 6: [p_I; rotation vector], J = Eq. (2.33).

    ``target`` is (position, orientation) with orientation a quaternion or rotation matrix,
    or a callable t -> ((position, quaternion), [p_dot; omega]). ``relative_to`` as for
    :class:`FramePosition` and :class:`FrameOrientation`.
    """

    def __init__(
        self,
        robot: UVMS,
        target,
        frame: str = "ee",
        *,
        relative_to: str = INERTIAL,
        gain=1.0,
        name: str | None = None,
    ) -> None:
        self.frame = frame
        default_name = _frame_name(robot, frame, relative_to, "pose")
        self.relative_to = check_reference_frame(robot, relative_to, name or default_name)
        super().__init__(robot, 6, name or default_name, target, gain, value_dim=7)

    def set_target(self, target) -> None:
        """Change the pose target.

        Args:
            target: (position [m], orientation: unit quaternion [w, x, y, z] or rotation matrix), a
                7-vector [p, quaternion], or a callable t -> ([p, quaternion], [p_dot, omega]).
        """
        if not callable(target) and isinstance(target, (tuple, list)) and len(target) == 2:
            position, orientation = target
            target = np.concatenate(
                (as_vector(position, 3, f"{self.name} target position"), _as_quaternion(orientation))
            )
        super().set_target(target)

    def _normalise_target(self, target) -> np.ndarray:
        target = as_vector(target, 7, f"{self.name} target [position, quaternion]")
        return np.concatenate((target[:3], _as_quaternion(target[3:])))

    def _pose(self, state) -> tuple[np.ndarray, np.ndarray]:
        if self.relative_to is None:
            return self.robot.frame_pose(state, self.frame)
        p = relative_position(self.robot, state, self.frame, None, self.relative_to)
        return p, relative_rotation(self.robot, state, self.frame, self.relative_to)

    def value(self, state) -> np.ndarray:
        p, R = self._pose(state)
        return np.concatenate((p, rotation_vector(R)))

    def value_difference(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.concatenate((a[:3] - b[:3], rotation_difference(a[3:], b[3:])))

    def error_from(self, desired: np.ndarray, state, t: float = 0.0) -> np.ndarray:
        p, R = self._pose(state)
        return np.concatenate(
            (desired[:3] - p, quaternion_error_unchecked(desired[3:], rotation_to_quaternion_unchecked(R)))
        )

    def jacobian(self, state) -> np.ndarray:
        if self.relative_to is None:
            return self.robot.frame_jacobian(state, self.frame)
        J_p = relative_position_jacobian(self.robot, state, self.frame, None, self.relative_to)
        return np.vstack((J_p, relative_rotation_jacobian(self.robot, state, self.frame, self.relative_to)))


class EndEffectorPosition(FramePosition):
    """End-effector position, m = 3 (the `ee` frame), inertial or relative to a robot frame (e.g. ``"vehicle"``)."""

    def __init__(
        self, robot: UVMS, target, *, relative_to: str = INERTIAL, gain=1.0, name: str | None = None
    ) -> None:
        super().__init__(robot, target, "ee", relative_to=relative_to, gain=gain, name=name)


class EndEffectorOrientation(FrameOrientation):
    """End-effector orientation, m = 3, quaternion error; inertial or relative to a robot frame."""

    def __init__(
        self, robot: UVMS, target, *, relative_to: str = INERTIAL, gain=1.0, name: str | None = None
    ) -> None:
        super().__init__(robot, target, "ee", relative_to=relative_to, gain=gain, name=name)


class EndEffectorPose(FramePose):
    """End-effector pose, m = 6; inertial or relative to a robot frame."""

    def __init__(
        self, robot: UVMS, target, *, relative_to: str = INERTIAL, gain=1.0, name: str | None = None
    ) -> None:
        super().__init__(robot, target, "ee", relative_to=relative_to, gain=gain, name=name)


__all__ = [
    "EndEffectorOrientation",
    "EndEffectorPose",
    "EndEffectorPosition",
    "FrameOrientation",
    "FramePose",
    "FramePosition",
    "quaternion_to_rotation",
    "rotation_difference",
    "rotation_vector",
]
