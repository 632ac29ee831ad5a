"""The ``taskqp`` command line: ``list``, ``run <experiment>``, ``bench [name ...]``, ``console``."""

from __future__ import annotations

import argparse
import logging
import platform
import sys
import time
from datetime import UTC, datetime
from pathlib import Path
from typing import NoReturn

from taskqp.errors import TaskqpError
from taskqp.tools import registry
from taskqp.tools.campaign import to_json
from taskqp.tools.progress import ProgressBar
from taskqp.tools.results import ResultFolder

#: Exit status of a run stopped by Ctrl-C (128 + SIGINT).
INTERRUPTED = 130


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def _cmd_list(_args) -> int:
    table = registry.experiments()
    width = max((len(n) for n in table), default=0)
    for name, experiment in table.items():
        print(f"{name:<{width}}  {experiment.description}")
    benches = registry.benchmarks()
    if benches:
        print("\nbenchmarks (taskqp bench NAME):")
        width = max(len(n) for n in benches)
        for name, bench in benches.items():
            print(f"  {name:<{width}}  {bench.description}")
    return 0


def _experiment_parser(experiment: registry.Experiment) -> argparse.ArgumentParser:
    parser = OneLineParser(prog=f"taskqp run {experiment.name}", description=experiment.description)
    parser.add_argument("--out", type=Path, default=Path("results"), help="results root (default: ./results)")
    parser.add_argument(
        "--view", action="store_true", help="serve a 3-D replay of the run's scenes (127.0.0.1)"
    )
    parser.add_argument("--view-port", type=int, default=8080, help="first port of the --view servers")
    for option in experiment.options:
        flag = "--" + option.name.replace("_", "-")
        if option.type is bool:
            parser.add_argument(
                flag,
                dest=option.name,
                action=argparse.BooleanOptionalAction,
                default=option.default,
                help=option.help,
            )
        else:
            parser.add_argument(
                flag,
                dest=option.name,
                type=option.type,
                default=option.default,
                help=f"{option.help} (default: {option.default})",
            )
    return parser


def _parse_options(experiment: registry.Experiment, rest: list[str]) -> tuple[Path, dict]:
    """The run's ``--out`` root and options, every option checked against its declared range."""
    options = vars(_experiment_parser(experiment).parse_args(rest))
    out_root = options.pop("out")
    for option in experiment.options:
        option.check(options[option.name])
    return out_root, options


def _published(value, folder: ResultFolder):
    """``value`` with paths into the staging folder rewritten to where they are published."""
    if isinstance(value, dict):
        return {k: _published(v, folder) for k, v in value.items()}
    if isinstance(value, list):
        return [_published(v, folder) for v in value]
    if isinstance(value, str) and value.startswith(str(folder.staging)):
        return str(folder.final) + value[len(str(folder.staging)) :]
    return value


def _cmd_run(args, rest: list[str]) -> int:
    experiment = registry.lookup("experiment", args.experiment, registry.experiments())
    out_root, options = _parse_options(experiment, rest)
    view, view_port = options.pop("view"), options.pop("view_port")
    folder = ResultFolder(out_root, experiment.name)  # checks --out is writable before computing
    context = registry.RunContext(
        out_dir=folder.staging,
        options=options,
        progress=ProgressBar(),
        experiment=experiment.name,
        journal_dir=folder.journal_dir,
    )
    started = datetime.now(UTC).isoformat(timespec="seconds")
    start = time.perf_counter()
    try:
        summary = experiment.run(context)
    except BaseException as err:
        folder.discard()
        kept = f"; {folder.final} is untouched" if folder.final.exists() else ""
        if isinstance(err, KeyboardInterrupt):
            print(f"\n{experiment.name}: interrupted ({err}){kept}", file=sys.stderr)
            return INTERRUPTED
        print(f"{experiment.name}: failed{kept}", file=sys.stderr)
        raise
    elapsed = time.perf_counter() - start
    journals = [j for j in context.journals if j.exists()]
    document = {
        "experiment": experiment.name,
        "options": options,
        "started_utc": started,
        "elapsed_s": elapsed,
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "processor": platform.machine(),
        },
        **summary,
        "files": sorted({p.name for p in folder.own_files()} | {j.name for j in journals} | {"summary.json"}),
    }
    figures = folder.own_files("*.png")
    replaced = folder.publish(_published(to_json(document), folder), journals)
    print(f"{experiment.name}: done in {elapsed:.1f} s; summary in {folder.final / 'summary.json'}")
    if replaced is not None:
        print(f"  replaced the previous run, kept as {replaced}")
    for figure in figures:
        print(f"  figure: {folder.published_path(figure)}")
    if view:
        _view(experiment.name, context.scenes, view_port)
    return 0


def _view(name: str, scenes: list, port: int) -> None:
    """Serve one 3-D replay per scene the experiment offered, until Ctrl-C."""
    if not scenes:
        print(f"{name} has no 3-D scene to view", file=sys.stderr)
        return
    from taskqp import viz

    viewers = [viz.replay(log, hierarchy, port=port + i) for i, (_, log, hierarchy) in enumerate(scenes)]
    for (label, _, _), viewer in zip(scenes, viewers):
        print(f"  replay {label}: {viewer.url}")
    print("serving the replays (Ctrl-C to stop)")
    try:
        viewers[0].wait()
    finally:
        for viewer in viewers:
            viewer.close()


def format_table(rows: list[dict]) -> str:
    """Rows of dicts as an aligned text table (floats with 4 significant digits)."""
    if not rows:
        return "(no rows)"
    columns = list(dict.fromkeys(key for row in rows for key in row))

    def cell(value) -> str:
        if isinstance(value, float):
            return f"{value:.4g}"
        return "" if value is None else str(value)

    cells = [[cell(row.get(c)) for c in columns] for row in rows]
    widths = [max(len(c), *(len(r[i]) for r in cells)) for i, c in enumerate(columns)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(columns, widths)), "  ".join("-" * w for w in widths)]
    lines += ["  ".join(v.ljust(w) for v, w in zip(r, widths)) for r in cells]
    return "\n".join(lines)


def _cmd_bench(args) -> int:
    if args.repeat < 1:
        raise TaskqpError(f"--repeat must be >= 1, got {args.repeat}")
    table = registry.benchmarks()
    names = args.names or list(table)
    results = {}
    for name in names:
        bench = registry.lookup("benchmark", name, table)
        print(f"== {name}: {bench.description} (repeat {args.repeat}, medians)")
        rows = bench.run(args.repeat)
        results[name] = (bench.description, rows)
        print(format_table(rows))
        print()
    if args.json is not None:
        from taskqp.tools.bench_json import bench_document, write_bench_json

        print(
            f"rows and machine description in {write_bench_json(args.json, bench_document(results, args.repeat))}"
        )
    return 0


def _cmd_console(args) -> int:
    from taskqp.operator.server import run_console

    def announce(url: str) -> None:
        print(f"taskqp console: open {url} (Ctrl-C to stop)", flush=True)

    return run_console(host=args.host, port=args.port, mode=args.mode, announce=announce)


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="taskqp", description="Planning and control of underwater vehicle-manipulator systems."
    )
    parser.add_argument("-v", "--verbose", action="store_true", help="log at INFO level")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="name the experiments and benchmarks")
    run = sub.add_parser("run", help="run one experiment on its embedded defaults", add_help=False)
    run.add_argument("experiment")
    bench = sub.add_parser("bench", help="run timing benchmarks and print a table")
    bench.add_argument("names", nargs="*", help="benchmarks to run (default: all)")
    bench.add_argument("--repeat", type=int, default=2000, help="timed repeats per case (default: 2000)")
    bench.add_argument("--json", type=Path, default=None, help="also write every row + the machine to FILE")
    console = sub.add_parser(
        "console", help="serve the assistive ROV console (thesis §4.3) as a local web page"
    )
    console.add_argument("--port", type=int, default=8765, help="TCP port (default: 8765; 0: any free port)")
    console.add_argument("--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1)")
    console.add_argument(
        "--mode", choices=("kinematic", "dynamic"), default="kinematic", help="initial driving"
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    args, rest = parser.parse_known_args(argv)
    logging.basicConfig(
        level=logging.INFO if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s"
    )
    try:
        if args.command == "list":
            return _cmd_list(args)
        if args.command == "run":
            return _cmd_run(args, rest)
        if rest:
            parser.error(f"unrecognized arguments: {' '.join(rest)}")
        if args.command == "console":
            return _cmd_console(args)
        return _cmd_bench(args)
    except TaskqpError as err:
        print(f"taskqp: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
