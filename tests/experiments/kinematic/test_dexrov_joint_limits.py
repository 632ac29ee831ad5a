"""The §4.4.5 joint-limit experiment on a short setting."""

import json

from taskqp.tools import cli


def test_dexrov_joint_limits_short_run(tmp_path):
    """A 6 s run writes the summary, figures and logs, and every limit holds once reached."""
    assert cli.main(["run", "dexrov-joint-limits", "--out", str(tmp_path), "--duration", "6"]) == 0
    out = tmp_path / "dexrov-joint-limits"
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["scenarios"]) == {"2a_joint5_max", "2b_joint3_max_joint5_min"}
    for scenario in summary["scenarios"].values():
        for limit in scenario["limits"].values():
            assert limit["max_past_physical_rad"] == 0.0
    joint3 = summary["scenarios"]["2b_joint3_max_joint5_min"]["limits"]["joint3_max"]
    assert joint3["start_rad"] > joint3["safety_thresholds_rad"][1]  # starts above its maximum
    assert joint3["time_to_safe_set_s"] is not None and joint3["time_to_safe_set_s"] < 6.0
    assert len(list(out.glob("*.png"))) == 4 and len(list(out.glob("*_log.npz"))) == 2
