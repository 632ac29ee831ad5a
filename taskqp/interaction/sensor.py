"""The wrist force/torque sensor (thesis §4.4.2): the wrench the gripper transmits, in the sensor frame.

The sensor frame S is fixed on the end-effector frame: origin at ``offset`` [m] in EE
coordinates (behind the gripper, on the wrist flange), axes parallel to the EE axes. A
contact wrench (f, tau about the EE origin, inertial frame) is reported as

    f_S = R_IS^T f,   tau_S = R_IS^T (tau + (p_ee - p_S) x f)

plus a constant ``bias`` [N, N m] and, with ``noise`` > 0, zero-mean Gaussian noise of that
standard deviation per component (seeded: the same seed gives the same readings).
:func:`wrench_at_point` turns a reading back into the wrench about any point, inertial frame.
"""

from __future__ import annotations

import numpy as np

from robots.rotations import cross3
from robots.validation import as_scalar, as_vector


def wrench_at_point(
    force: np.ndarray, torque: np.ndarray, origin: np.ndarray, point: np.ndarray
) -> np.ndarray:
    """[f; tau'] with tau' = tau + (origin - point) x f: the same wrench about ``point`` [N, N m]."""
    return np.concatenate((force, torque + cross3(origin - point, force)))


class WrenchSensor:
    """``WrenchSensor(offset, noise=(sigma_f, sigma_tau), bias=..., seed=...)``; ``measure(...)``.

    Args:
        offset: sensor origin in end-effector coordinates [m] (default 0.10 m behind the EE).
        noise: standard deviations (force [N], torque [N m]); (0, 0) for an ideal sensor.
        bias: constant offset added to the reading, six values [N, N m].
        seed: random seed of the noise.
    """

    def __init__(self, offset=(0.0, 0.0, -0.10), *, noise=(0.0, 0.0), bias=None, seed: int = 0) -> None:
        self.offset = as_vector(offset, 3, "offset")
        sigma = as_vector(noise, 2, "noise")
        for value, name in zip(sigma, ("noise force", "noise torque")):
            as_scalar(value, name, nonnegative=True)
        self.sigma = np.repeat(sigma, 3)
        self.bias = np.zeros(6) if bias is None else as_vector(bias, 6, "bias")
        self._rng = np.random.default_rng(seed)

    def origin(self, position: np.ndarray, R: np.ndarray) -> np.ndarray:
        """The sensor origin [m], inertial frame, for an EE at ``position`` with rotation ``R``."""
        return position + R @ self.offset

    def measure(
        self, force: np.ndarray, torque: np.ndarray, position: np.ndarray, R: np.ndarray
    ) -> np.ndarray:
        """The reading [f_S; tau_S] for a contact wrench (f, tau about the EE origin), inertial frame.

        Args:
            force: [N], inertial frame.
            torque: about the EE origin [N m], inertial frame.
            position: EE origin [m].
            R: EE rotation (= sensor rotation) in the inertial frame.
        """
        about_sensor = wrench_at_point(force, torque, position, self.origin(position, R))
        reading = np.concatenate((R.T @ about_sensor[:3], R.T @ about_sensor[3:])) + self.bias
        if np.any(self.sigma > 0.0):
            reading = reading + self.sigma * self._rng.standard_normal(6)
        return reading

    def to_end_effector(self, reading: np.ndarray, position: np.ndarray, R: np.ndarray) -> np.ndarray:
        """A reading turned into the wrench about the EE origin, inertial frame (what Eq. 4.41 takes)."""
        force, torque = R @ reading[:3], R @ reading[3:]
        return wrench_at_point(force, torque, self.origin(position, R), position)
