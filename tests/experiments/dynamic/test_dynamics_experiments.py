"""The ch. 3 experiments and the dynamics benchmark, end to end through the CLI on short settings."""

import json

import pytest

from taskqp.tools import cli


@pytest.fixture(autouse=True)
def private_cache(tmp_path_factory, monkeypatch):
    """Compiled libraries go to a temporary cache, not the user's."""
    monkeypatch.setenv("TASKQP_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "taskqp-cache"))


def run(tmp_path, name, *options) -> dict:
    assert cli.main(["run", name, "--out", str(tmp_path), *options]) == 0
    figures = list((tmp_path / name).glob("*.png"))
    assert figures and all(f.stat().st_size > 1000 for f in figures)
    return json.loads((tmp_path / name / "summary.json").read_text())


def test_adaptive_auv_short(tmp_path):
    """adaptive-auv at 5% of its durations: learns the current force and compares on all four cases."""
    summary = run(tmp_path, "adaptive-auv", "--time-scale", "0.05")
    assert set(summary["cases"]) == {"1_station_keeping", "2_pitch", "3_yaw", "4_path"}
    assert summary["learning_phase"]["identified_parameters"]["F_x"] < -1.0  # pushing against the current
    assert all(len(case["better"]) == 4 for case in summary["cases"].values())
    assert summary["backend"] in ("compiled", "vm")


def test_thruster_dynamics_short(tmp_path):
    """thruster-dynamics at 10%: K_eq for the thruster runs, exact (3.46) pattern for the planar layout."""
    summary = run(tmp_path, "thruster-dynamics", "--time-scale", "0.1")
    pattern = summary["K_eq_zero_pattern_3_46"]["max_abs_where_3_46_has_zeros"]
    assert pattern["real + current, planar layout"] < 1e-9
    assert len(summary["K_eq_last_sample"]["real + current"]) == 6
    assert len(summary["K_inf_overestimate_50pct"]["F_ratio_overestimated_over_exact"]) == 3


def test_robust_waypoints_short(tmp_path):
    """robust-waypoints for 15 s: the error integrals (3.48) and ratios are reported beside the thesis'."""
    summary = run(tmp_path, "robust-waypoints", "--max-duration", "15")
    comparison = summary["error_integrals_3_48"]["adaptive (K_theta as rates)"]
    assert comparison["e_PI_linear"] > 0 and comparison["k_l"] > 0
    assert summary["thesis_sea_trial"]["k_a"] == 1.4


def test_bench_dynamics_prints_steps_per_second(capsys):
    """`taskqp bench dynamics` prints numpy and compiled rows with steps/s."""
    assert cli.main(["bench", "dynamics", "--repeat", "3"]) == 0
    out = capsys.readouterr().out
    assert "steps_per_s" in out and "numpy" in out and "1000 steps/call" in out
