"""§3.3.1, AUV simulations: adaptive law (3.1)-(3.5) with regressor (3.18) vs a body-frame PID in
the current nu_c = [0.2, 0.2, 0] m/s (Fig. 3.6-3.14).

A learning phase (station keeping) identifies the parameters; the adaptive law starts the four
cases from them: (1) station keeping, (2) pitch 0 -> pi/12 -> 0, (3) yaw 0 -> pi/2 -> 0,
(4) a square path in the xy plane, heading along each side, with a final descent.
Ts = 10 ms, trapezoidal velocity profiles, 8 static thrusters (BlueROV2 Heavy layout, 30.4 N).

The thesis' ROBUST vehicle parameters and its controller gains for §3.3.1 are not published; the
BlueROV2 Heavy stands in, the adaptive gains come from ``taskqp.control.tuning.adaptive_law``
(bandwidth 1 rad/s), and the PID has the same linearised gains (``equivalent_pid``). The PID
runs twice: from a zero integral, as the thesis' PID, and "warm", after its own learning phase.
"""

from __future__ import annotations

import numpy as np

import robots
from experiments.dynamic.vehicle_runs import (
    BACKEND_OPTION,
    THESIS_CURRENT,
    TIME_SCALE_OPTION,
    better,
    error_metrics,
    parameter_dict,
    plot_error_norms,
    plot_parameters,
    plot_path,
)
from experiments.plotting import new_figure, save
from taskqp.control import ClosedLoop
from taskqp.control.references import PoseSegment, pose_references
from taskqp.control.tuning import adaptive_law, equivalent_pid
from taskqp.tools.registry import Experiment, RunContext

DT = 0.01
LEARNING_S = 60.0
#: errors at or below this are numerically zero (a comparison between them is a tie) [m, -]
ZERO = 1e-6
CASES = {
    "1_station_keeping": [PoseSegment(30.0)],
    "2_pitch": [
        PoseSegment(5.0),
        PoseSegment(10.0, rpy=(0.0, np.pi / 12, 0.0)),
        PoseSegment(10.0),
        PoseSegment(10.0, rpy=(0.0, 0.0, 0.0)),
        PoseSegment(10.0),
    ],
    "3_yaw": [
        PoseSegment(5.0),
        PoseSegment(15.0, rpy=(0.0, 0.0, np.pi / 2)),
        PoseSegment(10.0),
        PoseSegment(15.0, rpy=(0.0, 0.0, 0.0)),
        PoseSegment(10.0),
    ],
    "4_path": [
        PoseSegment(5.0),
        PoseSegment(20.0, position=(4.0, 0.0, 0.0)),
        PoseSegment(10.0, rpy=(0.0, 0.0, np.pi / 2)),
        PoseSegment(20.0, position=(4.0, 4.0, 0.0)),
        PoseSegment(10.0, rpy=(0.0, 0.0, np.pi)),
        PoseSegment(20.0, position=(0.0, 4.0, 0.0)),
        PoseSegment(10.0, rpy=(0.0, 0.0, -np.pi / 2)),
        PoseSegment(20.0, position=(0.0, 0.0, 0.0)),
        PoseSegment(15.0, position=(0.0, 0.0, 2.0)),
        PoseSegment(10.0),
    ],
}


def _scaled(segments, scale: float):
    return [PoseSegment(s.duration * scale, s.position, s.rpy) for s in segments]


def run(ctx: RunContext) -> dict:
    scale, backend = ctx.options["time_scale"], ctx.options["backend"]
    current = np.array(THESIS_CURRENT)
    vehicle = robots.bluerov2_heavy()
    thrusters = robots.IdealThrusters(robots.bluerov2_heavy_layout(), robots.t200().max_thrust)
    law = adaptive_law(vehicle, bandwidth=1.0)
    pid = equivalent_pid(law)
    loops = {
        "adaptive": ClosedLoop(vehicle, law, thrusters, DT),
        "PID": ClosedLoop(vehicle, pid, thrusters, DT),
    }
    names = law.parameter_names
    total = 2 + len(CASES)
    ctx.progress(0, total, "adaptive-auv")

    learning_refs = pose_references([PoseSegment(LEARNING_S * scale)], DT)
    learned = {
        label: loop.simulate(loop.initial_state(), learning_refs, current, backend=backend)
        for label, loop in loops.items()
    }
    theta = learned["adaptive"].law_state[-1]
    integral = learned["PID"].law_state[-1]
    ctx.progress(1, total, "adaptive-auv")
    fig, axes = new_figure(1, 1, size=(8, 4))
    plot_parameters(
        axes[0, 0],
        learned["adaptive"],
        names,
        [3, 4, 5],
        "Learning phase: force parameters F (inertial) [N] (Fig. 3.6)",
    )
    save(fig, ctx.out_dir / "learning.png")

    summary_cases = {}
    for k, (case, segments) in enumerate(CASES.items()):
        refs = pose_references(_scaled(segments, scale), DT)
        runs = {
            "adaptive": loops["adaptive"].simulate(
                loops["adaptive"].initial_state(law_state=theta), refs, current, backend=backend
            ),
            "PID": loops["PID"].simulate(loops["PID"].initial_state(), refs, current, backend=backend),
            "PID warm": loops["PID"].simulate(
                loops["PID"].initial_state(law_state=integral), refs, current, backend=backend
            ),
        }
        metrics = {label: error_metrics(traj) for label, traj in runs.items()}
        statements = [
            better(
                f"{what} RMS ({rival})",
                {"adaptive": metrics["adaptive"][key], rival: metrics[rival][key]},
                unit,
                floor=ZERO,
            )
            for what, key, unit in (
                ("position", "position_rms_m", " m"),
                ("orientation", "orientation_rms", ""),
            )
            for rival in ("PID", "PID warm")
        ]
        summary_cases[case] = {
            "metrics": metrics,
            "better": statements,
            "saturated_steps": {label: int(np.count_nonzero(traj.saturated)) for label, traj in runs.items()},
            "adaptive_final_parameters": parameter_dict(names, runs["adaptive"].law_state[-1]),
        }
        rows = 3 if case != "4_path" else 4
        fig, axes = new_figure(rows, 1, size=(8, 2.6 * rows), sharex=False)
        plot_error_norms(axes[0, 0], axes[1, 0], runs, f"Case {case}: error norms, adaptive vs PID")
        plot_parameters(
            axes[2, 0],
            runs["adaptive"],
            names,
            range(len(names)),
            "adaptive parameters (GB body [N m], F [N], M [N m] inertial)",
        )
        if case == "4_path":
            plot_path(
                axes[3, 0],
                runs,
                refs[:, :2],
                "reference",
                "k--",
                "Path in the xy plane, then a 2 m descent (Fig. 3.12)",
            )
        save(fig, ctx.out_dir / f"case{case}.png")
        ctx.progress(2 + k, total, "adaptive-auv")

    return {
        "vehicle": repr(vehicle),
        "stand_in": (
            "The thesis' ROBUST vehicle parameters and §3.3.1 gains are unpublished: BlueROV2 Heavy "
            "(von Benzon et al. 2022) with tuned gains stands in, so the error magnitudes cannot be "
            "compared with Fig. 3.7-3.13, only the trends."
        ),
        "current_I_m_s": current,
        "controllers": {
            "adaptive": repr(law),
            "PID": (
                f"{pid!r} with the adaptive law's linearised gains (K_P, K_I, K_D) = "
                f"{pid.K_P.round(3).tolist()}, {pid.K_I.round(3).tolist()}, {pid.K_D.round(3).tolist()}"
            ),
        },
        "backend": learned["adaptive"].backend,
        "learning_phase": {
            "seconds": LEARNING_S * scale,
            "identified_parameters": parameter_dict(names, theta),
            "expected_restoring": dict(
                zip(("GB_x", "GB_y", "GB_z", "F_z"), vehicle.restoring_parameters.tolist())
            ),
            "note": (
                "F_z = -(W - B) = -0.98 N: the BlueROV2 Heavy is slightly heavy (the thesis' vehicle is "
                "neutral, F_z = 0 in Fig. 3.6). GB_z is not identifiable at rest (§3.1.2) and stays near "
                "0 until roll/pitch excite it."
            ),
        },
        "cases": summary_cases,
    }


EXPERIMENT = Experiment(
    name="adaptive-auv",
    description=(
        "§3.3.1: adaptive (3.18) vs body-frame PID in a current: learning, station keeping, "
        "pitch, yaw, path (Fig. 3.6-3.14)"
    ),
    run=run,
    options=(
        TIME_SCALE_OPTION,
        BACKEND_OPTION,
    ),
)
