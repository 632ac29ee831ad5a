"""``taskqp run assistive-survey``: the §4.3.3 survey flown by a scripted pilot (Fig. 4.19-4.21).

The pilot's run replayed without a browser, through the same requests the console page sends
(toggle, param, command, frame): rotations against the roll/pitch limits with the vehicle
still; attitude on to level it; one turn to the right; field of view towards the panel
(attitude off by the exclusion rule) with obstacle avoidance; auto-altitude at 2 m, then
auto-depth at 100 m (auto-altitude off by the rule) and the minimum altitude at 5 m; the pilot
flies north over the mound, where auto-depth hands over to auto-altitude and back (Fig. 4.14),
past a buoy that the laser-fed obstacle avoidance keeps away, to the panel, reached above its
top (the altimeter sees it: the minimum altitude's activation threshold is passed for a few
seconds, as in the thesis' pass over the panel); attitude on again (field of view off), the
turn compensated by one to the left, on past the panel; finally auto-heading. Writes the task-error and task-value
figures with enabled (green) / disabled (pink) shading and activation thresholds, a depth
profile over the seabed, and the summary: limits respected, minimum altitude vs its physical
threshold, spins at the end, time in each task, the automatic switches.
"""

from __future__ import annotations

import math

import numpy as np

from experiments.plotting import new_figure, save
from taskqp.operator.assistance import TOGGLES, AssistiveFramework
from taskqp.operator.realtime import ConsoleSession
from taskqp.operator.telemetry import PLOTS, task_series
from taskqp.tools.registry import Experiment, Option, RunContext

DT = 0.01
SPIN_RATE = 2.0 * math.pi / 10.0  # one turn in 10 s [rad/s]
ROTATE = 0.3  # roll/pitch command [rad/s]
SURGE = 0.6  # [m/s]


def _cmd(*velocity, frame=None) -> dict:
    message = {"type": "command", "velocity": [float(v) for v in velocity]}
    return message if frame is None else {"type": "frame", "frame": frame, "then": message}


#: The pilot's script: (time [s], page request). A "then" request follows in the same step.
SCRIPT: list[tuple[float, dict]] = [
    (0.0, _cmd(0, 0, 0, ROTATE, 0, 0, frame="body")),  # roll right, into the roll limit
    (6.0, _cmd(0, 0, 0, -ROTATE, 0, 0)),  # roll left, through level into the other limit
    (14.0, _cmd(0, 0, 0, 0, ROTATE, 0)),  # pitch up into the pitch limit
    (20.0, _cmd(0, 0, 0, 0, -ROTATE, 0)),  # pitch down into the other limit
    (28.0, _cmd(0, 0, 0, 0, 0, 0)),
    (30.0, {"type": "toggle", "task": "attitude", "on": True}),  # level the vehicle
    (38.0, _cmd(0, 0, 0, 0, 0, SPIN_RATE)),  # one full turn to the right (tether twist)
    (48.0, _cmd(0, 0, 0, 0, 0, 0)),
    (50.0, {"type": "param", "name": "fov_target", "value": "panel"}),
    (50.0, {"type": "toggle", "task": "field_of_view", "on": True}),  # attitude off by the rule
    (50.0, {"type": "toggle", "task": "obstacle_avoidance", "on": True}),
    (56.0, {"type": "param", "name": "altitude_target", "value": 2.0}),
    (56.0, {"type": "toggle", "task": "auto_altitude", "on": True}),
    (68.0, {"type": "param", "name": "depth_target", "value": 100.0}),
    (68.0, {"type": "toggle", "task": "auto_depth", "on": True}),  # auto-altitude off by the rule
    (80.0, {"type": "param", "name": "minimum_altitude", "value": 5.0}),
    (80.0, {"type": "toggle", "task": "minimum_altitude", "on": True}),
    (82.0, _cmd(SURGE, 0, 0, 0, 0, 0, frame="inertial")),  # fly north over the mound to the panel
    (162.0, _cmd(0, 0, 0, 0, 0, 0)),
    (163.0, {"type": "toggle", "task": "attitude", "on": True}),  # level again: field of view off
    (165.0, _cmd(0, 0, 0, 0, 0, -SPIN_RATE, frame="body")),  # compensate the turn: one to the left
    (175.0, _cmd(0, 0, 0, 0, 0, 0)),
    (176.0, _cmd(0.4, 0, 0, 0, 0, 0, frame="inertial")),  # on, past the panel
    (190.0, _cmd(0, 0, 0, 0, 0, 0)),
    (191.0, {"type": "heading_here"}),  # auto-heading on, holding the current heading, level pitch
]
DURATION = 200.0
SET_BASED = ("roll_limit", "pitch_limit", "yaw_limit", "obstacle_avoidance", "minimum_altitude")


def _apply(session: ConsoleSession, request: dict) -> None:
    if request["type"] == "heading_here":
        yaw = math.degrees(float(session.vehicle.state.rpy[2]))
        session.request({"type": "param", "name": "heading_deg", "value": round(yaw, 3)})
        session.request({"type": "toggle", "task": "heading", "on": True})
        return
    session.request({k: v for k, v in request.items() if k != "then"})
    if "then" in request:
        session.request(request["then"])


def fly(duration: float = DURATION, *, mode: str = "kinematic") -> dict:
    """Run the script for ``duration`` s; returns the logged arrays and the framework."""
    session = ConsoleSession(AssistiveFramework(), mode=mode, publish_every=10**9)
    fw = session.framework
    steps = int(round(duration / DT))
    t = np.arange(steps) * DT
    series = {key: np.full((steps, 2 if key in ("attitude", "heading") else 1), np.nan) for key in PLOTS}
    enabled = {key: np.zeros(steps, dtype=bool) for key in list(TOGGLES) + ["command"]}
    active = {name: np.zeros(steps, dtype=bool) for name in SET_BASED}
    position = np.zeros((steps, 3))
    rpy = np.zeros((steps, 3))
    altitude = np.zeros(steps)
    seabed = np.zeros(steps)
    turns = np.zeros(steps)
    solve_time = np.zeros(steps)
    script = list(SCRIPT)
    for k in range(steps):
        while script and script[0][0] <= t[k] + 1e-9:
            _apply(session, script.pop(0)[1])
        state = session.vehicle.state
        report = fw.step(state, t[k], DT)
        session.vehicle.step(report.zeta)
        for key, values in task_series(fw, state, report.zeta, t[k]).items():
            series[key][k] = values
        for key in TOGGLES:
            enabled[key][k] = fw.enabled(key)
        enabled["command"][k] = True
        names = {name for name, _ in report.active}
        for name in active:
            active[name][k] = name in names
        position[k] = state.position
        rpy[k] = state.rpy
        altitude[k] = fw.altitude_reading.altitude
        seabed[k] = fw.scenario.seabed.depth(state.position[0], state.position[1])
        turns[k] = fw.spins.turns
        solve_time[k] = report.time_s
    return {
        "t": t,
        "series": series,
        "enabled": enabled,
        "active": active,
        "position": position,
        "rpy": rpy,
        "altitude": altitude,
        "seabed": seabed,
        "turns": turns,
        "solve_time": solve_time,
        "framework": fw,
        "mode": mode,
    }


def _shade(ax, t, on) -> None:
    ax.fill_between(t, 0, 1, where=on, transform=ax.get_xaxis_transform(), color="#b9e6b9", alpha=0.8, lw=0)
    ax.fill_between(t, 0, 1, where=~on, transform=ax.get_xaxis_transform(), color="#f4c7d6", alpha=0.8, lw=0)


def _figure(run: dict, panels, path, title: str):
    fig, axes = new_figure(len(panels), 1, size=(8.0, 1.9 * len(panels) + 0.6))
    fw = run["framework"]
    for ax, (key, label, unit) in zip(axes[:, 0], panels):
        _shade(ax, run["t"], run["enabled"].get(key, np.ones_like(run["t"], dtype=bool)))
        values = run["series"][key]
        for d in range(values.shape[1]):
            ax.plot(run["t"], values[:, d], lw=1.2, label=f"{label}[{d}]" if values.shape[1] > 1 else label)
        if PLOTS[key][1] == "value":
            th = fw.hierarchy.task(PLOTS[key][0]).thresholds
            for v in (th.lower_activation, th.upper_activation):
                if v is not None:
                    ax.axhline(v, color="black", lw=1.0)
        ax.set_ylabel(f"{label} [{unit}]", fontsize=8)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("t [s]")
    axes[0, 0].set_title(title, fontsize=9)
    return save(fig, path)


def _profile(run: dict, path):
    fig, axes = new_figure(1, 1, size=(8.0, 3.2))
    ax = axes[0, 0]
    x = run["position"][:, 0]
    ax.plot(x, run["position"][:, 2], label="vehicle depth", color="tab:blue")
    ax.plot(x, run["seabed"], label="seabed under the vehicle", color="saddlebrown")
    ax.plot(
        x, run["position"][:, 2] + run["altitude"], ":", label="seabed as the altimeter sees it", color="k"
    )
    switched = run["enabled"]["auto_altitude"] & (run["t"] > 68.0)
    ax.fill_between(
        x,
        0,
        1,
        where=switched,
        transform=ax.get_xaxis_transform(),
        color="#b9e6b9",
        alpha=0.6,
        label="auto-altitude (auto-switched)",
    )
    ax.invert_yaxis()
    ax.set_xlabel("north x [m]")
    ax.set_ylabel("depth z [m] (NED)")
    ax.set_title("auto-depth <-> auto-altitude over the mound (cf. Fig. 4.14)", fontsize=9)
    ax.legend(fontsize=7)
    return save(fig, path)


def summarise(run: dict) -> dict:
    fw = run["framework"]
    t, rpy = run["t"], run["rpy"]
    roll_th, pitch_th = fw.roll_limit.thresholds, fw.pitch_limit.thresholds
    alt_th = fw.minimum_altitude_task.thresholds
    obstacle = run["series"]["obstacle_avoidance"][:, 0]
    on_alt = run["enabled"]["minimum_altitude"]
    alt = run["altitude"]
    on_obstacle = run["enabled"]["obstacle_avoidance"]
    fov_on = run["enabled"]["field_of_view"]
    dt = DT
    return {
        "mode": run["mode"],
        "duration_s": float(t[-1] + dt),
        "limits": {
            "max_abs_roll_deg": float(np.degrees(np.max(np.abs(rpy[:, 0])))),
            "max_abs_pitch_deg": float(np.degrees(np.max(np.abs(rpy[:, 1])))),
            "roll_safety_deg": float(np.degrees(roll_th.upper_safety)),
            "roll_physical_deg": float(np.degrees(roll_th.upper_physical)),
            "pitch_safety_deg": float(np.degrees(pitch_th.upper_safety)),
            "pitch_physical_deg": float(np.degrees(pitch_th.upper_physical)),
            "respected": bool(
                np.max(np.abs(rpy[:, 0])) < roll_th.upper_physical
                and np.max(np.abs(rpy[:, 1])) < pitch_th.upper_physical
            ),
        },
        "minimum_altitude": {
            "lowest_altitude_while_enabled_m": float(np.min(alt[on_alt])) if on_alt.any() else None,
            "lowest_altitude_whole_run_m": float(np.min(alt)),
            "activation_m": alt_th.lower_activation,
            "safety_m": alt_th.lower_safety,
            "physical_m": alt_th.lower_physical,
            "time_below_activation_s": float(np.sum(on_alt & (alt < alt_th.lower_activation)) * dt),
            "never_passed_physically": bool(not on_alt.any() or np.min(alt[on_alt]) > alt_th.lower_physical),
        },
        "obstacle_avoidance": {
            "closest_laser_return_while_enabled_m": float(np.min(obstacle[on_obstacle]))
            if on_obstacle.any()
            else None,
            "activation_m": fw.obstacle_task.thresholds.lower_activation,
            "physical_m": fw.obstacle_task.thresholds.lower_physical,
        },
        "spins": {
            "turns_at_end": float(run["turns"][-1]),
            "max_turns": float(np.max(run["turns"])),
            "right_at_end": fw.spins.right_spins,
            "left_at_end": fw.spins.left_spins,
        },
        "field_of_view_error_at_end_of_its_window_rad": float(run["series"]["field_of_view"][fov_on][-1, 0])
        if fov_on.any()
        else None,
        "time_enabled_s": {k: round(v, 2) for k, v in sorted(fw.clock.enabled.items())},
        "time_active_s": {k: round(v, 2) for k, v in sorted(fw.clock.active.items())},
        "events": [f"{tt:.2f} s: {m}" for tt, m in fw.events],
        "automatic_switches": [f"{tt:.2f} s: {m}" for tt, m in fw.events if "->" in m],
        "median_solve_us": float(np.median(run["solve_time"]) * 1e6),
        "final_position_m": run["position"][-1].tolist(),
    }


#: Figure file -> (title, panels as (PLOTS key, label, unit)), as Fig. 4.19-4.21.
FIGURES = {
    "fig_4_19_equality_errors.png": (
        "Equality-based task errors (cf. Fig. 4.19); green: enabled, pink: disabled",
        [
            ("attitude", "attitude error", "rad"),
            ("heading", "heading error", "rad"),
            ("field_of_view", "field-of-view error", "rad"),
        ],
    ),
    "fig_4_20_altitude_depth_command.png": (
        "Altitude and depth errors, pilot-command override (cf. Fig. 4.20)",
        [
            ("auto_altitude", "altitude error", "m"),
            ("auto_depth", "depth error", "m"),
            ("command", "pilot command override |J zeta - u|", "m/s, rad/s"),
        ],
    ),
    "fig_4_21_set_based.png": (
        "Set-based task values, activation thresholds in black (cf. Fig. 4.21)",
        [
            ("obstacle_avoidance", "obstacle distance", "m"),
            ("minimum_altitude", "altitude", "m"),
            ("pitch_limit", "pitch", "rad"),
            ("roll_limit", "roll", "rad"),
        ],
    ),
}


def run(ctx: RunContext) -> dict:
    duration = min(float(ctx.options["duration"]), DURATION)
    flight = fly(duration, mode=ctx.options["mode"])
    out = ctx.out_dir
    figures = [_figure(flight, panels, out / name, title) for name, (title, panels) in FIGURES.items()]
    figures.append(_profile(flight, out / "fig_4_14_depth_altitude_profile.png"))
    summary = summarise(flight)
    summary["figures"] = [p.name for p in figures]
    return summary


EXPERIMENT = Experiment(
    name="assistive-survey",
    description="§4.3.3: a scripted pilot flies the assistive framework's survey (Fig. 4.19-4.21)",
    run=run,
    options=(
        Option("duration", float, DURATION, "simulated seconds of the script to fly (at most its length)"),
        Option("mode", str, "kinematic", "vehicle driving: kinematic or dynamic"),
    ),
)
