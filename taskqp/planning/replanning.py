"""Re-planning in the background, the logic of thesis Algorithm 2 (§5.1.4): one perception
message in, one reply out (re-plan from t_B = t_A + Delta_T on a violation or a deviation,
else try to optimise), with no process or clock of its own (docs/planning.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from taskqp.planning.global_planner import GlobalPlanner
from taskqp.planning.scene import Scene
from taskqp.planning.trajectory import Trajectory


@dataclass(frozen=True)
class Observation:
    """What the local loop sends at t_A: the perceived scene, the id of the trajectory it
    runs, the Delta_T budget [s] the reply may take, the robot's actual joint positions and
    end-effector position, and whether the goal is reached."""

    request: int
    t: float
    delta_t: float
    scene: Scene
    trajectory: int
    q: np.ndarray
    ee: np.ndarray
    goal_reached: bool = False


@dataclass(frozen=True)
class Violation:
    """A predicted violation: at planned time ``time`` [s] the watched ``point`` comes within
    ``clearance`` [m] of ``obstacle``, below what the constraint allows. A deviation from the
    plan is reported as the end-effector's violation of "r(t)" with minus the deviation."""

    time: float
    point: str
    obstacle: str
    clearance: float


@dataclass
class Reply:
    """The planner's answer: ``kind`` is "replan" or "optimised" (with a trajectory starting at
    ``switch_time`` = t_B), "keep" (the current trajectory stands), "failed" (a violation and no
    feasible re-plan; ``report`` says why), "idle" (goal reached) or "error"."""

    request: int
    t_request: float
    kind: str
    switch_time: float
    trajectory: Trajectory | None = None
    planning_time_s: float = 0.0
    violation: Violation | None = None
    attempts: int = 0
    ik_failures: int = 0
    report: str = ""
    stage_times: dict = field(default_factory=dict)


@dataclass(frozen=True)
class ReplanConfig:
    """``optimise``: try a better plan when nothing is violated; ``min_improvement`` [s]: how
    much sooner an optimised plan must arrive; ``replan_margin`` [m] added to what the IK-check
    accepts (safety threshold less its tolerance) when checking the planned motion against a
    new perception; ``deviation`` [m]: an end-effector this far from r(t_A) (the local planner
    had to leave the plan, e.g. for an obstacle that moved) is re-planned from where it is;
    ``seed``: first OMPL seed of the re-plans."""

    optimise: bool = True
    min_improvement: float = 0.3
    replan_margin: float = 0.0
    deviation: float = 0.05
    seed: int = 1000


def find_violation(
    trajectory: Trajectory, scene: Scene, t_from: float, minimum: dict[str, float]
) -> Violation | None:
    """The first predicted violation of the planned motion against a perceived scene.

    Args:
        trajectory: the current r(t), with its planned watched points (IK-check).
        scene: the perceived scene.
        t_from: check from this planned time on [s].
        minimum: per watched point, the clearance [m] it must keep from every obstacle.

    Returns:
        The first :class:`Violation` at a planned time >= ``t_from``, or None.
    """
    plan_t, plan_points = trajectory.plan_t, trajectory.plan_points
    if plan_t is None or plan_points is None or not scene.obstacles:
        return None
    rows = np.flatnonzero(plan_t >= t_from)
    for name, limit in minimum.items():
        k = trajectory.point_names.index(name)
        clearance = scene.obstacle_clearances(plan_points[rows, k])
        bad = np.argwhere(clearance < limit)
        if bad.size:
            i, j = bad[0]
            return Violation(float(plan_t[rows[i]]), name, scene.obstacles[j].name, float(clearance[i, j]))
    return None


@dataclass
class DeltaTEstimator:
    """Delta_T [s]: "a plan needs, in average, Delta_T s" from "a statistical survey" (§5.1.4):
    ``factor`` times the ``quantile`` (default the median) of the measured planning times,
    rounded up to ``grid`` and never below ``floor`` (so that it changes, and makes a simulated
    run differ, only when planning gets slow)."""

    floor: float = 0.3
    factor: float = 2.0
    quantile: float = 0.5
    grid: float = 0.05
    samples: list[float] = field(default_factory=list)

    def add(self, planning_time_s: float) -> None:
        """Record a measured planning time.

        Args:
            planning_time_s: the time a plan took [s].
        """
        self.samples.append(float(planning_time_s))

    @property
    def value(self) -> float:
        if not self.samples:
            return self.floor
        estimate = self.factor * float(np.quantile(self.samples, self.quantile))
        return max(self.floor, math.ceil(estimate / self.grid - 1e-9) * self.grid)


class Replanner:
    """Algorithm 2's loop body: ``handle(observation) -> Reply``; owns the current trajectory
    (the last one it handed over) and numbers the new ones."""

    def __init__(
        self, planner: GlobalPlanner, goal, initial: Trajectory, config: ReplanConfig | None = None
    ) -> None:
        self.planner = planner
        self.goal = np.asarray(goal, dtype=float)
        self.current = initial
        self.config = config or ReplanConfig()
        self._next_ident = initial.ident + 1
        self._seed = self.config.seed
        suite = planner.suite
        points = suite.obstacle_points or ("ee",)
        accepted = suite.obstacle_limits.safety - planner.config.ik_check.violation_tolerance
        self.minimum = {p: accepted + self.config.replan_margin for p in points}

    def handle(self, obs: Observation) -> Reply:
        """Algorithm 2, one pass: check the current r(t) against the perception (and the robot against
        r(t)); re-plan from the planned state at t_B on a violation, from the actual state on a
        deviation, else try to optimise.

        Args:
            obs: the perception message sent at t_A.

        Returns:
            The :class:`Reply` (its ``kind`` says what was decided).
        """
        current = self.current
        t_B = obs.t + obs.delta_t
        if obs.goal_reached:
            return Reply(obs.request, obs.t, "idle", t_B)
        violation = find_violation(current, obs.scene, obs.t, self.minimum)
        deviation = float(np.linalg.norm(np.asarray(obs.ee) - current(obs.t)[0]))
        if deviation > self.config.deviation:  # SystemState_check: the robot left r(t)
            q_start, start_position, initial_speed = obs.q, obs.ee, 0.0
            kind = "replan"
            violation = violation or Violation(obs.t, "ee", "r(t)", -deviation)
        elif violation is None and not self.config.optimise:
            return Reply(obs.request, obs.t, "keep", t_B)
        elif t_B >= current.end_time:
            kind = "failed" if violation else "keep"
            return Reply(
                obs.request,
                obs.t,
                kind,
                t_B,
                violation=violation,
                report="the trajectory ends before t_B: nothing left to re-plan",
            )
        else:
            p_B, v_B = current(t_B)
            q_start, start_position, initial_speed = current.planned_q(t_B), p_B, float(np.linalg.norm(v_B))
            kind = "replan" if violation else "optimised"
        self._seed += self.planner.config.max_attempts
        result = self.planner.plan(
            q_start,
            self.goal,
            obs.scene,
            t0=t_B,
            start_position=start_position,
            initial_speed=initial_speed,
            seed=self._seed,
            kind=kind,
        )

        def reply(kind: str, trajectory: Trajectory | None = None, report: str = "") -> Reply:
            return Reply(
                obs.request,
                obs.t,
                kind,
                t_B,
                trajectory,
                planning_time_s=result.planning_time_s,
                violation=violation,
                attempts=len(result.attempts),
                ik_failures=result.ik_failures,
                report=report,
                stage_times=result.stage_times,
            )

        trajectory = result.trajectory if result.ok else None
        if trajectory is None:
            return reply("failed", report=result.report) if violation is not None else reply("keep")
        if violation is None and trajectory.end_time > current.end_time - self.config.min_improvement:
            return reply("keep")
        trajectory.ident = self._next_ident
        self._next_ident += 1
        self.current = trajectory
        return reply(trajectory.kind, trajectory)
