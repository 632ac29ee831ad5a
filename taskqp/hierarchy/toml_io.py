"""Hierarchies written in TOML: ``taskqp.load_hierarchy(path, robot)``.

A file is a list of levels, highest priority first; each level lists its tasks by class name
(anything exported by the ``tasks`` package) with their keyword parameters::

    # DexROV joint-limit experiment (thesis §4.4.5)
    [[level]]
    tasks = [{ type = "JointLimit", joint = 4, lower = -3.0, upper = 1.2 }]

    [[level]]
    [[level.task]]
    type = "EndEffectorPosition"
    target = [0.6, 0.0, 0.3]
    gain = 1.0

The robot is passed as the first argument of every task. A parameter written as a table with
a ``type`` key builds that object first (e.g. ``obstacle = { type = "Sphere", ... }``); a
``type`` naming a function that returns several tasks (e.g. ``joint_limits``) puts all of them
in the level. ``enabled = false`` on a task loads it disabled.
"""

from __future__ import annotations

import inspect
import re
import tomllib
from pathlib import Path

import tasks as task_library
from robots import UVMS
from taskqp.errors import TaskqpError
from taskqp.hierarchy.levels import Hierarchy

#: Hierarchy files shipped with taskqp.
BUNDLED = Path(__file__).parent / "bundled"

_LEVEL_KEYS = {"task", "tasks", "name"}


def _library() -> dict[str, object]:
    return {
        name: getattr(task_library, name)
        for name in task_library.__all__
        if callable(getattr(task_library, name))
    }


def _signature_hint(factory) -> str:
    try:
        params = [p for p in inspect.signature(factory).parameters if p not in ("robot", "self")]
    except (TypeError, ValueError):
        return ""
    return f"; its parameters: {', '.join(params)}"


def _build(spec: dict, robot: UVMS, where: str, library: dict):
    if not isinstance(spec, dict) or "type" not in spec:
        raise TaskqpError(f"{where}: expected a table with a 'type' key, got {spec!r}")
    type_name = spec["type"]
    factory = library.get(type_name)
    if factory is None:
        raise TaskqpError(f"{where}: unknown type {type_name!r}; valid types: {', '.join(sorted(library))}")
    kwargs = {}
    for key, value in spec.items():
        if key in ("type", "enabled"):
            continue
        kwargs[key] = (
            _build(value, robot, f"{where}.{key}", library)
            if isinstance(value, dict) and "type" in value
            else value
        )
    try:
        parameters = inspect.signature(factory).parameters
        takes_robot = next(iter(parameters), None) == "robot"
    except (TypeError, ValueError):
        takes_robot = True
    try:
        return factory(robot, **kwargs) if takes_robot else factory(**kwargs)
    except TypeError as err:
        raise TaskqpError(f"{where} ({type_name}): {err}{_signature_hint(factory)}") from err
    except TaskqpError as err:
        raise TaskqpError(f"{where} ({type_name}): {err}") from err


def hierarchy_from_dict(
    document: dict, robot: UVMS, *, source: str = "hierarchy", level_lines: list[int] | None = None
) -> Hierarchy:
    """Build a :class:`Hierarchy` from the parsed TOML structure (see the module docstring)."""
    unknown = set(document) - {"level", "description"}
    if unknown:
        raise TaskqpError(f"{source}: unknown top-level key(s) {sorted(unknown)}; valid: level, description")
    levels = document.get("level")
    if not isinstance(levels, list) or not levels:
        raise TaskqpError(f"{source}: needs at least one [[level]] table")
    library = _library()
    built, disabled = [], []
    for i, level in enumerate(levels):
        line = f", line {level_lines[i]}" if level_lines and i < len(level_lines) else ""
        where = f"{source}: level {i + 1}{line}"
        if not isinstance(level, dict):
            raise TaskqpError(f"{where}: a level must be a table")
        extra = set(level) - _LEVEL_KEYS
        if extra:
            raise TaskqpError(
                f"{where}: unknown key(s) {sorted(extra)}; valid: task (array of tables) or tasks (inline array)"
            )
        specs = list(level.get("task", [])) + list(level.get("tasks", []))
        if not specs:
            raise TaskqpError(f"{where}: a level needs at least one task")
        level_tasks = []
        for k, spec in enumerate(specs):
            made = _build(spec, robot, f"{where}, task {k + 1}", library)
            made = made if isinstance(made, list) else [made]
            for task in made:
                if not isinstance(task, task_library.Task):
                    raise TaskqpError(
                        f"{where}, task {k + 1}: {spec.get('type')!r} did not build a task (got {type(task).__name__})"
                    )
                if spec.get("enabled", True) is False:
                    disabled.append(task.name)
            level_tasks.extend(made)
        built.append(level_tasks)
    hierarchy = Hierarchy(built)
    for name in disabled:
        hierarchy.disable(name)
    return hierarchy


def load_hierarchy(path: str | Path, robot: UVMS) -> Hierarchy:
    """Read a hierarchy from a TOML file; errors name the file, level (and its line) and key."""
    path = Path(path)
    if not path.is_file():
        bundled = BUNDLED / path.name
        if bundled.is_file():
            path = bundled
        else:
            raise TaskqpError(
                f"hierarchy file not found: {path} (bundled ones: {', '.join(bundled_hierarchies())})"
            )
    text = path.read_text()
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise TaskqpError(f"{path}: not valid TOML: {err}") from err
    lines = [n + 1 for n, line in enumerate(text.splitlines()) if re.match(r"\s*\[\[\s*level\s*\]\]", line)]
    return hierarchy_from_dict(document, robot, source=str(path), level_lines=lines)


def bundled_hierarchies() -> list[str]:
    """Names of the hierarchy files shipped with taskqp (taskqp/hierarchy/bundled/*.toml)."""
    return sorted(p.name for p in (BUNDLED).glob("*.toml"))
