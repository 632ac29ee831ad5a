"""`taskqp run uvms-adaptive` end to end through the CLI on short settings."""

import json

import numpy as np

from taskqp.tools import cli


def test_uvms_adaptive_short(tmp_path):
    """2% of the durations on the CasADi VM: three runs, the three figures, the comparison table."""
    assert (
        cli.main(["run", "uvms-adaptive", "--out", str(tmp_path), "--time-scale", "0.02", "--backend", "vm"])
        == 0
    )
    figures = sorted(p.name for p in (tmp_path / "uvms-adaptive").glob("*.png"))
    assert figures == ["fig3_19_control.png", "fig3_20_vehicle_errors.png", "fig3_21_ee_errors.png"]
    summary = json.loads((tmp_path / "uvms-adaptive" / "summary.json").read_text())
    table = summary["table"]
    ratio = table["ratio with / without"]
    assert np.isfinite(ratio) and ratio > 0.0
    assert table["peak vehicle orientation error, with arm knowledge"] > 0.0
    runs = summary["runs"]
    assert (
        runs["with arm knowledge"]["parameters"] == 9 + 6 * 7
        and runs["without arm knowledge"]["parameters"] == 9
    )
    assert all(run["backend"] == "vm" for run in runs.values())
    assert "6.0% of the dry weight" in summary["scene"]
