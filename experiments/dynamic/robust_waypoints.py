"""§3.4.1, ROBUST preliminary sea trials: waypoints G1..G4 (action A_g) in a current, the
velocity-only adaptive law (3.47) vs the PI, error integrals (3.48), k_l and k_a (Fig. 3.25-3.30).

The loop is the ROBUST architecture without the arm (the UVMS-dynamics stack has not landed):
mission control sends A_g for G2, G3, G4 in turn (each back to HOLD when within 1 m), the
kinematic layer (STPIK on the bundled A_g hierarchy, 10 Hz, on the measured state) sends body
velocities, the switchable dynamic layer tracks them at 100 Hz on the measured velocities
(DVL/IMU-like noise and rates), through 8 Yoerger thrusters (k1 = 0.5015, saturation) on the
ROBUST-like hull (anisotropic added mass, CG below CB), in a seeded Gauss-Markov current.

The fair comparison (default): K_s = K_P (the thesis' own choice) and the adaptive law's
integral action matched per axis to the PI's K_I (see ``integral_rates``: the equivalent rate
of each axis equals K_I exactly); a sweep scales both integral actions together. T_f of (3.48)
is the adaptive run's final time, used for both runs of a seed (the thesis: "the adaptive final
time (the shortest) has been chosen"); k = e_PI / e_adaptive per seed, mean and spread over
seeds. The comparison shipped before (the printed K_theta used as adaptation rates, 2-28x slower
than K_I) is kept as the labelled variant ``shipped``. The match is exact at R = I; since the
adaptive force integral lives in the inertial frame, ``fair, isotropic x-y`` gives both laws the
same horizontal rate on x and y so that the match holds at every heading.
"""

from __future__ import annotations

import numpy as np

from experiments.dynamic.robust_setup import (
    CURRENT_NOTE,
    DT,
    K_I,
    K_P,
    K_S,
    K_THETA,
    SEABED_DEPTH,
    RunSpec,
    error_integral,
    fair_gains,
    integral_rate_table,
    run_one,
    shipped_gains,
)
from experiments.dynamic.vehicle_runs import BACKEND_OPTION
from experiments.plotting import new_figure, save
from taskqp.control.regressors import PERSISTENT_NAMES as PARAMETER_NAMES
from taskqp.mission import mission_from_dict
from taskqp.tools.campaign import run_campaign
from taskqp.tools.registry import Experiment, Option, RunContext

WAYPOINTS = np.array([[-8.0, 21.0], [-28.0, 28.0], [-35.0, 8.0], [-15.0, 1.0]])  # G1..G4 (x, y) [m], NED
DEPTH = 20.0
THESIS = {
    "e_adaptive_linear": 0.28,
    "e_PI_linear": 0.30,
    "e_adaptive_angular": 0.05,
    "e_PI_angular": 0.07,
    "k_l": 1.07,
    "k_a": 1.4,
}
#: extra time in HOLD after G4 so that the slower run still has samples up to the other's T_f [s]
TAIL = 60.0


def waypoint_mission(legs: int, law: str, max_speed: float = 0.3, timeout: float = 200.0):
    goals = [
        {"type": "goal", "goal": [*w, DEPTH], "timeout": timeout, "max_speed": max_speed}
        for w in WAYPOINTS[1 : 1 + legs]
    ]
    return mission_from_dict({"seabed_depth": SEABED_DEPTH, "law": law, "action": goals}, "robust-waypoints")


def _specs(label, gains, seeds, legs, max_duration, backend, trace=False, tail=TAIL) -> list[RunSpec]:
    yaw = float(np.arctan2(*(WAYPOINTS[1] - WAYPOINTS[0])[::-1]))
    return [
        RunSpec(
            label,
            law,
            gains,
            waypoint_mission(legs, law),
            (*WAYPOINTS[0], DEPTH),
            yaw,
            seed,
            max_duration,
            tail,
            backend,
            keep_trace=trace and seed == seeds[0],
        )
        for seed in seeds
        for law in ("adaptive", "pi")
    ]


def compare(results: list[dict]) -> dict:
    """k_l, k_a per seed (T_f = the adaptive run's final time) and their mean and spread."""
    by_seed: dict = {}
    for r in results:
        by_seed.setdefault(r["seed"], {})[r["law"]] = r
    rows = []
    for seed, pair in sorted(by_seed.items()):
        adp, pi = pair["adaptive"], pair["pi"]
        t_f = adp["completion_time"]
        if t_f is None:
            rows.append({"seed": seed, "completed": False})
            continue
        e = {
            "e_adaptive_linear": error_integral(adp["s_linear"], t_f),
            "e_adaptive_angular": error_integral(adp["s_angular"], t_f),
            "e_PI_linear": error_integral(pi["s_linear"], t_f),
            "e_PI_angular": error_integral(pi["s_angular"], t_f),
        }
        own = pi["completion_time"] or float(pi["s_linear"].shape[0] * DT)
        rows.append(
            {
                "seed": seed,
                "completed": pi["completion_time"] is not None,
                "T_f_s": t_f,
                "T_PI_s": pi["completion_time"],
                **e,
                "k_l": e["e_PI_linear"] / e["e_adaptive_linear"],
                "k_a": e["e_PI_angular"] / e["e_adaptive_angular"],
                "k_l_own_T_f": error_integral(pi["s_linear"], own) / e["e_adaptive_linear"],
                "k_a_own_T_f": error_integral(pi["s_angular"], own) / e["e_adaptive_angular"],
            }
        )
    done = [r for r in rows if "k_l" in r]

    def stat(key):
        values = np.array([r[key] for r in done])
        if values.size == 0:
            return {"mean": None, "std": None, "min": None, "max": None, "n": 0}
        return {
            "mean": float(values.mean()),
            "std": float(values.std(ddof=1)) if values.size > 1 else 0.0,
            "min": float(values.min()),
            "max": float(values.max()),
            "n": int(values.size),
        }

    keys = ("k_l", "k_a", "e_adaptive_linear", "e_PI_linear", "e_adaptive_angular", "e_PI_angular")
    return {"per_seed": rows, **{key: stat(key) for key in keys}, "k_l_own_T_f": stat("k_l_own_T_f")}


def _figures(ctx: RunContext, traced: dict, sweep: dict) -> None:
    fig, axes = new_figure(2, 2, size=(11, 8), sharex=False)
    ax = axes[0, 0]
    ax.plot(WAYPOINTS[:, 1], WAYPOINTS[:, 0], "ks", label="G1..G4")
    for label, trace in traced.items():
        ax.plot(trace["position"][:, 1], trace["position"][:, 0], label=label)
    ax.set_xlabel("y (East) [m]")
    ax.set_ylabel("x (North) [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Waypoint navigation (Fig. 3.25)")
    ax.legend(fontsize="small")
    for label, trace in traced.items():
        t = trace["t"]
        axes[0, 1].plot(t, trace["force_norm"][: t.size], label=f"{label} force [N]")
        axes[1, 0].plot(t, trace["moment_norm"][: t.size], label=label)
    axes[0, 1].set_title("control force norm (Fig. 3.26)")
    axes[1, 0].set_title("control moment norm [N m] (Fig. 3.27)")
    for scale, row in sorted(sweep.items()):
        if row["k_l"]["mean"] is not None:
            axes[1, 1].errorbar(scale, row["k_l"]["mean"], row["k_l"]["std"], fmt="o", color="C0")
            axes[1, 1].errorbar(scale, row["k_a"]["mean"], row["k_a"]["std"], fmt="s", color="C1")
    axes[1, 1].axhline(1.07, color="C0", linestyle=":", label="thesis k_l = 1.07")
    axes[1, 1].axhline(1.4, color="C1", linestyle=":", label="thesis k_a = 1.4")
    axes[1, 1].axhline(1.0, color="k", linewidth=0.5)
    axes[1, 1].set_xscale("log")
    axes[1, 1].set_xlabel("integral-rate scale (x K_I, both laws)")
    axes[1, 1].set_title("k_l (o), k_a (s): mean +- std over seeds")
    for a in (axes[0, 1], axes[1, 0], axes[1, 1]):
        a.legend(fontsize="small")
    save(fig, ctx.out_dir / "waypoints.png")


def _error_figure(ctx: RunContext, traced_runs: dict) -> None:
    fig, axes = new_figure(3, 1, size=(9, 9), sharex=False)
    for label, r in traced_runs.items():
        t = np.arange(r["s_linear"].shape[0]) * DT
        axes[0, 0].plot(t, r["s_linear"], label=label, linewidth=0.7)
        axes[1, 0].plot(t, r["s_angular"], label=label, linewidth=0.7)
    axes[0, 0].set_title("linear velocity error norm ||s_l|| [m/s] (Fig. 3.28)")
    axes[1, 0].set_title("angular velocity error norm ||s_a|| [rad/s] (Fig. 3.29)")
    adaptive = next(r for r in traced_runs.values() if r["law"] == "adaptive")
    trace = adaptive["trace"]
    for j in range(9):
        axes[2, 0].plot(trace["t"], trace["theta"][:, j], label=PARAMETER_NAMES[j])
    axes[2, 0].set_title("adaptive law: identified parameters (Fig. 3.30)")
    axes[2, 0].set_xlabel("t [s]")
    for a in axes[:, 0]:
        a.legend(fontsize="small", ncol=3)
    save(fig, ctx.out_dir / "errors_parameters.png")


def run(ctx: RunContext) -> dict:
    o = ctx.options
    seeds = list(range(int(o["seeds"])))
    legs, max_duration, backend = int(o["legs"]), float(o["max_duration"]), o["backend"]
    tail = float(o["tail"])
    scales = [float(v) for v in str(o["sweep"]).split(",") if v.strip()]
    sweep_seeds = list(range(int(o["sweep_seeds"])))
    shipped_seeds = list(range(int(o["shipped_seeds"])))
    jobs = {"fair": _specs("fair", fair_gains(), seeds, legs, max_duration, backend, trace=True, tail=tail)}
    isotropic_seeds = list(range(int(o["isotropic_seeds"])))
    if isotropic_seeds:
        jobs["fair, isotropic x-y"] = _specs(
            "fair, isotropic x-y",
            fair_gains(isotropic=True),
            isotropic_seeds,
            legs,
            max_duration,
            backend,
            tail=tail,
        )
    for scale in scales:
        if scale != 1.0:
            jobs[f"sweep x{scale:g}"] = _specs(
                f"sweep x{scale:g}", fair_gains(scale), sweep_seeds, legs, max_duration, backend, tail=tail
            )
    if shipped_seeds:
        jobs["shipped"] = _specs(
            "shipped", shipped_gains(), shipped_seeds, legs, max_duration, backend, tail=tail
        )
    flat = [spec for specs in jobs.values() for spec in specs]
    workers = int(o["workers"]) if int(o["workers"]) > 0 else None
    results = run_campaign(run_one, flat, workers=workers, progress=ctx.progress, label="robust-waypoints")
    grouped: dict = {}
    for spec, result in zip(flat, results):
        grouped.setdefault(spec.label, []).append(result)
    comparisons = {label: compare(rs) for label, rs in grouped.items()}
    sweep = {1.0: comparisons["fair"]}
    sweep.update({s: comparisons[f"sweep x{s:g}"] for s in scales if s != 1.0})

    traced_runs = {f"{r['law']} (seed {r['seed']})": r for r in grouped["fair"] if "trace" in r}
    _figures(ctx, {label: r["trace"] for label, r in traced_runs.items()}, sweep)
    _error_figure(ctx, traced_runs)
    fair = comparisons["fair"]
    return {
        "setup": {
            "vehicle": "robots.robust_auv() (ROBUST-like three-torpedo stand-in; estimates)",
            "actuators": "robots.robust_actuators(): 8 Yoerger thrusters, k1 = 0.5015, k2 = -0.5 s/m, +-24 V",
            "sensors": "robots.vehicle.sensors.NavigationSensors() defaults (USBL 1 Hz 0.15 m, DVL 5 Hz 0.01 m/s, ...)",
            "current": CURRENT_NOTE,
            "kinematic_layer": "STPIK on taskqp/mission/actions/goal.toml, 10 Hz, max speed 0.3 m/s",
            "dynamic_layer": "taskqp.control.switched at 100 Hz, s = nu_d - nu_measured (3.47)",
            "legs": legs,
            "depth_m": DEPTH,
            "T_f": "the adaptive run's completion time, for both runs of a seed (thesis §3.4.1)",
        },
        "gains_thesis": {"K_s": K_S, "K_theta": K_THETA, "K_P": K_P, "K_I": K_I},
        "integral_rates": {
            "fair": integral_rate_table(fair_gains()),
            "fair, isotropic x-y": integral_rate_table(fair_gains(isotropic=True)),
            "shipped": integral_rate_table(shipped_gains()),
            "mapping": (
                "k_axis = [G_Fx, G_Fy, G_Fz, G_Mx + G_GBy, G_My + G_GBx, G_Mz] with G = K_theta^-1 "
                "(taskqp.control.tuning.axis_integral_rates); the fair rates are "
                "matched_adaptation_rates(K_I), so k_axis = K_I exactly at R = I; the adaptive force "
                "integral lives in the inertial frame, so at heading psi its body-frame gain is "
                "R^T diag(G_F) R, equal to diag(K_I) at every heading only when K_I,x = K_I,y: the "
                "'fair, isotropic x-y' variant gives both laws K_I,x = K_I,y = 145.5"
            ),
        },
        "seeds": len(seeds),
        "k_l": fair["k_l"],
        "k_a": fair["k_a"],
        "thesis_sea_trial": THESIS,
        "comparisons": comparisons,
        "sweep_k": {f"x{s:g}": {"k_l": sweep[s]["k_l"], "k_a": sweep[s]["k_a"]} for s in sorted(sweep)},
        "verdict": (
            f"fair: k_l = {fair['k_l']['mean']} +- {fair['k_l']['std']}, k_a = {fair['k_a']['mean']} +- "
            f"{fair['k_a']['std']} over {fair['k_l']['n']} seeds (thesis 1.07, 1.4; > 1: adaptive better)"
        ),
        "timeline_seed0": {label: r["timeline"] for label, r in traced_runs.items()},
    }


EXPERIMENT = Experiment(
    name="robust-waypoints",
    description=(
        "§3.4.1: waypoints G1..G4 (A_g) on the ROBUST-like vehicle in a current, velocity-only adaptive "
        "(3.47) vs PI with matched integral action, e of (3.48), k_l and k_a over seeds"
    ),
    run=run,
    options=(
        Option("seeds", int, 10, "seeds per law of the fair comparison"),
        Option("isotropic_seeds", int, 10, "seeds per law of the isotropic x-y variant (0 = skip it)"),
        Option("sweep", str, "0.25,0.5,2", "integral-rate scales of the sweep (comma list; '' = none)"),
        Option("sweep_seeds", int, 3, "seeds per law and sweep point"),
        Option("shipped_seeds", int, 3, "seeds per law of the shipped variant (0 = skip it)"),
        Option("legs", int, 3, "how many of G2, G3, G4 to visit (1 for a smoke run)"),
        Option("max_duration", float, 500.0, "stop a run after this many seconds [s]"),
        Option("tail", float, TAIL, "seconds in HOLD after G4, so the slower run has samples up to T_f [s]"),
        Option("workers", int, 0, "processes (0 = one per core, 1 = in-process)"),
        BACKEND_OPTION,
    ),
)
