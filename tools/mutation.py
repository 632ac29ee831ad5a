#!/usr/bin/env python3
"""Mutation testing of taskqp's core numerical modules (docs/mutation.md), independent of the CLI.

A small mutator over the AST: each mutant changes one thing in one module (a comparison
flipped, min/max swapped, a term dropped, a constant changed, a condition negated, ...), is
written into a private copy of the source tree, and that module's tests (:data:`MODULES`) run
against it with ``pytest -x``: a failing run kills the mutant, a passing one lets it survive,
a run past the per-mutant timeout is "timed-out". Survivors listed in
tools/mutation_equivalent.json (mutant id -> reason) are counted apart as "equivalent".

Runs at most 2 mutants at a time, each in a process forked from a parent that has already
imported numpy, scipy and pytest (never the project's packages), so a mutant costs its tests,
not the interpreter start-up. Mutants are a seeded sample per module (``--max-mutants``).

    nice python tools/mutation.py --label before --max-mutants 20 --seed 19

writes ``<out>/<label>.json`` and ``<out>/<label>.md`` (default out: results/mutation).
"""

from __future__ import annotations

import argparse
import ast
import contextlib
import copy
import json
import os
import random
import shutil
import signal
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
EQUIVALENT_FILE = ROOT / "tools" / "mutation_equivalent.json"
#: What each worker's copy of the tree holds.
COPIED = ("robots", "tasks", "taskqp", "experiments", "tests", "pyproject.toml", "README.md")

#: Module -> the tests that exercise it (directories include every test file in them).
MODULES: dict[str, tuple[str, ...]] = {
    "taskqp/solvers/stpik/solver.py": ("tests/taskqp/solvers/stpik",),
    "taskqp/solvers/stpik/levels.py": ("tests/taskqp/solvers/stpik",),
    "taskqp/solvers/stpik/tree.py": ("tests/taskqp/solvers/stpik",),
    "taskqp/solvers/stpik/saturation.py": ("tests/taskqp/solvers/stpik",),
    "taskqp/solvers/evaluation.py": (
        "tests/taskqp/solvers/stpik",
        "tests/taskqp/solvers/hqp",
        "tests/taskqp/solvers/test_base.py",
    ),
    "taskqp/solvers/hqp/cascade.py": ("tests/taskqp/solvers/hqp",),
    "taskqp/solvers/hqp/problem.py": ("tests/taskqp/solvers/hqp",),
    "taskqp/solvers/damping/base.py": ("tests/taskqp/solvers/damping", "tests/taskqp/solvers/stpik"),
    "taskqp/solvers/damping/strategies.py": ("tests/taskqp/solvers/damping",),
    "tasks/base.py": ("tests/tasks",),
    "robots/vehicle/model.py": ("tests/robots/vehicle",),
    "robots/vehicle/hydrodynamics.py": ("tests/robots/vehicle",),
    "robots/vehicle/parameters.py": ("tests/robots/vehicle",),
}

MAX_WORKERS = 2
#: Third-party modules the parent imports once before forking (never robots/tasks/taskqp).
PRELOAD = (
    "numpy",
    "scipy.linalg",
    "scipy.optimize",
    "pytest",
    "hypothesis",
    "proxsuite",
    "qpsolvers",
    "daqp",
)

_COMPARE_SWAPS: dict[type, tuple[type, ...]] = {
    ast.Lt: (ast.LtE, ast.Gt),
    ast.LtE: (ast.Lt, ast.GtE),
    ast.Gt: (ast.GtE, ast.Lt),
    ast.GtE: (ast.Gt, ast.LtE),
    ast.Eq: (ast.NotEq,),
    ast.NotEq: (ast.Eq,),
    ast.Is: (ast.IsNot,),
    ast.IsNot: (ast.Is,),
    ast.In: (ast.NotIn,),
    ast.NotIn: (ast.In,),
}
_BINOP_SWAPS: dict[type, type] = {
    ast.Add: ast.Sub,
    ast.Sub: ast.Add,
    ast.Mult: ast.Div,
    ast.Div: ast.Mult,
    ast.FloorDiv: ast.Mult,
    ast.Pow: ast.Mult,
    ast.MatMult: ast.Mult,
}
_AUG_SWAPS: dict[type, type] = {ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult}
_MINMAX = {
    "min": "max",
    "max": "min",
    "minimum": "maximum",
    "maximum": "minimum",
    "argmin": "argmax",
    "argmax": "argmin",
    "amin": "amax",
    "amax": "amin",
    "fmin": "fmax",
    "fmax": "fmin",
}


@dataclass
class Site:
    """Where a mutant is and what it changes."""

    id: str
    module: str
    line: int
    operator: str
    description: str
    source_line: str


@dataclass
class Mutant(Site):
    """One change: the ``index``-th node of the traversal, replaced by its ``variant``-th mutation."""

    index: int
    variant: int


# ---------------------------------------------------------------------------- the mutations
def _skipped_subtrees(tree: ast.AST) -> set[int]:
    """Nodes never mutated: annotations, f-strings, raise statements, ``__all__``, docstrings,
    decorators and the tests of input validation (an ``if`` whose body only raises)."""
    skipped: set[int] = set()

    def skip(node: ast.AST | None) -> None:
        if node is not None:
            skipped.update(id(n) for n in ast.walk(node))

    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            skip(node.returns)
            for arg in node.args.args + node.args.kwonlyargs + node.args.posonlyargs:
                skip(arg.annotation)
            for decorator in node.decorator_list:
                skip(decorator)
        elif isinstance(node, ast.AnnAssign):
            skip(node.annotation)
        elif _never_mutated(node):
            skip(node)
        elif isinstance(node, ast.ClassDef):
            for decorator in node.decorator_list:
                skip(decorator)
    return skipped


def _never_mutated(node: ast.AST) -> bool:
    """f-strings, raise statements, ``__all__`` and input validation (an ``if`` that only raises)."""
    if isinstance(node, (ast.JoinedStr, ast.Raise)):
        return True
    if isinstance(node, ast.Assign):
        return any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets)
    return isinstance(node, ast.If) and all(isinstance(s, ast.Raise) for s in node.body) and not node.orelse


def _number_variants(value: float | int) -> list[tuple[Any, str]]:
    if value == 0:
        return [(1, "0 -> 1")]
    if isinstance(value, float) and abs(value) < 1e-3:
        loosened = 0.1 if value > 0 else -0.1
        return [(loosened, f"{value!r} -> {loosened!r} (tolerance loosened)")]
    if isinstance(value, int):
        return [(value + 1, f"{value} -> {value + 1}")]
    return [(value * 2.0, f"{value!r} -> {value * 2.0!r}")]


def _mutations(node: ast.AST) -> list[tuple[str, str, ast.AST]]:
    """(operator, description, replacement node) for one node."""
    out: list[tuple[str, str, ast.AST]] = []
    mutated: Any
    new: Any
    if isinstance(node, ast.Compare):
        for i, op in enumerate(node.ops):
            for new in _COMPARE_SWAPS.get(type(op), ()):
                mutated = copy.deepcopy(node)
                mutated.ops[i] = new()
                which = f"#{i + 1} " if len(node.ops) > 1 else ""  # a chained comparison's i-th operator
                out.append(("compare", f"{which}{type(op).__name__} -> {new.__name__}", mutated))
    elif isinstance(node, ast.BinOp):
        new = _BINOP_SWAPS.get(type(node.op))
        if new is not None:
            mutated = copy.deepcopy(node)
            mutated.op = new()
            out.append(("binop", f"{type(node.op).__name__} -> {new.__name__}", mutated))
        if isinstance(node.op, (ast.Add, ast.Sub)):
            out.append(("drop-term", f"a {type(node.op).__name__} b -> a", copy.deepcopy(node.left)))
            if isinstance(node.op, ast.Add):
                out.append(("drop-term", "a + b -> b", copy.deepcopy(node.right)))
    elif isinstance(node, ast.UnaryOp):
        if isinstance(node.op, (ast.Not, ast.USub)):
            out.append(("unary", f"drop {type(node.op).__name__}", copy.deepcopy(node.operand)))
    elif isinstance(node, ast.BoolOp):
        new_op = ast.Or if isinstance(node.op, ast.And) else ast.And
        mutated = copy.deepcopy(node)
        mutated.op = new_op()
        out.append(("boolop", f"{type(node.op).__name__} -> {new_op.__name__}", mutated))
    elif isinstance(node, ast.Call):
        func = node.func
        name = (
            func.id if isinstance(func, ast.Name) else func.attr if isinstance(func, ast.Attribute) else None
        )
        if name in _MINMAX:
            mutated = copy.deepcopy(node)
            if isinstance(mutated.func, ast.Name):
                mutated.func.id = _MINMAX[name]
            else:
                mutated.func.attr = _MINMAX[name]
            out.append(("min-max", f"{name} -> {_MINMAX[name]}", mutated))
    elif isinstance(node, ast.Constant):
        if isinstance(node.value, bool):
            out.append(("constant", f"{node.value} -> {not node.value}", ast.Constant(not node.value)))
        elif isinstance(node.value, (int, float)):
            for value, text in _number_variants(node.value):
                out.append(("constant", text, ast.Constant(value)))
    elif isinstance(node, ast.AugAssign):
        new = _AUG_SWAPS.get(type(node.op))
        if new is not None:
            mutated = copy.deepcopy(node)
            mutated.op = new()
            out.append(("augassign", f"{type(node.op).__name__}= -> {new.__name__}=", mutated))
        out.append(("drop-statement", "augmented assignment removed", ast.Pass()))
    if isinstance(node, (ast.If, ast.While, ast.IfExp)):
        mutated = copy.deepcopy(node)
        mutated.test = ast.UnaryOp(ast.Not(), mutated.test)
        out.append(("negate-condition", "condition negated", mutated))
    return out


def _short(node: ast.AST, width: int = 70) -> str:
    text = ast.unparse(node)
    return text if len(text) <= width else text[: width - 3] + "..."


def _nodes(tree: ast.AST) -> list[ast.AST]:
    """Every node in a deterministic order (the traversal indices mutants refer to)."""
    return list(ast.walk(tree))


def enumerate_mutants(module: str) -> list[Mutant]:
    """Every mutant of ``module`` (a path relative to the repository root)."""
    source = (ROOT / module).read_text()
    lines = source.splitlines()
    tree = ast.parse(source)
    skipped = _skipped_subtrees(tree)
    mutants = []
    node: Any
    for index, node in enumerate(_nodes(tree)):
        if id(node) in skipped or not hasattr(node, "lineno"):
            continue
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            continue
        for variant, (operator, description, replacement) in enumerate(_mutations(node)):
            line = node.lineno
            where = f"{line}:{node.col_offset}-{node.end_lineno}:{node.end_col_offset}"
            mutant_id = f"{module}:{where}:{operator}:{description}"
            if not isinstance(node, (ast.If, ast.While, ast.AugAssign)):  # the expression, before -> after
                description = f"{_short(node)} -> {_short(replacement)}"
            mutants.append(
                Mutant(
                    mutant_id, module, line, operator, description, lines[line - 1].strip(), index, variant
                )
            )
    return mutants


class _Replace(ast.NodeTransformer):
    def __init__(self, target: ast.AST, replacement: ast.AST) -> None:
        self.target, self.replacement = target, replacement

    def visit(self, node: ast.AST) -> ast.AST:
        if node is self.target:
            return ast.copy_location(self.replacement, node)
        return self.generic_visit(node)


def mutant_source(mutant: Mutant) -> str:
    """The module's source with the mutant applied."""
    tree = ast.parse((ROOT / mutant.module).read_text())
    node = _nodes(tree)[mutant.index]
    _, _, replacement = _mutations(node)[mutant.variant]
    mutated = ast.fix_missing_locations(_Replace(node, replacement).visit(tree))
    return ast.unparse(mutated) + "\n"


def sample(mutants: list[Mutant], max_mutants: int | None, seed: int, module: str) -> list[Mutant]:
    """A seeded subset of at most ``max_mutants`` (all when None), in source order."""
    if max_mutants is None or len(mutants) <= max_mutants:
        return mutants
    chosen = random.Random(f"{seed}:{module}").sample(mutants, max_mutants)
    return sorted(chosen, key=lambda m: (m.line, m.index, m.variant))


# ---------------------------------------------------------------------------- running
@dataclass
class Outcome(Site):
    """A mutant's fate."""

    status: str  # killed | survived | timed-out | equivalent
    seconds: float
    exit_code: int | None = None  # pytest's (1: a test failed, 2: collection/import error)
    reason: str = ""


class Slot:
    """A private copy of the tree one mutant at a time runs in."""

    def __init__(self, base: Path, number: int, tests_from: Path = ROOT) -> None:
        self.path = base / f"slot{number}"
        self.path.mkdir()
        for name in COPIED:
            src = (tests_from if name == "tests" else ROOT) / name
            if src.is_dir():
                shutil.copytree(
                    src, self.path / name, ignore=shutil.ignore_patterns("__pycache__", ".hypothesis")
                )
            elif src.exists():
                shutil.copy2(src, self.path / name)
        self.pid: int | None = None
        self.job: tuple[Mutant | None, float, float, Path] | None = None

    def start(self, mutant: Mutant | None, tests: tuple[str, ...], timeout: float, log: Path) -> None:
        """Fork a child running ``tests`` with ``mutant`` applied (None: the unmutated tree)."""
        if mutant is not None:
            (self.path / mutant.module).write_text(mutant_source(mutant))
        pid = os.fork()
        if pid == 0:  # the child: never returns
            try:
                os.setpgid(0, 0)
                fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
                os.dup2(fd, 1)
                os.dup2(fd, 2)
                os.chdir(self.path)
                sys.path.insert(0, str(self.path))
                import pytest

                args = [*tests, "-x", "-q", "-p", "no:cacheprovider", "--no-header", "-o", "addopts="]
                code = pytest.main([*args, "--import-mode=importlib"])
                os._exit(int(code))
            except BaseException:  # the child reports through its exit code
                os._exit(99)
        self.pid = pid
        self.job = (mutant, time.monotonic(), timeout, log)

    def poll(self) -> tuple[int | None, float] | None:
        """None while running; else (exit code or None when timed out, seconds)."""
        assert self.pid is not None and self.job is not None
        _, started, timeout, _ = self.job
        done, status = os.waitpid(self.pid, os.WNOHANG)
        elapsed = time.monotonic() - started
        if done == 0:
            if elapsed <= timeout:
                return None
            os.killpg(self.pid, signal.SIGKILL)
            os.waitpid(self.pid, 0)
            code = None
        else:
            code = os.waitstatus_to_exitcode(status)
        self._restore()
        return code, elapsed

    def _restore(self) -> None:
        mutant = self.job[0] if self.job else None
        if mutant is not None:
            shutil.copy2(ROOT / mutant.module, self.path / mutant.module)
        shutil.rmtree(self.path / ".hypothesis", ignore_errors=True)
        self.pid = None


def _preload() -> None:
    os.environ.update(OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
    os.environ["PYTHONDONTWRITEBYTECODE"] = "1"
    sys.dont_write_bytecode = True
    import importlib

    for name in PRELOAD:
        with contextlib.suppress(ImportError):
            importlib.import_module(name)
    leaked = [m for m in ("robots", "tasks", "taskqp", "experiments") if m in sys.modules]
    if leaked:
        raise SystemExit(f"preloading imported the project's packages {leaked}: mutants would not be seen")


def run_all(
    jobs: Sequence[tuple[Mutant | None, tuple[str, ...], float]], slots: list[Slot], logs: Path, progress
):
    """Run ``jobs`` (mutant or None, tests, timeout) over the slots; yield (job, code, seconds)."""
    pending = list(jobs)
    running: dict[int, tuple[Mutant | None, tuple[str, ...], float]] = {}
    try:
        while pending or running:
            for number, slot in enumerate(slots):
                if slot.pid is None and pending:
                    job = pending.pop(0)
                    name = "baseline" if job[0] is None else f"m{abs(hash(job[0].id)) % 10**8}"
                    slot.start(job[0], job[1], job[2], logs / f"{name}.log")
                    running[number] = job
            time.sleep(0.1)
            for number, slot in enumerate(slots):
                if slot.pid is not None:
                    result = slot.poll()
                    if result is not None:
                        progress(running[number], *result)
                        yield running.pop(number), result[0], result[1]
    finally:  # interrupted: end the children this run started
        for slot in slots:
            if slot.pid is not None:
                os.killpg(slot.pid, signal.SIGKILL)
                os.waitpid(slot.pid, 0)
                slot.pid = None


# ---------------------------------------------------------------------------- reports
def summarise(outcomes: list[Outcome], totals: dict[str, int]) -> dict[str, dict]:
    summary = {}
    for module in totals:
        mine = [o for o in outcomes if o.module == module]
        counts = {
            s: sum(o.status == s for o in mine) for s in ("killed", "survived", "timed-out", "equivalent")
        }
        scored = len(mine) - counts["equivalent"]
        summary[module] = {
            **counts,
            "sampled": len(mine),
            "all_mutants": totals[module],
            "score": (counts["killed"] + counts["timed-out"]) / scored if scored else None,
        }
    return summary


def write_reports(out: Path, label: str, meta: dict, summary: dict, outcomes: list[Outcome]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    data = {"meta": meta, "summary": summary, "mutants": [asdict(o) for o in outcomes]}
    (out / f"{label}.json").write_text(json.dumps(data, indent=1) + "\n")
    md = [
        f"# Mutation report: {label}",
        "",
        f"Command: `{meta['command']}`  ",
        f"Sample: at most {meta['max_mutants']} mutants per module, seed {meta['seed']}; "
        f"{meta['workers']} workers; per-mutant timeout {meta['timeout_factor']} x the module's "
        f"unmutated test time + {meta['timeout_margin_s']:.0f} s; wall time {meta['wall_s'] / 60:.1f} min.",
        "",
        "Score = (killed + timed-out) / (sampled - equivalent).",
        "",
        "| module | killed | timed-out | survived | equivalent | sampled / all | score |",
        "|---|---|---|---|---|---|---|",
    ]
    for module, s in summary.items():
        score = "-" if s["score"] is None else f"{s['score']:.0%}"
        md.append(
            f"| {module} | {s['killed']} | {s['timed-out']} | {s['survived']} | {s['equivalent']} "
            f"| {s['sampled']} / {s['all_mutants']} | {score} |"
        )
    for status in ("survived", "equivalent"):
        rows = [o for o in outcomes if o.status == status]
        md += ["", f"## {status.capitalize()} ({len(rows)})", ""]
        for o in rows:
            why = f" - {o.reason}" if o.reason else ""
            md.append(f"- `{o.module}:{o.line}` {o.operator}: {o.description} in `{o.source_line}`{why}")
    (out / f"{label}.md").write_text("\n".join(md) + "\n")


def rescore(report: Path, equivalent: dict[str, str]) -> int:
    """Re-classify a report's survivors with the current equivalent list; rewrite its JSON and markdown."""
    data = json.loads(report.read_text())
    outcomes = [Outcome(**m) for m in data["mutants"]]
    for o in outcomes:
        if o.status in ("survived", "equivalent"):
            o.status, o.reason = ("equivalent", equivalent[o.id]) if o.id in equivalent else ("survived", "")
    totals = {module: s["all_mutants"] for module, s in data["summary"].items()}
    write_reports(report.parent, report.stem, data["meta"], summarise(outcomes, totals), outcomes)
    print(f"rescored {report}")
    return 0


# ---------------------------------------------------------------------------- command line
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--modules", nargs="*", default=None, help="modules (paths) to mutate; default all")
    parser.add_argument("--max-mutants", type=int, default=20, help="seeded sample per module (0: all)")
    parser.add_argument("--seed", type=int, default=19)
    parser.add_argument("--workers", type=int, default=MAX_WORKERS, help=f"at most {MAX_WORKERS}")
    parser.add_argument("--timeout-factor", type=float, default=3.0)
    parser.add_argument("--timeout-margin", type=float, default=20.0, help="seconds added to the timeout")
    parser.add_argument("--label", default="report")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "mutation")
    parser.add_argument(
        "--only", nargs="*", default=None, help="keep the mutants whose id contains one of these"
    )
    parser.add_argument(
        "--tests-from",
        type=Path,
        default=ROOT,
        help="a directory whose tests/ to run instead of this tree's (e.g. an older commit's, exported)",
    )
    parser.add_argument("--list", action="store_true", help="list the sampled mutants and exit")
    parser.add_argument(
        "--rescore",
        type=Path,
        default=None,
        help="re-apply the equivalent list to a JSON report and rewrite it",
    )
    args = parser.parse_args(argv)
    modules = list(MODULES) if not args.modules else args.modules
    unknown = [m for m in modules if m not in MODULES]
    if unknown:
        parser.error(f"unknown modules {unknown}; known: {', '.join(MODULES)}")
    if not 1 <= args.workers <= MAX_WORKERS:
        parser.error(f"--workers must be 1..{MAX_WORKERS}")
    max_mutants = None if args.max_mutants == 0 else args.max_mutants
    equivalent: dict[str, str] = json.loads(EQUIVALENT_FILE.read_text()) if EQUIVALENT_FILE.exists() else {}

    if args.rescore is not None:
        return rescore(args.rescore, equivalent)

    totals, chosen = {}, []
    for module in modules:
        everything = enumerate_mutants(module)
        totals[module] = len(everything)
        if args.only:
            everything = [m for m in everything if any(text in m.id for text in args.only)]
        chosen += sample(everything, max_mutants, args.seed, module)
    if args.list:
        for m in chosen:
            print(f"{m.id}\t{m.source_line}")
        print(f"{len(chosen)} mutants sampled of {sum(totals.values())}")
        return 0

    _preload()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # clean up the copies and children
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="taskqp-mutation-") as tmp:
        base = Path(tmp)
        logs = base / "logs"
        logs.mkdir()
        slots = [Slot(base, i, args.tests_from) for i in range(args.workers)]
        test_sets = sorted({MODULES[m] for m in modules})

        def progress(job, code, seconds):
            what = "baseline " + " ".join(job[1]) if job[0] is None else job[0].id
            print(f"[{time.monotonic() - start:7.1f}s] {what}: exit {code} in {seconds:.1f}s", flush=True)

        baseline: dict[tuple[str, ...], float] = {}
        for job, code, seconds in run_all([(None, t, 1800.0) for t in test_sets], slots, logs, progress):
            if code != 0:
                print(f"unmutated tests {job[1]} fail (exit {code}); see {logs}", file=sys.stderr)
                print((logs / "baseline.log").read_text()[-3000:], file=sys.stderr)
                return 2
            baseline[job[1]] = seconds
        jobs = [
            (m, MODULES[m.module], args.timeout_factor * baseline[MODULES[m.module]] + args.timeout_margin)
            for m in chosen
        ]
        outcomes = []
        for job, code, seconds in run_all(jobs, slots, logs, progress):
            m = job[0]
            status = "timed-out" if code is None else "survived" if code == 0 else "killed"
            reason = ""
            if status == "survived" and m.id in equivalent:
                status, reason = "equivalent", equivalent[m.id]
            site = Site(m.id, m.module, m.line, m.operator, m.description, m.source_line)
            outcomes.append(
                Outcome(**asdict(site), status=status, seconds=seconds, exit_code=code, reason=reason)
            )
    outcomes.sort(key=lambda o: (modules.index(o.module), o.line, o.id))
    stale = sorted(k for k in equivalent if k in {o.id for o in outcomes if o.status == "killed"})
    for k in stale:
        print(f"warning: {k} is listed as equivalent but was killed", file=sys.stderr)
    meta = {
        "command": "python tools/mutation.py " + " ".join(argv if argv is not None else sys.argv[1:]),
        "max_mutants": args.max_mutants,
        "seed": args.seed,
        "workers": args.workers,
        "timeout_factor": args.timeout_factor,
        "timeout_margin_s": args.timeout_margin,
        "baseline_test_s": {" ".join(k): round(v, 1) for k, v in baseline.items()},
        "wall_s": round(time.monotonic() - start, 1),
    }
    summary = summarise(outcomes, totals)
    write_reports(args.out, args.label, meta, summary, outcomes)
    for module, s in summary.items():
        print(
            f"{module}: killed {s['killed']} timed-out {s['timed-out']} survived {s['survived']} "
            f"equivalent {s['equivalent']} of {s['sampled']} sampled ({s['all_mutants']} in all)"
        )
    print(f"wrote {args.out / (args.label + '.md')} in {meta['wall_s'] / 60:.1f} min")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
