"""Up-front check that a control law's gains do not make the sampled loop diverge.

Per body axis the vehicle is linearised about rest, decoupled: m_i v_dot = -d_i v + u, with m_i
the diagonal of M_RB + M_A and d_i the linear damping (Eq. 2.20 without Coriolis, restoring and
quadratic terms). The law's linear part, held over a sample (zero-order hold), is
u_k = -k_p x_k - k_d v_k + w_k with an integral state w_{k+1} = w_k - dt k_i y_k, and the plant
is stepped by the same RK4 step the simulation uses. The loop is unstable when the closed-loop
transition matrix has a spectral radius above 1: then a small error grows every sample whatever
the reference, which no run can survive. This is a necessary condition only: saturation,
thruster lag, Coriolis and restoring terms are not modelled, so a loop that passes can still
misbehave; one that fails cannot work.

The law's gains per axis (orientation errors are quaternion vector parts, about half the angle):
AdaptiveLaw k_d = K_s, k_p = K_s lambda (velocity-only: 0), adaptation ignored (slow);
PID k_p = K_P, k_d = K_D, k_i on the pose error; VelocityPI k_d = K_P, k_i on the velocity error.
"""

from __future__ import annotations

import numpy as np

from robots.errors import TaskqpError

AXES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
#: Spectral radius above which the sampled loop is called divergent (1 + margin for round-off).
UNSTABLE_RADIUS = 1.0 + 1e-9
#: Orientation errors are eps ~ theta / 2 (unit-quaternion vector part, Eq. 3.2).
ORIENTATION_ERROR_SCALE = np.array([1.0, 1.0, 1.0, 0.5, 0.5, 0.5])


def axis_gains(law) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool, str] | None:
    """(k_p, k_d, k_i, integral on position, gain names) per axis, or None for an unknown law."""
    from taskqp.control.laws import PID, AdaptiveLaw, VelocityPI

    zero = np.zeros(6)
    if isinstance(law, AdaptiveLaw):
        k_p = zero if law.velocity_only else law.K_s * law.lam * ORIENTATION_ERROR_SCALE
        return k_p, law.K_s, zero, False, "K_s, lambda"
    if isinstance(law, PID):
        return (
            law.K_P * ORIENTATION_ERROR_SCALE,
            law.K_D,
            law.K_I * ORIENTATION_ERROR_SCALE,
            True,
            "K_P, K_I, K_D",
        )
    if isinstance(law, VelocityPI):
        return zero, law.K_P, law.K_I, False, "K_P, K_I"
    return None


def _rk4_zoh(A: np.ndarray, B: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Transition and input matrices of one RK4 step of x' = A x + B u with u held."""
    Ah = A * h
    identity = np.eye(A.shape[0])
    Phi = identity + Ah + Ah @ Ah / 2 + Ah @ Ah @ Ah / 6 + Ah @ Ah @ Ah @ Ah / 24
    Gamma = (identity + Ah / 2 + Ah @ Ah / 6 + Ah @ Ah @ Ah / 24) @ B * h
    return Phi, Gamma


def spectral_radius(mass: float, damping: float, k_p: float, k_d: float, k_i: float, on_position: bool,
                    dt: float) -> float:  # fmt: skip
    """Largest |eigenvalue| of one axis' sampled closed loop (module docstring), state [x, v, w]."""
    A = np.array([[0.0, 1.0], [0.0, -damping / mass]])
    B = np.array([[0.0], [1.0 / mass]])
    Phi, Gamma = _rk4_zoh(A, B, dt)
    K = np.array([[k_p, k_d]])
    closed = np.zeros((3, 3))
    closed[:2, :2] = Phi - Gamma @ K
    closed[:2, 2:] = Gamma
    closed[2, :2] = -dt * k_i * (np.array([1.0, 0.0]) if on_position else np.array([0.0, 1.0]))
    closed[2, 2] = 1.0
    return float(np.max(np.abs(np.linalg.eigvals(closed))))


def check_sampled_loop(vehicle, law, dt: float) -> None:
    """Raise TaskqpError when ``law``'s gains make the sampled loop on ``vehicle`` diverge at ``dt``.

    Args:
        vehicle: VehicleParameters (its mass matrix and linear damping are used).
        law: AdaptiveLaw, PID or VelocityPI (other laws are not checked).
        dt: sample time [s].
    """
    gains = axis_gains(law)
    if gains is None:
        return
    k_p, k_d, k_i, on_position, names = gains
    masses = np.diag(vehicle.mass_matrix)
    worst = None  # (stable scale, axis, radius) of the axis needing the smallest scale
    for axis in range(6):
        args = (masses[axis], vehicle.linear_damping[axis])
        radius = spectral_radius(*args, k_p[axis], k_d[axis], k_i[axis], on_position, dt)
        if radius <= UNSTABLE_RADIUS:
            continue
        low, high = 0.0, 1.0  # the largest common scale of this axis' gains that is stable
        for _ in range(40):
            mid = 0.5 * (low + high)
            stable = spectral_radius(
                *args, mid * k_p[axis], mid * k_d[axis], mid * k_i[axis], on_position, dt
            )
            low, high = (mid, high) if stable <= UNSTABLE_RADIUS else (low, mid)
        if worst is None or low < worst[0]:
            worst = (low, axis, radius)
    if worst is not None:
        scale, axis, radius = worst
        raise TaskqpError(
            f"the gains of {law!r} ({names}) make the sampled loop diverge on {vehicle.name} at dt = {dt:g} s "
            f"(worst: the {AXES[axis]} axis, closed-loop pole |z| = {radius:.4g} > 1): "
            f"scale the gains below {scale:.4g} times, or shorten dt"
        )
