"""``taskqp bench --json FILE``: every benchmark's rows with a description of the machine, so
two runs (two machines, two commits) can be compared row by row.

Document: ``{"format": "taskqp-bench/1", "machine": {...}, "repeat": N, "benchmarks":
{name: {"description": ..., "rows": [...]}}}``. Non-finite floats are written as the strings
"inf", "-inf", "nan" (strict JSON) and read back as floats.
"""

from __future__ import annotations

import json
import os
import platform
from importlib import metadata
from pathlib import Path

from taskqp.errors import TaskqpError

FORMAT = "taskqp-bench/1"
#: Distributions whose versions go into the machine description.
LIBRARIES = (
    "numpy",
    "scipy",
    "pin",
    "proxsuite",
    "daqp",
    "osqp",
    "clarabel",
    "qpsolvers",
    "casadi",
    "mujoco",
    "mink",
    "pin-pink",
    "ompl",
    "taskqp",
)
_NON_FINITE = {"inf": float("inf"), "-inf": float("-inf"), "nan": float("nan")}


def cpu_model() -> str:
    """The CPU's model name (/proc/cpuinfo on Linux, else platform.processor())."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_description() -> dict:
    """CPU, core count, OS, Python and the versions of the libraries the timings depend on."""
    versions: dict[str, str | None] = {}
    for name in LIBRARIES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    return {
        "cpu": cpu_model(),
        "cores": os.cpu_count(),
        "cores_usable": affinity,
        "machine": platform.machine(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "libraries": versions,
    }


def _encode(value):
    if isinstance(value, dict):
        return {str(k): _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):  # numpy scalars
        value = value.item()
    if isinstance(value, float) and value != value:
        return "nan"
    if isinstance(value, float) and value in (float("inf"), float("-inf")):
        return "inf" if value > 0 else "-inf"
    return value


def _decode(value):
    if isinstance(value, dict):
        return {k: _decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v) for v in value]
    if isinstance(value, str) and value in _NON_FINITE:
        return _NON_FINITE[value]
    return value


def bench_document(results: dict[str, tuple[str, list[dict]]], repeat: int) -> dict:
    """The JSON document of ``{name: (description, rows)}`` measured with ``repeat`` repeats."""
    return {
        "format": FORMAT,
        "machine": machine_description(),
        "repeat": int(repeat),
        "benchmarks": {name: {"description": d, "rows": rows} for name, (d, rows) in results.items()},
    }


def write_bench_json(path: str | Path, document: dict) -> Path:
    """Write ``document`` (:func:`bench_document`) to ``path``. Returns the path."""
    path = Path(path)
    path.write_text(json.dumps(_encode(document), indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return path


def read_bench_json(path: str | Path) -> dict:
    """Read a file written by :func:`write_bench_json` (TaskqpError if it is not one)."""
    path = Path(path)
    try:
        document = _decode(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, json.JSONDecodeError) as err:
        raise TaskqpError(f"cannot read benchmark file {path}: {err}") from err
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise TaskqpError(f"{path} is not a {FORMAT} benchmark file")
    return document
