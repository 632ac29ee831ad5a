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


def test_uvms_adaptive_variant_options(tmp_path):
    """No learning phase, links frozen at zero, no manipulability task: the law "with arm knowledge" whose
    link parameters cannot move is the vehicle-only law, so both runs give the same peak error."""
    args = ["run", "uvms-adaptive", "--out", str(tmp_path), "--time-scale", "0.02", "--backend", "vm"]
    args += ["--learning-s", "0", "--link-rate", "1e-12", "--manipulability-gain", "0", "--move-s", "10"]
    assert cli.main(args) == 0
    summary = json.loads((tmp_path / "uvms-adaptive" / "summary.json").read_text())
    assert summary["durations_s"] == {"learning": 0.0, "move": 0.2, "hold": 0.2}
    assert summary["manipulability_gain"] == 0.0
    table = summary["table"]
    with_arm = table["peak vehicle orientation error, with arm knowledge"]
    without = table["peak vehicle orientation error, without arm knowledge"]
    assert without > 0.0
    assert abs(with_arm - without) <= 1e-9 * without
    # links started at the model's values (and frozen there) do change the result
    assert table["peak vehicle orientation error, with arm knowledge, links from the model"] != without
