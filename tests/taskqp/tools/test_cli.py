"""The command line: list, run, bench, and its errors."""

import json

import pytest

from taskqp.tools import cli, registry


def test_list_names_registered_experiments(capsys):
    """`taskqp list` prints each registered experiment with its description."""
    assert cli.main(["list"]) == 0
    out = capsys.readouterr().out
    assert "kinematics-demo" in out and "benchmarks" in out


def test_run_writes_summary_and_figure(tmp_path):
    """`taskqp run kinematics-demo` on a short setting writes summary.json and a PNG."""
    assert cli.main(["run", "kinematics-demo", "--out", str(tmp_path), "--duration", "2.0"]) == 0
    summary = json.loads((tmp_path / "kinematics-demo" / "summary.json").read_text())
    assert summary["experiment"] == "kinematics-demo"
    assert summary["options"]["duration"] == 2.0
    assert summary["position_error_m"]["max_after_1s"] < 5e-3  # a 10 cm circle in 2 s
    assert (tmp_path / "kinematics-demo" / "tracking.png").stat().st_size > 1000


def test_unknown_experiment_is_a_clear_error(capsys):
    """An unknown experiment name exits 2 and lists the available ones."""
    assert cli.main(["run", "no-such-thing"]) == 2
    assert "available: " in capsys.readouterr().err


def test_bench_prints_a_table(capsys):
    """`taskqp bench kinematics` prints one row per robot with the ratio column."""
    assert cli.main(["bench", "kinematics", "--repeat", "20"]) == 0
    out = capsys.readouterr().out
    assert "ratio" in out and "UVMS 13-DOF" in out


def test_format_table_aligns_columns():
    """format_table pads every cell of a column to the same width."""
    lines = cli.format_table([{"a": 1.23456, "b": "x"}, {"a": 10.0, "b": "long"}]).splitlines()
    assert len({len(line.rstrip()) for line in lines[2:]}) <= 2 and lines[0].startswith("a")


def test_registry_lookup_lists_choices():
    """registry.lookup names the valid choices when a name is unknown."""
    with pytest.raises(Exception, match="available: a, b"):
        registry.lookup("experiment", "c", {"a": 1, "b": 2})


def test_bench_json_round_trips(tmp_path, capsys):
    """`taskqp bench kinematics --json FILE` writes the printed rows and the machine; reading the
    file back gives the same rows (infinities too) and a description with CPU, cores, versions."""
    from taskqp.tools.bench_json import bench_document, read_bench_json, write_bench_json

    path = tmp_path / "bench.json"
    assert cli.main(["bench", "kinematics", "--repeat", "5", "--json", str(path)]) == 0
    document = read_bench_json(path)
    rows = document["benchmarks"]["kinematics"]["rows"]
    assert rows and "UVMS 13-DOF" in str(rows) and document["repeat"] == 5
    machine = document["machine"]
    assert machine["cpu"] and machine["cores"] >= 1 and machine["libraries"]["pin"] and machine["python"]
    again = read_bench_json(write_bench_json(tmp_path / "again.json", document))
    assert again == document
    special = bench_document(
        {"x": ("d", [{"a": float("inf"), "b": -float("inf"), "c": 1.5, "s": "text"}])}, 1
    )
    back = read_bench_json(write_bench_json(tmp_path / "s.json", special))["benchmarks"]["x"]["rows"][0]
    assert back == {"a": float("inf"), "b": -float("inf"), "c": 1.5, "s": "text"}
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(Exception, match="not a taskqp-bench/1"):
        read_bench_json(tmp_path / "bad.json")


def test_run_view_serves_a_replay_of_each_scene(tmp_path, capsys, monkeypatch):
    """`taskqp run dexrov-joint-limits --view` serves one replay per scenario on 127.0.0.1 (the
    wait for Ctrl-C is skipped here)."""
    from taskqp.viz import viewer

    served = []
    monkeypatch.setattr(viewer.Viewer, "wait", lambda self: served.append(self))
    port = viewer.free_port()
    args = [
        "run",
        "dexrov-joint-limits",
        "--out",
        str(tmp_path),
        "--duration",
        "3",
        "--view",
        "--view-port",
    ]
    assert cli.main([*args, str(port)]) == 0
    out = capsys.readouterr().out
    assert f"http://127.0.0.1:{port}" in out and out.count("replay ") >= 2
    assert len(served) == 1 and served[0].log.t.shape == (300,)
