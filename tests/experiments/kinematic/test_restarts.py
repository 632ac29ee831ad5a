"""The restart classification of compare-solvers' discordant scenes (experiments.kinematic.restarts)."""

import dataclasses

import pytest

from experiments.kinematic.compare_solvers import (
    SUCCESS_POSITION_TOL,
    TRACKING_MOVE_FRACTION,
    SceneJob,
    restart_discordant,
    run_scene,
)
from experiments.kinematic.restarts import CLASSES, classify, discordant_jobs, tally

PAIR = ("stpik-fast", "hqp-proxqp")


def test_classify_covers_the_three_outcomes():
    assert classify(True, True) == classify(True, False) == "slow"
    assert classify(False, True) == "solver-specific"
    assert classify(False, False) == "shared minimum"


def _result(index, reachable, a, b, protocol="reach"):
    runs = {PAIR[0]: {"success": a, "final_position_error_m": 0.0 if a else 0.1}}
    runs[PAIR[1]] = {"success": b, "final_position_error_m": 0.0 if b else 0.2}
    return {"scene": {"index": index, "seed": 3, "reachable": reachable, "protocol": protocol}, "runs": runs}


def test_discordant_jobs_take_reachable_scenes_where_one_solver_won():
    results = [
        _result(0, True, True, False),
        _result(1, True, True, True),
        _result(2, False, True, False),  # unreachable: not counted
        _result(3, True, False, True, "tracking"),
        _result(4, True, False, False),
    ]
    jobs = discordant_jobs(results, PAIR, 5.0, 0.01, "jaco2_dh", TRACKING_MOVE_FRACTION)
    assert [(j.index, j.winner, j.loser, j.logged_error_m, j.protocol) for j in jobs] == [
        (0, PAIR[0], PAIR[1], 0.2, "reach"),
        (3, PAIR[1], PAIR[0], 0.1, "tracking"),
    ]
    counts = tally(
        [{"winner": PAIR[0], "class": "shared minimum"}, {"winner": PAIR[1], "class": "slow"}], PAIR
    )
    assert counts[f"only {PAIR[0]}"] == {**dict.fromkeys(CLASSES, 0), "shared minimum": 1}
    assert counts[f"only {PAIR[1]}"] == {**dict.fromkeys(CLASSES, 0), "slow": 1}


@pytest.mark.parametrize(
    ("index", "protocol", "expected"),
    [
        (96, "reach", "solver-specific"),  # STPIK's damping at an elbow singularity; HQP escapes
        (96, "tracking", "slow"),  # the same region, STPIK converging
        (48, "reach", "shared minimum"),  # joints at their limits: HQP stuck there too
    ],
)
def test_restarts_classify_seed_6_scenes(index, protocol, expected):
    """Seed 6 scenes (10 s, where HQP reached the target and STPIK did not) classified by
    restarting both from STPIK's final state, as the campaign does."""
    result = run_scene(SceneJob(index, 6, 10.0, 0.01, PAIR, protocol=protocol))
    (job,) = discordant_jobs([result], PAIR, 10.0, 0.01, "jaco2_dh", TRACKING_MOVE_FRACTION)
    assert (job.winner, job.loser) == (PAIR[1], PAIR[0])
    restart = restart_discordant(job)
    assert restart["class"] == expected
    assert restart["loser_error_m"] == pytest.approx(job.logged_error_m, abs=1e-9)
    continued, winner = restart["loser_continued_error_m"], restart["winner_from_loser_error_m"]
    assert (continued <= SUCCESS_POSITION_TOL) == (expected == "slow")
    assert (winner <= SUCCESS_POSITION_TOL) == (expected != "shared minimum")
    if expected == "shared minimum":  # neither moves: the same minimum to within a millimetre
        assert abs(continued - job.logged_error_m) < 1e-3 and abs(winner - job.logged_error_m) < 1e-3


def test_a_run_that_does_not_reproduce_is_flagged():
    result = run_scene(SceneJob(96, 6, 10.0, 0.01, PAIR))
    (job,) = discordant_jobs([result], PAIR, 10.0, 0.01, "jaco2_dh", TRACKING_MOVE_FRACTION)
    restart = restart_discordant(dataclasses.replace(job, logged_error_m=job.logged_error_m + 0.01))
    assert restart["class"] == "not reproduced" and "winner_from_loser_error_m" not in restart
