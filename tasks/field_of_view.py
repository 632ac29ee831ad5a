"""Field of view: point a camera axis fixed on the robot at a target point (Eq. 4.27-4.28).

The value is the angle theta in [0, pi] between the camera axis and the line of sight (the
thesis' sigma_FoV shifted by pi/2); the Jacobian is written with unit vectors so that it stays
bounded on the axis. The singular cases and the derivation: docs/tasks.md.
"""

from __future__ import annotations

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.validation import as_scalar, as_vector
from tasks.base import EqualityTask, SetBasedTask, Thresholds
from tasks.geometry import point_source

#: |a x u| below which the target counts as on the camera axis (angle 0 or pi).
AXIS_TOLERANCE = 1e-12
#: Line-of-sight length [m] below which the target counts as at the camera.
MINIMUM_SIGHT_DISTANCE = 1e-9
#: Default activation margin inside, and physical margin outside, a cone's half-angle [rad].
DEFAULT_CONE_ACTIVATION_MARGIN = 0.05
DEFAULT_CONE_PHYSICAL_MARGIN = 0.05


class _FieldOfViewAngle:
    """Angle between a camera axis and the line of sight to a target (module doc)."""

    robot: UVMS
    name: str

    def _init_camera(self, robot: UVMS, target, frame: str | None, axis, camera_point) -> None:
        self.frame = frame if frame is not None else ("vehicle" if robot.floating else "ee")
        robot.frame_id(self.frame)
        if axis is None:
            axis = (1.0, 0.0, 0.0) if self.frame == "vehicle" else (0.0, 0.0, 1.0)
        axis = as_vector(axis, 3, "camera axis")
        norm = float(np.linalg.norm(axis))
        if norm < 1e-9:
            raise TaskqpError(f"camera axis must be a non-zero vector, got {axis}")
        self.axis = axis / norm
        self.camera_point = None if camera_point is None else as_vector(camera_point, 3, "camera point")
        # fallback rotation axis for theta = pi, in the camera frame (module doc)
        e = np.eye(3)[int(np.argmin(np.abs(self.axis)))]
        fallback = e - (e @ self.axis) * self.axis
        self._fallback_axis = fallback / np.linalg.norm(fallback)
        self.aim_at(target)

    def aim_at(self, target) -> None:
        """Change the target point: a 3-vector, a zero-argument callable, or an Obstacle [m]."""
        self._target = point_source(target, "field-of-view target")

    def _geometry(self, state):
        p_camera, R = self.robot.frame_pose(state, self.frame, self.camera_point)
        a = R @ self.axis
        sight = self._target() - p_camera
        distance = float(np.linalg.norm(sight))
        if distance < MINIMUM_SIGHT_DISTANCE:
            raise TaskqpError(
                f"{self.name}: the target is at the camera point {p_camera}: the viewing angle is undefined"
            )
        cross = np.cross(a, sight)
        return a, sight, distance, cross, R

    def value(self, state) -> np.ndarray:
        a, sight, _, cross, _ = self._geometry(state)
        return np.array([np.arctan2(np.linalg.norm(cross), a @ sight)])

    def jacobian(self, state) -> np.ndarray:
        a, sight, distance, cross, R = self._geometry(state)
        u = sight / distance
        sine = float(np.linalg.norm(cross)) / distance
        if sine < AXIS_TOLERANCE:
            if a @ u > 0.0:
                return np.zeros((1, self.robot.nv))
            n = R @ self._fallback_axis
        else:
            n = cross / (sine * distance)
        t = np.cross(u, n)
        J = self.robot.frame_jacobian(state, self.frame, self.camera_point)
        return (t @ J[:3] / distance - n @ J[3:])[None, :]


class FieldOfView(_FieldOfViewAngle, EqualityTask):
    """Viewing angle theta [rad] between a camera axis and a target, m = 1, equality (Eq. 4.27-4.28).

    ``target``: the point looked at [m] (a 3-vector, a zero-argument callable or an Obstacle;
    change it with :meth:`aim_at`). ``frame``: the camera's frame (default the vehicle, the
    end-effector on a fixed base); ``axis``: the camera axis in that frame (default x for the
    vehicle, z otherwise); ``camera_point``: the camera's offset on it. ``angle``: the desired
    angle (default 0: look straight at the target); :meth:`set_target` changes the desired angle.
    """

    def __init__(
        self,
        robot: UVMS,
        target,
        *,
        frame: str | None = None,
        axis=None,
        camera_point=None,
        angle=0.0,
        gain=1.0,
        name: str | None = None,
    ) -> None:
        self.name = name or "field_of_view"
        self._init_camera(robot, target, frame, axis, camera_point)
        super().__init__(robot, 1, self.name, angle, gain)


class FieldOfViewCone(_FieldOfViewAngle, SetBasedTask):
    """Keep a target within a cone about the camera axis: theta <= half_angle, set-based, m = 1.

    Same geometry as :class:`FieldOfView`. ``half_angle`` [rad] is the safety threshold; the
    activation threshold sits ``activation_margin`` inside it, the physical one (e.g. the
    camera's actual half field of view) ``physical_margin`` outside.
    """

    def __init__(
        self,
        robot: UVMS,
        target,
        half_angle: float,
        *,
        frame: str | None = None,
        axis=None,
        camera_point=None,
        activation_margin: float = DEFAULT_CONE_ACTIVATION_MARGIN,
        physical_margin: float = DEFAULT_CONE_PHYSICAL_MARGIN,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        self.name = name or "field_of_view_cone"
        half_angle = as_scalar(half_angle, f"{self.name} half_angle", positive=True)
        if half_angle >= np.pi:
            raise TaskqpError(f"{self.name}: half_angle must be in (0, pi) rad, got {half_angle}")
        self._init_camera(robot, target, frame, axis, camera_point)
        thresholds = Thresholds.from_safety(
            upper=half_angle, activation_margin=activation_margin, physical_margin=physical_margin
        )
        super().__init__(robot, self.name, thresholds, gain)
