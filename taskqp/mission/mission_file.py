"""Mission files: a TOML list of actions with their targets (thesis §3.4, Fig. 3.23-3.24).

::

    description = "survey point to nodule"
    seabed_depth = 30.0          # flat seabed [m], NED
    law = "adaptive"             # dynamic layer at the start: adaptive (3.47) | pi

    [[action]]
    type = "heading_alignment"   # or A_a; goal / A_g, positioning / A_p, landing / A_d, hold
    target = [-10.0, 20.0, 25.0]
    timeout = 60.0               # [s]; back to HOLD with a timeout event
    tolerance = { heading = 0.05 }

    [[action]]
    type = "goal"
    goal = [-10.0, 20.0, 25.0]
    law = "pi"                   # switch the dynamic layer when this action starts

Errors raise :class:`taskqp.TaskqpError` naming the file, the action (index and type) and the key.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from taskqp.control.switched import LAWS
from taskqp.errors import TaskqpError
from taskqp.mission.actions import ACTIONS, action_spec

COMMON_KEYS = {"type", "timeout", "tolerance", "law", "settle"}
DEFAULT_TIMEOUT = 300.0
DEFAULT_SETTLE = 1.0
_VECTOR_KEYS = {"target", "goal", "nodule"}
_TOP_KEYS = {"description", "seabed_depth", "law", "action"}


@dataclass(frozen=True)
class ActionCommand:
    """One action of a mission: its name, targets, tolerances, timeout [s], how long [s] the
    objectives must hold before it counts as met, and the dynamic-layer law to use (None: keep)."""

    action: str
    targets: dict
    tolerances: dict
    timeout: float = DEFAULT_TIMEOUT
    settle: float = DEFAULT_SETTLE
    law: str | None = None


@dataclass(frozen=True)
class Mission:
    actions: tuple[ActionCommand, ...]
    seabed_depth: float = 30.0
    law: str = "adaptive"
    description: str = ""
    source: str = "mission"
    extra: dict = field(default_factory=dict)


def _number(value, where: str, key: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise TaskqpError(f"{where}: key {key!r} must be a number, got {value!r}")
    if positive and value <= 0:
        raise TaskqpError(f"{where}: key {key!r} must be > 0, got {value!r}")
    return float(value)


def _law(value, where: str) -> str:
    if value not in LAWS:
        raise TaskqpError(f"{where}: key 'law' must be one of {', '.join(LAWS)}, got {value!r}")
    return str(value)


def action_command(entry: dict, where: str) -> ActionCommand:
    """Validate one ``[[action]]`` table (``where`` names it in errors)."""
    if not isinstance(entry, dict):
        raise TaskqpError(f"{where}: an action must be a table, got {entry!r}")
    if "type" not in entry:
        raise TaskqpError(f"{where}: missing key 'type' (one of {', '.join(ACTIONS)})")
    try:
        spec = action_spec(entry["type"])
    except TaskqpError as err:
        raise TaskqpError(f"{where}: key 'type': {err}") from None
    where = f"{where} ({spec.name})"
    allowed = COMMON_KEYS | set(spec.required) | set(spec.defaults)
    for key in entry:
        if key not in allowed:
            raise TaskqpError(f"{where}: unknown key {key!r}; valid: {', '.join(sorted(allowed))}")
    for key in spec.required:
        if key not in entry:
            raise TaskqpError(f"{where}: missing key {key!r}")
    targets = dict(spec.defaults)
    for key in set(spec.required) | set(spec.defaults):
        if key not in entry:
            continue
        value = entry[key]
        if key in _VECTOR_KEYS:
            if not isinstance(value, list) or len(value) != 3:
                raise TaskqpError(f"{where}: key {key!r} must be 3 numbers [x, y, z] (NED, m), got {value!r}")
            targets[key] = np.array([_number(v, where, key) for v in value])
        else:
            targets[key] = _number(value, where, key)
    tolerances = dict(spec.tolerances)
    given = entry.get("tolerance", {})
    if not isinstance(given, dict):
        raise TaskqpError(f"{where}: key 'tolerance' must be a table, e.g. {{ position = 0.5 }}")
    for key, value in given.items():
        if key not in spec.tolerances:
            valid = ", ".join(spec.tolerances) or "none (this action has no objectives)"
            raise TaskqpError(f"{where}: unknown key 'tolerance.{key}'; valid: {valid}")
        tolerances[key] = _number(value, where, f"tolerance.{key}", positive=True)
    return ActionCommand(
        action=spec.name,
        targets=targets,
        tolerances=tolerances,
        timeout=_number(entry.get("timeout", DEFAULT_TIMEOUT), where, "timeout", positive=True),
        settle=_number(entry.get("settle", DEFAULT_SETTLE), where, "settle"),
        law=None if "law" not in entry else _law(entry["law"], where),
    )


def mission_from_dict(document: dict, source: str = "mission") -> Mission:
    """A :class:`Mission` from the parsed TOML structure (see the module docstring)."""
    for key in document:
        if key not in _TOP_KEYS:
            raise TaskqpError(
                f"{source}: unknown top-level key {key!r}; valid: {', '.join(sorted(_TOP_KEYS))}"
            )
    entries = document.get("action")
    if not isinstance(entries, list) or not entries:
        raise TaskqpError(f"{source}: needs at least one [[action]] table")
    commands = tuple(action_command(entry, f"{source}: action {i + 1}") for i, entry in enumerate(entries))
    return Mission(
        actions=commands,
        seabed_depth=_number(document.get("seabed_depth", 30.0), source, "seabed_depth"),
        law=_law(document.get("law", "adaptive"), source),
        description=str(document.get("description", "")),
        source=source,
    )


def load_mission(path: str | Path) -> Mission:
    """Read a mission file; a bare name is looked up among the bundled missions."""
    path = Path(path)
    if not path.is_file():
        bundled = Path(__file__).parent / "missions" / path.name
        if not bundled.is_file():
            raise TaskqpError(f"mission file not found: {path}")
        path = bundled
    try:
        document = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise TaskqpError(f"{path}: not valid TOML: {err}") from err
    return mission_from_dict(document, str(path))
