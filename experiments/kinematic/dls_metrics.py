"""The four metrics of thesis §4.2.1, computed from a :class:`~experiments.kinematic.dls_protocol.ClikLog`.

I   chattering absence. A *reversal* is a sample k where some joint's acceleration
    (qdot_j[k+1] - qdot_j[k]) / Ts changes sign with both accelerations above
    CHATTER_ACCELERATION in magnitude; the chattering rate is reversals per second, over all
    joints. I holds when the rate is at most CHATTER_MAX_RATE (isolated reversals, e.g. at one
    sharp corner of the velocity, are not chattering).
II  high tracking precision. The error ||x_d - x|| is reported as RMS and max; since a target
    outside the workspace leaves an error no strategy can remove, II is judged on the *excess*
    error max(0, ||x_d - x|| - d_W(x_d)), where d_W = max(0, ||x_d - c|| - R) is the distance
    of x_d from the reachable ball (centre c the shoulder, radius R the arm's reach). Under a
    velocity bound some excess is unavoidable too, so it is compared with a reference run: the
    sample-by-sample optimum min ||x_r - J qdot|| subject to ||qdot|| <= ||qdot||_max, a
    trust-region problem whose solution is the DLS step with Deo and Walker's lambda (Eq. 4.12).
    II holds when the RMS excess is at most TRACKING_RMS_MAX or at most (1 + TRACKING_MARGIN)
    times the reference's.
III exact saturation. The peak over the run of the strategy's own bounded quantity, as a
    fraction of its bound: ||qdot|| / ||qdot||_max for the norm-bounded strategies (and those
    with no bound at all, judged on the protocol's ||qdot||_max), max_j |qdot_j| / qdot_max,j
    for the per-joint one. III holds when that peak lies in
    [1 - SATURATION_TOLERANCE, 1 + OVERSHOOT_TOLERANCE]: it reaches the bound, never exceeds it.
IV  trajectory independence. The same parameters on two targets (x_d1, x_d2, with
    ||qdot||_max = 1 rad/s as in the thesis' Fig. 4.11): IV holds when I and III hold on both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

import robots
from experiments.kinematic.dls_protocol import ClikLog

#: I: joint accelerations below this [rad/s^2] never count as a reversal.
CHATTER_ACCELERATION = 1.0
#: I: at most this many reversals per second (over all joints) is chattering-free.
CHATTER_MAX_RATE = 1.0
#: II: an RMS excess tracking error [m] up to this always counts as high precision ...
TRACKING_RMS_MAX = 0.005
#: II: ... and so does one within this fraction above the trust-region reference's.
TRACKING_MARGIN = 0.25
#: III: the peak must reach at least (1 - SATURATION_TOLERANCE) of the bound ...
SATURATION_TOLERANCE = 0.02
#: III: ... and exceed it by no more than this fraction (the iterations' tolerance).
OVERSHOOT_TOLERANCE = 1e-6


def yes_no(flag: bool) -> str:
    return "Yes" if flag else "No"


def reversals(qdot: np.ndarray, dt: float) -> int:
    """Number of (sample, joint) pairs where the acceleration changes sign, both sides above
    CHATTER_ACCELERATION (metric I)."""
    acceleration = np.diff(qdot, axis=0) / dt
    strong = np.abs(acceleration) > CHATTER_ACCELERATION
    flips = (acceleration[1:] * acceleration[:-1] < 0.0) & strong[1:] & strong[:-1]
    return int(np.count_nonzero(flips))


#: Local maximisations (seeded starts near q = 0) behind the reach R.
REACH_STARTS = 4


def reach_radius(robot: robots.UVMS, centre: np.ndarray, seed: int = 0) -> float:
    """The arm's reach R [m]: the largest ||p_ee(q) - centre||, by BFGS from REACH_STARTS
    seeded starts within 0.3 rad of the stretched pose q = 0 (itself a stationary point)."""

    def negative_distance(q: np.ndarray) -> float:
        return -float(np.linalg.norm(robot.frame_pose(robot.state(q=q))[0] - centre))

    rng = np.random.default_rng(seed)
    starts = [rng.normal(scale=0.3, size=robot.nv) for _ in range(REACH_STARTS)]
    return max(-float(minimize(negative_distance, q, method="BFGS").fun) for q in starts)


@dataclass(frozen=True)
class RunMetrics:
    """Metrics I-III of one run (see the module docstring for the definitions)."""

    reversals: int
    chattering_rate: float
    error_rms: float
    error_max: float
    excess_rms: float
    excess_max: float
    final_error: float
    peak_norm: float
    peak_joint_ratio: float
    saturation_ratio: float
    reference_excess_rms: float

    @property
    def chattering_free(self) -> bool:
        return self.chattering_rate <= CHATTER_MAX_RATE

    @property
    def precise(self) -> bool:
        return self.excess_rms <= max(TRACKING_RMS_MAX, (1.0 + TRACKING_MARGIN) * self.reference_excess_rms)

    @property
    def saturates_exactly(self) -> bool:
        return 1.0 - SATURATION_TOLERANCE <= self.saturation_ratio <= 1.0 + OVERSHOOT_TOLERANCE

    def as_dict(self) -> dict:
        values = {name: getattr(self, name) for name in self.__dataclass_fields__}
        return {
            **values,
            "I": yes_no(self.chattering_free),
            "II": yes_no(self.precise),
            "III": yes_no(self.saturates_exactly),
        }


def excess_error(log: ClikLog, centre: np.ndarray, reach: float) -> np.ndarray:
    """max(0, ||x_d - x|| - d_W(x_d)) [m] at each sample (metric II)."""
    unreachable = np.maximum(np.linalg.norm(log.x_d - centre, axis=1) - reach, 0.0)
    return np.maximum(log.error_norm - unreachable, 0.0)


def rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2)))


def evaluate(
    log: ClikLog,
    *,
    max_norm: float,
    max_abs: np.ndarray,
    per_joint: bool,
    centre: np.ndarray,
    reach: float,
    reference_excess_rms: float,
) -> RunMetrics:
    """Metrics I-III of ``log``; ``per_joint`` selects the bound III is judged on,
    ``reference_excess_rms`` is the trust-region reference's RMS excess error (II)."""
    dt = float(log.t[1] - log.t[0])
    duration = dt * len(log.t)
    error = log.error_norm
    excess = excess_error(log, centre, reach)
    peak_norm = float(log.qdot_norm.max())
    peak_joint_ratio = float(np.max(np.abs(log.qdot) / max_abs))
    count = reversals(log.qdot, dt)
    return RunMetrics(
        reversals=count,
        chattering_rate=count / duration,
        error_rms=rms(error),
        error_max=float(error.max()),
        excess_rms=rms(excess),
        excess_max=float(excess.max()),
        final_error=float(error[-1]),
        peak_norm=peak_norm,
        peak_joint_ratio=peak_joint_ratio,
        saturation_ratio=peak_joint_ratio if per_joint else peak_norm / max_norm,
        reference_excess_rms=float(reference_excess_rms),
    )
