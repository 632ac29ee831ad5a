"""The global planner in another process (thesis §5.1.1, §5.1.4), which the 100 Hz local loop
feeds and polls without ever waiting (docs/planning.md).
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import queue
import traceback
from collections.abc import Callable
from multiprocessing.context import ForkContext, ForkServerContext, SpawnContext

from taskqp.errors import TaskqpError
from taskqp.planning.global_planner import GlobalPlanner, PlannerConfig
from taskqp.planning.replanning import Observation, ReplanConfig, Replanner, Reply
from taskqp.planning.suite import TaskSuite
from taskqp.planning.trajectory import Trajectory
from taskqp.solvers.stpik.kernels import warm_up

#: Seconds the child waits for a message before checking that its parent is alive.
IDLE_POLL_S = 1.0
#: Seconds the child waits for the initial trajectory after it has started.
INITIAL_TIMEOUT_S = 60.0
#: Seconds ``close`` waits for the child to exit before terminating it.
CLOSE_TIMEOUT_S = 5.0


def _serve(robot_factory, suite, planner_config, replan_config, goal, requests, replies) -> None:
    """The child process: Algorithm 2 until told to stop (None) or orphaned. The first message
    is the initial trajectory (sent through the queue, not the process arguments, so that the
    start-up payload stays small)."""
    try:
        planner = GlobalPlanner(robot_factory(), suite, planner_config)
        warm_up()  # load STPIK's compiled kernel now, not inside the first re-plan's timing
        planner.ik_check.warm_up()  # and the IK-check's compiled loop
        initial = requests.get(timeout=INITIAL_TIMEOUT_S)
        replanner = Replanner(planner, goal, initial, replan_config)
        replies.put("ready")
        while True:
            try:
                message = requests.get(timeout=IDLE_POLL_S)
            except queue.Empty:
                parent = mp.parent_process()
                if parent is not None and not parent.is_alive():
                    return
                continue
            if message is None:
                return
            replies.put(replanner.handle(message))
    except Exception:  # report any failure to the loop instead of dying silently
        replies.put(Reply(-1, 0.0, "error", 0.0, report=traceback.format_exc()))


class BackgroundPlanner:
    """``with BackgroundPlanner(robot_factory, suite, goal, initial) as planner: ...``

    ``robot_factory`` is a picklable zero-argument callable returning the robot (a module-level
    function); ``context`` the multiprocessing start method ("spawn" default: a clean
    interpreter, safe with OMPL's and Pinocchio's threads).
    """

    def __init__(
        self,
        robot_factory: Callable,
        suite: TaskSuite,
        goal,
        initial: Trajectory,
        *,
        planner_config: PlannerConfig | None = None,
        replan_config: ReplanConfig | None = None,
        context: str = "spawn",
        start_timeout: float = 60.0,
    ) -> None:
        ctx = mp.get_context(context) if context in mp.get_all_start_methods() else None
        if not isinstance(ctx, (SpawnContext, ForkServerContext, ForkContext)):
            raise TaskqpError(
                f"context must be a start method, one of {', '.join(mp.get_all_start_methods())}; got {context!r}"
            )
        self._requests = ctx.Queue()
        self._replies = ctx.Queue()
        args = (
            robot_factory,
            suite,
            planner_config or PlannerConfig(),
            replan_config or ReplanConfig(),
            goal,
            self._requests,
            self._replies,
        )
        self._initial = initial
        self._process = ctx.Process(target=_serve, args=args, name="taskqp-global-planner", daemon=True)
        self._start_timeout = start_timeout
        self.submitted = 0

    def __enter__(self) -> BackgroundPlanner:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self) -> None:
        """Start the child and wait until it has built its planner (before the loop runs)."""
        self._process.start()
        self._requests.put(self._initial)
        try:
            first = self._replies.get(timeout=self._start_timeout)
        except queue.Empty:
            self.close()
            raise TaskqpError(
                f"the background planner did not start within {self._start_timeout} s"
            ) from None
        if first != "ready":
            self.close()
            raise TaskqpError(f"the background planner failed to start:\n{getattr(first, 'report', first)}")

    def submit(self, observation: Observation) -> None:
        """Hand a perception message over without waiting.

        Args:
            observation: the message (the perceived scene, the robot's state, the Delta_T budget).
        """
        self._requests.put_nowait(observation)
        self.submitted += 1

    def poll(self) -> Reply | None:
        """A reply if one has arrived; never waits.

        Returns:
            The :class:`~taskqp.planning.replanning.Reply`, or None.
        """
        try:
            return self._replies.get_nowait()
        except queue.Empty:
            return None

    def wait(self, timeout: float) -> Reply | None:
        """Wait for a reply; only for simulated time, where the simulation has run ahead of the
        wall clock (the loop's simulated clock is not advanced meanwhile).

        Args:
            timeout: how long to wait at most [s].

        Returns:
            The reply, or None after ``timeout``.
        """
        try:
            return self._replies.get(timeout=timeout)
        except queue.Empty:
            return None

    @property
    def alive(self) -> bool:
        return self._process.is_alive()

    def close(self) -> None:
        """Ask the child to stop; terminate it if it has not within CLOSE_TIMEOUT_S."""
        if self._process.pid is None:
            return
        if self._process.is_alive():
            with contextlib.suppress(ValueError, OSError):
                self._requests.put_nowait(None)
            self._process.join(CLOSE_TIMEOUT_S)
        if self._process.is_alive():
            self._process.terminate()
            self._process.join(CLOSE_TIMEOUT_S)
        self._requests.cancel_join_thread()
        self._replies.close()
        self._requests.close()
