"""The ROBUST dynamic control layer (thesis §3.4): the velocity-only adaptive law (3.47) and the
velocity PI, switchable at run time, on measured (noisy, sample-and-hold) states, with the
gains as run-time inputs so that one compiled function serves every law and gain setting.

Per sample, with s = nu_d - nu_m (3.47) on the measured twist nu_m:

- adaptive: tau_c = Y(R_m) theta + K_s s (3.4) with the regressor Y of (3.18) and
  theta_dot = Gamma Y^T s, Gamma = K_theta^-1 of (3.5) written as per-parameter rates;
- PI: tau_c = K_P s + w, w_dot = K_I s (clamped to +-limit).

Only the active law's state evolves (the other is frozen); :func:`bumpless` hands the integral
part over at a switch. Explicit Euler at the sample time, as :mod:`taskqp.control.laws`.

State ``x = [plant (13 + actuator states), theta (9), w (6), measurement (13)]``. Per-sample
inputs: the reference row (see :mod:`taskqp.control.laws`), the inertial current [m/s], the
sensor noise and refresh flags (:class:`robots.vehicle.sensors.NavigationSensors`) and the
parameter vector of :class:`LayerGains`. Log ``y = [tau_c (6), tau_v (6), s (6), s_true (6),
saturated (1)]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from robots.errors import TaskqpError
from robots.vehicle.model import rotation
from robots.vehicle.parameters import VehicleParameters
from robots.vehicle.plant import Plant
from taskqp.control import symbolic as sx
from taskqp.control.codegen import AUTO, CompiledFunction, compile_function
from taskqp.control.laws import REFERENCE_SIZE
from taskqp.control.regressors import persistent, persistent_sx

N_THETA = 9
PARAMETER_SIZE = 1 + 6 + N_THETA + 6 + 6 + 6
LOG_SIZE = 25
LAWS = ("adaptive", "pi")


@dataclass(frozen=True)
class LayerGains:
    """Gains of both laws: K_s (6), adaptation rates Gamma (9, = 1 / K_theta of Eq. 3.5, >= 0;
    0 freezes a parameter), K_P (6), K_I (6) and the PI's integral clamp (6, finite; default 1e12 = none)."""

    K_s: np.ndarray
    rates: np.ndarray
    K_P: np.ndarray
    K_I: np.ndarray
    integral_limit: np.ndarray = field(default_factory=lambda: np.full(6, 1e12))

    def __post_init__(self) -> None:
        for name, size in (("K_s", 6), ("rates", N_THETA), ("K_P", 6), ("K_I", 6), ("integral_limit", 6)):
            value = np.broadcast_to(np.asarray(getattr(self, name), dtype=float), (size,)).copy()
            if not np.all(np.isfinite(value)) or np.any(value < 0.0):
                raise TaskqpError(f"LayerGains.{name} must be {size} finite values >= 0, got {value}")
            object.__setattr__(self, name, value)

    def vector(self, law: str) -> np.ndarray:
        """The parameter input for ``law`` (``adaptive`` or ``pi``)."""
        if law not in LAWS:
            raise TaskqpError(f"law must be one of {LAWS}, got {law!r}")
        selector = 1.0 if law == "adaptive" else 0.0
        return np.concatenate(([selector], self.K_s, self.rates, self.K_P, self.K_I, self.integral_limit))


def measure_quaternion(q, delta):
    """Q * [1, delta / 2] normalised: Q perturbed by the small body-frame rotation delta [rad]."""
    eta, eps = q[0], q[1:4]
    half = 0.5 * delta
    w = eta - ca.dot(eps, half)
    v = eps + eta * half + sx.cross(eps, half)
    out = ca.vertcat(w, v)
    return out / ca.norm_2(out)


def measure_quaternion_np(q: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """numpy twin of :func:`measure_quaternion`."""
    eta, eps = q[0], q[1:4]
    half = 0.5 * np.asarray(delta)
    out = np.concatenate(([eta - eps @ half], eps + eta * half + np.cross(eps, half)))
    return out / np.linalg.norm(out)


def law_outputs(R_m, nu_m, ref, theta, w, p, dt: float):
    """(tau_c, theta_next, w_next, s) of the active law (module docstring), CasADi SX."""
    selector = p[0]
    K_s, rates, K_P, K_I, limit = p[1:7], p[7:16], p[16:22], p[22:28], p[28:34]
    nu_d = ca.vertcat(ca.mtimes(R_m.T, ref[7:10]), ca.mtimes(R_m.T, ref[10:13]))
    s = nu_d - nu_m
    Y = persistent_sx(R_m.T)
    tau_a = ca.mtimes(Y, theta) + K_s * s
    tau_p = K_P * s + w
    theta_next = theta + selector * dt * rates * ca.mtimes(Y.T, s)
    w_next = ca.fmin(ca.fmax(w + (1 - selector) * dt * K_I * s, -limit), limit)
    return selector * tau_a + (1 - selector) * tau_p, theta_next, w_next, s


def law_outputs_np(R_m, nu_m, ref, theta, w, p, dt: float):
    """numpy twin of :func:`law_outputs`."""
    selector = p[0]
    K_s, rates, K_P, K_I, limit = p[1:7], p[7:16], p[16:22], p[22:28], p[28:34]
    s = np.concatenate((R_m.T @ ref[7:10], R_m.T @ ref[10:13])) - nu_m
    Y = persistent(R_m.T)
    tau_a = Y @ theta + K_s * s
    tau_p = K_P * s + w
    theta_next = theta + selector * dt * rates * (Y.T @ s)
    w_next = np.clip(w + (1 - selector) * dt * K_I * s, -limit, limit)
    return selector * tau_a + (1 - selector) * tau_p, theta_next, w_next, s


def bumpless(law: str, x: np.ndarray, n_plant: int) -> np.ndarray:
    """x with the integral part handed to ``law``: switching to the PI sets w = Y(R_m) theta,
    to the adaptive law theta = Y^+ w (least squares), so tau_c is continuous at rest."""
    x = x.copy()
    theta = x[n_plant : n_plant + N_THETA]
    w = x[n_plant + N_THETA : n_plant + N_THETA + 6]
    m = x[n_plant + N_THETA + 6 :]
    Y = persistent(rotation(m[3:7]).T)
    if law == "pi":
        x[n_plant + N_THETA : n_plant + N_THETA + 6] = Y @ theta
    elif law == "adaptive":
        x[n_plant : n_plant + N_THETA] = np.linalg.lstsq(Y, w, rcond=None)[0]
    else:
        raise TaskqpError(f"law must be one of {LAWS}, got {law!r}")
    return x


class SwitchedLayer:
    """Plant + actuators + sensors' hold + the two laws in one sampled step (module docstring)."""

    def __init__(self, vehicle: VehicleParameters, actuators, dt: float = 0.01) -> None:
        self.vehicle = vehicle
        self.actuators = actuators
        self.plant = Plant(vehicle, actuators)
        self.dt = float(dt)
        self.n_plant = self.plant.n_states
        self.n_states = self.n_plant + N_THETA + 6 + 13
        self._functions: dict = {}

    def initial_state(self, position=(0.0, 0.0, 0.0), rpy=None, *, theta0=None) -> np.ndarray:
        """Plant at rest at ``position``/``rpy``; the laws' states zero (or theta0); the sensors
        reading the true state."""
        plant_state = self.plant.initial_state(position, rpy)
        theta = np.zeros(N_THETA) if theta0 is None else np.asarray(theta0, dtype=float)
        return np.concatenate((plant_state, theta, np.zeros(6), plant_state[:13]))

    def measurement(self, x: np.ndarray) -> np.ndarray:
        """The held measured rigid state [eta1, Q, nu] in ``x``."""
        return x[self.n_plant + N_THETA + 6 :]

    def symbolic_step(self) -> ca.Function:
        if "step" not in self._functions:
            n = self.n_plant
            x = ca.SX.sym("x", self.n_states)
            ref = ca.SX.sym("reference", REFERENCE_SIZE)
            current = ca.SX.sym("current", 3)
            noise = ca.SX.sym("noise", 13)
            flags = ca.SX.sym("flags", 13)
            p = ca.SX.sym("parameters", PARAMETER_SIZE)
            theta, w, m_old = x[n : n + N_THETA], x[n + N_THETA : n + N_THETA + 6], x[n + N_THETA + 6 :]
            fresh = ca.vertcat(
                x[0:3] + noise[0:3], measure_quaternion(x[3:7], noise[3:6]), x[7:13] + noise[7:13]
            )
            m = flags * fresh + (1 - flags) * m_old
            q_m = m[3:7] / ca.norm_2(m[3:7])
            R_m = sx.rotation(q_m)
            tau, theta_next, w_next, s = law_outputs(R_m, m[7:13], ref, theta, w, p, self.dt)
            R = sx.rotation(x[3:7])
            s_true = ca.vertcat(ca.mtimes(R.T, ref[7:10]), ca.mtimes(R.T, ref[10:13])) - x[7:13]
            u, saturated = sx.actuator_command(self.actuators, tau)
            plant_x = x[0:n]
            tau_v = sx.plant_wrench(self.actuators, plant_x, u, current)
            plant_next = sx.rk4_step(
                lambda y: sx.plant_derivative(self.vehicle, self.actuators, y, u, current), plant_x, self.dt
            )
            self._functions["step"] = ca.Function(
                "robust_layer_step",
                [x, ref, current, noise, flags, p],
                [ca.vertcat(plant_next, theta_next, w_next, m), ca.vertcat(tau, tau_v, s, s_true, saturated)],
            )
        return self._functions["step"]

    def compiled(self, steps: int, backend: str = "compiled", *, cache=None) -> CompiledFunction:
        """``steps`` samples per call: (x0, refs, currents, noise, flags, params), each (size x steps)
        -> (X, Y); compiled to C and cached on disk, or the CasADi VM for ``backend="vm"``."""
        key = (int(steps), backend, str(cache))
        if key not in self._functions:
            if backend not in ("compiled", "vm"):
                raise TaskqpError(f"backend must be compiled or vm, got {backend!r}")
            accumulated = self.symbolic_step().mapaccum(int(steps))
            sym = [
                ca.MX.sym(name, size, int(steps))
                for name, size in (
                    ("references", REFERENCE_SIZE),
                    ("currents", 3),
                    ("noise", 13),
                    ("flags", 13),
                    ("parameters", PARAMETER_SIZE),
                )
            ]
            x0 = ca.MX.sym("x0", self.n_states)
            batch = ca.Function(f"robust_layer{int(steps)}", [x0, *sym], accumulated.call([x0, *sym]))
            self._functions[key] = compile_function(
                batch, cache=cache, compiler=AUTO if backend == "compiled" else None
            )
        return self._functions[key]
