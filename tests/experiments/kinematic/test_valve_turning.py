"""The §4.4.6 valve-turning experiment on a short timeline."""

import json

import numpy as np

from experiments.kinematic.valve_turning import VALVE_TOLERANCE_DEG
from taskqp.tools import cli


def test_valve_turning_short_run(tmp_path):
    """A 12.8 s timeline: run (1) turns the valve by the requested angle, the filter absorbs run (2)'s contacts."""
    cases = "known,misestimated,misestimated_no_admittance"
    argv = ["run", "valve-turning", "--out", str(tmp_path), "--time-scale", "0.2", "--cases", cases]
    assert cli.main(argv) == 0
    out = tmp_path / "valve-turning"
    summary = json.loads((out / "summary.json").read_text())
    known = summary["runs"]["known"]
    # (1) the valve turns by the requested 90 degrees and back, within the stated tolerance
    assert abs(known["valve"]["reached_minus_requested_deg"]) <= VALVE_TOLERANCE_DEG
    assert abs(known["valve"]["final_angle_deg"]) <= VALVE_TOLERANCE_DEG
    assert summary["known_valve_within_tolerance"] is True
    assert known["wrench"]["max_panel_penetration_m"] == 0.0  # no unexpected collision
    # rotating: the commanded rotation about the valve axis goes through, the other axes yield
    deviation = summary["runs"]["misestimated"]["rotating_phase_desired_minus_requested"]
    assert (
        deviation["rotation_after_turn_rad"][2] < 1e-3 < deviation["rotation_rad"][2]
    )  # grasp offset returned
    assert (
        max(deviation["position_after_turn_m"]) > 5e-3
        and max(deviation["rotation_after_turn_rad"][:2]) > 1e-3
    )
    # (2) unexpected contact: the filter keeps the peak force far below the run without it
    assert summary["runs"]["misestimated"]["wrench"]["peak_force_N"] > 5.0
    assert summary["misestimated_peak_force_ratio_without_over_with_admittance"] > 3.0
    enabled = known["margins"]["manipulability_enabled_fraction_per_phase"]
    assert enabled == {"approach": 1.0, "grasp": 0.0, "rotating": 0.0, "release": 1.0}  # off while turning
    for run in summary["runs"].values():
        assert run["margins"]["min_joint_margin_to_physical_rad"] > 0.0
        assert run["margins"]["walls"]["foam_wall"]["min_to_physical_m"] > 0.0
    assert np.isfinite(summary["runs"]["misestimated"]["valve"]["turned_deg"])
    assert len(list(out.glob("*.png"))) == 2 * 5 + 1
