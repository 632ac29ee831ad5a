"""Arm manipulability, Eq. (4.33)-(4.35): a set-based minimum, and an optimisation (gradient)
task whose pseudo-inverse step is the projected-gradient step K J_w^T (derivation:
docs/tasks.md). w(q) depends on the joints only: J_w = [0 ... 0, dw/dq].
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

    def error_from(self, desired: np.ndarray, state, t: float = 0.0) -> np.ndarray:
        """||dw/dq||^2: the rate at which w rises along zeta = dw/dq; 0 at a stationary point of w."""
        gradient = self.robot.manipulability_gradient(state, self.frame)
        return np.array([gradient @ gradient])
