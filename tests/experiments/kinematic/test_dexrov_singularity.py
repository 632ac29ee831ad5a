"""The §4.4.5 singularity experiment on a short setting."""

import json

from taskqp.tools import cli


def test_dexrov_singularity_short_run(tmp_path):
    """12 s (past the singular crossing at ~11 s): the pose runs reach it, the manipulability runs stay above w_m."""
    assert cli.main(["run", "dexrov-singularity", "--out", str(tmp_path), "--duration", "12"]) == 0
    summary = json.loads((tmp_path / "dexrov-singularity" / "summary.json").read_text())
    variants = summary["variants"]
    assert set(variants) == {
        "pose_caccavale",
        "pose_baerlocher",
        "manipulability_caccavale",
        "manipulability_baerlocher",
    }
    w_m = summary["manipulability_minimum"]
    for name, v in variants.items():
        assert v["peak_joint_rate_rad_s"] <= 1.5 + 1e-9  # within the arm's velocity limits
        if name.startswith("pose"):
            assert v["min_singular_value"] < 1e-2  # the circle takes the wrist through the singularity
            assert v["max_position_error_m"] < 0.02
        else:
            assert v["min_manipulability"] >= w_m - 1e-3
            assert v["max_position_error_m"] > variants["pose_caccavale"]["max_position_error_m"]
    assert len(list((tmp_path / "dexrov-singularity").glob("*.png"))) == 3
