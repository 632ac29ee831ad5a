"""Navigation sensors with noise and their own rates (sample-and-hold), seeded.

The measured state has the layout of the rigid plant state, ``[eta1 (3), Q (4), nu (6)]``.
Each channel is refreshed at its own rate with white Gaussian noise and held in between
(zero-order hold); :meth:`NavigationSensors.sample` returns, per control sample, the noise to
add and a 0/1 flag saying whether that channel refreshes at that sample. The defaults are
typical datasheet orders of magnitude (documented estimates, not a particular product):

| channel | stands for | rate | noise (1 sigma) |
|---|---|---|---|
| north/east position | USBL fix (about 1% of a 15 m slant range) | 1 Hz | 0.15 m |
| depth | pressure sensor | 10 Hz | 0.02 m |
| roll, pitch | AHRS | 50 Hz | 0.1 deg |
| heading | AHRS / north-seeking gyro | 50 Hz | 0.5 deg |
| body linear velocity | DVL bottom lock | 5 Hz | 0.01 m/s |
| body angular velocity | IMU gyros | 100 Hz | 0.002 rad/s |
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_scalar

#: channel -> (columns of the 13-vector noise it perturbs, rate attribute, sigma attribute)
CHANNELS = {
    "position_xy": ((0, 1), "usbl_rate", "usbl_sigma"),
    "depth": ((2,), "depth_rate", "depth_sigma"),
    "attitude": ((3, 4, 5), "ahrs_rate", "ahrs_sigma"),
    "linear_velocity": ((7, 8, 9), "dvl_rate", "dvl_sigma"),
    "angular_velocity": ((10, 11, 12), "gyro_rate", "gyro_sigma"),
}
MEASUREMENT_SIZE = 13


@dataclass(frozen=True)
class NavigationSensors:
    """Rates [Hz] and noise standard deviations (SI; ``ahrs_sigma`` = (roll/pitch, heading) [rad]).

    The attitude noise is a small rotation vector applied in the body frame; it is returned in
    columns 3-5 of the noise (column 6 unused) and applied by the loop as Q * exp(delta / 2).
    """

    usbl_rate: float = 1.0
    usbl_sigma: float = 0.15
    depth_rate: float = 10.0
    depth_sigma: float = 0.02
    ahrs_rate: float = 50.0
    ahrs_sigma: tuple[float, float] = (np.deg2rad(0.1), np.deg2rad(0.5))
    dvl_rate: float = 5.0
    dvl_sigma: float = 0.01
    gyro_rate: float = 100.0
    gyro_sigma: float = 0.002

    def __post_init__(self) -> None:
        for _, rate, sigma in CHANNELS.values():
            as_scalar(getattr(self, rate), f"sensors.{rate}", positive=True)
            for value in np.atleast_1d(getattr(self, sigma)):
                as_scalar(value, f"sensors.{sigma}", nonnegative=True)

    @classmethod
    def ideal(cls) -> NavigationSensors:
        """Noise-free sensors refreshed every sample (the true state)."""
        return cls(
            usbl_rate=1e9,
            usbl_sigma=0.0,
            depth_rate=1e9,
            depth_sigma=0.0,
            ahrs_rate=1e9,
            ahrs_sigma=(0.0, 0.0),
            dvl_rate=1e9,
            dvl_sigma=0.0,
            gyro_rate=1e9,
            gyro_sigma=0.0,
        )

    def sample(self, steps: int, dt: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """(noise (steps, 13), refresh flags (steps, 13)) for samples t = 0, dt, ...; a channel
        refreshes every round(1 / (rate dt)) samples (at least every sample), first at t = 0.

        Args:
            steps: number of control samples.
            dt: the control sample time [s].
            seed: the random seed (same seed, same series).
        Returns:
            The noise to add to the true state at a refresh and the 0/1 refresh flags.
        """
        dt = as_scalar(dt, "dt", positive=True)
        if int(steps) < 0:
            raise TaskqpError(f"steps must be >= 0, got {steps}")
        steps = int(steps)
        rng = np.random.default_rng(seed)
        noise = np.zeros((steps, MEASUREMENT_SIZE))
        flags = np.zeros((steps, MEASUREMENT_SIZE))
        flags[:, 6] = 1.0  # the quaternion's 4th component follows the attitude channel
        for columns, rate, sigma in CHANNELS.values():
            period = max(1, int(round(1.0 / (getattr(self, rate) * dt))))
            sig = np.atleast_1d(getattr(self, sigma)).astype(float)
            if rate == "ahrs_rate":
                sig = np.array([sig[0], sig[0], sig[-1]])
            cols = list(columns)
            noise[:, cols] = rng.standard_normal((steps, len(cols))) * sig
            refresh = (np.arange(steps) % period == 0).astype(float)
            flags[:, cols] = refresh[:, None]
            if rate == "ahrs_rate":
                flags[:, 6] = refresh
        return noise, flags
