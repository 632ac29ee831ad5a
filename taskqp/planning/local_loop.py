"""The combined planner at run time (thesis Fig. 5.1): the local STPIK loop at 100 Hz tracking
r(t), fed by the global planner in the background (Algorithm 2); a real-time or a simulated,
deterministic clock (docs/planning.md).
"""

from __future__ import annotations

import gc
import time
from collections.abc import Callable
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

import numpy as np

from robots import UVMS
from taskqp.errors import TaskqpError
from taskqp.planning.background import BackgroundPlanner
from taskqp.planning.global_planner import GlobalPlanner, PlannerConfig, PlanResult
from taskqp.planning.perception import ScriptedPerception
from taskqp.planning.replanning import DeltaTEstimator, Observation, ReplanConfig, Reply
from taskqp.planning.suite import SuiteTasks, TaskSuite, build_suite
from taskqp.planning.trajectory import Trajectory, time_parametrise
from taskqp.simulation import SimulationLog, simulate
from taskqp.solvers.stpik.solver import STPIK, THESIS_OPTIONS

CLOCKS = ("simulated", "realtime")


@dataclass(frozen=True)
class LoopConfig:
    """``dt`` loop period [s]; ``perception_period`` [s] between messages to the planner;
    ``clock`` "simulated" or "realtime"; ``goal_tolerance`` [m]; ``duration`` of the run [s]
    (default: 1.6 x the initial trajectory + 4 s); ``delta_t_floor`` [s] the least Delta_T;
    ``late_tolerance`` [s] how late (real time) a re-plan may still be switched in;
    ``reply_timeout`` [s] how long simulated time waits for a due reply before giving up."""

    dt: float = 0.01
    perception_period: float = 0.1
    clock: str = "simulated"
    goal_tolerance: float = 0.01
    duration: float | None = None
    delta_t_floor: float = 0.3
    late_tolerance: float = 0.5
    reply_timeout: float = 60.0


@contextmanager
def _collector_paused():
    """Pause Python's cyclic garbage collector (reference counting still frees everything
    acyclic): a full collection in a process holding many objects takes tens of ms, i.e. it
    would stall a 10 ms step, so real-time loops keep it off and collect afterwards."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


class TrajectorySwitch:
    """The end-effector reference of the local loop: the current r(t), swapped on hand-over."""

    def __init__(self, trajectory: Trajectory) -> None:
        self.current = trajectory

    def __call__(self, t: float):
        return self.current(t)


@dataclass
class HandOver:
    """A trajectory switched in at loop time ``t`` (its start ``switch_time`` = t_B)."""

    t: float
    switch_time: float
    t_request: float
    kind: str
    ident: int
    planning_time_s: float
    late: bool


@dataclass
class RunResult:
    """What a combined run produced: the initial plan, the loop's log and tasks, hand-overs,
    every reply (trajectories stripped), the trajectories run, and the loop's timing."""

    initial: PlanResult
    log: SimulationLog | None = None
    tasks: SuiteTasks | None = None
    handovers: list[HandOver] = field(default_factory=list)
    replies: list[Reply] = field(default_factory=list)
    trajectories: list[Trajectory] = field(default_factory=list)
    step_cpu_s: np.ndarray = field(default_factory=lambda: np.zeros(0))
    deadline_misses: int = 0
    catch_up_wait_s: float = 0.0
    goal_reached_at: float | None = None

    @property
    def planning_times_s(self) -> list[float]:
        """The initial plan's and every background plan's time [s]."""
        return [self.initial.planning_time_s] + [
            r.planning_time_s for r in self.replies if r.planning_time_s > 0
        ]


class _Driver:
    """The per-step work of the local loop around the solver (``simulate``'s ``on_step``)."""

    def __init__(
        self,
        robot,
        tasks: SuiteTasks,
        switch: TrajectorySwitch,
        perception,
        goal,
        config: LoopConfig,
        planner,
        result: RunResult,
    ) -> None:
        self.robot, self.tasks, self.switch, self.perception = robot, tasks, switch, perception
        self.goal, self.config, self.planner, self.result = np.asarray(goal, float), config, planner, result
        self.delta_t = DeltaTEstimator(floor=config.delta_t_floor)
        self.delta_t.add(result.initial.planning_time_s)
        self.outstanding: Observation | None = None
        self.arrived: Reply | None = None
        self.pending: tuple[Reply, bool] | None = None
        self.last_request = -np.inf
        self.requests = 0
        self.step_cpu: list[float] = []
        self._cpu: float | None = None
        self._wall0: float | None = None

    def __call__(self, t: float, state) -> None:
        cpu = time.thread_time()
        if self._cpu is not None:
            self.step_cpu.append(cpu - self._cpu)
        self._cpu = cpu
        if self.config.clock == "realtime":
            self._pace(t)
        scene = self.perception.scene_at(t)
        self.tasks.set_scene(scene)
        self.tasks.refresh(state)
        if self.planner is not None:
            self._exchange(t, scene, state)
        if (
            self.result.goal_reached_at is None
            and t >= self.switch.current.end_time
            and np.linalg.norm(self.robot.frame_pose(state)[0] - self.goal) < self.config.goal_tolerance
        ):
            self.result.goal_reached_at = t

    def _pace(self, t: float) -> None:
        now = time.perf_counter()
        if self._wall0 is None:
            self._wall0 = now - t
        ahead = self._wall0 + t - now
        if ahead > 0:
            time.sleep(ahead)
        elif -ahead > self.config.dt:
            self.result.deadline_misses += 1

    def _exchange(self, t: float, scene, state) -> None:
        simulated = self.config.clock == "simulated"
        reply = self.planner.poll()
        while reply is not None:
            self._arrive(reply, t)
            reply = self.planner.poll()
        if simulated and self.outstanding is not None and self.arrived is None and t >= self._due():
            begin = time.perf_counter()
            reply = self.planner.wait(self.config.reply_timeout)
            self.result.catch_up_wait_s += time.perf_counter() - begin
            if reply is None:
                raise TaskqpError(
                    f"the background planner sent no reply within {self.config.reply_timeout} s"
                )
            self._arrive(reply, t)
        if self.arrived is not None and (not simulated or t >= self._due()):
            self._deliver(self.arrived, t)
        if self.pending is not None and t >= self.pending[0].switch_time - 1e-9:
            self._switch(t)
        if self.outstanding is None and t - self.last_request >= self.config.perception_period - 1e-9:
            self._request(t, scene, state)

    def _due(self) -> float:
        """When the outstanding request's reply is due [s]: t_A + Delta_T."""
        if self.outstanding is None:
            raise TaskqpError("no outstanding planner request")
        return self.outstanding.t + self.outstanding.delta_t

    def _arrive(self, reply: Reply, t: float) -> None:
        if reply.kind == "error":
            raise TaskqpError(f"the background planner failed:\n{reply.report}")
        self.arrived = reply

    def _deliver(self, reply: Reply, t: float) -> None:
        self.arrived, self.outstanding = None, None
        if reply.planning_time_s > 0:
            self.delta_t.add(reply.planning_time_s)
        self.result.replies.append(replace(reply, trajectory=None))
        if reply.trajectory is None:
            return
        late = reply.planning_time_s > reply.switch_time - reply.t_request
        if self.config.clock == "realtime" and t - reply.switch_time > self.config.late_tolerance:
            return  # too late to join: the next message re-plans from a fresh t_B
        self.pending = (reply, late)

    def _switch(self, t: float) -> None:
        if self.pending is None:
            raise TaskqpError("no delivered trajectory to switch to")
        reply, late = self.pending
        trajectory = reply.trajectory
        if trajectory is None:
            raise TaskqpError(f"reply {reply.request} ({reply.kind}) carries no trajectory")
        self.switch.current = trajectory
        self.result.trajectories.append(trajectory)
        self.result.handovers.append(
            HandOver(
                t,
                reply.switch_time,
                reply.t_request,
                reply.kind,
                trajectory.ident,
                reply.planning_time_s,
                late,
            )
        )
        self.pending = None

    def _request(self, t: float, scene, state) -> None:
        ee = self.robot.frame_pose(state)[0].copy()
        reached = self.result.goal_reached_at is not None
        self.outstanding = Observation(
            self.requests,
            t,
            self.delta_t.value,
            scene,
            self.switch.current.ident,
            state.q.copy(),
            ee,
            reached,
        )
        self.requests += 1
        self.last_request = t
        self.planner.submit(self.outstanding)


def run_combined(
    robot: UVMS,
    suite: TaskSuite,
    perception: ScriptedPerception,
    q_start,
    goal,
    *,
    robot_factory: Callable | None = None,
    planner_config: PlannerConfig | None = None,
    replan_config: ReplanConfig | None = None,
    loop_config: LoopConfig | None = None,
    background: bool = True,
    seed: int = 1,
    progress=None,
) -> RunResult:
    """Plan r(t) on the scene perceived at t = 0, then run the local loop on it with (or, for a
    static scene, without) the background planner.

    Args:
        robot: the robot model.
        suite: the §5.2 task suite.
        perception: the scripted perception stream.
        q_start: start joint positions (n,) [rad].
        goal: goal end-effector position (3,) [m].
        robot_factory: a picklable function returning ``robot``, rebuilt in the planner's
            process (required with ``background``).
        planner_config: the global planner's settings.
        replan_config: Algorithm 2's settings.
        loop_config: the local loop's settings (clock, dt [s], duration [s], ...).
        background: run the background re-planner.
        seed: the initial plan's OMPL seed.
        progress: a progress callback (done, total, label).

    Returns:
        The :class:`RunResult`: the initial plan, the simulation log, the trajectories, the
        hand-overs and the planner's replies.
    """
    loop = loop_config or LoopConfig()
    if loop.clock not in CLOCKS:
        raise TaskqpError(f"clock must be one of {CLOCKS}, got {loop.clock!r}")
    if background and robot_factory is None:
        raise TaskqpError(
            "the background planner needs robot_factory: a picklable function returning the robot"
        )
    planner_config = planner_config or PlannerConfig()
    scene0 = perception.scene_at(0.0)
    initial = GlobalPlanner(robot, suite, planner_config).plan(q_start, goal, scene0, seed=seed)
    result = RunResult(initial)
    trajectory = initial.trajectory
    if not initial.ok or trajectory is None:
        return result
    result.trajectories.append(trajectory)
    switch = TrajectorySwitch(trajectory)
    tasks = build_suite(robot, suite, scene0, switch, obstacle_names=perception.all_obstacle_names)
    duration = loop.duration or 1.6 * trajectory.duration + 4.0
    solver = STPIK(tasks.hierarchy, **THESIS_OPTIONS)  # the thesis' local loop (§5.1)
    state = robot.state(q=q_start)
    planner = None
    try:
        if background and robot_factory is not None:  # checked above: background needs it
            planner = BackgroundPlanner(
                robot_factory,
                suite,
                goal,
                trajectory,
                planner_config=planner_config,
                replan_config=replan_config,
            )
            planner.start()
        driver = _Driver(robot, tasks, switch, perception, goal, loop, planner, result)
        with _collector_paused():
            result.log = simulate(
                solver, state, duration, dt=loop.dt, on_step=driver, progress=progress, label="local loop"
            )
    finally:
        if planner is not None:
            planner.close()
    result.tasks = tasks
    result.step_cpu_s = np.array(driver.step_cpu)
    result.deadline_misses += int(np.sum(result.step_cpu_s > loop.dt))
    return result


def run_stpik_alone(
    robot: UVMS,
    suite: TaskSuite,
    perception: ScriptedPerception,
    q_start,
    goal,
    duration: float,
    *,
    dt: float = 0.01,
) -> tuple[SimulationLog, SuiteTasks]:
    """The local planner without a global one (the baseline of §5.1): the same hierarchy
    tracking the straight segment to the goal with the same time law.

    Args:
        robot: the robot model.
        suite: the §5.2 task suite.
        perception: the scripted perception stream.
        q_start: start joint positions (n,) [rad].
        goal: goal end-effector position (3,) [m].
        duration: simulated time [s].
        dt: the loop's sampling time [s].

    Returns:
        (the simulation log, the suite's tasks).
    """
    state = robot.state(q=q_start)
    start = robot.frame_pose(state)[0].copy()
    reference = time_parametrise(np.array([start, np.asarray(goal, float)]))
    tasks = build_suite(
        robot, suite, perception.scene_at(0.0), reference, obstacle_names=perception.all_obstacle_names
    )

    def on_step(t: float, s) -> None:
        tasks.set_scene(perception.scene_at(t))
        tasks.refresh(s)

    log = simulate(STPIK(tasks.hierarchy, **THESIS_OPTIONS), state, duration, dt=dt, on_step=on_step)
    return log, tasks
