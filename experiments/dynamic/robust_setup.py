"""Shared set-up of the ROBUST experiments (§3.4): the ROBUST-like vehicle with its Yoerger
thrusters, the sensors, the seeded Gauss-Markov current, the thesis' gains and the fair
matching of the adaptive law's integral action to the PI's K_I."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

import robots
from robots import arms
from robots.vehicle.sensors import NavigationSensors
from taskqp.control.switched import LayerGains, SwitchedLayer
from taskqp.control.tuning import axis_integral_rates, matched_adaptation_rates
from taskqp.mission import Mission, run_mission

DT = 0.01
SEABED_DEPTH = 30.0
#: §3.4.1 gains
K_S = np.array([333.33, 416, 555, 350, 175, 176])
K_THETA = np.array([20, 20, 20, 40, 40, 20, 20, 20, 50.0])
K_P = K_S.copy()
K_I = np.array([83, 208, 554, 0, 0, 152.0])
#: the mean current of §3.3.1/§3.4.1 [m/s], plus a Gauss-Markov deviation (stationary std ~0.035 m/s)
CURRENT = robots.OceanCurrent(mean=np.array([0.2, 0.2, 0.0]), mu=0.01, sigma=0.005, seed=1000)
CURRENT_NOTE = (
    "nu_c = [0.2, 0.2, 0] m/s plus a first-order Gauss-Markov deviation per axis (mu = 0.01 1/s, "
    "sigma = 0.005 m/s^2/sqrt(Hz): stationary std 0.035 m/s, correlation time 100 s), seeded per run"
)


def fair_gains(scale: float = 1.0, *, isotropic: bool = False) -> LayerGains:
    """K_s = K_P; the adaptation rates matched so that the per-axis integral rates equal
    ``scale`` K_I (taskqp.control.tuning.matched_adaptation_rates).

    The match is exact at R = I. The adaptive law integrates the force in the inertial frame
    (F_dot = Gamma_F R s), so at heading psi its body-frame integral gain is R^T Gamma_F R: equal
    to diag(K_I) at every heading only if K_I,x = K_I,y. ``isotropic`` gives both laws the mean
    horizontal rate (K_I,x = K_I,y = (83 + 208) / 2), so the match holds at every heading.
    """
    k_i = scale * K_I
    if isotropic:
        k_i = k_i.copy()
        k_i[0:2] = k_i[0:2].mean()
    return LayerGains(K_s=K_S, rates=matched_adaptation_rates(k_i), K_P=K_P, K_I=k_i)


def shipped_gains() -> LayerGains:
    """The comparison shipped before issue 15: the printed K_theta used as adaptation rates
    (per-axis integral rates 40/40/20/40/40/50, 2-28x slower than the PI's K_I)."""
    return LayerGains(K_s=K_S, rates=K_THETA, K_P=K_P, K_I=K_I)


def integral_rate_table(gains: LayerGains) -> dict:
    """Per axis: the adaptive law's equivalent integral rate and the PI's K_I."""
    return {
        "axes": ["x", "y", "z", "roll", "pitch", "yaw"],
        "adaptive_equivalent_integral_rate": axis_integral_rates(gains.rates),
        "PI_K_I": gains.K_I,
        "K_s": gains.K_s,
        "K_P": gains.K_P,
    }


@dataclass(frozen=True)
class RunSpec:
    """One seeded mission run (picklable, for the campaign runner)."""

    label: str
    law: str
    gains: LayerGains
    mission: Mission
    position: tuple
    yaw: float
    seed: int
    max_duration: float
    tail: float
    backend: str
    keep_trace: bool = False
    law_switches: tuple = ()  # ((time [s], law), ...) run-time switches of the dynamic layer
    hull: Callable = robots.robust_auv  # module-level factory of the VehicleParameters (picklable)
    current: robots.OceanCurrent = CURRENT
    sensors: NavigationSensors | None = None  # None: NavigationSensors() defaults


_CACHE: dict = {}


def _world(hull: Callable = robots.robust_auv):
    key = f"{hull.__module__}.{hull.__qualname__}"
    if key not in _CACHE:
        vehicle = hull()
        robot = robots.UVMS(arms.kinova_gen3_7dof(), vehicle=vehicle)
        _CACHE[key] = (robot, SwitchedLayer(vehicle, robots.robust_actuators(), DT))
    return _CACHE[key]


def run_one(spec: RunSpec) -> dict:
    """Run a :class:`RunSpec`; returns the completion time, the per-sample norms of s (3.47)
    (linear, angular; float32) and, with ``keep_trace``, a trace for the figures."""
    robot, layer = _world(spec.hull)
    log = run_mission(
        spec.mission,
        robot,
        layer,
        spec.gains,
        position=spec.position,
        yaw=spec.yaw,
        current=spec.current,
        sensors=spec.sensors,
        seed=spec.seed,
        max_duration=spec.max_duration,
        tail=spec.tail,
        backend=spec.backend,
        law_switches=dict(spec.law_switches),
    )
    out = {
        "label": spec.label,
        "law": spec.law,
        "seed": spec.seed,
        "completion_time": log.completion_time,
        "s_linear": np.linalg.norm(log.s[:, :3], axis=1).astype(np.float32),
        "s_angular": np.linalg.norm(log.s[:, 3:], axis=1).astype(np.float32),
        "actions": log.actions,
        "timeline": log.timeline(),
    }
    if spec.keep_trace:
        every = int(round(0.1 / DT))
        out["trace"] = {
            "t": log.t,
            "position": log.x[:, 0:3],
            "quaternion": log.x[:, 3:7],
            "states": log.states,
            "laws": log.laws,
            "force_norm": np.linalg.norm(log.tau_c[::every, :3], axis=1),
            "moment_norm": np.linalg.norm(log.tau_c[::every, 3:], axis=1),
            "theta": log.theta,
        }
    return out


def error_integral(norms: np.ndarray, t_final: float) -> float:
    """Eq. (3.48): 1/T_f int_0^T_f ||s|| dt, by the rectangle rule at the sample time."""
    n = min(int(round(t_final / DT)), norms.shape[0])
    return float(np.sum(norms[:n], dtype=float) * DT / t_final)
