"""Desired values of equality tasks: a constant or a trajectory sigma_d(t), sigma_dot_d(t).

A reference is any callable ``ref(t) -> (sigma_d, sigma_dot_d)``. For orientation tasks
sigma_d is a unit quaternion (scalar first) and sigma_dot_d an angular velocity [rad/s] in
the inertial frame.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from robots.errors import TaskqpError
from robots.validation import as_vector


class Reference(Protocol):
    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]: ...


class Constant:
    """sigma_d constant, sigma_dot_d = 0."""

    def __init__(self, value: np.ndarray, rate_dim: int) -> None:
        self.value = np.array(value, dtype=float)
        self.value.setflags(write=False)
        self._zero = np.zeros(rate_dim)
        self._zero.setflags(write=False)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self.value, self._zero

    def __repr__(self) -> str:
        return f"Constant({self.value.tolist()})"


def as_reference(
    target, value_dim: int, rate_dim: int, name: str, normalise: Callable | None = None
) -> Reference:
    """A task's reference from a constant or a callable.

    Args:
        target: a constant vector, or a callable t -> (value, rate) (checked once at t = 0).
        value_dim: the value's length.
        rate_dim: the rate's length.
        name: the task's name, for error messages.
        normalise: applied to a constant target instead of plain validation (e.g. a quaternion).

    Returns:
        The :class:`Reference`: the callable itself, or a :class:`Constant`.
    """
    if callable(target):
        value, rate = target(0.0)
        as_vector(value, value_dim, f"{name} reference value at t=0")
        as_vector(rate, rate_dim, f"{name} reference rate at t=0")
        return target
    if target is None:
        raise TaskqpError(
            f"{name} needs a target: a vector of length {value_dim} or a callable t -> (value, rate)"
        )
    value = normalise(target) if normalise is not None else as_vector(target, value_dim, f"{name} target")
    return Constant(value, rate_dim)
