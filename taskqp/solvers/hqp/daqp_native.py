"""The whole hierarchy in one call to DAQP's native hierarchical least squares.

DAQP takes the constraint rows of every priority level at once (``break_points``: the row at
which each level ends) and minimises each level's violation lexicographically, the levels
above kept at their optimum (darnstrom.github.io/daqp, "Hierarchical QP"). qpsolvers does not
pass ``break_points`` through, so this calls ``daqp.solve`` directly.

DAQP measures a level's violation with every row scaled to unit norm. To minimise the same
||A_i zeta - r_i||^2 as the cascade (taskqp.solvers.hqp.problem), the equality tasks' rates become
variables y = A zeta, with unit rows y_j = r_j at their level; likewise u = W^(1/2) zeta for
the last, minimum-norm level u = 0. Set-based rows stay as they are, c zeta within [lo, hi]:
their violation is measured in units of ||c|| (the cascade's slack when one row of a level is
violated; a different weighting when several rows of one level are violated at once).
Levels, from the top: velocity bounds, the definitions of y and u (both always satisfiable),
the hierarchy's levels, the minimum-norm level.
"""

from __future__ import annotations

from ctypes import c_int

import numpy as np

from taskqp.solvers.hqp.backends import require
from taskqp.solvers.hqp.problem import LevelRows, minimum_norm_rows

#: DAQP's infinity (its bounds are finite numbers).
DAQP_INF = 1e30
#: H = rho I of DAQP's problem. Its levels are solved exactly whatever rho (the explicit
#: minimum-norm level does the selection); rho only conditions the factorisations, and values
#: below ~1e-6 make them lose accuracy.
DAQP_REGULARIZATION = 1e-4
#: Feasibility/optimality tolerances asked of DAQP (its defaults are 1e-6).
DAQP_TOLERANCE = 1e-10
#: Exit flags of DAQP (darnstrom.github.io/daqp/parameters); 2 = some soft level was relaxed.
EXIT_FLAGS = {
    2: "soft optimal",
    1: "optimal",
    -1: "infeasible",
    -2: "cycling detected",
    -3: "unbounded problem",
    -4: "iteration limit reached",
    -5: "nonconvex problem",
    -6: "initial working set overdetermined",
}


def exit_status(flag: int) -> str:
    return f"{EXIT_FLAGS.get(flag, 'unknown')} (exitflag {flag})"


class DAQPHierarchy:
    """Builds and solves the single hierarchical problem; ``solve`` returns (zeta, status, ok)."""

    name = "daqp-hierarchical"

    def __init__(self) -> None:
        require(self.name)
        import daqp

        self._daqp = daqp

    def problem(self, levels: tuple[LevelRows, ...], weights: np.ndarray, limits: np.ndarray):
        """(H, f, A, bupper, blower, sense, break_points) of DAQP's problem (module doc)."""
        nv = weights.size
        levels = tuple(rows for rows in levels if rows.m or rows.k)
        # y = [A zeta (the equality tasks' rates); W^(1/2) zeta (for the minimum-norm level)]
        A_y = np.vstack([rows.A for rows in levels] + [np.diag(np.sqrt(weights))])
        n_y = A_y.shape[0]
        n = nv + n_y
        blocks = [np.hstack((-A_y, np.eye(n_y)))]
        upper, lower = [np.zeros(n_y)], [np.zeros(n_y)]
        ends = [nv, nv + n_y]  # bounds level, then the y definitions
        offset = 0
        for rows in (*levels, minimum_norm_rows(nv, len(levels))):
            m = rows.m if rows.index < len(levels) else nv
            block = np.zeros((m + rows.k, n))
            block[:m, nv + offset : nv + offset + m] = np.eye(m)
            block[m:, :nv] = rows.C
            offset += m
            blocks.append(block)
            r = rows.r if rows.m == m else np.zeros(m)
            upper += [r, rows.upper]
            lower += [r, rows.lower]
            ends.append(ends[-1] + m + rows.k)
        bound = np.minimum(limits, DAQP_INF)
        bupper = np.minimum(np.concatenate([bound, *upper]), DAQP_INF)
        blower = np.maximum(np.concatenate([-bound, *lower]), -DAQP_INF)
        sense = np.zeros(bupper.size, dtype=c_int)
        sense[nv : nv + n_y] = 5  # equality: the definitions of y
        H = DAQP_REGULARIZATION * np.eye(n)
        return H, np.zeros(n), np.vstack(blocks), bupper, blower, sense, np.array(ends, dtype=np.intc)

    def solve(
        self, levels: tuple[LevelRows, ...], weights: np.ndarray, limits: np.ndarray
    ) -> tuple[np.ndarray, str, bool, int]:
        """(zeta, status, ok, iterations) for the evaluated levels."""
        H, f, A, bupper, blower, sense, break_points = self.problem(levels, weights, limits)
        x, _, flag, info = self._daqp.solve(
            H,
            f,
            A,
            bupper,
            blower,
            sense,
            break_points=break_points,
            primal_tol=DAQP_TOLERANCE,
            dual_tol=DAQP_TOLERANCE,
        )
        nv = weights.size
        return (
            np.asarray(x[:nv], dtype=float).copy(),
            exit_status(int(flag)),
            flag > 0,
            int(info["iterations"]),
        )


__all__ = ["DAQPHierarchy", "exit_status"]
