"""Joint-limit tasks, Eq. (4.31)-(4.32)."""

from __future__ import annotations

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from tasks.base import SetBasedTask, Thresholds

#: Default distance of the activation threshold inside the safety one, and of the physical
#: threshold outside it [rad] (or [m] for prismatic joints).
DEFAULT_ACTIVATION_MARGIN = 0.05
DEFAULT_PHYSICAL_MARGIN = 0.05


class JointLimit(SetBasedTask):
    """q_{i,m} <= q_i <= q_{i,M} (Eq. 4.31); J = e_i^T (Eq. 4.32), joint counted from 0.

    ``lower``/``upper`` are the safety thresholds (either may be None for a one-sided limit);
    the activation thresholds sit ``activation_margin`` inside them and the physical ones
    ``physical_margin`` outside, unless given as keywords.
    """

    def __init__(
        self,
        robot: UVMS,
        joint: int,
        lower: float | None = None,
        upper: float | None = None,
        *,
        activation_margin: float = DEFAULT_ACTIVATION_MARGIN,
        physical_margin: float = DEFAULT_PHYSICAL_MARGIN,
        lower_physical: float | None = None,
        upper_physical: float | None = None,
        lower_activation: float | None = None,
        upper_activation: float | None = None,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        if not isinstance(joint, (int, np.integer)) or not 0 <= joint < robot.n_joints:
            raise TaskqpError(f"joint must be an index in 0..{robot.n_joints - 1}, got {joint!r}")
        thresholds = Thresholds.from_safety(
            lower,
            upper,
            activation_margin=activation_margin,
            physical_margin=physical_margin,
            lower_physical=lower_physical,
            upper_physical=upper_physical,
            lower_activation=lower_activation,
            upper_activation=upper_activation,
        )
        super().__init__(robot, name or f"joint_limit_{joint}", thresholds, gain)
        self.joint = int(joint)
        self._column = robot.nv - robot.n_joints + self.joint
        self._jacobian = np.zeros((1, robot.nv))
        self._jacobian[0, self._column] = 1.0
        self._jacobian.setflags(write=False)

    def value(self, state) -> np.ndarray:
        return state.q[self.joint : self.joint + 1]  # a view: State arrays are read-only

    def jacobian(self, state) -> np.ndarray:
        return self._jacobian


def joint_limits(
    robot: UVMS,
    margin: float = 0.0,
    *,
    activation_margin: float = DEFAULT_ACTIVATION_MARGIN,
    physical_margin: float | None = None,
    gain: float = 1.0,
) -> list[JointLimit]:
    """One :class:`JointLimit` per bounded joint of the arm, from the arm's own limits.

    Args:
        robot: the robot model.
        margin: the safety thresholds sit this far inside the arm's limits [rad or m].
        activation_margin: the activation thresholds sit this much further in [rad or m].
        physical_margin: physical thresholds this far outside the safety ones (default
            ``margin``: the arm's limits) [rad or m].
        gain: K of each activated task [1/s].

    Returns:
        The tasks, in joint order; continuous joints get none.
    """
    tasks = []
    for i, (lo, hi) in enumerate(zip(robot.arm.lower, robot.arm.upper)):
        if not np.isfinite(lo) and not np.isfinite(hi):
            continue
        physical = margin if physical_margin is None else physical_margin
        lower = lo + margin if np.isfinite(lo) else None
        upper = hi - margin if np.isfinite(hi) else None
        tasks.append(
            JointLimit(
                robot,
                i,
                lower,
                upper,
                activation_margin=activation_margin,
                physical_margin=physical,
                gain=gain,
            )
        )
    return tasks
