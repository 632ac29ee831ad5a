"""Arm manipulability, Eq. (4.33)-(4.35): a set-based minimum, and an optimisation (gradient) task.

w(q) = sqrt(det(J_arm J_arm^T)) depends on the joints only, so both tasks have the Jacobian
J_w = [0 ... 0, dw/dq] (1 x nv), with dw/dq from :meth:`robots.UVMS.manipulability_gradient`
(analytic; finite at singular configurations, where it is a one-sided derivative).

**The gradient task.** :class:`ManipulabilityGradient` is an equality task with value w and
Jacobian J_w whose "error" is ||dw/dq||^2 and desired rate 0, so its CLIK reference
(Eq. 2.43) is K ||dw/dq||^2 and the pseudo-inverse step is exactly the gradient step of the
projected-gradient method:

    zeta = J_w^+ K ||dw/dq||^2 = K dw/dq / ||dw/dq||^2 * ||dw/dq||^2 = K J_w^T.

At a lower priority it climbs w in the null space of the tasks above; where dw/dq = 0 (a
stationary point of w, e.g. a maximum) the row and the reference are both zero, so the task
asks for nothing, never NaN.
"""

from __future__ import annotations

import numpy as np

from robots import UVMS
from robots.validation import as_scalar
from tasks.base import EqualityTask, SetBasedTask, Thresholds


class _ManipulabilityValue:
    robot: UVMS
    frame: str

    def value(self, state) -> np.ndarray:
        return np.array([self.robot.manipulability(state, self.frame)])

    def jacobian(self, state) -> np.ndarray:
        J = np.zeros((1, self.robot.nv))
        J[0, self.robot.arm_slice] = self.robot.manipulability_gradient(state, self.frame)
        return J


class ManipulabilityLimit(_ManipulabilityValue, SetBasedTask):
    """w >= w_m (Eq. 4.33), set-based, m = 1; J = [0, dw/dq].

    ``minimum`` is the safety threshold w_m; the activation threshold sits ``activation_margin``
    above it (default a quarter of ``minimum``), the physical one at ``physical`` (default 0:
    the singularity itself). ``frame`` is the frame whose arm Jacobian defines w (Eq. 4.35).
    """

    def __init__(
        self,
        robot: UVMS,
        minimum: float,
        *,
        frame: str = "ee",
        activation_margin: float | None = None,
        physical: float = 0.0,
        gain: float = 1.0,
        name: str = "manipulability_limit",
    ) -> None:
        robot.frame_id(frame)
        self.frame = frame
        minimum = as_scalar(minimum, f"{name} minimum", positive=True)
        margin = 0.25 * minimum if activation_margin is None else activation_margin
        thresholds = Thresholds.from_safety(lower=minimum, activation_margin=margin, lower_physical=physical)
        super().__init__(robot, name, thresholds, gain)


class ManipulabilityGradient(_ManipulabilityValue, EqualityTask):
    """Maximise w (Eq. 4.34) by its gradient, m = 1: value w, J = [0, dw/dq], reference
    K ||dw/dq||^2 so the pseudo-inverse step is K dw/dq (module doc). ``gain`` is K."""

    def __init__(
        self, robot: UVMS, *, frame: str = "ee", gain: float = 1.0, name: str = "manipulability_gradient"
    ) -> None:
        robot.frame_id(frame)
        self.frame = frame
        super().__init__(robot, 1, name, 0.0, gain)

    def error(self, state, t: float = 0.0) -> np.ndarray:
        """||dw/dq||^2: the rate at which w rises along zeta = dw/dq; 0 at a stationary point of w."""
        gradient = self.robot.manipulability_gradient(state, self.frame)
        return np.array([gradient @ gradient])
