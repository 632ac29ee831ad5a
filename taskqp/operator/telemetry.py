"""Telemetry bookkeeping: the left/right spin counter (tether twisting) and time in each task."""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np


def wrap(angle: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class SpinCounter:
    """Unwraps the yaw [rad] sample by sample (steps below pi per sample) and counts full turns.

    NED yaw grows clockwise seen from above: ``turns`` > 0 is a twist to the right. ``spins`` is
    the number of completed turns (truncated towards zero), the tether's net twist.
    """

    def __init__(self, yaw: float = 0.0) -> None:
        self._start = float(yaw)
        self._last = float(yaw)
        self.cumulative = float(yaw)

    def unwrapped(self, yaw: float) -> float:
        """The unwrapped yaw [rad] of a sample taken after the last update (not stored)."""
        return self.cumulative + wrap(yaw - self._last)

    def update(self, yaw: float) -> float:
        """Add a yaw sample [rad]; returns the unwrapped yaw."""
        self.cumulative = self.unwrapped(yaw)
        self._last = float(yaw)
        return self.cumulative

    @property
    def turns(self) -> float:
        """Net turns since the start (+ right / clockwise, - left)."""
        return (self.cumulative - self._start) / (2.0 * math.pi)

    @property
    def spins(self) -> int:
        """Completed net turns, truncated towards zero (+ right, - left)."""
        return int(self.turns)

    @property
    def right_spins(self) -> int:
        return max(self.spins, 0)

    @property
    def left_spins(self) -> int:
        return max(-self.spins, 0)


class TaskClock:
    """Seconds each task has been enabled, and each set-based task active."""

    def __init__(self) -> None:
        self.enabled: dict[str, float] = defaultdict(float)
        self.active: dict[str, float] = defaultdict(float)

    def tick(self, dt: float, enabled, active) -> None:
        for name in enabled:
            self.enabled[name] += dt
        for name in active:
            self.active[name] += dt


#: Plotted series: key -> (task name, "error" for equality tasks or "value" for set-based ones).
PLOTS = {
    "attitude": ("attitude", "error"),
    "heading": ("heading", "error"),
    "field_of_view": ("field_of_view", "error"),
    "auto_altitude": ("auto_altitude", "error"),
    "auto_depth": ("auto_depth", "error"),
    "command": ("operator", "error"),
    "obstacle_avoidance": ("obstacle_avoidance", "value"),
    "minimum_altitude": ("minimum_altitude", "value"),
    "pitch_limit": ("pitch_limit", "value"),
    "roll_limit": ("roll_limit", "value"),
}
#: Laser returns beyond this distance are plotted at it [m].
PLOT_DISTANCE_CAP = 15.0


def task_series(framework, state, zeta: np.ndarray, t: float) -> dict[str, np.ndarray]:
    """The plotted quantity of each :data:`PLOTS` entry at ``state``: equality tasks' errors
    sigma_d - sigma (Fig. 4.19-4.20), set-based tasks' values (Fig. 4.21), and the pilot
    command's override |J zeta - u| for the reference velocity ``zeta``."""
    series = {}
    for key, (name, kind) in PLOTS.items():
        if key == "command":
            series[key] = np.array([framework.command_error(state, zeta)])
            continue
        task = framework.hierarchy.task(name)
        if kind == "error":
            series[key] = np.asarray(task.error(state, t), dtype=float)
        else:
            value = float(task.value(state)[0])
            series[key] = np.array([min(value, PLOT_DISTANCE_CAP) if key == "obstacle_avoidance" else value])
    return series
