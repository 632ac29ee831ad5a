"""Gains scaled to a hull, and the PID that matches an adaptive law's linearised gains.

Linearised about rest, the adaptive law (3.4)-(3.5) with the regressor (3.18) acts on each axis
as tau = K_s s + k int(s) dt with s ~ e_dot + lambda e, i.e. as a PID with
K_D = K_s, K_P = K_s lambda + k, K_I = k lambda, where k = K_theta^-1 seen by that axis.
:func:`equivalent_pid` returns that PID, so that a comparison isolates what the thesis argues
about: in which frame the integral action lives (body for the PID, inertial for F and M).
"""

from __future__ import annotations

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_scalar
from robots.vehicle.parameters import VehicleParameters
from taskqp.control.laws import PID, AdaptiveLaw


def adaptive_law(
    vehicle: VehicleParameters,
    *,
    bandwidth: float = 1.0,
    regressor: str = "persistent",
    velocity_only: bool = False,
    theta0=None,
) -> AdaptiveLaw:
    """An adaptive law for ``vehicle`` with lambda = bandwidth [rad/s], K_s = 4 bandwidth M_ii and
    adaptation rates k = bandwidth^2 M_ii per axis (per axis: M s^3 + 4 s^2 + 5 s + 1 at
    bandwidth 1, poles -0.25 and -1.9 +- 0.75j). For ``persistent``/``further_reduced`` only."""
    if not isinstance(vehicle, VehicleParameters):
        raise TaskqpError(f"adaptive_law needs a robots.VehicleParameters, got {type(vehicle).__name__}")
    w = as_scalar(bandwidth, "bandwidth", positive=True)
    if regressor not in ("persistent", "further_reduced"):
        raise TaskqpError(
            f"adaptive_law tunes the reduced regressors (persistent, further_reduced), not {regressor!r}"
        )
    m = np.diag(vehicle.mass_matrix)
    k = w * w * m
    rates = np.array(
        [0.5 * k[4], 0.5 * k[3], 0.25 * (k[3] + k[4]), k[0], k[1], k[2], 0.5 * k[3], 0.5 * k[4], k[5]]
    )
    if regressor == "further_reduced":
        rates = np.r_[k[4], k[3], 0.5 * (k[3] + k[4]), k[0:3]]
    return AdaptiveLaw(
        regressor,
        K_s=4.0 * w * m,
        K_theta=1.0 / rates,
        lambda_p=w,
        lambda_o=w,
        velocity_only=velocity_only,
        theta0=theta0,
    )


def axis_adaptation_rates(law: AdaptiveLaw) -> np.ndarray:
    """k per axis [x, y, z, roll, pitch, yaw]: the integral gain the parameters give each axis at rest."""
    r = 1.0 / law.K_theta
    if law.regressor.name == "persistent":
        return np.array([r[3], r[4], r[5], r[6] + r[1], r[7] + r[0], r[8]])
    if law.regressor.name == "further_reduced":
        return np.array([r[3], r[4], r[5], r[1], r[0], 0.0])
    raise TaskqpError(f"no PID equivalent for the {law.regressor.name!r} regressor")


def equivalent_pid(law: AdaptiveLaw, integral_limit=None) -> PID:
    """The body-frame PID with the adaptive law's linearised gains (module docstring)."""
    k = axis_adaptation_rates(law)
    return PID(K_P=law.K_s * law.lam + k, K_I=k * law.lam, K_D=law.K_s, integral_limit=integral_limit)


def equivalent_pd(law: AdaptiveLaw) -> PID:
    """The same without integral action (plain PD): K_P = K_s lambda, K_D = K_s."""
    return PID(K_P=law.K_s * law.lam, K_I=np.zeros(6), K_D=law.K_s)
