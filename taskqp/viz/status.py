"""Where each set-based task stands against its thresholds (Fig. 4.1), per logged step, and
the colour that shows it: inside (green), past activation (amber), past safety (red), past the
physical limit (purple)."""

from __future__ import annotations

import numpy as np

INSIDE, ACTIVE, PAST_SAFETY, PAST_PHYSICAL = 0, 1, 2, 3
LABELS = ("inside", "past activation", "past safety", "past physical")
COLOURS = ((0.2, 0.75, 0.3), (1.0, 0.65, 0.0), (0.9, 0.1, 0.1), (0.55, 0.1, 0.75))


def threshold_status(values: np.ndarray, thresholds: dict[str, float]) -> np.ndarray:
    """Status (INSIDE..PAST_PHYSICAL) at each step of a set-based task's logged values
    (steps x 1, the first column is the task value) and its thresholds (log.thresholds[name])."""
    v = np.asarray(values, dtype=float).reshape(len(values), -1)[:, 0]
    status = np.zeros(v.shape, dtype=np.int8)
    for level, kind in ((ACTIVE, "activation"), (PAST_SAFETY, "safety"), (PAST_PHYSICAL, "physical")):
        crossed = np.zeros(v.shape, dtype=bool)
        if f"upper_{kind}" in thresholds:
            crossed |= v > thresholds[f"upper_{kind}"]
        if f"lower_{kind}" in thresholds:
            crossed |= v < thresholds[f"lower_{kind}"]
        status[crossed] = level
    return status


def log_statuses(log) -> dict[str, np.ndarray]:
    """Every set-based task's status over the run of a :class:`taskqp.SimulationLog`."""
    return {
        name: threshold_status(log.values[name], th)
        for name, th in log.thresholds.items()
        if name in log.values
    }
