"""How smooth a solver's velocity reference is: the chattering of thesis §4.2's metric I.

A kinematic controller's output zeta_d feeds the dynamic controller at every step; a reference
that jumps between its velocity limits from one step to the next ("chattering", bang-bang) is
what §4.2 rejects in a damping strategy (Table 4.1, metric I), whatever the final error.

The chatter index of a run is the median, over the steps of its last CHATTER_WINDOW fraction, of
max_i |zeta_i[k] - zeta_i[k-1]| / b_i: the largest change of one component in one step, as a
fraction of that component's velocity bound b_i (the shared default bounds,
taskqp.solvers.base.velocity_bounds; components without a bound are left out). A settled robot
or a smooth motion gives ~0 (a change of 1e-3 b per 10 ms step is an acceleration of 0.1 b/s);
a reference flipping between +b and -b gives 2. Runs above CHATTER_THRESHOLD are counted as
chattering.
"""

from __future__ import annotations

import numpy as np

#: The last fraction of the run over which the index is taken (where the runs have settled).
CHATTER_WINDOW = 0.25
#: A run chatters when its index exceeds this (a tenth of a velocity bound per step).
CHATTER_THRESHOLD = 0.1


def chatter_index(zeta: np.ndarray, bounds: np.ndarray, window: float = CHATTER_WINDOW) -> float:
    """The chatter index of a run (module docstring).

    Args:
        zeta: the logged references, shape (steps, nv) [m/s, rad/s].
        bounds: the velocity bounds b (nv,) (inf: not counted).
        window: the fraction of the run, at its end, the median is taken over.

    Returns:
        The index (0 for a run of fewer than two steps in the window or with no bounded component).
    """
    zeta = np.asarray(zeta, dtype=float)
    bounds = np.asarray(bounds, dtype=float)
    counted = np.isfinite(bounds) & (bounds > 0)
    start = int(np.floor((1.0 - window) * zeta.shape[0]))
    tail = zeta[start:, counted]
    if tail.shape[0] < 2 or tail.shape[1] == 0:
        return 0.0
    jumps = np.abs(np.diff(tail, axis=0)) / bounds[counted]
    return float(np.median(jumps.max(axis=1)))
