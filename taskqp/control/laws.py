"""Vehicle control laws in the body frame: the adaptive law (3.1)-(3.5) and its velocity-only
variant (3.47), and the PID / PI baselines with anti-windup.

A law is a pure function of (vehicle pose, twist, reference, its own state, dt); each has a
numpy ``step`` and a CasADi ``symbolic`` twin with the same meaning, so that a whole simulated
step can be code-generated. The reference row is ``[p_d (3), Q_d (4), v_d^I (3), omega_d^I (3)]``:
desired NED position [m], attitude quaternion, inertial linear and angular velocity [m/s, rad/s];
nu_d is their projection on the body axes. Discrete updates are explicit Euler at the sample time.
"""

from __future__ import annotations

from typing import NamedTuple

import casadi as ca
import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_flag, as_scalar, as_vector
from robots.vehicle.hydrodynamics import cross
from robots.vehicle.model import rotation
from taskqp.control import symbolic as sx
from taskqp.control.regressors import Regressor, regressor

REFERENCE_SIZE = 13


class LawOutput(NamedTuple):
    """tau_c [N, N m], the law's next state, the pose error e (3.2) and s (3.3 or 3.47)."""

    tau: object
    state: object
    error: object
    s: object


def body_quaternion_error(q: np.ndarray, q_d: np.ndarray) -> np.ndarray:
    """Vector part of Q^-1 * Q_d (body frame), sign chosen for the shorter rotation: eps~ of Eq. (3.2)."""
    eta, eps = q[0], q[1:]
    eta_d, eps_d = q_d[0], q_d[1:]
    eps_t = eta * eps_d - eta_d * eps - cross(eps, eps_d)
    return -eps_t if eta * eta_d + eps @ eps_d < 0.0 else eps_t


def pose_error(p, q, ref) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(R_IB, e, nu_d): e = [R_I^B (p_d - p); eps~] of Eq. (3.2), nu_d the reference twist in body axes."""
    R = rotation(q)
    e = np.concatenate((R.T @ (ref[0:3] - p), body_quaternion_error(q, ref[3:7])))
    nu_d = np.concatenate((R.T @ ref[7:10], R.T @ ref[10:13]))
    return R, e, nu_d


def pose_error_sx(p, q, ref):
    """CasADi twin of :func:`pose_error`."""
    R = sx.rotation(q)
    eta, eps, eta_d, eps_d = q[0], q[1:4], ref[3], ref[4:7]
    eps_t = eta * eps_d - eta_d * eps - sx.cross(eps, eps_d)
    eps_t = ca.if_else(eta * eta_d + ca.dot(eps, eps_d) < 0, -eps_t, eps_t)
    e = ca.vertcat(ca.mtimes(R.T, ref[0:3] - p), eps_t)
    nu_d = ca.vertcat(ca.mtimes(R.T, ref[7:10]), ca.mtimes(R.T, ref[10:13]))
    return R, e, nu_d


def _gains(values, size: int, name: str, *, positive: bool) -> np.ndarray:
    g = as_vector(values, None, name)
    if g.shape[0] not in (1, size):
        raise TaskqpError(f"{name} must be a scalar or have {size} entries, got {g.shape[0]}")
    g = np.broadcast_to(g, (size,)).astype(float)
    if np.any(g < 0.0) or (positive and np.any(g == 0.0)):
        raise TaskqpError(f"{name} must be {'> 0' if positive else '>= 0'} element-wise, got {g}")
    return g


class AdaptiveLaw:
    """tau_c = Y theta_hat + K_s s (3.4), theta_hat_dot = K_theta^-1 Y^T s (3.5),
    s = nu_ref - nu with nu_ref = nu_d + diag(lambda_p I, lambda_o I) e (3.1, 3.3), or, with
    ``velocity_only``, s = nu_d - nu (3.47).

    ``regressor``: ``persistent`` (3.18, the thesis' choice), ``further_reduced`` (3.22) or
    ``full`` (2.21; nu_ref_dot by a backward difference of nu_ref, zero at the first sample).
    Gains are the diagonals of K_s (6) and K_theta (one per parameter).
    """

    def __init__(
        self,
        regressor_name: str = "persistent",
        *,
        K_s,
        K_theta,
        lambda_p: float = 1.0,
        lambda_o: float = 1.0,
        velocity_only: bool = False,
        theta0=None,
    ) -> None:
        self.regressor: Regressor = regressor(regressor_name)
        self.K_s = _gains(K_s, 6, "K_s", positive=True)
        self.K_theta = _gains(K_theta, self.regressor.size, "K_theta", positive=True)
        self.lam = np.r_[
            np.full(3, as_scalar(lambda_p, "lambda_p", positive=True)),
            np.full(3, as_scalar(lambda_o, "lambda_o", positive=True)),
        ]
        self.velocity_only = as_flag(velocity_only, "velocity_only")
        self.theta0 = (
            np.zeros(self.regressor.size)
            if theta0 is None
            else as_vector(theta0, self.regressor.size, "theta0")
        )
        self._memory = 7 if self.regressor.uses_reference_rate else 0
        self.n_states = self.regressor.size + self._memory

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return self.regressor.parameter_names

    def initial_state(self, theta0=None) -> np.ndarray:
        theta = self.theta0 if theta0 is None else as_vector(theta0, self.regressor.size, "theta0")
        return np.concatenate((theta, np.zeros(self._memory)))

    def step(self, p, q, nu, ref, z, dt: float) -> LawOutput:
        R, e, nu_d = pose_error(p, q, ref)
        nu_ref = nu_d if self.velocity_only else nu_d + self.lam * e
        s = nu_ref - nu
        n = self.regressor.size
        theta = z[:n]
        nu_ref_dot = z[-1] * (nu_ref - z[n : n + 6]) / dt if self._memory else None
        Y = self.regressor.matrix(R.T, nu, nu_ref, nu_ref_dot)
        tau = Y @ theta + self.K_s * s
        theta_next = theta + dt * (Y.T @ s) / self.K_theta
        state = np.concatenate((theta_next, nu_ref, [1.0])) if self._memory else theta_next
        return LawOutput(tau, state, e, s)

    def symbolic(self, p, q, nu, ref, z, dt: float) -> LawOutput:
        R, e, nu_d = pose_error_sx(p, q, ref)
        nu_ref = nu_d if self.velocity_only else nu_d + ca.DM(self.lam) * e
        s = nu_ref - nu
        n = self.regressor.size
        theta = z[0:n]
        nu_ref_dot = z[n + 6] * (nu_ref - z[n : n + 6]) / dt if self._memory else None
        Y = self.regressor.symbolic(R.T, nu, nu_ref, nu_ref_dot)
        tau = ca.mtimes(Y, theta) + ca.DM(self.K_s) * s
        theta_next = theta + dt * ca.mtimes(Y.T, s) / ca.DM(self.K_theta)
        state = ca.vertcat(theta_next, nu_ref, 1) if self._memory else theta_next
        return LawOutput(tau, state, e, s)

    def __repr__(self) -> str:
        kind = "velocity-only (3.47)" if self.velocity_only else "pose (3.1)-(3.5)"
        return f"AdaptiveLaw({self.regressor.name} regressor, Eq. {self.regressor.equation}, {kind})"


class _ClampedIntegral:
    """Anti-windup by clamping: the integral wrench w_I = K_I int(x) dt stays within +-limit [N, N m]
    (no clamp when ``integral_limit`` is None)."""

    n_states = 6

    def __init__(self, K_I, integral_limit) -> None:
        self.K_I = _gains(K_I, 6, "K_I", positive=False)
        self.limit = (
            np.full(6, np.inf)
            if integral_limit is None
            else _gains(integral_limit, 6, "integral_limit", positive=True)
        )

    def initial_state(self, integral=None) -> np.ndarray:
        return np.zeros(6) if integral is None else as_vector(integral, 6, "integral wrench")

    def _next(self, w, x, dt):
        return np.clip(w + dt * self.K_I * x, -self.limit, self.limit)

    def _next_sx(self, w, x, dt):
        lim = ca.DM(self.limit)
        return ca.fmin(ca.fmax(w + dt * ca.DM(self.K_I) * x, -lim), lim)


class PID(_ClampedIntegral):
    """Body-frame PID on the pose error of Eq. (3.2): tau_c = K_P e + K_D (nu_d - nu) + w_I,
    w_I_dot = K_I e, clamped (anti-windup). K_I = 0 gives the plain PD."""

    def __init__(self, K_P, K_I, K_D, integral_limit=None) -> None:
        super().__init__(K_I, integral_limit)
        self.K_P = _gains(K_P, 6, "K_P", positive=False)
        self.K_D = _gains(K_D, 6, "K_D", positive=False)

    def step(self, p, q, nu, ref, z, dt: float) -> LawOutput:
        _, e, nu_d = pose_error(p, q, ref)
        s = nu_d - nu
        return LawOutput(self.K_P * e + self.K_D * s + z, self._next(z, e, dt), e, s)

    def symbolic(self, p, q, nu, ref, z, dt: float) -> LawOutput:
        _, e, nu_d = pose_error_sx(p, q, ref)
        s = nu_d - nu
        return LawOutput(ca.DM(self.K_P) * e + ca.DM(self.K_D) * s + z, self._next_sx(z, e, dt), e, s)

    def __repr__(self) -> str:
        return "PID(body frame, pose error)" if self.K_I.any() else "PD(body frame, pose error)"


class VelocityPI(_ClampedIntegral):
    """The ROBUST baseline of §3.4: tau_c = K_P s + w_I, w_I_dot = K_I s, s = nu_d - nu (3.47)."""

    def __init__(self, K_P, K_I, integral_limit=None) -> None:
        super().__init__(K_I, integral_limit)
        self.K_P = _gains(K_P, 6, "K_P", positive=False)

    def step(self, p, q, nu, ref, z, dt: float) -> LawOutput:
        _, e, nu_d = pose_error(p, q, ref)
        s = nu_d - nu
        return LawOutput(self.K_P * s + z, self._next(z, s, dt), e, s)

    def symbolic(self, p, q, nu, ref, z, dt: float) -> LawOutput:
        _, e, nu_d = pose_error_sx(p, q, ref)
        s = nu_d - nu
        return LawOutput(ca.DM(self.K_P) * s + z, self._next_sx(z, s, dt), e, s)

    def __repr__(self) -> str:
        return "VelocityPI(body frame, Eq. 3.47)"
