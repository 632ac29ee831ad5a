"""Evaluating one task for a solver, shared by the solvers: the checked Jacobian, the CLIK
reference of an equality task (Eq. 2.43) and the error the reports give."""

from __future__ import annotations

import numpy as np

from taskqp.errors import SolverError
from tasks import EqualityTask, SetBasedTask


def checked_jacobian(task, state, nv: int, level: int) -> np.ndarray:
    """task.jacobian(state), raising SolverError naming the task if it is not (dim, nv)."""
    J = task.jacobian(state)
    if J.shape != (task.dim, nv):
        raise SolverError(
            f"task {task.name!r} returned a Jacobian of shape {J.shape}, expected ({task.dim}, {nv})",
            level=level,
        )
    return J


def clik_reference(task: EqualityTask, state, t: float) -> tuple[np.ndarray, float]:
    """(sigma_dot_d + K sigma_tilde, ||sigma_tilde||): the reference rate of Eq. (2.43) and the error norm."""
    error = task.error(state, t)
    _, desired_rate = task.reference(t)
    return desired_rate + task.gain * error, float(np.linalg.norm(error))


def set_based_value(task: SetBasedTask, state) -> tuple[float, float]:
    """(sigma, depth past the safety thresholds) of a set-based task (Fig. 4.1)."""
    value = float(task.value(state)[0])
    return value, task.thresholds.depth_past_safety(value)


__all__ = ["checked_jacobian", "clik_reference", "set_based_value"]
