"""`taskqp run compare-solvers` on its short setting, and its scenes."""

import json

import numpy as np
import pytest

from experiments.kinematic.compare_solvers import SOLVERS
from experiments.kinematic.solver_scenes import build_hierarchy, make_robot, make_scene, start_state
from taskqp.tools import cli


def test_scenes_are_seeded_and_cover_both_robots():
    """The same (seed, index) gives the same scene; even indices are the Jaco2, odd the UVMS."""
    a, b = make_scene(3, seed=7), make_scene(3, seed=7)
    assert a == b and a.robot == "uvms" and make_scene(2, seed=7).robot == "jaco2"
    assert make_scene(3, seed=8) != a


def test_outside_start_lies_between_safety_and_physical():
    """A scene starting outside a limit has one joint past its safety but not its physical threshold."""
    scene = next(s for s in (make_scene(i, 0) for i in range(40)) if s.start_outside)
    q = np.array(scene.q0)
    past = [j for j, (lo, hi) in enumerate(scene.safety) if not lo <= q[j] <= hi]
    assert len(past) == 1
    lo, hi = scene.physical[past[0]]
    assert lo < q[past[0]] < hi
    robot = make_robot(scene.robot)
    assert (
        build_hierarchy(scene, robot).task(f"joint_limit_{past[0]}").crossed(start_state(scene, robot))
        is not None
    )


def test_compare_solvers_short_setting(tmp_path, capsys):
    """3 scenes of 2 s: summary.json with every solver, both figures, the printed table, and
    the HQP backends reaching the same final errors scene by scene."""
    assert (
        cli.main(
            [
                "run",
                "compare-solvers",
                "--out",
                str(tmp_path),
                "--scenes",
                "3",
                "--duration",
                "2",
                "--workers",
                "1",
            ]
        )
        == 0
    )
    out_dir = tmp_path / "compare-solvers"
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["scenes"] == 3 and set(summary["solvers"]) == set(SOLVERS)
    assert len(summary["per_scene"]) == 3
    table = capsys.readouterr().out
    for name in SOLVERS:
        assert f"\n{name} " in table
        stats = summary["solvers"][name]
        assert stats["runs"] == 3 and 0.0 <= stats["success_rate"] <= 1.0
    for figure in ("time_per_step.png", "violations.png"):
        assert (out_dir / figure).stat().st_size > 1000
    for scene in summary["per_scene"]:
        errors = [
            m["final_position_error_m"]
            for n, m in scene["runs"].items()
            if n.startswith("hqp-") and "failed" not in m
        ]
        assert len(errors) == 5 and max(errors) - min(errors) < 1e-3, errors


def test_compare_solvers_on_a_shipped_urdf_arm_with_chosen_solvers(tmp_path):
    """--robot oberon7 --solvers stpik-fast,mink,pink: 2 scenes (fixed base and on the vehicle)
    of the URDF underwater arm, only those three solvers, none failing to run."""
    args = ["run", "compare-solvers", "--out", str(tmp_path), "--scenes", "2", "--duration", "0.5"]
    args += ["--workers", "1", "--robot", "oberon7", "--solvers", "stpik-fast,mink,pink"]
    assert cli.main(args) == 0
    summary = json.loads((tmp_path / "compare-solvers" / "summary.json").read_text())
    assert summary["robot"] == "oberon7" and list(summary["solvers"]) == ["stpik-fast", "mink", "pink"]
    assert [s["robot"] for s in summary["per_scene"]] == ["jaco2", "uvms"]
    assert all(s["arm"] == "oberon7" for s in summary["per_scene"])
    assert cli.main(args[:-1] + ["stpik-fast,nope"]) == 2  # unknown solver: a clear error


def test_compare_solvers_tracking_protocol_statistics(tmp_path):
    """--protocols reach,tracking: both summaries with Wilson intervals, violation rates,
    convergence checkpoints and the paired comparison; the tracking reference starts at the
    end-effector's start pose and ends at the target."""
    args = ["run", "compare-solvers", "--out", str(tmp_path), "--scenes", "2", "--duration", "1.0"]
    args += ["--workers", "1", "--solvers", "stpik-fast,hqp-proxqp", "--protocols", "reach,tracking"]
    assert cli.main(args) == 0
    summary = json.loads((tmp_path / "compare-solvers" / "summary.json").read_text())
    assert summary["protocols"] == ["reach", "tracking"]
    for result in (summary, summary["tracking"]):
        for stats in result["solvers"].values():
            low, high = stats["reachable"]["ci95"]
            assert 0.0 <= low <= high <= 1.0 and stats["reachable"]["n"] <= 2
            assert set(stats["violations"]) == {"past_safety", "deepened_past_safety", "past_physical"}
            assert len(stats["convergence"]["successes_at"]) == 4
            chattering = stats["chattering"]
            assert chattering["reachable"]["n"] + chattering["unreachable"]["n"] == stats["runs"]
            assert 0 <= chattering["reachable"]["count"] <= chattering["reachable"]["n"]
        for scene in result["per_scene"]:
            assert all(0.0 <= m["chatter_index"] <= 2.0 + 1e-9 for m in scene["runs"].values())
        paired = result["paired"]
        assert paired["a"] == "stpik-fast" and paired["b"] == "hqp-proxqp"
        counts = paired["restarts"]["counts"]  # every discordant scene restarted and classified
        assert set(counts) == {"only stpik-fast", "only hqp-proxqp"}
        assert sum(sum(c.values()) for c in counts.values()) == paired["only_a"] + paired["only_b"]
    for stats in summary["tracking"]["solvers"].values():
        assert stats["tracking_position_rms_m"]["median"] >= 0.0
    assert cli.main(args[:-1] + ["reach,nope"]) == 2


def test_tracking_reference_runs_from_the_start_pose_to_the_target():
    from experiments.kinematic.solver_scenes import make_robot, make_scene, start_state, tracking_reference
    from robots.rotations import quaternion_to_rotation

    scene = make_scene(1, 0)
    robot = make_robot(scene.robot, scene.arm)
    reference = tracking_reference(scene, robot, 2.0)
    p0, R0 = robot.frame_pose(start_state(scene, robot))
    start, rate0 = reference(0.0)
    end, rate_end = reference(2.5)
    np.testing.assert_allclose(start[:3], p0, atol=1e-12)
    np.testing.assert_allclose(quaternion_to_rotation(start[3:]), R0, atol=1e-12)
    np.testing.assert_allclose(end[:3], scene.target_position, atol=1e-12)
    np.testing.assert_allclose(
        quaternion_to_rotation(end[3:]), quaternion_to_rotation(np.array(scene.target_quaternion)), atol=1e-9
    )
    np.testing.assert_allclose(np.r_[rate0, rate_end], 0.0, atol=1e-12)
    h = 1e-6  # the angular rate is the derivative of the slerp (finite differences)
    Ra, Rb = (quaternion_to_rotation(reference(t)[0][3:]) for t in (1.0 - h, 1.0 + h))
    import pinocchio as pin

    omega = pin.log3(Rb @ Ra.T) / (2 * h)
    np.testing.assert_allclose(reference(1.0)[1][3:], omega, atol=1e-6)


def test_physical_depth_counts_from_the_start():
    """A task starting 4 mm inside an obstacle that its solver pulls out is past physical but
    not deeper than at the start; one going from 4 to 5 mm is 1 mm deeper; one pulled out that
    goes in again counts from the shallowest depth it had (0)."""
    from types import SimpleNamespace

    from experiments.kinematic.compare_solvers import _depths

    thresholds = {"distance": {"lower_physical": 0.0, "lower_safety": 0.05}}

    def depths(values):
        return _depths(SimpleNamespace(thresholds=thresholds, values={"distance": np.array(values)[:, None]}))

    pulled_out = depths([-0.004, -0.003, 0.02])
    assert pulled_out["physical"] == 0.003 and pulled_out["physical_growth"] == 0.0
    assert pulled_out["safety_growth"] == 0.0
    pushed_in = depths([-0.004, -0.005, -0.002])
    assert pushed_in["physical_growth"] == np.float64(0.005) - 0.004
    assert depths([0.01, -0.002])["physical_growth"] == 0.002
    # out of the obstacle, then in again less deep than at the start: a re-entry of 3 mm
    reentered = depths([-0.004, 0.02, 0.03, -0.003])
    assert reentered["physical_growth"] == 0.003
    assert reentered["safety_growth"] == pytest.approx(0.053 - 0.02)  # 2 cm past safety at its shallowest


def test_seeds_are_parsed_as_lists_and_ranges():
    from experiments.kinematic.compare_solvers import parse_seeds
    from taskqp import TaskqpError

    assert parse_seeds("", 7) == (7,)
    assert parse_seeds("4,5", 0) == (4, 5) and parse_seeds("2-5", 0) == (2, 3, 4, 5)
    assert parse_seeds(" 9, 2-3 ", 0) == (9, 2, 3)
    for bad in ("4,4", "5-2", "x", "-1", "1-2-3", "2-3,3"):
        with pytest.raises(TaskqpError, match="--seeds"):
            parse_seeds(bad, 0)


def test_compare_solvers_pools_seeds(tmp_path):
    """--seeds 0,1: one scene of each seed in one table (the reachable count and the paired
    comparison over both), every scene tagged with its seed, the runs those of --seed alone."""
    base = ["run", "compare-solvers", "--scenes", "1", "--duration", "0.3", "--workers", "1"]
    base += ["--solvers", "stpik-fast,hqp-proxqp"]
    assert cli.main(base + ["--out", str(tmp_path / "pooled"), "--seeds", "0,1"]) == 0
    assert cli.main(base + ["--out", str(tmp_path / "alone"), "--seed", "1", "--no-restarts"]) == 0
    pooled = json.loads((tmp_path / "pooled" / "compare-solvers" / "summary.json").read_text())
    alone = json.loads((tmp_path / "alone" / "compare-solvers" / "summary.json").read_text())
    assert pooled["seeds"] == [0, 1] and not pooled["held_out"]
    assert [(s["seed"], s["index"]) for s in pooled["per_scene"]] == [(0, 0), (1, 0)]
    reachable = sum(s["reachable"] for s in pooled["per_scene"])
    assert pooled["solvers"]["stpik-fast"]["reachable"]["n"] == reachable
    assert pooled["paired"]["scenes"] == reachable
    assert "restarts" in pooled["paired"] and "restarts" not in alone["paired"]
    for name in ("stpik-fast", "hqp-proxqp"):
        a, b = pooled["per_scene"][1]["runs"][name], alone["per_scene"][0]["runs"][name]
        assert a["final_position_error_m"] == b["final_position_error_m"]
