#!/usr/bin/env python3
"""Count numba's reference-count operations in one compiled STPIK step (docs/performance.md).

Every array a numba function takes, views or extracts from a tuple may cost an
``NRT_incref`` / ``NRT_decref`` pair: an atomic (``lock``-prefixed) increment and decrement,
a few nanoseconds each, which LLVM's refcount pruning removes only where it can prove them
redundant. This tool counts them exactly on the bench's case (c) (``taskqp bench stpik``,
j active set-based tasks, fast search): a child process builds the step, warms it up and
waits; gdb attaches with a breakpoint on each of the two functions (hits counted, never
stopping) and then releases it, the child runs ``--steps`` fused steps and exits; the counts per step are printed.
Instruction counts (callgrind) miss this cost: each operation is one instruction there.

    python tools/refcounts.py --j 10 --steps 20

Needs gdb (``apt-get install gdb``) and ptrace permission (root, or ptrace_scope 0). The
source tree measured is the one Python imports (``PYTHONPATH`` selects another checkout).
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


def _child(j: int, steps: int, handshake: Path) -> None:
    """Build the case-(c) step, warm it up, publish the two functions' addresses, wait for
    gdb (the ``.go`` file), run ``steps`` steps and exit without Python's teardown."""
    from numba.core.runtime import nrt

    from experiments.benchmarks.stpik import problem_c
    from taskqp import STPIK

    hierarchy, state = problem_c(j)
    solver = STPIK(hierarchy, search="fast")
    report = solver.solve(state)  # compiles or loads the kernels
    step = solver._fused_step
    if step is None:
        raise SystemExit("the fused compiled step does not cover this case")
    configuration = state.configuration
    for _ in range(5):
        step(configuration)
    library = nrt.rtsys.library
    incref = library.get_pointer_to_function("NRT_incref")
    decref = library.get_pointer_to_function("NRT_decref")
    handshake.write_text(f"{incref:#x} {decref:#x} {os.getpid()} {report.branches_evaluated}\n")
    go = handshake.with_suffix(".go")
    while not go.exists():
        time.sleep(0.02)
    for _ in range(steps):
        step(configuration)
    os._exit(0)


def count(j: int, steps: int) -> dict[str, float]:
    """Reference-count operations per fused step of case (c) with j active tasks.

    Args:
        j: active set-based tasks (0-10, as the bench).
        steps: steps counted.

    Returns:
        {"incref" / "decref": per step with a meminfo (the atomic operations), "incref calls" /
        "decref calls": all calls per step, "leaves": branches evaluated per step}.

    Raises:
        RuntimeError: gdb is missing or the child failed.
    """
    if shutil.which("gdb") is None:
        raise RuntimeError("gdb is not installed (apt-get install gdb)")
    with tempfile.TemporaryDirectory() as folder:
        handshake = Path(folder) / "child"
        child = subprocess.Popen(
            [
                sys.executable,
                __file__,
                "--child",
                "--j",
                str(j),
                "--steps",
                str(steps),
                "--handshake",
                str(handshake),
            ],
            cwd=ROOT,
        )
        while not handshake.exists() or not handshake.read_text().endswith("\n"):
            if child.poll() is not None:
                raise RuntimeError(f"the child exited with {child.returncode} before the count")
            time.sleep(0.2)
        incref, decref, pid, leaves = handshake.read_text().split()
        commands = [
            f"break *{incref}",
            f"break *{decref}",
            f"break *{incref}",
            f"break *{decref}",
            "condition 3 $rdi != 0",  # the first argument, the meminfo (x86-64 calling convention)
            "condition 4 $rdi != 0",
            "ignore 1 1000000000",
            "ignore 2 1000000000",
            "ignore 3 1000000000",
            "ignore 4 1000000000",
            f"shell touch {handshake.with_suffix('.go')}",  # the child starts once both are set
            "continue",
            "info breakpoints",
        ]
        arguments = ["gdb", "-batch", "-p", pid]
        for command in commands:
            arguments += ["-ex", command]
        gdb = subprocess.Popen(
            arguments,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        output, _ = gdb.communicate(timeout=3600)
        child.wait(timeout=60)
    hits = [int(h) for h in re.findall(r"already hit (\d+) time", output)]
    if len(hits) != 4:
        raise RuntimeError(f"gdb did not report the four breakpoints:\n{output[-2000:]}")
    return {
        "incref calls": hits[0] / steps,
        "decref calls": hits[1] / steps,
        "incref": hits[2] / steps,
        "decref": hits[3] / steps,
        "leaves": float(leaves),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--j", type=int, default=10, help="active set-based tasks (bench case (c))")
    parser.add_argument("--steps", type=int, default=20, help="steps counted")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--handshake", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        if not os.environ.get("PYTHONPATH"):  # this checkout, unless another one is chosen
            sys.path.insert(0, str(ROOT))
        _child(args.j, args.steps, args.handshake)
        return
    result = count(args.j, args.steps)
    total = result["incref"] + result["decref"]
    print(
        f"case (c) j = {args.j}: {result['incref']:.0f} NRT_incref + {result['decref']:.0f} NRT_decref "
        f"per step ({total:.0f} atomic operations, {total / result['leaves']:.0f} per leaf over "
        f"{result['leaves']:.0f} leaves); calls with a NULL meminfo (borrowed arrays, no atomic): "
        f"{result['incref calls'] - result['incref']:.0f} + {result['decref calls'] - result['decref']:.0f}"
    )


if __name__ == "__main__":
    main()
