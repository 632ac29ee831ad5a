"""The kinematic control loop (§4.3.2, the thesis' "kinematic plugin"): zeta_d applied exactly.

``simulate(solver, state, duration)`` runs the solver every ``dt`` (10 ms default), integrates
the state on SE(3) x R^n and logs task values, errors, activation and timings into arrays
preallocated for the whole run. A solver that takes the control period (HQP's next-step
constraints, STPIK's one-step safety check) is given the loop's ``dt``. When the solver
raises, the steps logged so far are not lost: :class:`SimulationError` carries them
(``err.log``), or with ``on_error="return"`` the partial log comes back with ``log.error`` set.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from robots.validation import as_scalar
from taskqp.errors import SolverError, TaskqpError
from taskqp.solvers.base import DEFAULT_DT, Solver
from tasks import SetBasedTask


@dataclass
class SimulationLog:
    """Arrays over the run's ``steps`` samples (row k is the state at t[k] and the solver's
    output there). ``values``/``errors``/``active`` are keyed by task name; ``active`` holds
    +1 (upper side), -1 (lower side) or 0 for set-based tasks."""

    t: np.ndarray
    zeta: np.ndarray
    position: np.ndarray
    quaternion: np.ndarray
    q: np.ndarray
    solve_time: np.ndarray
    branches: np.ndarray
    scale: np.ndarray
    values: dict[str, np.ndarray] = field(default_factory=dict)
    errors: dict[str, np.ndarray] = field(default_factory=dict)
    active: dict[str, np.ndarray] = field(default_factory=dict)
    thresholds: dict[str, dict] = field(default_factory=dict)
    final_state: object = None
    #: The solver's error when the run ended early (``on_error="return"``), else None.
    error: str | None = None

    def truncate(self, steps: int) -> SimulationLog:
        """Keep the first ``steps`` samples of every array (in place).

        Args:
            steps: how many samples to keep.

        Returns:
            This log.
        """
        for name in ("t", "zeta", "position", "quaternion", "q", "solve_time", "branches", "scale"):
            setattr(self, name, getattr(self, name)[:steps])
        for group in (self.values, self.errors, self.active):
            for name in group:
                group[name] = group[name][:steps]
        return self

    @classmethod
    def allocate(cls, steps: int, nv: int, n: int, tasks) -> SimulationLog:
        log = cls(
            t=np.zeros(steps),
            zeta=np.zeros((steps, nv)),
            position=np.zeros((steps, 3)),
            quaternion=np.zeros((steps, 4)),
            q=np.zeros((steps, n)),
            solve_time=np.zeros(steps),
            branches=np.zeros(steps, dtype=int),
            scale=np.ones(steps),
        )
        for task in tasks:
            log.values[task.name] = np.full((steps, task.dim), np.nan)
            log.errors[task.name] = np.full(steps, np.nan)
            if isinstance(task, SetBasedTask):
                log.active[task.name] = np.zeros(steps, dtype=np.int8)
                log.thresholds[task.name] = {k: v for k, v in vars(task.thresholds).items() if v is not None}
        return log

    def save(self, path: str | Path) -> Path:
        """Write every array to one compressed .npz (task arrays as 'values/<name>', ...)."""
        arrays = {
            k: getattr(self, k)
            for k in ("t", "zeta", "position", "quaternion", "q", "solve_time", "branches", "scale")
        }
        for group in ("values", "errors", "active"):
            for name, array in getattr(self, group).items():
                arrays[f"{group}/{name}"] = array
        for name, thresholds in self.thresholds.items():
            keys = sorted(thresholds)
            arrays[f"thresholds/{name}"] = np.array([thresholds[k] for k in keys])
            arrays[f"threshold_names/{name}"] = np.array(keys)
        path = Path(path)
        np.savez_compressed(path, **arrays)
        return path

    @property
    def completed(self) -> bool:
        """False when the solver failed before the end of the run."""
        return self.error is None

    @classmethod
    def load(cls, path: str | Path) -> SimulationLog:
        with np.load(path) as data:
            plain = {
                k: data[k]
                for k in ("t", "zeta", "position", "quaternion", "q", "solve_time", "branches", "scale")
            }
            log = cls(**plain)
            for key in data.files:
                group, _, name = key.partition("/")
                if group in ("values", "errors", "active"):
                    getattr(log, group)[name] = data[key]
                elif group == "thresholds":
                    names = data[f"threshold_names/{name}"]
                    log.thresholds[name] = {str(k): float(v) for k, v in zip(names, data[key])}
        return log


class SimulationError(SolverError):
    """The solver failed during :func:`simulate`; ``log`` holds the steps before the failure
    (``log.final_state`` the state the solver failed at), ``time`` the failure's time [s]."""

    def __init__(self, message: str, log: SimulationLog, time: float) -> None:
        super().__init__(message)
        self.log = log
        self.time = time


ON_ERROR = ("raise", "return")


def simulate(
    solver: Solver,
    state,
    duration: float,
    *,
    dt: float = DEFAULT_DT,
    on_step: Callable[[float, object], None] | None = None,
    progress: Callable[[int, int, str], None] | None = None,
    label: str = "simulate",
    on_error: str = "raise",
    start_time: float = 0.0,
) -> SimulationLog:
    """Run ``solver`` in closed loop on the kinematic model.

    Args:
        solver: any :class:`taskqp.solvers.base.Solver` (STPIK, HQP, ``taskqp.make_solver(...)``).
        state: the start state.
        duration: run length [s].
        dt: control period [s].
        on_step: ``on_step(t, state)`` called before each solve (move obstacles, change targets,
            enable or disable tasks).
        progress: ``progress(done, total, label)`` callback.
        label: the progress label.
        on_error: what a solver exception does: "raise" a :class:`SimulationError` carrying
            the partial log (the default), or "return" the partial log with ``log.error``.
        start_time: the time of the first step [s] (the references are read at
            ``start_time + k dt``): continue an earlier run from its final state.

    Returns:
        The :class:`SimulationLog`; ``log.final_state`` is the state after the last step (the
        state the solver failed at when it failed).

    Raises:
        SimulationError: the solver raised (``on_error="raise"``); ``err.log`` the partial log.
    """
    duration = as_scalar(duration, "duration", positive=True)
    dt = as_scalar(dt, "dt", positive=True)
    start_time = as_scalar(start_time, "start_time")
    if on_error not in ON_ERROR:
        raise TaskqpError(f"on_error must be one of {ON_ERROR}, got {on_error!r}")
    if hasattr(solver, "use_control_period"):  # HQP's next-step constraints, STPIK's safety check
        solver.use_control_period(dt)
    steps = int(round(duration / dt))
    if steps < 1:
        raise TaskqpError(f"duration {duration} s is shorter than one step of {dt} s")
    robot = solver.robot
    hierarchy = solver.hierarchy
    all_tasks = list(hierarchy.tasks())
    # operator velocity commands in the body frame have no position-level value to log
    logged = [task for task in all_tasks if getattr(task, "integrable", True)]
    log = SimulationLog.allocate(steps, robot.nv, robot.n_joints, all_tasks)
    tick = max(steps // 100, 1)
    for k in range(steps):
        t = start_time + k * dt
        if on_step is not None:
            on_step(t, state)
        try:
            report = solver.solve(state, t)
        except Exception as err:  # the steps so far are kept (module doc)
            log.truncate(k)
            log.final_state = state
            log.error = f"t = {t:.4g} s (step {k}): {type(err).__name__}: {err}"
            if on_error == "return":
                return log
            raise SimulationError(f"simulate: the solver failed at {log.error}", log, t) from err
        log.t[k] = t
        log.zeta[k] = report.zeta
        log.position[k] = state.position
        log.quaternion[k] = state.quaternion
        log.q[k] = state.q
        log.solve_time[k] = report.time_s
        log.branches[k] = report.branches_evaluated
        log.scale[k] = report.scale
        for task in logged:
            log.values[task.name][k] = task.value(state)
        for name, error in report.task_errors.items():
            log.errors[name][k] = error
        for name, side in report.active:
            log.active[name][k] = 1 if side == "upper" else -1
        state = robot.integrate(state, report.zeta, dt)
        if progress is not None and (k % tick == 0 or k == steps - 1):
            progress(k + 1, steps, label)
    log.final_state = state
    return log
