"""Velocity-level tasks for operator commands (§4.3, Fig. 4.13 and 4.15).

:class:`VehicleVelocity` (m = 6) follows a joystick's vehicle velocity command as a pure
feed-forward in the ``"inertial"``, ``"body"`` or ``"yaw_inertial"`` frame; the frames, their
Jacobians and why body-frame commands have no value: docs/tasks.md.
"""

from __future__ import annotations

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.rotations import euler_rate_matrix
from robots.validation import as_vector
from tasks.base import EqualityTask
from tasks.end_effector import rotation_difference, rotation_vector
from tasks.vehicle import require_floating

COMMAND_FRAMES = ("inertial", "body", "yaw_inertial")


class VehicleVelocity(EqualityTask):
    """A commanded vehicle velocity, m = 6, in the ``"inertial"``, ``"body"`` or ``"yaw_inertial"``
    frame (module doc). ``command`` is a 6-vector [m/s, rad/s] or a callable t -> 6-vector;
    change it with :meth:`set_command`. ``reference_rate`` returns it; ``error`` is zero."""

    def __init__(
        self, robot: UVMS, command=(0.0,) * 6, *, frame: str = "body", name: str | None = None
    ) -> None:
        if frame not in COMMAND_FRAMES:
            raise TaskqpError(f"command frame must be one of {', '.join(COMMAND_FRAMES)}, got {frame!r}")
        name = name or f"vehicle_velocity_{frame}"
        require_floating(robot, name)
        self.frame = frame
        self.integrable = frame == "inertial"
        super().__init__(robot, 6, name, command, gain=0.0)

    def set_target(self, target) -> None:
        """Same as :meth:`set_command`: for a velocity task the target is the command.

        Args:
            target: a 6-vector in the task's command frame [m/s, rad/s], or a callable t -> 6-vector.
        """
        if callable(target):
            as_vector(target(0.0), 6, f"{self.name} command at t=0")
            self._command = lambda t: as_vector(target(t), 6, f"{self.name} command")
        else:
            fixed = as_vector(target, 6, f"{self.name} command").copy()
            fixed.setflags(write=False)
            self._command = lambda t: fixed
        self.reference = lambda t: (np.zeros(6), self._command(t))

    def set_command(self, command) -> None:
        """Change the commanded velocity.

        Args:
            command: a 6-vector in the task's command frame [m/s, rad/s], or a callable t -> 6-vector.
        """
        self.set_target(command)

    def command(self, t: float = 0.0) -> np.ndarray:
        """The command at time ``t``.

        Args:
            t: time [s].

        Returns:
            The commanded velocity (6,) [m/s, rad/s] in the task's command frame.
        """
        return self._command(t)

    def value(self, state) -> np.ndarray:
        if not self.integrable:
            raise TaskqpError(
                f"{self.name}: a velocity command in the {self.frame!r} frame has no position-level value "
                "(body-frame velocities are not integrable); use jacobian and reference_rate"
            )
        return np.concatenate((state.position, rotation_vector(state.R_IB)))

    def value_difference(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.concatenate((a[:3] - b[:3], rotation_difference(a[3:], b[3:])))

    def jacobian(self, state) -> np.ndarray:
        J = np.zeros((6, self.robot.nv))
        if self.frame == "inertial":
            J[:3, :3] = state.R_IB
            J[3:, 3:6] = state.R_IB
        else:
            J[:, :6] = np.eye(6)
            if self.frame == "yaw_inertial":
                J[5, 3:6] = euler_rate_matrix(state.rpy)[2]
        return J

    def error_from(self, desired: np.ndarray, state, t: float = 0.0) -> np.ndarray:
        """Zero: a velocity command has no position error to feed back."""
        return np.zeros(6)

    def reference_rate(self, state, t: float = 0.0) -> np.ndarray:
        """The commanded velocity at time t."""
        return self._command(t)
