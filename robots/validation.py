"""Checks at the public boundary: shapes, finiteness, unit quaternions."""

from __future__ import annotations

import numpy as np

from robots.errors import TaskqpError

QUATERNION_NORM_TOLERANCE = 1e-6


def _refuse_text_and_flags(value, name: str, what: str) -> None:
    """Strings and booleans are not numbers here, even where numpy would convert them
    (``"1.0"`` from a config file, ``True`` for 1): name the argument instead."""
    if isinstance(value, (str, bytes, bool, np.bool_)):
        raise TaskqpError(f"{name} must be {what}, got {type(value).__name__} {value!r}")
    if isinstance(value, (list, tuple, np.ndarray)):
        try:
            kind = np.asarray(value).dtype.kind
        except (TypeError, ValueError):  # ragged: np.asarray below reports it
            return
        if kind in "USb":
            raise TaskqpError(f"{name} must be {what}, got {value!r}")


def as_vector(value, size: int | None, name: str) -> np.ndarray:
    """``value`` as a finite float64 vector.

    Args:
        value: anything numpy turns into a 1-D array.
        size: the required length (None: any).
        name: what it is, for the error message.

    Returns:
        The array; bad input raises a TaskqpError naming ``name``.
    """
    _refuse_text_and_flags(value, name, "a vector of numbers")
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise TaskqpError(f"{name} must be a vector of numbers, got {value!r}") from err
    array = np.atleast_1d(array)
    if array.ndim != 1:
        raise TaskqpError(f"{name} must be a 1-D vector, got an array of shape {array.shape}")
    if size is not None and array.shape[0] != size:
        raise TaskqpError(f"{name} must have length {size}, got length {array.shape[0]}")
    if not np.all(np.isfinite(array)):
        raise TaskqpError(f"{name} must be finite (no NaN or inf), got {array}")
    return array


def as_matrix(value, shape: tuple[int, int], name: str) -> np.ndarray:
    """``value`` as a finite float64 matrix.

    Args:
        value: anything numpy turns into an array.
        shape: the required shape.
        name: what it is, for the error message.

    Returns:
        The array; bad input raises a TaskqpError naming ``name``.
    """
    _refuse_text_and_flags(value, name, "a matrix of numbers")
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise TaskqpError(f"{name} must be a matrix of numbers, got {value!r}") from err
    if array.shape != shape:
        raise TaskqpError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise TaskqpError(f"{name} must be finite (no NaN or inf)")
    return array


def as_scalar(value, name: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    """``value`` as a finite float.

    Args:
        value: a number.
        name: what it is, for the error message.
        positive: require > 0.
        nonnegative: require >= 0.

    Returns:
        The float; bad input raises a TaskqpError naming ``name``.
    """
    _refuse_text_and_flags(value, name, "a number")
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise TaskqpError(f"{name} must be a number, got {type(value).__name__} {value!r}") from err
    if not np.isfinite(number):
        raise TaskqpError(f"{name} must be finite, got {number}")
    if positive and number <= 0.0:
        raise TaskqpError(f"{name} must be > 0, got {number}")
    if nonnegative and number < 0.0:
        raise TaskqpError(f"{name} must be >= 0, got {number}")
    return number


def as_unit_quaternion(value, name: str = "quaternion") -> np.ndarray:
    """A scalar-first unit quaternion [eta, eps] with eta >= 0 (thesis §2.2.2).

    A norm off by more than ``QUATERNION_NORM_TOLERANCE`` is an error (not silently normalised);
    within it the quaternion is renormalised.

    Args:
        value: 4 numbers [eta, eps_x, eps_y, eps_z].
        name: what it is, for the error message.

    Returns:
        The normalised quaternion (4,), sign chosen so that eta >= 0.
    """
    quaternion = as_vector(value, 4, name)
    norm = float(np.linalg.norm(quaternion))
    if abs(norm - 1.0) > QUATERNION_NORM_TOLERANCE:
        raise TaskqpError(
            f"{name} must be a unit quaternion [eta, eps_x, eps_y, eps_z] "
            f"(norm 1 within {QUATERNION_NORM_TOLERANCE:g}), got norm {norm:.9g}"
        )
    quaternion = quaternion / norm
    if quaternion[0] < 0.0:
        quaternion = -quaternion
    return quaternion


def as_count(value, name: str, *, minimum: int = 0) -> int:
    """Return ``value`` as an int >= ``minimum`` (an integral float such as 3.0 is accepted)."""
    _refuse_text_and_flags(value, name, f"an integer >= {minimum}")
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise TaskqpError(f"{name} must be an integer >= {minimum}, got {value!r}") from err
    if not np.isfinite(number) or number != int(number) or number < minimum:
        raise TaskqpError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(number)


def as_flag(value, name: str) -> bool:
    """Return ``value`` as a bool; only True/False (not "no", 0 or 1) are accepted."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TaskqpError(f"{name} must be true or false, got {type(value).__name__} {value!r}")
