"""Ocean current nu_c^I of Eq. (2.19): constant in the inertial frame, or slowly varying as a
first-order Gauss-Markov process (Fossen 2011, §8.3: V_dot + mu V = w), seeded."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.validation import as_count, as_scalar, as_vector


@dataclass(frozen=True, eq=False)
class OceanCurrent:
    """Inertial-frame current [m/s]: ``mean`` plus, when ``sigma > 0``, a Gauss-Markov deviation
    x_dot = -mu x + w with white noise w of intensity ``sigma`` [m/s^2/sqrt(Hz)] per axis.

    ``sample`` discretises it exactly (x_{k+1} = phi x_k + sqrt(sigma^2 (1 - phi^2) / (2 mu)) n_k,
    phi = exp(-mu dt)), so the series does not depend on dt beyond the sampling; the same seed
    gives the same series.
    """

    mean: np.ndarray = field(default_factory=lambda: np.zeros(3))
    mu: float = 0.01
    sigma: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mean", as_vector(self.mean, 3, "current mean"))
        object.__setattr__(self, "mu", as_scalar(self.mu, "current mu", positive=True))
        object.__setattr__(self, "sigma", as_scalar(self.sigma, "current sigma", nonnegative=True))
        object.__setattr__(self, "seed", as_count(self.seed, "current seed"))

    def sample(self, steps: int, dt: float) -> np.ndarray:
        """The current at t = 0, dt, ..., (steps - 1) dt (exact discretisation, seeded).

        Args:
            steps: how many samples.
            dt: sampling time [s].

        Returns:
            (steps, 3) inertial-frame current velocities [m/s].
        """
        dt = as_scalar(dt, "dt", positive=True)
        steps = as_count(steps, "steps")
        series = np.tile(self.mean, (steps, 1))
        if self.sigma == 0.0 or steps == 0:
            return series
        rng = np.random.default_rng(self.seed)
        phi = np.exp(-self.mu * dt)
        spread = self.sigma * np.sqrt((1.0 - phi**2) / (2.0 * self.mu))
        noise = rng.standard_normal((steps, 3)) * spread
        deviation = np.zeros(3)
        for k in range(steps):
            series[k] += deviation
            deviation = phi * deviation + noise[k]
        return series
