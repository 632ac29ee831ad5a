"""Scene functions for the campaign fault tests (importable by spawned workers)."""

import ctypes
import os
import time


def square(x: int) -> int:
    return x * x


def faulty(x: int) -> int:
    """Scene 3 raises, scene 5 exits the process, scene 7 segfaults; the others return x * x."""
    if x == 3:
        raise RuntimeError("scene three is broken")
    if x == 5:
        os._exit(7)
    if x == 7:
        ctypes.string_at(0)  # reads address 0: SIGSEGV
    return x * x


def slow(x: int) -> int:
    """Fast for the first scenes, then slow enough that a campaign is still running."""
    time.sleep(0.05 if x < 4 else 30.0)
    return x
