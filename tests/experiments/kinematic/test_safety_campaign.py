"""The safety campaign: its verdicts detect what they name, and a short run counts every solver."""

import json

import numpy as np

from experiments.kinematic import safety_campaign as campaign
from taskqp.simulation import SimulationLog
from taskqp.tools import cli


def _log(values: np.ndarray, zeta: np.ndarray) -> SimulationLog:
    steps = len(values)
    return SimulationLog(
        t=np.arange(steps) * 0.01,
        zeta=zeta,
        position=np.zeros((steps, 3)),
        quaternion=np.tile([1.0, 0, 0, 0], (steps, 1)),
        q=np.zeros((steps, 1)),
        solve_time=np.zeros(steps),
        branches=np.zeros(steps, dtype=int),
        scale=np.ones(steps),
        values={"limit": values[:, None]},
        thresholds={"limit": {"upper_safety": 1.0, "upper_physical": 1.2}},
    )


def test_judge_detects_crossings_deepening_nan_and_velocity():
    """A value going past its physical threshold, deeper past safety, a NaN and an over-limit
    command are each reported; a start already past safety that recedes is not a deepening."""
    limits = np.array([1.0])
    crossing = campaign.judge(_log(np.array([0.9, 1.1, 1.3]), np.array([[0.5], [2.0], [np.nan]])), limits)
    assert crossing["physical_crossing"] and crossing["safety_deepened"] and crossing["nan"]
    assert crossing["velocity_violation_steps"] == 1
    receding = campaign.judge(_log(np.array([1.1, 1.05, 1.0]), np.array([[0.5], [0.5], [0.5]])), limits)
    assert not any(receding[k] for k in ("physical_crossing", "safety_deepened", "nan"))
    assert receding["velocity_violation_steps"] == 0


def test_scenes_cover_both_robots_walls_rpy_limits_and_outside_starts():
    """Forty scenes include the fixed and the floating robot, walls, roll/pitch limits,
    starts outside the safety set, unreachable targets and several hierarchy shapes."""
    described = [campaign.build_safety_hierarchy(i, 0) for i in range(40)]
    scenes = [d for *_, d in described]
    assert {s["robot"] for s in scenes} == {"jaco2", "uvms"}
    assert any(s["walls"] for s in scenes) and any(s["start_outside"] for s in scenes)
    assert any(not s["reachable"] for s in scenes) and len({s["levels"] for s in scenes}) >= 3
    names = {t.name for _, _, h, _ in described for t in h.tasks()}
    assert {"vehicle_roll_limit", "vehicle_pitch_limit", "wall0"} <= names


def test_a_short_campaign_counts_every_solver(tmp_path):
    """`taskqp run safety-campaign` on 4 short scenes: every solver ran every scene, the counts
    are within the runs, and the journal of the scenes is published with the summary."""
    assert (
        cli.main(
            [
                "run",
                "safety-campaign",
                "--out",
                str(tmp_path),
                "--scenes",
                "4",
                "--duration",
                "0.05",
                "--workers",
                "1",
            ]
        )
        == 0
    )
    summary = json.loads((tmp_path / "safety-campaign" / "summary.json").read_text())
    assert set(summary["solvers"]) == set(campaign.SOLVERS) and summary["failed_scenes"]["count"] == 0
    for counts in summary["solvers"].values():
        assert counts["runs"] == 4
        assert all(0 <= counts[key] <= 4 for key in campaign.COUNTS)
    assert any(name.endswith(".jsonl") for name in summary["files"])


def test_stpik_in_simulate_checks_each_step_over_the_loop_period():
    """Scene 34 of the 10,000-scene campaign (seed 0): the thesis' uniform scaling without the
    one-step check deepens a task past its safety threshold (2.3e-5 in that run); STPIK built
    without a dt takes the loop's from simulate and keeps every task no deeper than at the start."""
    from taskqp import STPIK, simulate

    def run(**options):
        robot, start, hierarchy, _ = campaign.build_safety_hierarchy(34, 0)
        limits = np.concatenate(([np.inf] * (robot.nv - robot.n_joints), robot.arm.velocity_limits))
        solver = STPIK(hierarchy, saturation="scale", velocity_limits=limits, **options)
        log = simulate(solver, start, 0.5, dt=0.01)
        return solver, campaign.judge(log, limits)

    _, verdict = run(safety_check=False)
    assert verdict["safety_deepened"] and verdict["safety_depth_growth"] > 1e-5
    checked, verdict = run()
    assert checked.dt == 0.01
    assert not verdict["safety_deepened"] and not verdict["physical_crossing"]
