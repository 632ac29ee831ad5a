"""The UVMS adaptive law, Eq. (3.44)-(3.45), with the reduced recursive regressor of §3.2.1.

tau_c = Y_bar(R, q) theta_hat + K_s s (3.44), theta_hat_dot = K_theta^-1 Y_bar^T s (3.45), with s of
Eq. (3.1)-(3.3) on the vehicle pose as in :class:`taskqp.control.laws.AdaptiveLaw`. ``arm_knowledge``
keeps the arm's columns (9 + 6n parameters, Eq. 3.18 for the vehicle and 3.22 per link); without it
only Y_0 of Eq. (3.18) remains and the law is :class:`~taskqp.control.laws.AdaptiveLaw` exactly.
Same numpy / CasADi pairing as the vehicle laws, so it code-generates with the rest of a step.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_scalar, as_vector
from taskqp.control.laws import LawOutput, _gains, pose_error, pose_error_sx
from taskqp.control.recursive import Chain, parameter_names, reduced_regressor, reduced_regressor_sx


class RecursiveAdaptiveLaw:
    """Eq. (3.44)-(3.45) for a vehicle carrying ``chain``; ``step`` also takes the joint positions q.

    ``K_s`` (6), ``K_theta`` (9 for the vehicle), ``K_theta_links`` (6, the same for every link, or
    6n; default the vehicle's GB and F entries), ``lambda_p``/``lambda_o`` of Eq. (3.1); ``theta0``
    the initial estimate (9 or 9 + 6n).
    """

    uses_joints = True

    def __init__(
        self,
        chain: Chain,
        *,
        K_s,
        K_theta,
        K_theta_links=None,
        lambda_p: float = 1.0,
        lambda_o: float = 1.0,
        arm_knowledge: bool = True,
        theta0=None,
    ) -> None:
        if not isinstance(chain, Chain):
            raise TaskqpError(f"chain must be a taskqp.control.recursive.Chain, got {type(chain).__name__}")
        self.chain = chain
        self.arm_knowledge = bool(arm_knowledge)
        n = chain.n_joints
        self.names = parameter_names(n, self.arm_knowledge)
        self.size = len(self.names)
        self.K_s = _gains(K_s, 6, "K_s", positive=True)
        rates = [_gains(K_theta, 9, "K_theta", positive=True)]
        if self.arm_knowledge:
            links = rates[0][:6] if K_theta_links is None else np.atleast_1d(np.asarray(K_theta_links, float))
            if links.shape[0] not in (6, 6 * n):
                raise TaskqpError(
                    f"K_theta_links must have 6 (one link) or {6 * n} entries, got {links.shape[0]}"
                )
            rates.append(_gains(np.resize(links, 6 * n), 6 * n, "K_theta_links", positive=True))
        self.K_theta = np.concatenate(rates)
        self.lam = np.r_[
            np.full(3, as_scalar(lambda_p, "lambda_p", positive=True)),
            np.full(3, as_scalar(lambda_o, "lambda_o", positive=True)),
        ]
        self.theta0 = np.zeros(self.size) if theta0 is None else as_vector(theta0, self.size, "theta0")
        self.n_states = self.size

    @property
    def parameter_names(self) -> tuple[str, ...]:
        return self.names

    def initial_state(self, theta0=None) -> np.ndarray:
        return self.theta0.copy() if theta0 is None else as_vector(theta0, self.size, "theta0")

    def regressor(self, R_IB: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Y_bar(R_IB, q), 6 x size."""
        return reduced_regressor(self.chain, R_IB, q, self.arm_knowledge)

    def step(self, p, quaternion, nu, ref, z, dt: float, q=None) -> LawOutput:
        if q is None:
            raise TaskqpError("RecursiveAdaptiveLaw.step needs the joint positions q")
        R, e, nu_d = pose_error(p, quaternion, ref)
        s = nu_d + self.lam * e - nu
        Y = self.regressor(R, q)
        tau = Y @ z + self.K_s * s
        return LawOutput(tau, z + dt * (Y.T @ s) / self.K_theta, e, s)

    def symbolic(self, p, quaternion, nu, ref, z, dt: float, q=None) -> LawOutput:
        if q is None:
            raise TaskqpError("RecursiveAdaptiveLaw.symbolic needs the joint positions q")
        R, e, nu_d = pose_error_sx(p, quaternion, ref)
        s = nu_d + ca.DM(self.lam) * e - nu
        Y = reduced_regressor_sx(self.chain, R, q, self.arm_knowledge)
        tau = ca.mtimes(Y, z) + ca.DM(self.K_s) * s
        return LawOutput(tau, z + dt * ca.mtimes(Y.T, s) / ca.DM(self.K_theta), e, s)

    def __repr__(self) -> str:
        arm = (
            f"with arm knowledge, {self.size} parameters"
            if self.arm_knowledge
            else "vehicle only, 9 parameters"
        )
        return f"RecursiveAdaptiveLaw(Eq. 3.44-3.45, reduced 3.18 + 3.22, {arm})"
