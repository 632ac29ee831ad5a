"""Kinematics demo: the 13-DOF UVMS tracks an end-effector circle by resolved-rate CLIK.

Single task, Eq. (2.43) with the weighted damped pseudo-inverse of Eq. (2.41)/(2.44): the
vehicle is weighted 10x heavier than the arm, so the arm does most of the work. It exercises
the public kinematics API (states, frame poses, Jacobians, integration on SE(3)) end to end.
"""

from __future__ import annotations

import numpy as np

import robots
from experiments.plotting import new_figure, save
from taskqp.tools.registry import Experiment, Option, RunContext

#: CLIK gain K [1/s], damping lambda, vehicle/arm weights of Eq. (2.41).
GAIN = 2.0
DAMPING = 1e-3
VEHICLE_WEIGHT = 10.0


def default_uvms() -> robots.UVMS:
    """BlueROV2-Heavy-sized body with the Jaco2 hanging below its hull (z down in NED)."""
    return robots.UVMS(
        robots.arms.jaco2_7dof_spherical(), mount=robots.mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0])
    )


def run(ctx: RunContext) -> dict:
    duration, dt, radius = ctx.options["duration"], ctx.options["dt"], ctx.options["radius"]
    robot = default_uvms()
    state = robot.state(q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    centre = robot.frame_pose(state)[0] - np.array([0.0, radius, 0.0])
    omega = 2 * np.pi / duration
    W_inv = np.diag(np.r_[np.full(6, 1.0 / VEHICLE_WEIGHT), np.ones(robot.n_joints)])

    steps = int(round(duration / dt))
    t = np.arange(steps) * dt
    p_log, pd_log, err_log = np.empty((steps, 3)), np.empty((steps, 3)), np.empty(steps)
    zeta_log = np.empty((steps, robot.nv))
    for k in range(steps):
        phase = omega * t[k]
        p_d = centre + radius * np.array([0.0, np.cos(phase), np.sin(phase)])
        pdot_d = radius * omega * np.array([0.0, -np.sin(phase), np.cos(phase)])
        p = robot.frame_pose(state)[0]
        J = robot.frame_jacobian(state)[:3]
        JW = J @ W_inv
        zeta = W_inv @ J.T @ np.linalg.solve(JW @ J.T + DAMPING**2 * np.eye(3), pdot_d + GAIN * (p_d - p))
        p_log[k], pd_log[k], err_log[k], zeta_log[k] = p, p_d, np.linalg.norm(p_d - p), zeta
        state = robot.integrate(state, zeta, dt)
        if k % max(steps // 10, 1) == 0:
            ctx.progress(k, steps, "kinematics-demo")
    ctx.progress(steps, steps, "kinematics-demo")

    fig, axes = new_figure(2, 1, size=(8, 6))
    axes[0, 0].plot(t, err_log * 1e3)
    axes[0, 0].set_ylabel("position error [mm]")
    axes[0, 0].set_title("UVMS end-effector circle, resolved-rate CLIK (Eq. 2.43)")
    axes[1, 0].plot(t, np.linalg.norm(zeta_log[:, :6], axis=1), label="||[nu1, nu2]|| vehicle")
    axes[1, 0].plot(t, np.linalg.norm(zeta_log[:, 6:], axis=1), label="||qdot|| arm")
    axes[1, 0].set_xlabel("t [s]")
    axes[1, 0].set_ylabel("velocity norm")
    axes[1, 0].legend()
    save(fig, ctx.out_dir / "tracking.png")
    settled = t > 1.0
    return {
        "robot": repr(robot),
        "position_error_m": {
            "rms_after_1s": float(np.sqrt(np.mean(err_log[settled] ** 2))),
            "max_after_1s": float(err_log[settled].max()),
        },
        "vehicle_displacement_m": float(np.linalg.norm(state.position)),
        "final_state": {"position": state.position, "rpy": state.rpy, "q": state.q},
    }


EXPERIMENT = Experiment(
    name="kinematics-demo",
    description=(
        "13-DOF UVMS tracks an end-effector circle by weighted resolved-rate CLIK (public "
        "kinematics API end to end)"
    ),
    run=run,
    options=(
        Option("duration", float, 10.0, "trajectory duration [s]"),
        Option("dt", float, 0.01, "sampling time [s]"),
        Option("radius", float, 0.1, "circle radius [m]"),
    ),
)
