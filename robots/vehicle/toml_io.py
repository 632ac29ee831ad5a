"""Vehicle parameters (and optionally the hull and thruster layout) from and to TOML files.

Layout of a file (SI units; body frame x forward, y starboard, z down)::

    [vehicle]                 # robots.VehicleParameters
    name = "BlueROV2 Heavy"
    source = "von Benzon et al. 2022"
    mass = 13.5               # kg
    inertia = [[0.26, 0, 0], [0, 0.23, 0], [0, 0, 0.37]]   # kg m^2, about the CG (or 3 diagonal values)
    r_g = [0, 0, 0]           # m
    r_b = [0, 0, -0.01]       # m
    volume = 0.0134           # m^3
    added_mass = [[...6 numbers...], ...6 rows...]          # M_A
    linear_damping = [...6...]
    quadratic_damping = [...6...]
    rho = 1000.0              # kg/m^3 (optional)
    gravity = 9.82            # m/s^2 (optional)

    [hull]                    # optional: robots.vehicle.hull.Hull
    size = [0.457, 0.575, 0.254]
    centre = [0, 0, 0]

    [thrusters]               # optional: robots.ThrusterLayout
    positions = [[x, y, z], ...]
    directions = [[dx, dy, dz], ...]

Every problem raises TaskqpError naming the file and the key (``[vehicle].mass``).
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robots.actuation.thrusters import ThrusterLayout
from robots.errors import TaskqpError
from robots.vehicle.hull import Hull
from robots.vehicle.parameters import VehicleParameters

#: Key -> expected shape (None: a scalar; "name": a string) of the [vehicle] table.
VEHICLE_KEYS: dict[str, object] = {
    "name": "text",
    "source": "text",
    "mass": None,
    "inertia": (3, 3),
    "r_g": (3,),
    "r_b": (3,),
    "volume": None,
    "added_mass": (6, 6),
    "linear_damping": (6,),
    "quadratic_damping": (6,),
    "rho": None,
    "gravity": None,
}
OPTIONAL_VEHICLE_KEYS = ("source", "rho", "gravity")
HULL_KEYS: dict[str, object] = {"size": (3,), "centre": (3,), "source": "text"}
THRUSTER_KEYS: dict[str, object] = {"positions": (-1, 3), "directions": (-1, 3)}


@dataclass(frozen=True)
class VehicleFile:
    """What a vehicle file holds: the parameters (with their hull) and the thruster layout."""

    parameters: VehicleParameters
    thrusters: ThrusterLayout | None = None


def _value(table: dict, key: str, shape, where: str):
    value = table[key]
    label = f"{where}.{key}"
    if shape == "text":
        if not isinstance(value, str):
            raise TaskqpError(f"{label} must be a string, got {value!r}")
        return value
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise TaskqpError(
            f"{label} must be {'a number' if shape is None else 'numbers'}, got {value!r}"
        ) from None
    if isinstance(value, bool) or not np.all(np.isfinite(array)):
        raise TaskqpError(f"{label} must be finite numbers, got {value!r}")
    if shape is None:
        if array.shape != ():
            raise TaskqpError(f"{label} must be a number, got {value!r}")
        return float(array)
    if key == "inertia" and array.shape == (3,):
        array = np.diag(array)
    expected = tuple(array.shape[0] if s == -1 else s for s in shape) if array.ndim == len(shape) else shape
    if array.shape != expected:
        raise TaskqpError(f"{label} must have shape {'x'.join(str(s) for s in shape)}, got {array.shape}")
    return array


def _table(document: dict, name: str, keys: dict, required, where: str) -> dict:
    table = document.get(name)
    if not isinstance(table, dict):
        raise TaskqpError(f"{where}: missing table [{name}]")
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise TaskqpError(f"{where}: unknown key(s) {unknown} in [{name}]; valid keys: {list(keys)}")
    missing = [k for k in required if k not in table]
    if missing:
        raise TaskqpError(f"{where}: missing key(s) {missing} in [{name}]")
    return {k: _value(table, k, keys[k], f"{where} [{name}]") for k in table}


def vehicle_from_toml(text: str, *, where: str = "<toml>") -> VehicleFile:
    """Parse a vehicle file's text. Args: ``text``; ``where`` names it in errors.
    Returns: the :class:`VehicleFile`."""
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise TaskqpError(f"{where}: not valid TOML: {err}") from err
    unknown = sorted(set(document) - {"vehicle", "hull", "thrusters"})
    if unknown:
        raise TaskqpError(f"{where}: unknown table(s) {unknown}; valid: [vehicle], [hull], [thrusters]")
    required = [k for k in VEHICLE_KEYS if k not in OPTIONAL_VEHICLE_KEYS]
    values = _table(document, "vehicle", VEHICLE_KEYS, required, where)
    hull = None
    if "hull" in document:
        hull_values = _table(document, "hull", HULL_KEYS, ["size"], where)
        try:
            hull = Hull(**hull_values)
        except TaskqpError as err:
            raise TaskqpError(f"{where} [hull]: {err}") from err
    values.setdefault("source", where)
    try:
        parameters = VehicleParameters(**values, hull=hull)
    except TaskqpError as err:
        raise TaskqpError(f"{where} [vehicle]: {err}") from err
    thrusters = None
    if "thrusters" in document:
        layout = _table(document, "thrusters", THRUSTER_KEYS, list(THRUSTER_KEYS), where)
        if layout["positions"].shape != layout["directions"].shape:
            raise TaskqpError(f"{where} [thrusters]: positions and directions must list the same thrusters")
        try:
            thrusters = ThrusterLayout(layout["positions"], layout["directions"])
        except TaskqpError as err:
            raise TaskqpError(f"{where} [thrusters]: {err}") from err
    return VehicleFile(parameters, thrusters)


def load_vehicle(path: str | Path) -> VehicleFile:
    """Read a vehicle file (see the module docstring). Returns the :class:`VehicleFile`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise TaskqpError(f"cannot read vehicle file {path}: {err}") from err
    return vehicle_from_toml(text, where=str(path))


def _format(value) -> str:
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        return repr(float(array))
    return "[" + ", ".join(_format(row) for row in array) + "]"


def vehicle_to_toml(parameters: VehicleParameters, thrusters: ThrusterLayout | None = None) -> str:
    """The TOML text of ``parameters`` (its hull too) and an optional thruster layout; floats are
    written with their shortest exact representation, so a load gives the same numbers."""
    lines = ["[vehicle]"]
    lines += [f"{key} = {_format(getattr(parameters, key))}" for key in VEHICLE_KEYS]
    if parameters.hull is not None:
        hull = parameters.hull
        lines += ["", "[hull]", f"size = {_format(hull.size)}", f"centre = {_format(hull.centre)}"]
        lines.append(f"source = {_format(hull.source)}")
    if thrusters is not None:
        lines += ["", "[thrusters]", f"positions = {_format(thrusters.positions)}"]
        lines.append(f"directions = {_format(thrusters.directions)}")
    return "\n".join(lines) + "\n"


def save_vehicle(
    path: str | Path, parameters: VehicleParameters, thrusters: ThrusterLayout | None = None
) -> Path:
    """Write :func:`vehicle_to_toml` to ``path``. Returns the path."""
    path = Path(path)
    path.write_text(vehicle_to_toml(parameters, thrusters), encoding="utf-8")
    return path
