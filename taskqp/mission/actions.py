"""The ROBUST actions (thesis §3.4): each a bundled hierarchy (``taskqp/mission/actions/*.toml``)
plus how the mission's targets enter it and when its control objectives are met.

- HOLD (``hold``): keeps the pose at entry; no objectives (the default state).
- A_a (``heading_alignment``, ``target`` [m]): heading error to the target < ``heading`` (0.05 rad).
- A_g (``goal``, ``goal`` [m]): distance to the goal < ``position`` (1.0 m).
- A_p (``positioning``, ``nodule`` [m], ``standoff`` [m]): laser point error < ``position``
  (0.3 m), laser angle < ``angle`` (0.2 rad).
- A_d (``landing``, ``nodule`` [m], ``altitude`` [m]): altitude error < ``altitude`` (0.05 m),
  the laser point's horizontal distance to the nodule < ``position`` (0.3 m).

The position references of A_g and A_p are saturated: the task's target is a carrot at most
``max_speed / gain`` metres from the vehicle (default 0.5 m/s), so the KCL sends at most that
speed whatever the distance (the thesis moves "using the distance error ... without imposing a
trajectory", §3.4.1). A_g's heading follows the bearing of that velocity, frozen within 1 m.
A_p and A_d hold the heading at entry above the nodule tasks (the laser point is 0.9 m forward,
so otherwise they would steer it with the yaw). The A_p tolerances are set by the USBL noise
(0.15 m): 0.3 m on the laser point and 0.2 rad on the laser angle (atan(0.3 / 1.5)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import tasks as task_library
from robots.uvms import UVMS
from taskqp.errors import TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.hierarchy.toml_io import load_hierarchy

ACTION_DIR = Path(__file__).parent / "actions"
HOLD = "hold"
#: the thesis' symbols (Fig. 3.24) for the actions' names
SYMBOLS = {
    "hold": "HOLD",
    "heading_alignment": "A_a",
    "goal": "A_g",
    "positioning": "A_p",
    "landing": "A_d",
}
#: within this horizontal distance [m] A_g stops turning towards the goal
HEADING_FREEZE_DISTANCE = 1.0
#: the laser point (z 0.40 m) and the hull's bottom point (z 0.45 m) of the action files
LASER_ABOVE_BOTTOM = 0.05


def wrap(angle: float) -> float:
    return float((angle + np.pi) % (2.0 * np.pi) - np.pi)


def bearing(p: np.ndarray, target: np.ndarray) -> float:
    """Yaw [rad] of the horizontal line from p to target (NED: atan2(east, north))."""
    d = np.asarray(target)[:2] - np.asarray(p)[:2]
    return float(np.arctan2(d[1], d[0]))


def carrot(p: np.ndarray, goal: np.ndarray, reach: float) -> np.ndarray:
    """goal, or the point ``reach`` metres from p towards it when farther."""
    d = np.asarray(goal, dtype=float) - p
    n = float(np.linalg.norm(d))
    return np.asarray(goal, dtype=float) if n <= reach else p + d * (reach / n)


@dataclass
class ActionContext:
    """What an action's bindings see: the hierarchy, its targets and values kept across ticks."""

    hierarchy: Hierarchy
    targets: dict
    memory: dict = field(default_factory=dict)

    def task(self, name: str):
        return self.hierarchy.task(name)


@dataclass(frozen=True)
class ActionSpec:
    """One action: its hierarchy file, target keys (required and defaulted), tolerances, and
    the functions binding targets at entry and every tick and measuring the objectives."""

    name: str
    file: str
    required: tuple[str, ...]
    defaults: dict
    tolerances: dict
    enter: Callable[[ActionContext, object], None]
    tick: Callable[[ActionContext, object], None]
    objectives: Callable[[ActionContext, object], dict]

    @property
    def symbol(self) -> str:
        return SYMBOLS[self.name]


def _max_speed(ctx: ActionContext) -> float:
    return float(ctx.targets.get("max_speed", 0.5))


# ---------------------------------------------------------------- HOLD
def _hold_enter(ctx: ActionContext, state) -> None:
    ctx.task("hold_position").set_target(state.position)
    ctx.task("hold_heading").set_target([0.0, state.rpy[2]])


# ---------------------------------------------------------------- A_a
def _align_enter(ctx: ActionContext, state) -> None:
    ctx.task("hold_position").set_target(state.position)
    _align_tick(ctx, state)


def _align_tick(ctx: ActionContext, state) -> None:
    ctx.task("target_heading").set_target([0.0, bearing(state.position, ctx.targets["target"])])


def _align_objectives(ctx: ActionContext, state) -> dict:
    return {"heading": abs(wrap(bearing(state.position, ctx.targets["target"]) - state.rpy[2]))}


# ---------------------------------------------------------------- A_g
def _goal_enter(ctx: ActionContext, state) -> None:
    ctx.memory["heading"] = state.rpy[2]
    _goal_tick(ctx, state)


def _goal_tick(ctx: ActionContext, state) -> None:
    task = ctx.task("goal_position")
    goal = np.asarray(ctx.targets["goal"], dtype=float)
    task.set_target(carrot(state.position, goal, _max_speed(ctx) / float(task.gain.max())))
    if np.hypot(*(goal[:2] - state.position[:2])) > HEADING_FREEZE_DISTANCE:
        ctx.memory["heading"] = bearing(state.position, goal)
    ctx.task("velocity_heading").set_target([0.0, ctx.memory["heading"]])


def _goal_objectives(ctx: ActionContext, state) -> dict:
    return {"position": float(np.linalg.norm(np.asarray(ctx.targets["goal"]) - state.position))}


# ---------------------------------------------------------------- A_p, A_d
def _laser_goal(ctx: ActionContext, height: float) -> np.ndarray:
    return np.asarray(ctx.targets["nodule"], dtype=float) - np.array([0.0, 0.0, height])


def _nodule_enter(ctx: ActionContext, state) -> None:
    ctx.task("laser_alignment").aim_at(np.asarray(ctx.targets["nodule"], dtype=float))
    ctx.task("hold_heading").set_target([0.0, state.rpy[2]])
    ctx.memory["height"] = float(ctx.targets.get("standoff", 1.5))
    _nodule_tick(ctx, state)


def _nodule_tick(ctx: ActionContext, state) -> None:
    task = ctx.task("nodule_distance")
    here = task.value(state)
    task.set_target(
        carrot(here, _laser_goal(ctx, ctx.memory["height"]), _max_speed(ctx) / float(task.gain.max()))
    )


def _positioning_objectives(ctx: ActionContext, state) -> dict:
    laser = ctx.task("nodule_distance").value(state)
    return {
        "position": float(np.linalg.norm(_laser_goal(ctx, ctx.memory["height"]) - laser)),
        "angle": float(ctx.task("laser_alignment").value(state)[0]),
    }


def _landing_enter(ctx: ActionContext, state) -> None:
    ctx.task("landing_altitude").set_target(float(ctx.targets.get("altitude", 0.1)))
    _nodule_enter(ctx, state)
    # landed, the laser point sits LASER_ABOVE_BOTTOM above the hull's bottom point
    ctx.memory["height"] = float(ctx.targets.get("altitude", 0.1)) + LASER_ABOVE_BOTTOM


def _landing_objectives(ctx: ActionContext, state) -> dict:
    laser = ctx.task("nodule_distance").value(state)
    return {
        "altitude": float(abs(ctx.task("landing_altitude").error(state)[0])),
        "position": float(np.hypot(*(np.asarray(ctx.targets["nodule"])[:2] - laser[:2]))),
    }


def _nothing(ctx: ActionContext, state) -> None:
    return None


ACTIONS: dict[str, ActionSpec] = {
    spec.name: spec
    for spec in (
        ActionSpec("hold", "hold.toml", (), {"duration": 0.0}, {}, _hold_enter, _nothing, lambda c, s: {}),
        ActionSpec(
            "heading_alignment",
            "heading_alignment.toml",
            ("target",),
            {},
            {"heading": 0.05},
            _align_enter,
            _align_tick,
            _align_objectives,
        ),
        ActionSpec(
            "goal",
            "goal.toml",
            ("goal",),
            {"max_speed": 0.5},
            {"position": 1.0},
            _goal_enter,
            _goal_tick,
            _goal_objectives,
        ),
        ActionSpec(
            "positioning",
            "positioning.toml",
            ("nodule",),
            {"standoff": 1.5, "max_speed": 0.3},
            {"position": 0.3, "angle": 0.2},
            _nodule_enter,
            _nodule_tick,
            _positioning_objectives,
        ),
        ActionSpec(
            "landing",
            "landing.toml",
            ("nodule",),
            {"altitude": 0.1, "max_speed": 0.3},
            {"altitude": 0.05, "position": 0.3},
            _landing_enter,
            _nothing,
            _landing_objectives,
        ),
    )
}
#: the thesis' symbols accepted as action names too
ALIASES = {symbol: name for name, symbol in SYMBOLS.items()}


def action_spec(name: str) -> ActionSpec:
    """The action called ``name`` (or its thesis symbol A_a, A_g, A_p, A_d, HOLD)."""
    spec = ACTIONS.get(ALIASES.get(name, name))
    if spec is None:
        valid = ", ".join(f"{n} ({SYMBOLS[n]})" for n in ACTIONS)
        raise TaskqpError(f"unknown action {name!r}; valid: {valid}")
    return spec


def build_hierarchy(spec: ActionSpec, robot: UVMS, seabed_depth: float) -> Hierarchy:
    """The action's bundled hierarchy on ``robot``, its seabed tasks on a flat seabed at
    ``seabed_depth`` [m] (NED)."""
    hierarchy = load_hierarchy(ACTION_DIR / spec.file, robot)
    for task in hierarchy.tasks():
        if hasattr(task, "seabed"):
            task.seabed = task_library.FlatSeabed(seabed_depth)
    return hierarchy
