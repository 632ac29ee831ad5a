#!/usr/bin/env python3
"""Profile one compiled STPIK step by function: ``perf`` with the names of numba's functions.

perf cannot name JIT code (it shows ``[JIT] 0x7f...`` addresses). This tool compiles the bench's
case (c) step afresh (an empty numba cache in a temporary folder, so that every function's
object code is in memory), writes ``/tmp/perf-<pid>.map`` (perf's map of JIT symbols: address,
size, name for every function of every compiled dispatcher), runs the fused step in a loop and
samples it with ``perf record -e cpu-clock``; then prints the share of the samples per function
(numba's mangled names shortened to module.function).

    python tools/perfmap.py --j 10 --seconds 8

Needs perf (``apt-get install linux-perf``) and ``nm`` (binutils); the fresh compile takes a
minute or two. The source tree profiled is the one Python imports (``PYTHONPATH`` selects
another checkout).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _symbols(object_code: bytes, resolve) -> list[tuple[int, int, str]]:
    """(address, size, name) of the text symbols of one library's object code, placed by the
    address the JIT gave its first resolvable global symbol."""
    with tempfile.NamedTemporaryFile(suffix=".o") as handle:
        handle.write(object_code)
        handle.flush()
        listing = subprocess.run(
            ["nm", "-S", "--defined-only", handle.name], capture_output=True, text=True, check=True
        ).stdout
    symbols, base = [], None
    for line in listing.splitlines():
        parts = line.split()
        if len(parts) != 4 or parts[2] not in "tT":
            continue
        offset, size, name = int(parts[0], 16), int(parts[1], 16), parts[3]
        symbols.append((offset, size, name))
        if base is None and parts[2] == "T":
            address = resolve(name)
            if address:
                base = address - offset
    return [] if base is None else [(base + offset, size, name) for offset, size, name in symbols]


def _child(j: int, seconds: float, ready: Path) -> None:
    """Build and run the case-(c) step: write the perf map, signal ``ready``, loop ``seconds``."""
    import gc

    import numba

    from experiments.benchmarks.stpik import problem_c
    from taskqp import STPIK

    hierarchy, state = problem_c(j)
    solver = STPIK(hierarchy, search="fast")
    solver.solve(state)
    step = solver._fused_step
    if step is None:
        raise SystemExit("the fused compiled step does not cover this case")
    configuration = state.configuration
    step(configuration)
    rows: set[tuple[int, int, str]] = set()
    for dispatcher in gc.get_objects():
        if not isinstance(dispatcher, numba.core.registry.CPUDispatcher):
            continue
        for result in list(dispatcher.overloads.values()):
            library = result.library
            try:
                code = library._get_compiled_object()
            except Exception:  # loaded from a cache: no object code kept
                continue
            engine = library._codegen._engine

            def resolve(name: str, engine=engine) -> int:
                try:
                    return engine.get_function_address(name)
                except Exception:
                    return 0

            rows.update(_symbols(code, resolve))
    from numba.core.runtime import nrt

    runtime = nrt.rtsys.library  # the reference counts: two small functions, next to each other
    incref, decref = (runtime.get_pointer_to_function(name) for name in ("NRT_incref", "NRT_decref"))
    rows.update({(incref, decref - incref, "NRT_incref"), (decref, 0x30, "NRT_decref")})
    with open(f"/tmp/perf-{os.getpid()}.map", "w") as handle:
        for address, size, name in sorted(rows):
            handle.write(f"{address:x} {size:x} {name}\n")
    ready.write_text(f"{os.getpid()} {len(rows)}\n")
    end = time.time() + seconds + 5.0
    while time.time() < end:
        for _ in range(100):
            step(configuration)


def _short(name: str) -> str:
    """numba's mangled ``_ZN6taskqp7solvers...B4v..`` -> ``taskqp.solvers....function``."""
    match = re.match(r"_ZN((?:\d+\w+?)+?)B\d", name)
    if not match:
        return name
    parts, text = [], match.group(1)
    while text:
        length = re.match(r"\d+", text)
        if not length:
            break
        n = int(length.group(0))
        start = len(length.group(0))
        parts.append(text[start : start + n])
        text = text[start + n :]
    return ".".join(parts) or name


def profile(j: int, seconds: float) -> list[tuple[float, str]]:
    """Share of the samples per function while the case-(c) step runs.

    Args:
        j: active set-based tasks (0-10, as the bench).
        seconds: seconds sampled.

    Returns:
        (percent, function) pairs, largest first.

    Raises:
        RuntimeError: perf or nm is missing, or the child failed.
    """
    for tool in ("perf", "nm"):
        if shutil.which(tool) is None:
            raise RuntimeError(f"{tool} is not installed")
    with tempfile.TemporaryDirectory() as folder:
        ready = Path(folder) / "ready"
        environment = dict(os.environ, NUMBA_CACHE_DIR=str(Path(folder) / "numba"))
        command = [sys.executable, __file__, "--child", "--j", str(j), "--seconds", str(seconds)]
        child = subprocess.Popen([*command, "--ready", str(ready)], cwd=ROOT, env=environment)
        while not ready.exists() or not ready.read_text().endswith("\n"):
            if child.poll() is not None:
                raise RuntimeError(f"the child exited with {child.returncode} before the profile")
            time.sleep(0.5)
        pid = ready.read_text().split()[0]
        data = Path(folder) / "perf.data"
        subprocess.run(
            [
                "perf",
                "record",
                "-q",
                "-e",
                "cpu-clock",
                "-p",
                pid,
                "-o",
                str(data),
                "--",
                "sleep",
                str(seconds),
            ],
            check=True,
            capture_output=True,
        )
        report = subprocess.run(
            ["perf", "report", "-i", str(data), "--sort", "symbol", "--stdio"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        child.wait(timeout=seconds + 60)
    shares: dict[str, float] = {}
    for line in report.splitlines():
        match = re.match(r"\s*([\d.]+)%\s+\[\.\]\s+(\S+)", line)
        if match:
            name = _short(match.group(2))
            shares[name] = shares.get(name, 0.0) + float(match.group(1))
    return sorted(((share, name) for name, share in shares.items()), reverse=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--j", type=int, default=10, help="active set-based tasks (bench case (c))")
    parser.add_argument("--seconds", type=float, default=8.0, help="seconds sampled")
    parser.add_argument("--top", type=int, default=20, help="functions printed")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--ready", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        if not os.environ.get("PYTHONPATH"):  # this checkout, unless another one is chosen
            sys.path.insert(0, str(ROOT))
        _child(args.j, args.seconds, args.ready)
        return
    for share, name in profile(args.j, args.seconds)[: args.top]:
        print(f"{share:6.2f}%  {name}")


if __name__ == "__main__":
    main()
