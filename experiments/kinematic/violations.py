"""Depths past the set-based thresholds in a closed-loop log, and how much a run deepened them
(compare-solvers and safety-campaign count violations with these)."""

from __future__ import annotations

import numpy as np


def depth_past(values: np.ndarray, thresholds: dict, kind: str) -> np.ndarray:
    """Per step, how far a set-based task is past its ``kind`` thresholds [task units, >= 0].

    Args:
        values: the task's values per step (steps,).
        thresholds: ``{"lower_safety": ..., "upper_physical": ..., ...}`` (a log's thresholds).
        kind: "safety" or "physical".

    Returns:
        The depth per step (steps,): 0 inside, else the distance past the crossed threshold.
    """
    depth = np.zeros(values.shape[0])
    if f"upper_{kind}" in thresholds:
        depth = np.maximum(depth, values - thresholds[f"upper_{kind}"])
    if f"lower_{kind}" in thresholds:
        depth = np.maximum(depth, thresholds[f"lower_{kind}"] - values)
    return depth


def growth(depth: np.ndarray) -> float:
    """The largest growth of a depth beyond the shallowest it had been at an earlier step:
    max over k >= 1 of depth[k] - min(depth[:k]). A task starting past a threshold may stay as
    deep (a random scene may start there: no solver is to blame for it); a task that came out,
    or started out, may not go in again.

    Args:
        depth: the depth per step (steps,), >= 0 (:func:`depth_past`).

    Returns:
        The growth [task units], >= 0.
    """
    if depth.shape[0] < 2:
        return 0.0
    return float(max((depth[1:] - np.minimum.accumulate(depth)[:-1]).max(), 0.0))


__all__ = ["depth_past", "growth"]
