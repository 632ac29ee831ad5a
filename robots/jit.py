"""numba for the compiled kernels of every layer: one import, one cache folder, one switch.

``njit(function)`` compiles with ``cache=True`` (machine code written next to the module in
``__pycache__``, or under ``$TASKQP_CACHE_DIR/numba`` when that is set: numba's
``NUMBA_CACHE_DIR``, set here before numba is imported unless already set) and returns the
plain Python function when numba is missing, so the kernels stay callable (slowly) and the
Python reference paths stay usable. ``TASKQP_COMPILED=0`` in the environment turns the compiled
paths off by default (:data:`COMPILED_BY_DEFAULT`).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any, TypeVar

if os.environ.get("TASKQP_CACHE_DIR") and not os.environ.get("NUMBA_CACHE_DIR"):
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(os.environ["TASKQP_CACHE_DIR"], "numba")

try:
    import numba
except ImportError:  # pragma: no cover - numba is a dependency; the Python paths stay usable
    numba = None  # type: ignore[assignment]

F = TypeVar("F", bound=Callable[..., Any])

#: Whether numba imports (the compiled paths can run at all).
AVAILABLE = numba is not None
#: Whether the compiled paths are on unless a caller says otherwise.
COMPILED_BY_DEFAULT = AVAILABLE and os.environ.get("TASKQP_COMPILED", "1") != "0"


def njit(function: F) -> F:
    """``numba.njit(cache=True, nogil=True)`` of ``function`` (no fastmath: IEEE results equal
    to the Python reference's formulas), or ``function`` itself without numba.

    Args:
        function: a function written in numba's subset of Python and numpy.

    Returns:
        The compiled dispatcher (or the function).
    """
    if numba is None:  # pragma: no cover
        return function
    return numba.njit(cache=True, fastmath=False, nogil=True)(function)  # type: ignore[return-value]


__all__ = ["AVAILABLE", "COMPILED_BY_DEFAULT", "njit"]
