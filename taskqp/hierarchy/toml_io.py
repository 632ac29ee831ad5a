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
in the level. ``enabled = false`` on a task loads it disabled (``enabled`` must be a boolean).

``load_hierarchy`` takes a path; a bare file name (no directory) that does not exist in the
current directory names a bundled file (``bundled_hierarchies()``); a path with a directory
that does not exist is an error, never a bundled file of the same name.
"""

from __future__ import annotations

import inspect
import re
import tomllib
from collections.abc import Mapping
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


def _wants_number(parameter: inspect.Parameter) -> bool:
    """Whether a factory parameter takes numbers (so a TOML string there is a mistake)."""
    annotation = parameter.annotation
    if annotation is not inspect.Parameter.empty:
        text = annotation if isinstance(annotation, str) else getattr(annotation, "__name__", str(annotation))
        return "str" not in text and any(word in text for word in ("float", "int"))
    default = parameter.default
    return isinstance(default, (int, float, list, tuple)) and not isinstance(default, bool)


def _build(spec: dict, robot: UVMS, where: str, library: dict):
    if not isinstance(spec, dict) or "type" not in spec:
        raise TaskqpError(f"{where}: expected a table with a 'type' key, got {spec!r}")
    type_name = spec["type"]
    if not isinstance(type_name, str):
        raise TaskqpError(f"{where}: 'type' must be a string naming a task, got {type_name!r}")
    if "enabled" in spec and not isinstance(spec["enabled"], bool):
        raise TaskqpError(f"{where}: 'enabled' must be true or false, got {spec['enabled']!r}")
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
    parameters: Mapping[str, inspect.Parameter]
    try:
        parameters = inspect.signature(factory).parameters
        takes_robot = next(iter(parameters), None) == "robot"
    except (TypeError, ValueError):
        parameters, takes_robot = {}, True
    for key, value in kwargs.items():
        if isinstance(value, str) and key in parameters and _wants_number(parameters[key]):
            raise TaskqpError(
                f"{where} ({type_name}): {key} must be a number (or numbers), got the string {value!r}"
            )
    try:
        return factory(robot, **kwargs) if takes_robot else factory(**kwargs)
    except TaskqpError as err:
        raise TaskqpError(f"{where} ({type_name}): {err}") from err
    except TypeError as err:
        raise TaskqpError(f"{where} ({type_name}): {err}{_signature_hint(factory)}") from err
    except (ValueError, IndexError, KeyError, AttributeError) as err:
        # a parameter of the wrong kind that the task did not check itself (e.g. a string index)
        raise TaskqpError(
            f"{where} ({type_name}): bad parameter value ({type(err).__name__}: {err}){_signature_hint(factory)}"
        ) from err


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
        specs = []
        for key in ("task", "tasks"):
            entries = level.get(key, [])
            if not isinstance(entries, list):
                raise TaskqpError(
                    f"{where}: '{key}' must be an array of task tables, got {type(entries).__name__} {entries!r}"
                )
            specs += entries
        if "name" in level and not isinstance(level["name"], str):
            raise TaskqpError(f"{where}: a level's 'name' must be a string, got {level['name']!r}")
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


def resolve_hierarchy_path(path: str | Path) -> Path:
    """The file ``path`` names: itself, or for a bare file name absent here a bundled file."""
    if not isinstance(path, (str, Path)):
        raise TaskqpError(f"a hierarchy path is a str or pathlib.Path, got {type(path).__name__} {path!r}")
    path = Path(path)
    if path.is_file():
        return path
    if path.exists():
        raise TaskqpError(f"hierarchy path {path} is not a file")
    bundled = BUNDLED / path.name
    if path.parent == Path(".") and bundled.is_file():
        return bundled
    hint = f" (bundled ones: {', '.join(bundled_hierarchies())}"
    raise TaskqpError(f"hierarchy file not found: {path}{hint}, loaded by bare file name)")


def load_hierarchy(path: str | Path, robot: UVMS) -> Hierarchy:
    """Read a hierarchy from a TOML file; errors name the file, level (and its line) and key.

    Args:
        path: a TOML file, or the bare name of a bundled one (module docstring).
        robot: the robot every task is built on.

    Returns:
        The hierarchy, with the tasks marked ``enabled = false`` disabled.
    """
    if not isinstance(robot, UVMS):
        raise TaskqpError(f"load_hierarchy needs a robots.UVMS as robot, got {type(robot).__name__}")
    path = resolve_hierarchy_path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as err:
        raise TaskqpError(f"{path}: not UTF-8 text (TOML files are UTF-8): {err}") from err
    except OSError as err:
        raise TaskqpError(f"{path}: cannot be read ({err.strerror or err})") from err
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise TaskqpError(f"{path}: not valid TOML: {err}") from err
    lines = [n + 1 for n, line in enumerate(text.splitlines()) if re.match(r"\s*\[\[\s*level\s*\]\]", line)]
    return hierarchy_from_dict(document, robot, source=str(path), level_lines=lines)


def bundled_hierarchies() -> list[str]:
    """Names of the hierarchy files shipped with taskqp (taskqp/hierarchy/bundled/*.toml)."""
    return sorted(p.name for p in (BUNDLED).glob("*.toml"))
