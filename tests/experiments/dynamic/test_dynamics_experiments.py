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
    # k1 = 0.5015: the heave/roll/pitch diagonal of K_eq is the thesis' 0.5015 (issue 15); exact at
    # steady state (full durations), 0.48 at 10% of them (the propellers still spinning up)
    diagonal = summary["K_eq_diagonal_beside_thesis"]["real + current"]
    assert diagonal["taskqp"][2:5] == pytest.approx(diagonal["thesis"][2:5], abs=0.03)


def test_robust_waypoints_short(tmp_path):
    """robust-waypoints on one leg (G1 -> G2), 2 seeds, the shipped variant on 1: the error
    integrals (3.48) and k_l, k_a with their spread are reported beside the thesis', and the
    fair set-up's integral rates equal K_I per axis."""
    summary = run(
        tmp_path,
        "robust-waypoints",
        "--seeds",
        "2",
        "--sweep",
        "",
        "--shipped-seeds",
        "1",
        "--legs",
        "1",
        "--max-duration",
        "120",
        "--workers",
        "1",
    )
    fair = summary["comparisons"]["fair"]
    assert fair["k_l"]["n"] == 2 and fair["k_l"]["mean"] > 0 and fair["k_a"]["std"] >= 0
    assert all(row["e_PI_linear"] > 0 for row in fair["per_seed"])
    assert summary["thesis_sea_trial"]["k_a"] == 1.4
    rates = summary["integral_rates"]["fair"]
    assert rates["adaptive_equivalent_integral_rate"] == rates["PI_K_I"]
    assert summary["integral_rates"]["shipped"]["adaptive_equivalent_integral_rate"] == [
        40,
        40,
        20,
        40,
        40,
        50,
    ]
    assert summary["comparisons"]["shipped"]["k_l"]["n"] == 1


def test_turn_variants_short(tmp_path):
    """robust-why, one seed, one 90 deg turn: with the current an inertial constant the adaptive law wins
    (k_l > 1.05; the thesis' argument), without current both laws give nearly the same errors."""
    summary = run(
        tmp_path,
        "robust-why",
        "--variants",
        "turn-isotropic-hull,turn-no-current",
        "--seeds",
        "1",
        "--turns",
        "1",
        "--workers",
        "1",
    )
    table = summary["variants"]
    assert table["turn-isotropic-hull"]["k_l"]["mean"] > 1.05
    assert table["turn-no-current"]["k_l"]["mean"] == pytest.approx(1.0, abs=0.05)
    assert table["turn-no-current"]["k_a"]["mean"] == pytest.approx(1.0, abs=0.05)


def test_robust_mission_short(tmp_path):
    """robust-mission for 40 s with a run-time switch to the PI at 5 s: HOLD -> A_a -> HOLD -> A_g."""
    summary = run(tmp_path, "robust-mission", "--max-duration", "40", "--switch-at", "5")
    assert summary["timeline"][1].endswith("HOLD -> A_a")
    assert any("A_a -> HOLD" in line for line in summary["timeline"])
    assert any("HOLD -> A_g" in line for line in summary["timeline"])
    assert any("dynamic layer -> pi" in line for line in summary["timeline"])
    assert summary["actions"][0]["action"] == "A_a" and summary["actions"][0]["outcome"] == "met"


def test_bench_dynamics_prints_steps_per_second(capsys):
    """`taskqp bench dynamics` prints numpy and compiled rows with steps/s."""
    assert cli.main(["bench", "dynamics", "--repeat", "3"]) == 0
    out = capsys.readouterr().out
    assert "steps_per_s" in out and "numpy" in out and "1000 steps/call" in out
