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
        return axis_integral_rates(r)
    if law.regressor.name == "further_reduced":
        return np.array([r[3], r[4], r[5], r[1], r[0], 0.0])
    raise TaskqpError(f"no PID equivalent for the {law.regressor.name!r} regressor")


def axis_integral_rates(rates) -> np.ndarray:
    """The integral rate per axis [x, y, z, roll, pitch, yaw] [N/m, N m/rad] of the persistent
    regressor (3.18) with per-parameter adaptation rates Gamma = K_theta^-1 (3.5), at R = I.

    With theta_dot = Gamma Y^T s and tau = Y theta + K_s s, at rest (R_I^B = I) Y has the columns
    [[0, I, 0], [S(e_z), 0, I]]: F_i adds Gamma_F,i int(s_i) to axis i, M_i likewise to the
    rotational axes, and GB enters through S(e_z) Gamma_GB S(e_z)^T = diag(Gamma_GB,y,
    Gamma_GB,x, 0). So k = [G_Fx, G_Fy, G_Fz, G_Mx + G_GBy, G_My + G_GBx, G_Mz]: the axis behaves as
    the PI tau = K_P s + K_I int(s) with K_P = K_s and K_I = k (in body axes at R = I; the
    adaptive integral lives in the inertial frame, the difference the thesis argues about).
    """
    r = np.asarray(rates, dtype=float)
    if r.shape != (9,):
        raise TaskqpError(f"rates must have the 9 entries of the persistent regressor, got shape {r.shape}")
    return np.array([r[3], r[4], r[5], r[6] + r[1], r[7] + r[0], r[8]])


def matched_adaptation_rates(K_I, restoring_share: float = 0.5) -> np.ndarray:
    """Per-parameter rates Gamma (9) whose :func:`axis_integral_rates` equal ``K_I`` (6) exactly.

    Roll and pitch split their K_I between the restoring parameters GB_y, GB_x and the moments
    M_x, M_y (``restoring_share`` to GB); GB_z, which no axis sees at rest, gets the mean of the
    roll and pitch GB rates.
    """
    k = np.asarray(K_I, dtype=float)
    if k.shape != (6,) or np.any(k < 0.0):
        raise TaskqpError(f"K_I must be 6 values >= 0, got {K_I!r}")
    share = as_scalar(restoring_share, "restoring_share", nonnegative=True)
    if share > 1.0:
        raise TaskqpError(f"restoring_share must be in [0, 1], got {share}")
    gb_x, gb_y = share * k[4], share * k[3]
    return np.array([gb_x, gb_y, 0.5 * (gb_x + gb_y), k[0], k[1], k[2], k[3] - gb_y, k[4] - gb_x, k[5]])


def equivalent_pid(law: AdaptiveLaw, integral_limit=None) -> PID:
    """The body-frame PID with the adaptive law's linearised gains (module docstring)."""
    k = axis_adaptation_rates(law)
    return PID(K_P=law.K_s * law.lam + k, K_I=k * law.lam, K_D=law.K_s, integral_limit=integral_limit)


def equivalent_pd(law: AdaptiveLaw) -> PID:
    """The same without integral action (plain PD): K_P = K_s lambda, K_D = K_s."""
    return PID(K_P=law.K_s * law.lam, K_I=np.zeros(6), K_D=law.K_s)
