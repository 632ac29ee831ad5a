"""§3.4, the ROBUST mission (Fig. 3.23-3.24): heading alignment (A_a), goal (A_g), positioning
over a nodule (A_p) and landing (A_d), sequenced by the HOLD-based state machine, on the
ROBUST-like vehicle (vehicle-only loop: STPIK -> velocity references -> the switchable dynamic
layer -> Yoerger thrusters -> plant), with noisy sensors and the seeded current.

The mission is the bundled ``taskqp/mission/missions/robust_nodule.toml`` (or ``--mission``);
``--switch-at`` switches the dynamic layer between the adaptive law (3.47) and the PI at run
time. Writes the path (top and side views) and the state timeline.
"""

from __future__ import annotations

import numpy as np

from experiments.dynamic.robust_setup import RunSpec, fair_gains, run_one
from experiments.dynamic.vehicle_runs import BACKEND_OPTION
from experiments.plotting import new_figure, save
from taskqp.mission import load_mission
from taskqp.mission.actions import SYMBOLS
from taskqp.tools.registry import Experiment, Option, RunContext

START = (-5.0, 5.0, 20.0)
STATE_ORDER = ["hold", "heading_alignment", "goal", "positioning", "landing"]


def _figure(ctx: RunContext, trace: dict, mission) -> None:
    fig, axes = new_figure(3, 1, size=(9, 11), sharex=False)
    p = trace["position"]
    nodule = next((a.targets["nodule"] for a in mission.actions if "nodule" in a.targets), None)
    ax = axes[0, 0]
    ax.plot(p[:, 1], p[:, 0], "k-", linewidth=0.5)
    codes = [STATE_ORDER.index(s) for s in trace["states"]]
    for i, state in enumerate(STATE_ORDER):
        mask = np.array(codes) == i
        if mask.any():
            ax.plot(p[mask, 1], p[mask, 0], ".", markersize=3, color=f"C{i}", label=SYMBOLS[state])
    if nodule is not None:
        ax.plot(nodule[1], nodule[0], "r*", markersize=12, label="nodule")
    ax.plot(p[0, 1], p[0, 0], "go", label="start")
    ax.set_xlabel("y (East) [m]")
    ax.set_ylabel("x (North) [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Path, coloured by state")
    ax.legend(fontsize="small")
    ax = axes[1, 0]
    ax.plot(trace["t"], p[:, 2], label="depth z [m]")
    ax.axhline(mission.seabed_depth, color="brown", label="seabed")
    ax.invert_yaxis()
    ax.set_ylabel("depth [m] (down)")
    ax.set_title("Depth")
    ax.legend(fontsize="small")
    ax = axes[2, 0]
    ax.step(trace["t"], codes, where="post")
    ax.set_yticks(range(len(STATE_ORDER)), [SYMBOLS[s] for s in STATE_ORDER])
    laws = np.array([1.0 if law == "adaptive" else 0.0 for law in trace["laws"]])
    ax.fill_between(trace["t"], -0.4, -0.4 + 0.3 * laws, step="post", alpha=0.3, label="adaptive law on")
    ax.set_xlabel("t [s]")
    ax.set_title("State timeline (Fig. 3.24)")
    ax.legend(fontsize="small")
    save(fig, ctx.out_dir / "mission.png")


def run(ctx: RunContext) -> dict:
    o = ctx.options
    mission = load_mission(o["mission"])
    switches = {}
    if float(o["switch_at"]) > 0:
        switches[float(o["switch_at"])] = "pi" if mission.law == "adaptive" else "adaptive"
    spec = RunSpec(
        "mission",
        mission.law,
        fair_gains(),
        mission,
        START,
        0.0,
        int(o["seed"]),
        float(o["max_duration"]),
        5.0,
        o["backend"],
        keep_trace=True,
        law_switches=tuple(switches.items()),
    )
    result = run_one(spec)
    ctx.progress(1, 1, "robust-mission")
    _figure(ctx, result["trace"], mission)
    final = result["trace"]["position"][-1]
    return {
        "mission": mission.source,
        "description": mission.description,
        "law_at_start": mission.law,
        "run_time_switches": switches,
        "completion_time_s": result["completion_time"],
        "actions": [
            {"action": SYMBOLS[a], "start_s": start, "end_s": end, "outcome": outcome}
            for a, start, end, outcome in result["actions"]
        ],
        "timeline": result["timeline"],
        "final_position_m": final,
        "all_met": all(outcome == "met" for *_, outcome in result["actions"]),
    }


EXPERIMENT = Experiment(
    name="robust-mission",
    description=(
        "§3.4: the ROBUST mission A_a -> A_g -> A_p -> A_d over a nodule through the HOLD state "
        "machine; path and state timeline"
    ),
    run=run,
    options=(
        Option("mission", str, "robust_nodule.toml", "mission file (a bundled name or a path)"),
        Option("seed", int, 0, "seed of the current and the sensor noise"),
        Option(
            "switch_at", float, 0.0, "switch the dynamic layer (adaptive <-> PI) at this time [s]; 0 = never"
        ),
        Option("max_duration", float, 600.0, "stop after this many seconds [s]"),
        BACKEND_OPTION,
    ),
)
