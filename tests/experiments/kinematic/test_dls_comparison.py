"""The DLS protocol (trapezoidal line, CLIK loop), the metrics, and `taskqp run dls-comparison`."""

import json

import numpy as np
import pytest

import robots
from experiments.kinematic.dls_comparison import STRATEGIES, THESIS_TABLE_4_1, differences
from experiments.kinematic.dls_metrics import CHATTER_ACCELERATION, excess_error, reversals
from experiments.kinematic.dls_protocol import TrapezoidalLine, run_clik
from taskqp import TaskqpError
from taskqp.solvers.damping.strategies import make_damping
from taskqp.tools import cli


def test_trapezoidal_line_goes_from_start_to_goal_at_rest():
    """x_d starts and ends at rest on the endpoints, and xdot_d is the derivative of x_d."""
    line = TrapezoidalLine([0.0, 0.0, 0.0], [1.0, 2.0, 2.0], duration=10.0)
    np.testing.assert_allclose(line(0.0)[0], 0.0)
    np.testing.assert_allclose(line(10.0)[0], [1.0, 2.0, 2.0])
    assert not line(0.0)[1].any() and not line(10.0)[1].any()
    for t in np.linspace(0.1, 9.9, 37):
        numeric = (line(t + 1e-6)[0] - line(t - 1e-6)[0]) / 2e-6
        np.testing.assert_allclose(line(t)[1], numeric, atol=1e-6)
    assert line(5.0)[1] == pytest.approx(np.array([1.0, 2.0, 2.0]) / 8.0)  # cruise: 3 m over 0.8 Tf


def test_trapezoidal_line_rejects_a_bad_blend():
    """A blend beyond half the duration raises naming the parameter."""
    with pytest.raises(TaskqpError, match="blend_fraction"):
        TrapezoidalLine([0, 0, 0], [1, 0, 0], 1.0, blend_fraction=0.7)


def test_clik_tracks_a_reachable_line(jaco2):
    """The undamped CLIK keeps the end effector within a millimetre of a short reachable line."""
    q0 = np.array([0.0, 0.5, 0.0, 1.5, 0.0, 0.5, 0.0])
    x0 = jaco2.frame_pose(jaco2.state(q=q0))[0]
    log = run_clik(
        jaco2,
        q0,
        TrapezoidalLine(x0, x0 + [0.05, -0.05, 0.05], 2.0),
        make_damping("none"),
        dt=0.01,
        duration=2.0,
    )
    assert log.qdot.shape == (200, 7) and log.error_norm.max() < 1e-3


def test_reversals_count_chattering_only():
    """An alternating joint velocity counts a reversal per sample; a smooth ramp counts none."""
    dt = 0.01
    t = np.arange(100) * dt
    smooth = np.column_stack((np.sin(t), t))
    chatter = smooth.copy()
    chatter[:, 0] += 0.1 * (-1.0) ** np.arange(100)
    assert reversals(smooth, dt) == 0
    assert reversals(chatter, dt) == 98
    assert 0.1 * 2 / dt > CHATTER_ACCELERATION


def test_excess_error_ignores_the_unreachable_part():
    """Outside the reachable ball the excess error is the error less the distance to the ball."""

    class Log:
        x_d = np.array([[2.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
        x = np.array([[0.8, 0.0, 0.0], [0.4, 0.0, 0.0]])
        error_norm = np.linalg.norm(x_d - x, axis=1)

    np.testing.assert_allclose(excess_error(Log, np.zeros(3), 0.9), [0.1, 0.1])


def test_differences_skip_cells_the_thesis_did_not_evaluate():
    """Only cells with a thesis value are compared; '-' cells never count as disagreements."""
    row = {"algorithm": "Maciejewski", "case": 1, "I": "No", "II": "No", "III": "Yes", "IV": "Yes"}
    assert differences([row]) == [
        {"algorithm": "Maciejewski", "case": 1, "metric": "III", "measured": "Yes", "thesis": "No"}
    ]


def test_dls_comparison_short_run_writes_the_tables_and_figures(tmp_path):
    """A short run writes summary.json: measured and thesis tables, differing cells, a figure per strategy and case."""
    argv = [
        "run",
        "dls-comparison",
        "--out",
        str(tmp_path),
        "--duration",
        "1.0",
        "--dt",
        "0.05",
        "--strategies",
        "baerlocher,per-joint",
    ]
    assert cli.main(argv) == 0
    out = tmp_path / "dls-comparison"
    summary = json.loads((out / "summary.json").read_text())
    assert [(row["strategy"], row["case"]) for row in summary["table"]] == [
        ("baerlocher", 1),
        ("baerlocher", 2),
        ("per-joint", 1),
        ("per-joint", 2),
    ]
    for row in summary["table"]:
        assert {row[m] for m in ("I", "II", "III", "IV")} <= {"Yes", "No"}
    assert len(summary["thesis_table_4_1"]) == 2 * len(THESIS_TABLE_4_1)
    assert all(cell["algorithm"] == "Baerlocher" for cell in summary["differences"])
    assert set(summary["metrics"]["per-joint"]) == {"case1", "case2", "iv_x_d1", "iv_x_d2"}
    assert summary["robot"]["arm"] == robots.arms.jaco2_7dof_curved().name
    for name in (
        "baerlocher-case1.png",
        "baerlocher-case2.png",
        "per-joint-case1.png",
        "per-joint-case2.png",
        "independence.png",
    ):
        assert (out / name).stat().st_size > 1000
    assert "Per-joint limits" in summary["table_text"]


def test_dls_comparison_rejects_unknown_strategies(tmp_path, capsys):
    """An unknown --strategies name exits 2 listing the choices."""
    assert cli.main(["run", "dls-comparison", "--out", str(tmp_path), "--strategies", "levenberg"]) == 2
    assert "per-joint" in capsys.readouterr().err and set(STRATEGIES) >= {"none", "per-joint"}
