"""Why one solver of a pair missed a target the other reached: restarts from where it stopped.

For a discordant scene of compare-solvers' ``--pair`` (one solver reached the target, the other
did not), the loser's run is repeated to its final state, and from there both solvers run again
for the same duration, with the reference held at its final value (``taskqp.simulate``'s
``start_time``). The scene is then:

- ``"slow"``: the loser reaches the target when it goes on (it was converging, not stuck);
- ``"solver-specific"``: the loser stays stuck but the winner reaches the target from the
  loser's state (the state is not a minimum of the problem, only of the loser's rule);
- ``"shared minimum"``: neither reaches it from there (a local minimum of the constrained
  problem that the loser's path met and the winner's path did not: path dependence, not a
  property of the loser's step).

A loser whose repeated run does not end where the campaign's did (position error differing by
more than REPRODUCTION_TOL) is ``"not reproduced"`` (the solvers here are deterministic, so
this flags a nondeterministic solver).
"""

from __future__ import annotations

from dataclasses import dataclass

from experiments.kinematic.solver_scenes import (
    DEFAULT_ARM,
    make_robot,
    make_scene,
    protocol_hierarchy,
    start_state,
)
from taskqp import make_solver, simulate

CLASSES = ("slow", "solver-specific", "shared minimum", "not reproduced")
#: The repeated loser run matches the campaign's when its final position error is this close [m].
REPRODUCTION_TOL = 1e-6


@dataclass(frozen=True)
class RestartJob:
    """One discordant scene (picklable): ``winner`` reached the target, ``loser`` did not;
    ``logged_error_m`` is the loser's final position error in the campaign."""

    index: int
    seed: int
    duration: float
    dt: float
    winner: str
    loser: str
    logged_error_m: float
    arm: str = DEFAULT_ARM
    protocol: str = "reach"
    move_fraction: float = 0.6  # the tracking protocol's (compare_solvers.TRACKING_MOVE_FRACTION)


def classify(loser_continued: bool, winner_from_loser: bool) -> str:
    """The class of a reproduced discordant scene (module docstring).

    Args:
        loser_continued: whether the loser reaches the target when it goes on.
        winner_from_loser: whether the winner reaches it from the loser's final state.

    Returns:
        "slow", "solver-specific" or "shared minimum".
    """
    if loser_continued:
        return "slow"
    return "solver-specific" if winner_from_loser else "shared minimum"


def _run(job: RestartJob, name: str, state, start_time: float, errors) -> tuple:
    scene = make_scene(job.index, job.seed, job.arm)
    robot = make_robot(scene.robot, scene.arm)
    hierarchy = protocol_hierarchy(scene, robot, job.protocol, job.move_fraction * job.duration)
    if state is None:
        state = start_state(scene, robot)
    log = simulate(
        make_solver(name, hierarchy, dt=job.dt), state, job.duration, dt=job.dt, start_time=start_time
    )
    position, angle = errors(hierarchy, robot, log.final_state, job.duration)
    return log.final_state, position, angle


def restart_scene(job: RestartJob, errors, reached) -> dict:
    """Repeat the loser's run, then continue both solvers from its final state.

    Args:
        job: the scene and the pair.
        errors: ``errors(hierarchy, robot, state, t) -> (position [m], angle [rad])``, the
            end-effector's errors at ``state`` from the reference at ``t`` [s].
        reached: ``reached(position, angle) -> bool``, the campaign's success test.

    Returns:
        {"seed", "index", "protocol", "winner", "loser", "class", "loser_error_m",
        "loser_continued_error_m", "winner_from_loser_error_m", and the angle errors [rad]}.
    """
    out = {
        "seed": job.seed,
        "index": job.index,
        "protocol": job.protocol,
        "winner": job.winner,
        "loser": job.loser,
    }
    stuck, position, angle = _run(job, job.loser, None, 0.0, errors)
    out["loser_error_m"], out["loser_angle_rad"] = position, angle
    if abs(position - job.logged_error_m) > REPRODUCTION_TOL:
        return {**out, "class": "not reproduced"}
    _, p_loser, a_loser = _run(job, job.loser, stuck, job.duration, errors)
    _, p_winner, a_winner = _run(job, job.winner, stuck, job.duration, errors)
    out.update(
        loser_continued_error_m=p_loser,
        loser_continued_angle_rad=a_loser,
        winner_from_loser_error_m=p_winner,
        winner_from_loser_angle_rad=a_winner,
    )
    return {**out, "class": classify(reached(p_loser, a_loser), reached(p_winner, a_winner))}


def discordant_jobs(
    results: list[dict], pair: tuple[str, str], duration: float, dt: float, arm: str, move_fraction: float
) -> list:
    """A :class:`RestartJob` per reachable scene where exactly one of ``pair`` succeeded.

    Args:
        results: compare-solvers' per-scene results ({"scene", "runs"}).
        pair: the two solver names.
        duration: the campaign's run length [s].
        dt: its control period [s].
        arm: its arm.
        move_fraction: the tracking protocol's moving fraction of the run.

    Returns:
        The jobs, in scene order.
    """
    a, b = pair
    jobs = []
    for r in results:
        runs, scene = r["runs"], r["scene"]
        if not scene["reachable"] or a not in runs or b not in runs:
            continue
        won = {n: bool(runs[n].get("success", False)) for n in pair}
        if won[a] == won[b] or any("failed" in runs[n] for n in pair):
            continue
        winner, loser = (a, b) if won[a] else (b, a)
        jobs.append(
            RestartJob(
                scene["index"],
                scene["seed"],
                duration,
                dt,
                winner,
                loser,
                float(runs[loser]["final_position_error_m"]),
                arm,
                scene.get("protocol", "reach"),
                move_fraction,
            )
        )
    return jobs


def tally(restarts: list[dict], pair: tuple[str, str]) -> dict:
    """Counts per class for each direction: {"only <a>": {class: n}, "only <b>": {...}}.

    Args:
        restarts: :func:`restart_scene`'s results.
        pair: the two solver names.

    Returns:
        The counts (every class present, 0 when none).
    """
    counts = {f"only {name}": dict.fromkeys(CLASSES, 0) for name in pair}
    for r in restarts:
        counts[f"only {r['winner']}"][r["class"]] += 1
    return counts
