"""Result folders: a run is published whole or not at all, says what it replaced, lists only
its own files; concurrent runs do not corrupt each other; options are checked before computing."""

import json
import threading

import pytest

from taskqp.tools import cli, registry
from taskqp.tools.campaign import run_campaign

CALLS: list[dict] = []
INTERRUPT_AT: list[int] = []


def _figure_experiment(ctx: registry.RunContext) -> dict:
    """Writes one figure named by --figure and a large data file; fails when --fail is given."""
    CALLS.append(dict(ctx.options))
    (ctx.out_dir / f"{ctx.options['figure']}.png").write_bytes(b"png" * 1000)
    (ctx.out_dir / "data.txt").write_text(ctx.options["figure"] * 100_000)
    if ctx.options["fail"]:
        raise RuntimeError("the experiment broke half-way")
    return {"figure": ctx.options["figure"], "data": str(ctx.out_dir / "data.txt")}


def _scene(x: int) -> int:
    if x in INTERRUPT_AT:
        INTERRUPT_AT.clear()
        raise KeyboardInterrupt
    return 10 * x


def _campaign_experiment(ctx: registry.RunContext) -> dict:
    results = run_campaign(_scene, range(ctx.options["scenes"]), workers=1, journal=ctx.journal())
    return {"results": list(results), "resumed": results.resumed}


FAKE = {
    "figures": registry.Experiment(
        "figures",
        "test double",
        _figure_experiment,
        (
            registry.Option("figure", str, "a", "figure name"),
            registry.Option("fail", bool, False, "fail after writing"),
            registry.Option("scenes", int, 3, "scenes", minimum=1),
            registry.Option("gain", float, 1.0, "a gain", minimum=0.0, maximum=10.0),
        ),
    ),
    "campaign": registry.Experiment(
        "campaign",
        "test double",
        _campaign_experiment,
        (registry.Option("scenes", int, 5, "scenes", minimum=1),),
    ),
}


@pytest.fixture(autouse=True)
def fake_experiments(monkeypatch):
    monkeypatch.setattr(registry, "experiments", lambda: FAKE)
    CALLS.clear()


def run(tmp_path, *options: str) -> int:
    return cli.main(["run", "figures", "--out", str(tmp_path), *options])


def test_a_rerun_keeps_the_previous_run_and_says_so(tmp_path, capsys):
    """The second run replaces the first, which is kept as figures.previous, and the output says so."""
    assert run(tmp_path, "--figure", "first") == 0
    assert run(tmp_path, "--figure", "second") == 0
    out = capsys.readouterr().out
    assert f"kept as {tmp_path / 'figures.previous'}" in out
    summary = json.loads((tmp_path / "figures" / "summary.json").read_text())
    assert summary["figure"] == "second" and summary["replaced"]["options"]["figure"] == "first"
    assert json.loads((tmp_path / "figures.previous" / "summary.json").read_text())["figure"] == "first"


def test_a_run_lists_only_its_own_figures(tmp_path, capsys):
    """After a run that wrote a.png, a run writing b.png has and prints b.png only."""
    run(tmp_path, "--figure", "a")
    capsys.readouterr()
    run(tmp_path, "--figure", "b")
    out = capsys.readouterr().out
    assert "b.png" in out and "a.png" not in out
    assert sorted(p.name for p in (tmp_path / "figures").glob("*.png")) == ["b.png"]
    summary = json.loads((tmp_path / "figures" / "summary.json").read_text())
    assert summary["files"] == ["b.png", "data.txt", "summary.json"]
    assert summary["data"] == str(tmp_path / "figures" / "data.txt")  # the published path


def test_a_failed_run_leaves_the_published_one_untouched(tmp_path):
    """A run that raises after writing files publishes nothing and leaves no staging folder."""
    run(tmp_path, "--figure", "good")
    with pytest.raises(RuntimeError):
        run(tmp_path, "--figure", "bad", "--fail")
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == [
        "data.txt",
        "good.png",
        "summary.json",
    ]
    assert not (tmp_path / "figures.previous").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".figures.staging")] == []


def test_concurrent_runs_into_one_folder_stay_whole(tmp_path):
    """Four simultaneous runs into one --out: the published folder and its .previous are each one
    whole run (their data file matches their summary)."""
    barrier = threading.Barrier(4)
    codes = []

    def one(name):
        barrier.wait()
        codes.append(run(tmp_path, "--figure", name))

    threads = [threading.Thread(target=one, args=(name,)) for name in "wxyz"]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert codes == [0, 0, 0, 0]
    for folder in ("figures", "figures.previous"):
        summary = json.loads((tmp_path / folder / "summary.json").read_text())
        name = summary["figure"]
        assert (tmp_path / folder / "data.txt").read_text() == name * 100_000
        assert sorted(p.name for p in (tmp_path / folder).glob("*.png")) == [f"{name}.png"]


@pytest.mark.parametrize(
    "options, message",
    [
        (["--scenes", "abc"], "argument --scenes: invalid int value: 'abc'"),
        (["--scenes", "0"], "--scenes must be >= 1, got 0"),
        (["--gain", "11"], "--gain must be <= 10, got 11.0"),
        (["--gain", "nan"], "--gain must be a finite number"),
        (["--no-such-option"], "unrecognized arguments: --no-such-option"),
    ],
)
def test_bad_options_exit_2_with_one_line_before_computing(tmp_path, capsys, options, message):
    """A bad option exits 2 with one line on stderr and the experiment never runs."""
    with pytest.raises(SystemExit) as exit_info:
        code = run(tmp_path, *options)
        raise SystemExit(code)
    assert exit_info.value.code == 2 and not CALLS
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1


def test_an_unwritable_out_exits_2_before_computing(tmp_path, capsys):
    """--out below a regular file is refused up front with one line, exit 2."""
    blocker = tmp_path / "file.txt"
    blocker.write_text("x")
    assert run(blocker, "--figure", "a") == 2 and not CALLS
    err = capsys.readouterr().err.strip()
    assert "is not a writable directory" in err and len(err.splitlines()) == 1


def test_an_interrupted_campaign_resumes_on_the_same_command(tmp_path, capsys):
    """Ctrl-C in scene 3 exits 130 and publishes nothing; the same command resumes from the journal."""
    INTERRUPT_AT[:] = [3]
    assert cli.main(["run", "campaign", "--out", str(tmp_path)]) == 130
    assert not (tmp_path / "campaign").exists()
    assert "a rerun resumes" in capsys.readouterr().err
    assert cli.main(["run", "campaign", "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "campaign" / "summary.json").read_text())
    assert summary["results"] == [0, 10, 20, 30, 40] and summary["resumed"] == 3
    journals = [f for f in summary["files"] if f.endswith(".jsonl")]
    assert len(journals) == 1 and (tmp_path / "campaign" / journals[0]).exists()
    assert not list((tmp_path / ".journals").iterdir())
