"""The §4.3.3 scripted pilot on a short setting."""

import json

from taskqp.tools import cli


def test_assistive_survey_short_run(tmp_path):
    """The first 32 s (rotations into the roll/pitch limits, then attitude on) write the figures
    and a summary in which the limits held and the attitude task had been enabled."""
    assert cli.main(["run", "assistive-survey", "--out", str(tmp_path), "--duration", "32"]) == 0
    out = tmp_path / "assistive-survey"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["limits"]["respected"]
    assert summary["limits"]["max_abs_roll_deg"] > 40.0  # the pilot did push into the limit
    assert summary["time_active_s"]["roll_limit"] > 1.0 and summary["time_active_s"]["pitch_limit"] > 1.0
    assert summary["time_enabled_s"]["attitude"] > 1.0
    assert len(list(out.glob("*.png"))) == 4
