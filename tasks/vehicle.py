"""Vehicle tasks (thesis §4.3.1, Eq. 4.24-4.30): pose, attitude, heading, depth, angle limits.

The thesis writes them for an ROV (Jacobians m x 6); on a UVMS the arm columns are zero.
Position and orientation are the vehicle frame's inertial pose (quaternion error, angular
velocity in the inertial frame); roll, pitch and yaw tasks use Euler angles with
J = rows of [0, T(eta2), 0] (Eq. 2.14), singular at pitch = +-pi/2 (they raise there).
"""

from __future__ import annotations

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.rotations import euler_rate_matrix_unchecked
from tasks.base import EqualityTask, SetBasedTask, Thresholds
from tasks.end_effector import FrameOrientation, FramePose, FramePosition

#: Default activation margin inside, and physical margin outside, a roll/pitch/yaw limit [rad].
DEFAULT_ANGLE_ACTIVATION_MARGIN = 0.05
DEFAULT_ANGLE_PHYSICAL_MARGIN = 0.05

_ANGLES = {"roll": 0, "pitch": 1, "yaw": 2}


def require_floating(robot: UVMS, name: str) -> None:
    """Raise a TaskqpError unless ``robot`` has a vehicle (vehicle tasks need a floating UVMS).

    Args:
        robot: the robot model.
        name: the task's name, for the error message.
    """
    if not isinstance(robot, UVMS):
        raise TaskqpError(
            f"a task's first argument must be the robot (robots.UVMS), got {type(robot).__name__}"
        )
    if not robot.floating:
        raise TaskqpError(f"{name}: a fixed-base robot has no vehicle; this task needs a floating UVMS")


def wrap_angle(angle):
    """Angles wrapped to [-pi, pi).

    Args:
        angle: an angle or an array of angles [rad].

    Returns:
        The wrapped angle(s) [rad], as a float64 array.
    """
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


class VehiclePosition(FramePosition):
    """Vehicle position eta1 [m] in the inertial frame, m = 3; J = [R_IB, 0, 0] (Eq. 4.24)."""

    def __init__(self, robot: UVMS, target, *, gain=1.0, name: str = "vehicle_position") -> None:
        require_floating(robot, name)
        super().__init__(robot, target, "vehicle", gain=gain, name=name)


class VehicleOrientation(FrameOrientation):
    """Vehicle orientation, m = 3, quaternion error; J = [0, R_IB, 0] (Eq. 4.25 with the
    inertial angular velocity instead of Euler rates, so no representation singularity)."""

    def __init__(self, robot: UVMS, target, *, gain=1.0, name: str = "vehicle_orientation") -> None:
        require_floating(robot, name)
        super().__init__(robot, target, "vehicle", gain=gain, name=name)


class VehiclePose(FramePose):
    """Vehicle pose, m = 6: [eta1; rotation vector], J = [J_pos; J_ori] (Eq. 4.26)."""

    def __init__(self, robot: UVMS, target, *, gain=1.0, name: str = "vehicle_pose") -> None:
        require_floating(robot, name)
        super().__init__(robot, target, "vehicle", gain=gain, name=name)


class _EulerAngles:
    """Value and Jacobian of some of (roll, pitch, yaw): J = [0, T(eta2)[rows], 0] (Eq. 2.14)."""

    robot: UVMS
    _rows: list[int]

    def value(self, state) -> np.ndarray:
        return state.rpy[self._rows]

    def jacobian(self, state) -> np.ndarray:
        J = np.zeros((len(self._rows), self.robot.nv))
        J[:, 3:6] = euler_rate_matrix_unchecked(state.rpy)[self._rows]
        return J

    def value_difference(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Angle differences wrapped to [-pi, pi) (roll and yaw jump at +-pi)."""
        return wrap_angle(np.asarray(a) - np.asarray(b))


class _EulerAngleTask(_EulerAngles, EqualityTask):
    def error_from(self, desired: np.ndarray, state, t: float = 0.0) -> np.ndarray:
        """sigma_d - sigma wrapped to [-pi, pi): the shorter way round (Eq. 2.42)."""
        return wrap_angle(desired - self.value(state))


class VehicleAttitude(_EulerAngleTask):
    """Vehicle roll and pitch [rad], m = 2: J = [0, T(eta2)[:2], 0] (§4.3.1, Eq. 2.14).

    Default target: level (0, 0). Singular at pitch = +-pi/2 (raises there).
    """

    _rows = [0, 1]

    def __init__(self, robot: UVMS, target=(0.0, 0.0), *, gain=1.0, name: str = "vehicle_attitude") -> None:
        require_floating(robot, name)
        super().__init__(robot, 2, name, target, gain)


class VehicleHeading(_EulerAngleTask):
    """Vehicle pitch and yaw [rad], m = 2: J = [0, T(eta2)[1:], 0] (§4.3.1, auto-heading).

    The yaw error is wrapped to [-pi, pi). Singular at pitch = +-pi/2 (raises there).
    """

    _rows = [1, 2]

    def __init__(self, robot: UVMS, target, *, gain=1.0, name: str = "vehicle_heading") -> None:
        require_floating(robot, name)
        super().__init__(robot, 2, name, target, gain)


class VehicleDepth(EqualityTask):
    """Vehicle depth z [m] (NED, positive down), m = 1: J = third row of [R_IB, 0, 0] (§4.3.1, auto-depth)."""

    def __init__(self, robot: UVMS, target, *, gain=1.0, name: str = "vehicle_depth") -> None:
        require_floating(robot, name)
        super().__init__(robot, 1, name, target, gain)

    def value(self, state) -> np.ndarray:
        return state.position[2:3].copy()

    def jacobian(self, state) -> np.ndarray:
        J = np.zeros((1, self.robot.nv))
        J[0, :3] = state.R_IB[2]
        return J


class VehicleAngleLimit(_EulerAngles, SetBasedTask):
    """Limit on the vehicle's roll, pitch or yaw [rad], set-based, m = 1 (§4.3.1).

    ``angle`` is ``"roll"``, ``"pitch"`` or ``"yaw"``; ``lower``/``upper`` are the safety
    thresholds (either may be None), the activation thresholds ``activation_margin`` inside and
    the physical ones ``physical_margin`` outside. Yaw is measured in [-pi, pi]; for full control
    assign ``task.thresholds`` a :class:`tasks.Thresholds`.
    """

    def __init__(
        self,
        robot: UVMS,
        angle: str,
        lower: float | None,
        upper: float | None,
        *,
        activation_margin: float = DEFAULT_ANGLE_ACTIVATION_MARGIN,
        physical_margin: float = DEFAULT_ANGLE_PHYSICAL_MARGIN,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        if angle not in _ANGLES:
            raise TaskqpError(f"angle must be one of {', '.join(_ANGLES)}, got {angle!r}")
        name = name or f"vehicle_{angle}_limit"
        require_floating(robot, name)
        thresholds = Thresholds.from_safety(
            lower, upper, activation_margin=activation_margin, physical_margin=physical_margin
        )
        super().__init__(robot, name, thresholds, gain)
        self.angle = angle
        self._rows = [_ANGLES[angle]]


class RollLimit(VehicleAngleLimit):
    """Vehicle roll limit, set-based, m = 1 (§4.3.1); see :class:`VehicleAngleLimit`."""

    def __init__(self, robot: UVMS, lower: float | None, upper: float | None, **options) -> None:
        super().__init__(robot, "roll", lower, upper, **options)


class PitchLimit(VehicleAngleLimit):
    """Vehicle pitch limit, set-based, m = 1 (§4.3.1); see :class:`VehicleAngleLimit`."""

    def __init__(self, robot: UVMS, lower: float | None, upper: float | None, **options) -> None:
        super().__init__(robot, "pitch", lower, upper, **options)


class YawLimit(VehicleAngleLimit):
    """Vehicle yaw limit (e.g. the tether), set-based, m = 1 (§4.3.1); see :class:`VehicleAngleLimit`."""

    def __init__(self, robot: UVMS, lower: float | None, upper: float | None, **options) -> None:
        super().__init__(robot, "yaw", lower, upper, **options)
