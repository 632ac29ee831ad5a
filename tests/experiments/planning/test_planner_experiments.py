"""Short-setting smoke tests of the planner experiments and benchmark through the CLI."""

import json

from taskqp.tools import cli


def test_planner_jaco2_short_run_writes_figures_and_a_summary_without_violations(tmp_path):
    """`taskqp run planner-jaco2 --duration 6` writes Fig. 5.5-5.7 and a summary with 0 violations."""
    assert cli.main(["run", "planner-jaco2", "--out", str(tmp_path), "--duration", "6"]) == 0
    out = tmp_path / "planner-jaco2"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["violations"] == 0
    assert summary["initial_plan"]["attempts"] >= 1 and summary["planning_time_ms"]["all"]["count"] >= 1
    assert summary["loop"]["steps"] == 600 and summary["loop"]["step_cpu_ms"]["median"] > 0
    assert set(summary["minimum_distance_m"]) >= {"ee_obstacle1", "wrist_obstacle2", "elbow_obstacle3"}
    for name in (
        "fig5_5_ee_wrist_distances",
        "fig5_6a_elbow_distances",
        "fig5_6b_5_7_joints_self_hits",
        "paths",
        "planning_times",
    ):
        assert (out / f"{name}.png").stat().st_size > 1000


def test_planner_campaign_three_scenes(tmp_path):
    """`taskqp run planner-campaign --scenes 3` compares both methods on three seeded scenes."""
    assert (
        cli.main(["run", "planner-campaign", "--out", str(tmp_path), "--scenes", "3", "--workers", "1"]) == 0
    )
    summary = json.loads((tmp_path / "planner-campaign" / "summary.json").read_text())
    assert summary["scenes"] == 3 and len(summary["outcomes"]) == 3
    assert {o["alone"] for o in summary["outcomes"]} <= {"success", "stuck", "collision"}
    assert 0.0 <= summary["success_rate"] <= 1.0 and summary["planning_time_ms"]["median"] > 0
    assert (tmp_path / "planner-campaign" / "campaign.png").stat().st_size > 1000


def test_planner_benchmark_prints_the_stage_table(capsys):
    """`taskqp bench planner --repeat 2` prints one row per IK-check step with stage medians."""
    assert cli.main(["bench", "planner", "--repeat", "2"]) == 0
    out = capsys.readouterr().out
    assert "ik_check_ms" in out and "total_median_ms" in out
