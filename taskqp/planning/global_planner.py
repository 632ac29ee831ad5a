"""The global planner (thesis §5.1.3, Fig. 5.2): motion planner + time law + IK-check, retried
with a new seed and a keep-out sphere where the previous check failed (docs/planning.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from robots import UVMS
from robots.validation import as_vector
from taskqp.planning.cartesian import CartesianConfig, CartesianPlanner, KeepOut
from taskqp.planning.ik_check import IKCheck, IKCheckConfig
from taskqp.planning.scene import Scene
from taskqp.planning.suite import TaskSuite
from taskqp.planning.trajectory import ACCELERATION, CRUISE_SPEED, SAMPLING_TIME, Trajectory, time_parametrise


@dataclass(frozen=True)
class PlannerConfig:
    """The global planner's settings: the two steps', the time law (§5.2: 0.1 m/s cruise,
    Ts = 10 ms), the number of attempts and the keep-out radius [m] put where a check failed."""

    cartesian: CartesianConfig = field(default_factory=CartesianConfig)
    ik_check: IKCheckConfig = field(default_factory=IKCheckConfig)
    cruise_speed: float = CRUISE_SPEED
    acceleration: float = ACCELERATION
    sampling_time: float = SAMPLING_TIME
    max_attempts: int = 6
    keep_out_radius: float = 0.04


@dataclass
class Attempt:
    """One motion-planner + IK-check attempt: what failed (if anything) and the stage times [s]."""

    seed: int
    path_status: str
    ik_reason: str | None = None
    times: dict = field(default_factory=dict)
    keep_out: KeepOut | None = None

    @property
    def ok(self) -> bool:
        return self.path_status == "ok" and self.ik_reason == "ok"


@dataclass
class PlanResult:
    """``trajectory`` (None on failure), the attempts, the total planning time [s] (motion
    planning + smoothing + time law + IK-checks) and a one-paragraph failure ``report``."""

    ok: bool
    trajectory: Trajectory | None
    attempts: list[Attempt]
    planning_time_s: float
    report: str = ""

    @property
    def stage_times(self) -> dict[str, float]:
        """Time [s] spent in each stage, summed over the attempts."""
        total: dict[str, float] = {}
        for attempt in self.attempts:
            for stage, seconds in attempt.times.items():
                total[stage] = total.get(stage, 0.0) + seconds
        return total

    @property
    def ik_failures(self) -> int:
        return sum(1 for a in self.attempts if a.path_status == "ok" and a.ik_reason != "ok")


class GlobalPlanner:
    """``GlobalPlanner(robot, suite, config).plan(q_start, goal, scene)`` -> :class:`PlanResult`."""

    def __init__(self, robot: UVMS, suite: TaskSuite, config: PlannerConfig | None = None) -> None:
        self.robot = robot
        self.suite = suite
        self.config = config or PlannerConfig()
        self.motion_planner = CartesianPlanner(self.config.cartesian)
        self.ik_check = IKCheck(robot, suite, self.config.ik_check)

    def plan(
        self,
        q_start,
        goal,
        scene: Scene,
        *,
        t0: float = 0.0,
        start_position=None,
        initial_speed: float = 0.0,
        seed: int = 1,
        kind: str = "initial",
    ) -> PlanResult:
        """Plan r(t) to an end-effector position, retrying with new seeds (module doc).

        Args:
            q_start: start joint positions (n,) [rad].
            goal: goal end-effector position (3,) [m].
            scene: the perceived scene.
            t0: start time of r(t) [s].
            start_position: the end-effector's start (3,) [m] (default: forward kinematics of
                ``q_start``).
            initial_speed: speed at t0 [m/s] (a re-plan from the planned state at t_B).
            seed: the first attempt's OMPL seed.
            kind: the trajectory's label ("initial", "replan", "optimised").

        Returns:
            The :class:`PlanResult`: ``ok``, the checked trajectory, every attempt and its stage times
            [s], and a failure report.
        """
        cfg = self.config
        begin = time.perf_counter()
        q_start = as_vector(q_start, self.robot.n_joints, "q_start")
        goal = as_vector(goal, 3, "goal")
        start = (
            self.robot.frame_pose(self.robot.state(q=q_start))[0].copy()
            if start_position is None
            else as_vector(start_position, 3, "start_position")
        )
        attempts: list[Attempt] = []
        keep_out: list[KeepOut] = []
        for k in range(cfg.max_attempts):
            attempt = Attempt(seed=seed + k, path_status="")
            attempts.append(attempt)
            path = self.motion_planner.plan(start, goal, scene, seed=attempt.seed, keep_out=tuple(keep_out))
            attempt.path_status = path.status
            attempt.times.update(path.times)
            if not path.ok:
                if keep_out:  # the keep-out spheres may have closed every way: drop the oldest
                    keep_out.pop(0)
                continue
            stage = time.perf_counter()
            trajectory = time_parametrise(
                path.smoothed,
                cruise_speed=cfg.cruise_speed,
                acceleration=cfg.acceleration,
                dt=cfg.sampling_time,
                t0=t0,
                initial_speed=initial_speed,
            )
            attempt.times["time_law_s"] = time.perf_counter() - stage
            check = self.ik_check.run(trajectory, scene, q_start)
            attempt.times["ik_check_s"] = check.time_s
            attempt.ik_reason = check.reason
            if check.ok:
                trajectory.kind = kind
                trajectory.plan_t, trajectory.plan_q, trajectory.plan_points = (
                    check.plan_t,
                    check.plan_q,
                    check.plan_points,
                )
                trajectory.point_names = check.point_names
                trajectory.info = {
                    "attempts": len(attempts),
                    "raw_vertices": 0 if path.raw is None else len(path.raw),
                    "recovered_states": path.recovered,
                    "smoothing_kept": path.smoothing_kept,
                }
                return PlanResult(True, trajectory, attempts, time.perf_counter() - begin)
            blocked = self._keep_out(check.failure_position, start, goal)
            if blocked is not None:
                attempt.keep_out = blocked
                keep_out.append(blocked)
        lines = [
            f"attempt {i + 1} (seed {a.seed}): path {a.path_status}"
            + (f"; IK-check: {a.ik_reason}" if a.ik_reason else "")
            for i, a in enumerate(attempts)
        ]
        report = (
            f"no feasible trajectory to {np.round(goal, 3).tolist()} after {len(attempts)} attempts: "
            + "; ".join(lines)
        )
        return PlanResult(False, None, attempts, time.perf_counter() - begin, report)

    def _keep_out(self, position, start: np.ndarray, goal: np.ndarray) -> KeepOut | None:
        """A keep-out sphere at the failure, unless it would swallow the start or the goal."""
        if position is None:
            return None
        radius = self.config.keep_out_radius
        room = self.config.cartesian.margin + radius
        if np.linalg.norm(position - start) < room or np.linalg.norm(position - goal) < room:
            return None
        return KeepOut((float(position[0]), float(position[1]), float(position[2])), radius)
