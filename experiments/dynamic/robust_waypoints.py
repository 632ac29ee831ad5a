"""§3.4.1, ROBUST preliminary sea trials: waypoints G1..G4 in a current, velocity-only adaptive law
(3.47) vs the PI, with the thesis' gains (Fig. 3.25-3.30, Eq. 3.48).

The kinematic layer (action A_g) runs in numpy at every sample, as in ROBUST: it sends a velocity
toward the active goal, saturated, the heading turned toward it, roll and pitch driven to zero and
the depth held; the dynamic layer (the compiled law + plant) tracks it. The normalised error
integral e = 1/T_f int ||s|| dt (3.48) is computed for the linear and angular parts of s up to the
shorter of the runs' completion times, as the thesis does, and the ratios k_l, k_a are set beside
the sea-trial values 1.07 and 1.4.

Stand-ins: the ROBUST vehicle (three torpedo AUVs and an arm) has no published model; Girona 500
(98 kg, the size class for which the printed gains are stable at Ts = 10 ms) stands in, actuated by
the wrench directly. The printed K_theta are used two ways: literally in Eq. (3.5)
(theta_dot = K_theta^-1 Y^T s: adaptation 20-50x slower than the PI's integral) and as adaptation
rates (theta_dot = K_theta Y^T s), the reading under which the adaptive law matches the PI's
integral speed; the summary reports both.
"""

from __future__ import annotations

import numpy as np

import robots
from experiments.dynamic.vehicle_runs import (
    BACKEND_OPTION,
    THESIS_CURRENT,
    better,
    parameter_dict,
    plot_parameters,
    plot_path,
)
from experiments.plotting import new_figure, save
from robots.rotations import euler_rate_matrix_inverse, quaternion_to_rpy
from robots.vehicle.model import rotation
from taskqp.control import AdaptiveLaw, ClosedLoop, ClosedLoopLog, VelocityPI
from taskqp.tools.registry import Experiment, Option, RunContext

DT = 0.01
WAYPOINTS = np.array([[-8.0, 21.0], [-28.0, 28.0], [-35.0, 8.0], [-15.0, 1.0]])  # G1..G4 (x, y) [m], NED
DEPTH = 5.0
K_S = np.array([333.33, 416, 555, 350, 175, 176])
K_THETA = np.array([20, 20, 20, 40, 40, 20, 20, 20, 50.0])
K_P = np.array([333.33, 416, 555, 350, 175, 176])
K_I = np.array([83, 208, 554, 0, 0, 152.0])
THESIS = {
    "e_adaptive_linear": 0.28,
    "e_PI_linear": 0.30,
    "e_adaptive_angular": 0.05,
    "e_PI_angular": 0.07,
    "k_l": 1.07,
    "k_a": 1.4,
}


class GoalSeeking:
    """Action A_g: v = min(v_max, k_p d) towards the goal, scaled by cos(heading error) >= 0;
    yaw rate k_psi * heading error (saturated); roll, pitch -> 0; depth held. Reference rows."""

    def __init__(
        self,
        v_max: float = 0.5,
        k_p: float = 0.2,
        k_psi: float = 0.5,
        r_max: float = 0.2,
        k_att: float = 1.0,
        k_z: float = 0.5,
        reach: float = 1.0,
    ) -> None:
        self.v_max, self.k_p, self.k_psi, self.r_max, self.k_att, self.k_z, self.reach = (
            v_max,
            k_p,
            k_psi,
            r_max,
            k_att,
            k_z,
            reach,
        )

    def reference(self, x: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, float]:
        p, q = x[0:3], x[3:7]
        rpy = quaternion_to_rpy(q)
        d = goal - p[:2]
        distance = float(np.hypot(*d))
        heading_error = (
            float(np.angle(np.exp(1j * (np.arctan2(d[1], d[0]) - rpy[2])))) if distance > 0.2 else 0.0
        )
        speed = min(self.v_max, self.k_p * distance) * max(0.0, np.cos(heading_error))
        v = np.zeros(3)
        if distance > 1e-9:
            v[:2] = speed * d / distance
        v[2] = self.k_z * (DEPTH - p[2])
        rpy_rate = np.array(
            [
                -self.k_att * rpy[0],
                -self.k_att * rpy[1],
                np.clip(self.k_psi * heading_error, -self.r_max, self.r_max),
            ]
        )
        omega_I = rotation(q) @ euler_rate_matrix_inverse(rpy) @ rpy_rate
        return np.concatenate((p, q, v, omega_I)), distance


def drive(
    loop: ClosedLoop, guidance: GoalSeeking, current: np.ndarray, max_seconds: float, backend: str
) -> tuple[ClosedLoopLog, float | None, list[float]]:
    """Run through G2..G4 from G1; returns the trajectory, the completion time (None if G4 was
    not reached within max_seconds) and the arrival times."""
    step = loop.step_function(backend)
    steps = int(round(max_seconds / DT))
    x = loop.initial_state(
        position=[*WAYPOINTS[0], DEPTH], rpy=[0.0, 0.0, np.arctan2(*(WAYPOINTS[1] - WAYPOINTS[0])[::-1])]
    )
    X, Y = [x], []
    goal, arrivals = 1, []
    for k in range(steps):
        ref, distance = guidance.reference(x, WAYPOINTS[goal])
        if distance < guidance.reach:
            arrivals.append(k * DT)
            goal += 1
            if goal == len(WAYPOINTS):
                break
            ref, _ = guidance.reference(x, WAYPOINTS[goal])
        x, y = step(x, ref, current)
        X.append(x)
        Y.append(y)
    done = arrivals[-1] if len(arrivals) == len(WAYPOINTS) - 1 else None
    return (
        ClosedLoopLog(np.arange(len(X)) * DT, np.array(X), np.array(Y), loop.n_plant, backend),
        done,
        arrivals,
    )


def error_integral(traj: ClosedLoopLog, t_final: float) -> tuple[float, float]:
    """Eq. (3.48) for the linear and angular parts of s, up to t_final [s]."""
    n = min(int(round(t_final / DT)), traj.s.shape[0])
    s = traj.s[:n]
    return float(np.sum(np.linalg.norm(s[:, :3], axis=1)) * DT / t_final), float(
        np.sum(np.linalg.norm(s[:, 3:], axis=1)) * DT / t_final
    )


def run(ctx: RunContext) -> dict:
    backend, max_seconds = ctx.options["backend"], ctx.options["max_duration"]
    current = np.array([ctx.options["current_x"], ctx.options["current_y"], 0.0])
    vehicle = robots.girona500()
    controllers = {
        "PI": VelocityPI(K_P=K_P, K_I=K_I),
        "adaptive (K_theta as rates)": AdaptiveLaw(
            "persistent", K_s=K_S, K_theta=1.0 / K_THETA, velocity_only=True
        ),
        "adaptive (K_theta literal, Eq. 3.5)": AdaptiveLaw(
            "persistent", K_s=K_S, K_theta=K_THETA, velocity_only=True
        ),
    }
    guidance = GoalSeeking()
    runs, done, arrivals = {}, {}, {}
    for i, (label, law) in enumerate(controllers.items()):
        runs[label], done[label], arrivals[label] = drive(
            ClosedLoop(vehicle, law, None, DT), guidance, current, max_seconds, backend
        )
        ctx.progress(i + 1, len(controllers), "robust-waypoints")

    finished = [t for t in done.values() if t is not None]
    t_final = min(finished) if finished else max_seconds
    integrals = {label: error_integral(traj, t_final) for label, traj in runs.items()}
    comparisons = {}
    for label in list(controllers)[1:]:
        e_l, e_a = integrals[label]
        pi_l, pi_a = integrals["PI"]
        comparisons[label] = {
            "e_adaptive_linear": e_l,
            "e_adaptive_angular": e_a,
            "e_PI_linear": pi_l,
            "e_PI_angular": pi_a,
            "k_l": pi_l / e_l if e_l > 0 else float("inf"),
            "k_a": pi_a / e_a if e_a > 0 else float("inf"),
            "better": [
                better("linear error integral (3.48)", {label: e_l, "PI": pi_l}),
                better("angular error integral (3.48)", {label: e_a, "PI": pi_a}),
            ],
        }

    fig, axes = new_figure(2, 2, size=(11, 8), sharex=False)
    plot_path(axes[0, 0], runs, WAYPOINTS, "G1..G4", "ks", "Waypoint navigation in the current (Fig. 3.25)")
    for label, traj in runs.items():
        axes[0, 1].plot(traj.t[1:], np.linalg.norm(traj.tau_c[:, 3:], axis=1), label=label)
        axes[1, 0].plot(traj.t[1:], np.linalg.norm(traj.s[:, :3], axis=1), label=label)
        axes[1, 1].plot(traj.t[1:], np.linalg.norm(traj.s[:, 3:], axis=1), label=label)
    axes[0, 1].set_title("control moment norm [N m] (Fig. 3.27)")
    axes[1, 0].set_title("linear velocity error norm [m/s] (Fig. 3.28)")
    axes[1, 1].set_title("angular velocity error norm [rad/s] (Fig. 3.29)")
    for a in (axes[0, 1], axes[1, 0], axes[1, 1]):
        a.set_xlabel("t [s]")
        a.legend(fontsize="small")
    save(fig, ctx.out_dir / "waypoints.png")
    fig, axes = new_figure(1, 1, size=(8, 4))
    label = "adaptive (K_theta as rates)"
    plot_parameters(
        axes[0, 0],
        runs[label],
        controllers[label].parameter_names,
        range(9),
        f"{label}: parameters (Fig. 3.30)",
    )
    save(fig, ctx.out_dir / "parameters.png")

    return {
        "vehicle": repr(vehicle),
        "stand_in": (
            "ROBUST's UVMS has no published model: Girona 500 (UWSim parameters) with direct wrench "
            "actuation stands in, so the numbers test the mechanism, not the sea trial."
        ),
        "current_I_m_s": current,
        "gains": {"K_s": K_S, "K_theta": K_THETA, "K_P": K_P, "K_I": K_I},
        "backend": runs["PI"].backend,
        "completion_time_s": done,
        "arrival_times_s": arrivals,
        "T_f_s": t_final,
        "error_integrals_3_48": comparisons,
        "verdict": [
            f"{label}: k_l = {c['k_l']:.3g}, k_a = {c['k_a']:.3g} (> 1: adaptive better; the sea trial: 1.07, 1.4); "
            + (
                "adaptive better"
                if c["k_l"] > 1 and c["k_a"] > 1
                else "PI better"
                if c["k_l"] < 1 and c["k_a"] < 1
                else "mixed"
            )
            for label, c in comparisons.items()
        ],
        "thesis_sea_trial": THESIS,
        "final_parameters": {
            label: parameter_dict(controllers[label].parameter_names, runs[label].law_state[-1])
            for label in list(controllers)[1:]
        },
    }


EXPERIMENT = Experiment(
    name="robust-waypoints",
    description=(
        "§3.4.1: waypoints G1..G4 in a current, velocity-only adaptive (3.47) vs PI with the "
        "thesis' gains, error integrals (3.48)"
    ),
    run=run,
    options=(
        Option(
            "max_duration",
            float,
            600.0,
            "stop after this many seconds even if G4 is not reached (e.g. 20 for a smoke run)",
        ),
        Option("current_x", float, THESIS_CURRENT[0], "inertial current, north [m/s]"),
        Option("current_y", float, THESIS_CURRENT[1], "inertial current, east [m/s]"),
        BACKEND_OPTION,
    ),
)
