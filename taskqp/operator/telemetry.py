"""Telemetry bookkeeping: the left/right spin counter (tether twisting) and time in each task."""

from __future__ import annotations

import math
from collections import defaultdict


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
