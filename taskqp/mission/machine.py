"""The ROBUST control state machine (thesis Fig. 3.24): HOLD by default; an action command moves
it to that action's hierarchy; it returns to HOLD when the action's objectives are met (for
``settle`` seconds) or when the action times out. Every change is an :class:`Event`, also sent
to the ``taskqp.mission`` logger.
"""

from __future__ import annotations

import logging
from collections import deque
from dataclasses import dataclass

import numpy as np

from robots.uvms import UVMS
from taskqp.errors import TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.mission.actions import HOLD, SYMBOLS, ActionContext, action_spec, build_hierarchy
from taskqp.mission.mission_file import ActionCommand, Mission
from taskqp.solvers.stpik.solver import STPIK, THESIS_OPTIONS

LOGGER = logging.getLogger("taskqp.mission")
#: default bounds on the vehicle's reference twist [m/s, rad/s] (STPIK scales within them)
VELOCITY_LIMITS = np.array([0.6, 0.4, 0.4, 0.2, 0.2, 0.25])


@dataclass(frozen=True)
class Event:
    """``kind``: ``state`` (a transition), ``objective`` (objectives met), ``timeout``, ``law``."""

    t: float
    kind: str
    state: str
    detail: str

    def line(self) -> str:
        return f"t = {self.t:7.2f} s  {self.kind:9s} {self.state:18s} {self.detail}"


class MissionControl:
    """Supervises a mission: which action runs, its hierarchy and targets, and the transitions.

    ``step(state, t)`` returns the vehicle reference twist zeta_d[:6] (body frame) from STPIK on
    the active hierarchy; the arm's columns of the vehicle tasks are zero, so the arm stays still.
    """

    def __init__(
        self,
        robot: UVMS,
        mission: Mission | None = None,
        *,
        seabed_depth: float | None = None,
        velocity_limits=VELOCITY_LIMITS,
    ) -> None:
        self.robot = robot
        self.seabed_depth = float(
            seabed_depth if seabed_depth is not None else (mission.seabed_depth if mission else 30.0)
        )
        limits = np.full(robot.nv, np.inf)
        limits[:6] = velocity_limits
        self._limits = limits
        self._solvers: dict[str, tuple[STPIK, Hierarchy]] = {}
        self.queue: deque[ActionCommand] = deque(mission.actions if mission else ())
        self.events: list[Event] = []
        self.state = HOLD
        self.command: ActionCommand | None = None
        self.context: ActionContext | None = None
        self.entered = 0.0
        self._met_since: float | None = None
        self.law = mission.law if mission else "adaptive"
        self.completed: list[tuple[str, float, float, str]] = []  # (action, start, end, outcome)
        self._started = False

    # ----------------------------------------------------------------- transitions
    def _solver(self, name: str) -> tuple[STPIK, Hierarchy]:
        if name not in self._solvers:
            hierarchy = build_hierarchy(action_spec(name), self.robot, self.seabed_depth)
            self._solvers[name] = (
                STPIK(hierarchy, **{**THESIS_OPTIONS, "velocity_limits": self._limits}),
                hierarchy,
            )
        return self._solvers[name]

    def _emit(self, t: float, kind: str, detail: str) -> None:
        event = Event(t, kind, SYMBOLS[self.state], detail)
        self.events.append(event)
        LOGGER.info(event.line())

    def _enter(self, command: ActionCommand, state, t: float) -> None:
        previous = SYMBOLS[self.state] if self.events else "start"
        _, hierarchy = self._solver(command.action)
        self.state, self.command, self.entered, self._met_since = command.action, command, t, None
        self.context = ActionContext(hierarchy, dict(command.targets))
        action_spec(command.action).enter(self.context, state)
        self._emit(t, "state", f"{previous} -> {SYMBOLS[command.action]}")
        if command.law is not None and command.law != self.law:
            self.law = command.law
            self._emit(t, "law", f"dynamic layer -> {command.law}")

    def start(self, command: ActionCommand, state, t: float) -> None:
        """Send an action now (interrupting the running one)."""
        self._enter(command, state, t)

    def hold(self, state, t: float, outcome: str) -> None:
        """Back to HOLD at the current pose, recording how the action ended."""
        if self.command is not None and self.state != HOLD:
            self.completed.append((self.state, self.entered, t, outcome))
        self._enter(ActionCommand(HOLD, {}, {}, timeout=np.inf), state, t)

    @property
    def done(self) -> bool:
        """No action running and none queued."""
        return self.state == HOLD and not self.queue and self._started

    # ----------------------------------------------------------------- the tick
    def step(self, state, t: float) -> np.ndarray:
        """One kinematic-layer tick: transitions, then zeta_d[:6] for ``state`` at time ``t`` [s]."""
        if not self._started:
            self._started = True
            self.hold(state, t, "start")
        if self.state == HOLD and self.queue:
            hold_for = float(self.command.targets.get("duration", 0.0)) if self.command else 0.0
            if t - self.entered >= hold_for:
                self._enter(self.queue.popleft(), state, t)
        command, context = self.command, self.context
        if command is None or context is None:  # unreachable: the first tick entered HOLD
            raise TaskqpError("MissionControl has no active action")
        if self.state != HOLD:
            errors = action_spec(self.state).objectives(context, state)
            met = all(errors[k] < tol for k, tol in command.tolerances.items())
            if met:
                self._met_since = t if self._met_since is None else self._met_since
                if t - self._met_since >= command.settle:
                    detail = ", ".join(f"{k} {errors[k]:.3g} < {command.tolerances[k]:g}" for k in errors)
                    self._emit(t, "objective", f"met: {detail}")
                    self.hold(state, t, "met")
            else:
                self._met_since = None
            if self.state != HOLD and t - self.entered > command.timeout:
                self._emit(t, "timeout", f"after {command.timeout:g} s, errors {errors}")
                self.hold(state, t, "timeout")
        if self.context is not None:
            action_spec(self.state).tick(self.context, state)
        solver, _ = self._solver(self.state)
        return solver.solve(state, t).zeta[:6]
