"""Why the PI is ahead in ``robust-waypoints`` (thesis §3.4, §3.3.1 case 3): controlled variants.

Each variant changes one thing of the fair comparison (equal K_s = K_P, integral action matched
per axis, T_f = the adaptive run's final time, k = e_PI / e_adaptive per seed) and reports k_l,
k_a over a few seeds:

- ``waypoints``: the default comparison (G1..G4, Gauss-Markov current, noisy sensors, ROBUST-like hull);
- ``no-current``, ``constant-current``: the current removed, or its Gauss-Markov part removed;
- ``ideal-sensors``: the true state every sample (no noise, no hold);
- ``isotropic-hull``: a hull whose current force is a constant inertial vector (:func:`isotropic_hull`),
  so that the adaptive regressor (3.18) represents it exactly and the PI's body integrator does not;
  ``isotropic-added-mass`` and ``isotropic-drag`` change one of its two properties each (no Munk
  moment; heading-independent drag); ``isotropic-hull-no-current`` and ``isotropic-hull-slow``
  (0.15 m/s) change the share of the body-fixed own-motion drag in the persistent force;
- ``turn``, ``turn-isotropic-hull``: the thesis' case 3 (§3.3.1) in the loop: station keeping at G1
  with the heading switched between North and East by A_a, so that the only persistent term is the
  current, and the laws differ only in the frame of their integral (at heading 0 they are the same
  law; both get K_I,x = K_I,y so that the match holds at every heading); ``turn-no-current`` is its
  control.

``--isotropic-gains 1`` gives every variant K_I,x = K_I,y. Results and conclusion: docs/robust.md,
"Why the PI is ahead here".
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

import robots
from experiments.dynamic.robust_setup import CURRENT, SEABED_DEPTH, RunSpec, fair_gains, run_one
from experiments.dynamic.robust_waypoints import DEPTH, TAIL, WAYPOINTS, compare, waypoint_mission
from experiments.dynamic.vehicle_runs import BACKEND_OPTION
from experiments.plotting import new_figure, save
from robots.vehicle.sensors import NavigationSensors
from taskqp.errors import TaskqpError
from taskqp.mission import mission_from_dict
from taskqp.tools.campaign import run_campaign
from taskqp.tools.registry import Experiment, Option, RunContext

#: translational linear drag of the isotropic hull [N s/m]: its current force, 150 * 0.28 = 42 N, is of
#: the order of the ROBUST-like hull's (sway 620 N s^2/m^2 * 0.2^2 + 60 * 0.2 = 37 N)
ISOTROPIC_DRAG = 150.0


def _hull(added_mass: bool, drag: bool) -> robots.VehicleParameters:
    """The ROBUST-like hull with isotropic translational added mass (no Munk moment) and/or
    isotropic, purely linear translational drag (:data:`ISOTROPIC_DRAG`)."""
    base = robots.robust_auv()
    added = np.array(base.added_mass, dtype=float)
    linear = np.array(base.linear_damping, dtype=float)
    quadratic = np.array(base.quadratic_damping, dtype=float)
    if added_mass:
        added[:3, :3] = np.eye(3) * np.mean(np.diag(added)[:3])
    if drag:
        linear[:3] = ISOTROPIC_DRAG
        quadratic[:3] = 0.0
    what = " and ".join(n for n, on in (("added mass", added_mass), ("linear drag", drag)) if on)
    return dataclasses.replace(
        base,
        name=f"ROBUST-like, isotropic translational {what}",
        added_mass=added,
        linear_damping=linear,
        quadratic_damping=quadratic,
    )


def isotropic_hull() -> robots.VehicleParameters:
    """The ROBUST-like hull with isotropic translational added mass (no Munk moment) and isotropic,
    purely linear translational drag: in a constant current its hydrodynamic force is D R^T nu_c, a
    constant inertial vector D nu_c at every attitude, which the regressor (3.18) holds exactly.
    Mass, inertia, CG/CB and the rotational terms are the ROBUST-like hull's."""
    return _hull(added_mass=True, drag=True)


def isotropic_added_mass_hull() -> robots.VehicleParameters:
    """Only the added mass made isotropic (no Munk moment; the drag stays anisotropic and quadratic)."""
    return _hull(added_mass=True, drag=False)


def isotropic_drag_hull() -> robots.VehicleParameters:
    """Only the drag made isotropic and linear (the Munk moment stays)."""
    return _hull(added_mass=False, drag=True)


def turn_mission(turns: int, law: str, settle: float = 20.0, learning: float = 60.0):
    """Station keeping at G1 with A_a: ``learning`` s facing North, then ``turns`` 90 deg heading
    changes alternating East / North, each held ``settle`` s once aligned."""
    here = np.array([*WAYPOINTS[0], DEPTH])
    north, east = here + [1000.0, 0.0, 0.0], here + [0.0, 1000.0, 0.0]  # far: no bearing noise
    # tolerance 0.2 rad: the heading wanders +-0.07 rad in station keeping (AHRS and USBL noise)
    aligned = {"heading": 0.2}
    actions = [{"type": "heading_alignment", "target": list(north), "settle": learning, "tolerance": aligned}]
    for k in range(turns):
        target = east if k % 2 == 0 else north
        actions.append(
            {"type": "heading_alignment", "target": list(target), "settle": settle, "tolerance": aligned}
        )
    return mission_from_dict({"seabed_depth": SEABED_DEPTH, "law": law, "action": actions}, "robust-why turn")


#: variant -> (hypothesis it tests, what changes)
VARIANTS = {
    "waypoints": ("reference", "the default fair comparison"),
    "no-current": ("(b) current", "no current"),
    "constant-current": ("(b) current", "mean current only (no Gauss-Markov part)"),
    "ideal-sensors": ("(d) sensing", "true state every sample"),
    "isotropic-hull": ("(c) vehicle", "current force a constant inertial vector (isotropic_hull)"),
    "turn": ("(a) frame", "station keeping, 90 deg heading changes, ROBUST-like hull, K_I,x = K_I,y"),
    "isotropic-added-mass": ("(c) vehicle", "only the added mass isotropic (no Munk moment)"),
    "isotropic-drag": ("(c) vehicle", "only the drag isotropic and linear (Munk moment kept)"),
    "turn-isotropic-hull": ("(a)+(c)", "the same on isotropic_hull, constant current"),
    "turn-no-current": ("(a) control", "turn without current: nothing persistent changes with heading"),
    "isotropic-hull-no-current": ("(f) own drag", "isotropic_hull, no current: only the body-fixed drag"),
    "isotropic-hull-slow": ("(f) own drag", "isotropic_hull, constant current, max speed 0.15 m/s"),
}
#: the max speed [m/s] of the slow variant, and its A_g timeout [s]
SLOW = (0.15, 400.0)


def variant_specs(
    variant: str,
    seeds,
    legs: int,
    turns: int,
    max_duration: float,
    backend: str,
    isotropic_gains: bool = False,
):
    """The RunSpecs (both laws per seed) of ``variant`` (see :data:`VARIANTS`); ``isotropic_gains``
    gives both laws K_I,x = K_I,y (``fair_gains(isotropic=True)``; the turn variants always have it)."""
    if variant not in VARIANTS:
        raise TaskqpError(f"variant must be one of {', '.join(VARIANTS)}, got {variant!r}")
    steady = dataclasses.replace(CURRENT, sigma=0.0)
    still = dataclasses.replace(CURRENT, mean=np.zeros(3), sigma=0.0)
    changes: dict[str, dict[str, Any]] = {
        "no-current": {"current": still},
        "turn-no-current": {"current": still},
        "isotropic-hull-no-current": {"hull": isotropic_hull, "current": still},
        "isotropic-hull-slow": {"hull": isotropic_hull, "current": steady},
        "constant-current": {"current": steady},
        "ideal-sensors": {"sensors": NavigationSensors.ideal()},
        "isotropic-hull": {"hull": isotropic_hull},
        "isotropic-added-mass": {"hull": isotropic_added_mass_hull},
        "isotropic-drag": {"hull": isotropic_drag_hull},
        "turn-isotropic-hull": {"hull": isotropic_hull, "current": steady},
    }
    change = changes.get(variant, {})
    turning = variant.startswith("turn")
    if variant == "isotropic-hull-slow":
        max_duration = max_duration * 0.3 / SLOW[0]
    gains = fair_gains(isotropic=turning or isotropic_gains)
    yaw = 0.0 if turning else float(np.arctan2(*(WAYPOINTS[1] - WAYPOINTS[0])[::-1]))
    specs = []
    for seed in seeds:
        for law in ("adaptive", "pi"):
            if turning:
                mission = turn_mission(turns, law)
            elif variant == "isotropic-hull-slow":
                mission = waypoint_mission(legs, law, *SLOW)
            else:
                mission = waypoint_mission(legs, law)
            specs.append(
                RunSpec(
                    variant,
                    law,
                    gains,
                    mission,
                    (*WAYPOINTS[0], DEPTH),
                    yaw,
                    seed,
                    max_duration,
                    TAIL,
                    backend,
                    **change,
                )
            )
    return specs


def _figure(ctx: RunContext, table: dict) -> None:
    fig, axes = new_figure(1, 1, size=(10, 5))
    ax = axes[0, 0]
    for i, row in enumerate(table.values()):
        for offset, key, marker in ((-0.1, "k_l", "o"), (0.1, "k_a", "s")):
            if row[key]["mean"] is not None:
                color = "C0" if key == "k_l" else "C1"
                ax.errorbar(i + offset, row[key]["mean"], row[key]["std"], fmt=marker, color=color)
    ax.axhline(1.0, color="k", linewidth=0.5)
    ax.axhline(1.07, color="C0", linestyle=":", label="thesis k_l = 1.07")
    ax.axhline(1.4, color="C1", linestyle=":", label="thesis k_a = 1.4")
    ax.set_xticks(range(len(table)), list(table), rotation=30, ha="right")
    ax.set_title("k_l (o), k_a (s) = e_PI / e_adaptive (3.48), mean +- std over seeds; > 1: adaptive better")
    ax.legend(fontsize="small")
    save(fig, ctx.out_dir / "variants.png")


def run(ctx: RunContext) -> dict:
    o = ctx.options
    names = [v.strip() for v in str(o["variants"]).split(",") if v.strip()]
    seeds = list(range(int(o["seeds"])))
    jobs = {
        name: variant_specs(
            name,
            seeds,
            int(o["legs"]),
            int(o["turns"]),
            float(o["max_duration"]),
            o["backend"],
            bool(o["isotropic_gains"]),
        )
        for name in names
    }
    flat = [spec for specs in jobs.values() for spec in specs]
    workers = int(o["workers"]) if int(o["workers"]) > 0 else None
    results = run_campaign(run_one, flat, workers=workers, progress=ctx.progress, label="robust-why")
    grouped: dict = {}
    for spec, result in zip(flat, results):
        grouped.setdefault(spec.label, []).append(result)
    table = {}
    for name in names:
        c = compare(grouped[name])
        table[name] = {
            "hypothesis": VARIANTS[name][0],
            "change": VARIANTS[name][1],
            "k_l": c["k_l"],
            "k_a": c["k_a"],
            "e_adaptive_linear": c["e_adaptive_linear"]["mean"],
            "e_PI_linear": c["e_PI_linear"]["mean"],
            "e_adaptive_angular": c["e_adaptive_angular"]["mean"],
            "e_PI_angular": c["e_PI_angular"]["mean"],
            "per_seed": c["per_seed"],
        }
    _figure(ctx, table)
    return {
        "isotropic_gains": bool(o["isotropic_gains"]),
        "seeds": len(seeds),
        "legs": int(o["legs"]),
        "turns": int(o["turns"]),
        "variants": table,
    }


EXPERIMENT = Experiment(
    name="robust-why",
    description="why the PI is ahead in robust-waypoints: controlled variants (current, sensing, hull, turns)",
    run=run,
    options=(
        Option("variants", str, ",".join(VARIANTS), f"comma list of {', '.join(VARIANTS)}"),
        Option("seeds", int, 3, "seeds per law and variant"),
        Option("legs", int, 3, "waypoint legs (G2..G4) of the waypoint variants"),
        Option("turns", int, 4, "90 deg heading changes of the turn variants"),
        Option("isotropic_gains", int, 0, "1: K_I,x = K_I,y = 145.5 in every variant (turns: always)"),
        Option("max_duration", float, 500.0, "stop a run after this many seconds [s]"),
        Option("workers", int, 0, "processes (0 = one per core, 1 = in-process)"),
        BACKEND_OPTION,
    ),
)
