"""Thrusters: the TCM from positions and directions (Eq. 2.26-2.30), allocation by weighted
pseudo-inverse with saturation, Yoerger's propeller model (Eq. 3.23-3.25) and the distortion
matrix K_eq (Eq. 3.30-3.32)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_matrix, as_scalar, as_vector


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True, eq=False)
class ThrusterLayout:
    """Thruster i sits at ``positions[i]`` [m] (body frame) and pushes along the unit vector
    ``directions[i]``; ``tcm`` is B_v of Eq. (2.26), column i = [d_i; r_i x d_i].

    For horizontal thrusters in the body xy plane, d = [c_theta, s_theta, 0], the column is
    [c_theta, s_theta, 0, 0, 0, r_x s_theta - r_y c_theta] as in Eq. (2.28)-(2.30).
    """

    positions: np.ndarray
    directions: np.ndarray
    tcm: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        positions = np.asarray(self.positions, dtype=float)
        count = positions.shape[0] if positions.ndim == 2 else 0
        positions = as_matrix(positions, (count, 3), "thruster positions")
        directions = as_matrix(self.directions, (count, 3), "thruster directions")
        norms = np.linalg.norm(directions, axis=1)
        if count == 0 or np.any(norms < 1e-9):
            raise TaskqpError("thruster directions must be non-zero 3-vectors, one per thruster")
        directions = directions / norms[:, None]
        tcm = np.vstack((directions.T, np.cross(positions, directions).T))
        if np.linalg.matrix_rank(tcm) < 6:
            raise TaskqpError(
                f"the thruster layout does not actuate all 6 DOF (TCM rank {np.linalg.matrix_rank(tcm)})"
            )
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "directions", directions)
        object.__setattr__(self, "tcm", tcm)

    @property
    def count(self) -> int:
        return self.positions.shape[0]


def bluerov2_heavy_layout(horizontal_height: float = 0.085) -> ThrusterLayout:
    """The 8-thruster BlueROV2 Heavy (von Benzon et al. 2022, Table A1; the layout of Fig. 2.5).

    T1-T4 horizontal at J3(alpha) [0.156, 0.111, h], alpha = 0, 5.05, 1.91, pi, pushing along
    J3(beta) [1, -1, 0]/sqrt2, beta = 0, pi/2, 3pi/2, pi (the paper's 3pi/4 is a typo); T5-T8
    vertical at J3(gamma) [0.120, 0.218, 0], gamma = 0, 4.15, 1.01, pi, pushing along -z.
    ``horizontal_height = 0`` gives the planar layout of Fig. 2.5, whose horizontal thrusters
    produce no roll or pitch moment.
    """
    h = as_scalar(horizontal_height, "horizontal_height")
    positions, directions = [], []
    for alpha, beta in zip((0.0, 5.05, 1.91, np.pi), (0.0, np.pi / 2, 3 * np.pi / 2, np.pi)):
        positions.append(_rot_z(alpha) @ np.array([0.156, 0.111, h]))
        directions.append(_rot_z(beta) @ np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0))
    for gamma in (0.0, 4.15, 1.01, np.pi):
        positions.append(_rot_z(gamma) @ np.array([0.120, 0.218, 0.0]))
        directions.append(np.array([0.0, 0.0, -1.0]))
    return ThrusterLayout(np.array(positions), np.array(directions))


class Allocation(NamedTuple):
    """Thrusts [N] after saturation, the wrench they produce [N, N m], and which saturated."""

    thrust: np.ndarray
    wrench: np.ndarray
    saturated: np.ndarray

    @property
    def any_saturated(self) -> bool:
        return bool(self.saturated.any())


class Allocator:
    """u = W^-1 B^T (B W^-1 B^T)^-1 tau (the weighted pseudo-inverse of B), clipped to +-limit.

    Unsaturated, B u = tau exactly (B has full row rank); a saturated thruster is reported in
    :attr:`Allocation.saturated` and the wrench actually produced is returned.
    """

    def __init__(self, tcm: np.ndarray, limits, weights=None) -> None:
        tcm = np.asarray(tcm, dtype=float)
        count = tcm.shape[1] if tcm.ndim == 2 else 0
        self.tcm = as_matrix(tcm, (6, count), "tcm")
        self.limits = np.broadcast_to(
            as_vector(np.atleast_1d(limits), None, "thrust limits"), (count,)
        ).copy()
        if np.any(self.limits <= 0.0):
            raise TaskqpError(f"thrust limits must be > 0, got {self.limits}")
        w = np.ones(count) if weights is None else as_vector(weights, count, "allocation weights")
        if np.any(w <= 0.0):
            raise TaskqpError(f"allocation weights must be > 0, got {w}")
        W_inv = np.diag(1.0 / w)
        self.pseudo_inverse = W_inv @ self.tcm.T @ np.linalg.inv(self.tcm @ W_inv @ self.tcm.T)

    def allocate(self, tau) -> Allocation:
        tau = as_vector(tau, 6, "tau")
        u = self.pseudo_inverse @ tau
        clipped = np.clip(u, -self.limits, self.limits)
        return Allocation(clipped, self.tcm @ clipped, np.abs(u) > self.limits)


@dataclass(frozen=True)
class YoergerThruster:
    """Yoerger, Cooke, Slotine 1990: n_dot = -alpha n|n| + beta v_m (3.23), T = C_t n|n| (3.24),
    with the current degradation T = C_t n|n| k1 exp(k2 u_a) of Eq. (3.25), u_a the relative
    water speed along the thrust axis ([0 1 0] R_th^T nu_r in the thesis' thruster frame).

    Units: n [rad/s], v_m [V], alpha [1/rad], beta [rad/(V s^2)], C_t [N s^2/rad^2], k2 [s/m].
    """

    alpha: float
    beta: float
    c_t: float
    v_max: float
    k1: float = 1.0
    k2: float = 0.0

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "c_t", "v_max", "k1"):
            as_scalar(getattr(self, name), f"thruster {name}", positive=True)
        as_scalar(self.k2, "thruster k2")

    @property
    def steady_state_gain(self) -> float:
        """K_inf = C_t beta / alpha [N/V]: at steady state n|n| = beta v / alpha, so T = K_inf v."""
        return self.c_t * self.beta / self.alpha

    @property
    def max_thrust(self) -> float:
        return self.steady_state_gain * self.v_max

    def shaft_acceleration(self, n: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Eq. (3.23) [rad/s^2]."""
        return -self.alpha * n * np.abs(n) + self.beta * v

    def thrust(self, n: np.ndarray, axial_speed: np.ndarray) -> np.ndarray:
        """Eq. (3.25) [N] (Eq. 3.24 when k1 = 1, k2 = 0)."""
        return self.c_t * n * np.abs(n) * self.k1 * np.exp(self.k2 * axial_speed)


def t200(k1: float = 1.0, k2: float = -0.5) -> YoergerThruster:
    """A Yoerger model sized to the BlueROV2 Heavy's T200 thrusters (not a published fit).

    From von Benzon et al. 2022: 30.4 N at full input (their F(1)), ~13 rad/s dominant pole of
    K(s); with v_max = 16 V and n_max = 3800 rpm this gives C_t = T_max / n_max^2,
    beta / alpha = n_max^2 / v_max and a linearised time constant 1 / (2 alpha n_max) = 0.076 s.
    k1, k2 of Eq. (3.25) are illustrative (the thesis' ref. [58] values are not printed):
    k2 = -0.5 s/m loses 13% of thrust at 0.28 m/s of inflow along the axis.
    """
    n_max = 3800.0 * 2.0 * np.pi / 60.0
    v_max = 16.0
    t_max = 30.4
    alpha = 1.0 / (2.0 * 0.076 * n_max)
    return YoergerThruster(
        alpha=alpha, beta=alpha * n_max**2 / v_max, c_t=t_max / n_max**2, v_max=v_max, k1=k1, k2=k2
    )


def axial_speeds(layout: ThrusterLayout, nu_r: np.ndarray) -> np.ndarray:
    """u_a,i = d_i^T nu_r1: the vehicle's speed through the water along each thrust axis [m/s]."""
    return layout.directions @ nu_r[:3]


def effective_gains(
    thruster: YoergerThruster, n: np.ndarray, v: np.ndarray, axial_speed: np.ndarray
) -> np.ndarray:
    """K_i of Eq. (3.27): thrust over voltage at this instant [N/V]. Where |v_i| < 1e-9 V the
    ratio is undefined and the quasi-static gain K_inf k1 exp(k2 u_a) is used instead."""
    thrust = thruster.thrust(n, axial_speed)
    quasi_static = thruster.steady_state_gain * thruster.k1 * np.exp(thruster.k2 * axial_speed)
    small = np.abs(v) < 1e-9
    return np.where(small, quasi_static, thrust / np.where(small, 1.0, v))


def equivalent_gain_matrix(
    tcm: np.ndarray, gains: np.ndarray, k_inf_hat: float, tcm_pinv: np.ndarray
) -> np.ndarray:
    """K_eq = B K K_inf_hat^-1 B^dagger of Eq. (3.32): the 6x6 map from tau_c to tau_v (3.30)."""
    return tcm @ np.diag(np.asarray(gains, dtype=float) / k_inf_hat) @ tcm_pinv
