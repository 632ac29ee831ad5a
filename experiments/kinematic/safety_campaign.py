"""``taskqp run safety-campaign``: do the solvers keep a robot safe? Seeded random safety
hierarchies on the shipped robots, every solver, short closed-loop runs, counted failures.

Scene i (seeded by (seed, i)) starts from scene i of :mod:`experiments.kinematic.solver_scenes`
(the fixed-base Jaco2 for even i, the floating 13-DOF UVMS for odd i; random joint limits, a
start inside the safety set or with one joint between its safety and physical thresholds,
reachable or unreachable targets, 0-2 obstacles, the UVMS' minimum altitude) and adds:

- 0-2 virtual walls (Eq. 4.36-4.39) watched by the end-effector, placed WALL_DISTANCE_RANGE
  from its start or, in WALL_OUTSIDE_FRACTION of the walls, closer than the wall's minimum
  distance (a start outside the safety set);
- on the UVMS, roll and pitch limits (RPY_LIMIT_RANGE; the start's roll or pitch beyond its
  safety threshold in RPY_OUTSIDE_FRACTION of the scenes);
- a random hierarchy: the set-based tasks shuffled into 1-3 levels in a random order, above
  the end-effector pose (or position) task, with the vehicle attitude task last on the UVMS
  in half the scenes.

Solvers: STPIK with both searches and both saturations, HQP on every installed backend
(constructed directly; HQP's step is the loop's dt), all with the same velocity limits
(VEHICLE_VELOCITY_LIMITS and the arm's joint-rate limits). Per run: a crossing of a physical
threshold (any set-based task past its physical threshold by more than DEPTH_TOL at a step >= 1,
beyond the shallowest depth it had before: :func:`experiments.kinematic.violations.growth`), a
safety-threshold deepening (the depth past a safety threshold growing by more than DEPTH_TOL
beyond the shallowest it had before), NaN/inf in the command or state, an exception,
and commands above a velocity limit (by more than VELOCITY_TOL, relative). Scenes run on the
local process pool by default, on a Dask cluster with ``--scheduler``; every finished scene is
journalled, so an interrupted campaign resumes on the same command, and a larger campaign
(``--scenes 10000`` after the default 1000) reuses the scenes already done.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import tasks
from experiments.kinematic.solver_scenes import (
    EE_GAIN,
    joint_limit_tasks,
    make_robot,
    make_scene,
    obstacle_tasks,
    start_state,
)
from experiments.kinematic.violations import depth_past, growth
from experiments.plotting import new_figure, save
from taskqp import HQP, STPIK, Hierarchy, simulate
from taskqp.solvers.hqp.backends import BACKENDS
from taskqp.solvers.stpik.solver import SATURATIONS, SEARCHES
from taskqp.tools.campaign import run_campaign
from taskqp.tools.cli import format_table
from taskqp.tools.registry import Experiment, Option, RunContext

SOLVERS = (
    *(f"stpik-{search}-{saturation}" for search in SEARCHES for saturation in SATURATIONS),
    *(f"hqp-{backend}" for backend in BACKENDS),
)
#: |nu1| [m/s] and |nu2| [rad/s] bounds given to every solver (the joints use the arm's own).
VEHICLE_VELOCITY_LIMITS = (1.0, 1.0, 1.0, 0.5, 0.5, 0.5)
DEPTH_TOL = 1e-6  # [m or rad]
VELOCITY_TOL = 1e-6  # relative
WALL_MINIMUM = 0.05  # [m]
WALL_DISTANCE_RANGE = (0.1, 0.5)  # start distance of the end-effector from a wall [m]
WALL_OUTSIDE_FRACTION = 0.2
RPY_LIMIT_RANGE = (0.2, 0.4)  # |roll|, |pitch| safety thresholds [rad]
RPY_OUTSIDE_FRACTION = 0.2
RPY_ACTIVATION_MARGIN = 0.05  # [rad]
COUNTS = ("physical_crossings", "safety_deepened", "nan", "exceptions", "velocity_violations")


@dataclass(frozen=True)
class SafetyJob:
    """One scene for a worker (picklable)."""

    index: int
    seed: int
    duration: float
    dt: float
    solvers: tuple[str, ...]


def make_solver(name: str, hierarchy: Hierarchy, dt: float, limits: np.ndarray):
    """A campaign solver by name: ``stpik-<search>-<saturation>`` or ``hqp-<backend>``."""
    if name.startswith("hqp-"):
        return HQP(hierarchy, name.removeprefix("hqp-"), dt=dt, velocity_limits=limits)
    search, _, saturation = name.removeprefix("stpik-").partition("-")
    return STPIK(hierarchy, search=search, saturation=saturation, velocity_limits=limits, dt=dt)


def _walls(robot, start, rng: np.random.Generator) -> list:
    p_ee = robot.frame_pose(start)[0]
    walls = []
    for k in range(int(rng.integers(0, 3))):
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        outside = rng.random() < WALL_OUTSIDE_FRACTION
        distance = rng.uniform(0.2, 0.8) * WALL_MINIMUM if outside else rng.uniform(*WALL_DISTANCE_RANGE)
        origin = p_ee - distance * normal
        u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
        u /= np.linalg.norm(u)
        v = np.cross(normal, u)  # (u x v) = normal: the allowed side is the end-effector's
        walls.append(
            tasks.VirtualWall(
                robot, origin, origin + u, origin + v, "ee", minimum=WALL_MINIMUM, name=f"wall{k}"
            )
        )
    return walls


def _rpy_limits(robot, rpy0, rng: np.random.Generator) -> list:
    limits = []
    outside = rng.random() < RPY_OUTSIDE_FRACTION
    for cls, angle in ((tasks.RollLimit, rpy0[0]), (tasks.PitchLimit, rpy0[1])):
        bound = rng.uniform(*RPY_LIMIT_RANGE)
        if outside and abs(angle) > 2.0 * RPY_ACTIVATION_MARGIN:
            bound = max(abs(angle) * rng.uniform(0.5, 0.9), 1.2 * RPY_ACTIVATION_MARGIN)
        limits.append(cls(robot, -bound, bound, activation_margin=RPY_ACTIVATION_MARGIN))
    return limits


def build_safety_hierarchy(index: int, seed: int):
    """(robot, start state, hierarchy, scene description) of scene ``index`` (module docstring)."""
    scene = make_scene(index, seed)
    rng = np.random.default_rng([seed, index, 1])
    robot = make_robot(scene.robot)
    start = start_state(scene, robot)
    safety = joint_limit_tasks(scene, robot)
    if robot.floating:
        safety += _rpy_limits(robot, scene.rpy0, rng)
    safety += obstacle_tasks(scene, robot)
    safety += _walls(robot, start, rng)
    order = rng.permutation(len(safety))
    n_levels = int(rng.integers(1, min(3, len(safety)) + 1))
    cuts = np.sort(rng.choice(np.arange(1, len(safety)), size=n_levels - 1, replace=False))
    levels: list = [[safety[i] for i in part] for part in np.split(order, cuts)]
    target = (np.array(scene.target_position), np.array(scene.target_quaternion))
    if rng.random() < 0.8:
        levels.append(tasks.EndEffectorPose(robot, target, gain=EE_GAIN))
    else:
        levels.append(tasks.EndEffectorPosition(robot, target[0], gain=EE_GAIN))
    if robot.floating and rng.random() < 0.5:
        levels.append(tasks.VehicleAttitude(robot))
    describe = {
        **scene.describe(),
        "levels": len(levels),
        "set_based_tasks": len(safety),
        "walls": sum(isinstance(t, tasks.VirtualWall) for t in safety),
    }
    return robot, start, Hierarchy(levels), describe


def judge(log, limits: np.ndarray) -> dict:
    """The run's safety verdict (module docstring): physical crossing, safety deepening, NaN,
    velocity violations, and the worst depths [m or rad]."""
    crossed = deepened = False
    worst_physical = worst_growth = 0.0
    for name, thresholds in log.thresholds.items():
        values = log.values[name][:, 0]
        physical = depth_past(values, thresholds, "physical")
        safety = depth_past(values, thresholds, "safety")
        physical_growth, safety_growth = growth(physical), growth(safety)
        crossed |= physical_growth > DEPTH_TOL
        deepened |= safety_growth > DEPTH_TOL
        worst_physical = max(worst_physical, float(physical[1:].max(initial=0.0)))
        worst_growth = max(worst_growth, safety_growth)
    finite = bool(np.all(np.isfinite(log.zeta)) and np.all(np.isfinite(log.q)))
    excess = np.abs(log.zeta) > limits * (1.0 + VELOCITY_TOL) + 1e-12
    return {
        "physical_crossing": bool(crossed),
        "safety_deepened": bool(deepened),
        "nan": not finite,
        "exception": None,
        "velocity_violation_steps": int(np.any(excess, axis=1).sum()),
        "depth_past_physical": worst_physical,
        "safety_depth_growth": worst_growth,
    }


def run_scene(job: SafetyJob) -> dict:
    """One scene with every solver: {"scene": ..., "runs": {solver: verdict}}."""
    runs = {}
    _, _, _, describe = build_safety_hierarchy(job.index, job.seed)  # a bad scene fails the scene
    for name in job.solvers:
        try:
            robot, start, hierarchy, _ = build_safety_hierarchy(job.index, job.seed)
            limits = np.full(robot.nv, np.inf)
            if robot.floating:
                limits[:6] = VEHICLE_VELOCITY_LIMITS
            limits[robot.arm_slice] = robot.arm.velocity_limits
            log = simulate(make_solver(name, hierarchy, job.dt, limits), start, job.duration, dt=job.dt)
            runs[name] = judge(log, limits)
        except Exception as err:  # counted, not fatal: the point of the campaign
            runs[name] = {"exception": f"{type(err).__name__}: {str(err).splitlines()[0][:300]}"}
    return {"scene": describe, "runs": runs}


def tally(results: list[dict], solvers: tuple[str, ...]) -> dict:
    """Per solver: runs, and the scenes with each kind of failure (COUNTS)."""
    summary = {}
    for name in solvers:
        runs = [r["runs"][name] for r in results if name in r["runs"]]
        ran = [m for m in runs if m.get("exception") is None]
        exceptions: dict[str, int] = {}
        for m in runs:
            if m.get("exception"):
                kind = m["exception"].split(":")[0]
                exceptions[kind] = exceptions.get(kind, 0) + 1
        summary[name] = {
            "runs": len(runs),
            "physical_crossings": sum(m["physical_crossing"] for m in ran),
            "safety_deepened": sum(m["safety_deepened"] for m in ran),
            "nan": sum(m["nan"] for m in ran),
            "exceptions": len(runs) - len(ran),
            "exception_kinds": exceptions,
            "velocity_violations": sum(m["velocity_violation_steps"] > 0 for m in ran),
            "worst_depth_past_physical": max((m["depth_past_physical"] for m in ran), default=0.0),
            "worst_safety_depth_growth": max((m["safety_depth_growth"] for m in ran), default=0.0),
        }
    return summary


def _table(summary: dict) -> list[dict]:
    return [
        {
            "solver": name,
            "runs": s["runs"],
            "physical crossings": s["physical_crossings"],
            "safety deepened": s["safety_deepened"],
            "NaN": s["nan"],
            "exceptions": s["exceptions"],
            "velocity violations": s["velocity_violations"],
            "worst safety growth": s["worst_safety_depth_growth"],
        }
        for name, s in summary.items()
    ]


def _figure(summary: dict, out_dir) -> None:
    fig, axes = new_figure(1, 1, size=(10.0, 4.5))
    ax = axes[0, 0]
    names = list(summary)
    width = 0.8 / len(COUNTS)
    for k, key in enumerate(COUNTS):
        ax.bar(np.arange(len(names)) + k * width, [summary[n][key] for n in names], width, label=key)
    ax.set_xticks(np.arange(len(names)) + 0.4 - width / 2, names, rotation=30, ha="right")
    ax.set_ylabel("runs")
    ax.legend(fontsize=7)
    ax.set_title("Safety campaign: runs with each kind of failure, per solver")
    save(fig, out_dir / "safety.png")


def run(ctx: RunContext) -> dict:
    options = ctx.options
    jobs = [
        SafetyJob(i, options["seed"], options["duration"], options["dt"], SOLVERS)
        for i in range(options["scenes"])
    ]
    results = run_campaign(
        run_scene,
        jobs,
        workers=options["workers"] or None,
        scheduler=options["scheduler"] or None,
        progress=ctx.progress,
        label="safety-campaign",
        journal=ctx.journal(shared_by=("scenes",)),  # scene i depends on (seed, i) only
    )
    summary = tally(results, SOLVERS)
    table = _table(summary)
    print(format_table(table))
    _figure(summary, ctx.out_dir)
    return {
        "scenes": options["scenes"],
        "scenes_completed": len(results),
        "failed_scenes": results.failure_summary(),
        "resumed_scenes": results.resumed,
        "seed": options["seed"],
        "duration_s": options["duration"],
        "dt_s": options["dt"],
        "tolerances": {"depth": DEPTH_TOL, "velocity_relative": VELOCITY_TOL},
        "vehicle_velocity_limits": VEHICLE_VELOCITY_LIMITS,
        "solvers": summary,
        "table": table,
    }


EXPERIMENT = Experiment(
    name="safety-campaign",
    description=(
        "seeded random safety hierarchies (joint limits, obstacles, walls, altitude, roll/pitch) on "
        "the Jaco2 and the UVMS, every STPIK and HQP variant: threshold crossings, NaN, exceptions"
    ),
    run=run,
    options=(
        Option(
            "scenes",
            int,
            1000,
            "number of random scenes (half Jaco2, half UVMS); 10000 for the full one",
            minimum=1,
        ),
        Option("duration", float, 0.5, "closed-loop duration of each run [s]", minimum=1e-3),
        Option("dt", float, 0.01, "control period [s]", minimum=1e-4, maximum=1.0),
        Option("seed", int, 0, "campaign seed"),
        Option("workers", int, 0, "local worker processes; 0: one per core, 1: in this process", minimum=0),
        Option(
            "scheduler", str, "", "Dask scheduler address (tcp://host:8786) to run the scenes on a cluster"
        ),
    ),
)
