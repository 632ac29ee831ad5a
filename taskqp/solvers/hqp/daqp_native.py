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

A step's rows are written into the problem either level by level from
:class:`~taskqp.solvers.evaluation.LevelRows` (:meth:`DAQPHierarchy.solve`) or, from the compiled
evaluation's stacked buffers (:class:`taskqp.solvers.hqp.compiled_rows.BoundsTable`), by one
numba call (:meth:`DAQPHierarchy.fill_kept`, or within the compiled evaluation:
:mod:`taskqp.solvers.hqp.compiled_step`); both write the same numbers.
"""

from __future__ import annotations

from ctypes import c_int
from typing import Any

import numpy as np

from robots.jit import njit
from taskqp.solvers.hqp.backends import require
from taskqp.solvers.hqp.problem import LevelRows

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


#: The status strings of the exit flags met (:func:`exit_status`; a hot path may read it first).
STATUS_TEXTS: dict[int, str] = {}


def exit_status(flag: int) -> str:
    """DAQP's exit flag as a status string, e.g. "optimal (exitflag 1)"."""
    status = STATUS_TEXTS.get(flag)
    if status is None:
        status = STATUS_TEXTS[flag] = f"{EXIT_FLAGS.get(flag, 'unknown')} (exitflag {flag})"
    return status


class _Template:
    """DAQP's problem for one layout of the hierarchy (rows per level), preallocated: a step
    writes only what changes (the equality Jacobians in the y definitions, the set-based rows,
    the reference rates and rate bounds) into the arrays, in place."""

    def __init__(self, layout: tuple[tuple[int, int], ...], weights: np.ndarray, limits: np.ndarray) -> None:
        nv = weights.size
        m_total = sum(m for m, _ in layout)
        n_y = m_total + nv
        n = nv + n_y
        self.layout, self.nv, self.n_y = layout, nv, n_y
        rows = nv + n_y + sum(m + k for m, k in layout) + nv
        # the first nv rows of the bounds are DAQP's simple bounds on zeta: A starts after them
        self.A = np.zeros((rows - nv, n))
        self.bupper = np.zeros(rows)
        self.blower = np.zeros(rows)
        self.sense = np.zeros(rows, dtype=c_int)
        self.H = DAQP_REGULARIZATION * np.eye(n)
        self.f = np.zeros(n)
        bound = np.minimum(limits, DAQP_INF)
        self.bupper[:nv], self.blower[:nv] = bound, -bound  # level 0: the velocity bounds
        # level 1: y = [A zeta; W^(1/2) zeta] (equalities); the A rows are written per step
        self.A[:n_y, nv:] = np.eye(n_y)
        self.A[m_total:n_y, :nv] = -np.diag(np.sqrt(weights))
        self.sense[nv : nv + n_y] = 5
        ends = [nv, nv + n_y]
        self.equality_slices, self.set_slices = [], []
        row, offset = nv + n_y, 0
        for m, k in (*layout, (nv, 0)):  # the hierarchy's levels, then the minimum-norm level
            self.A[row - nv : row - nv + m, nv + offset : nv + offset + m] = np.eye(m)
            self.equality_slices.append(slice(row, row + m))
            self.set_slices.append(slice(row + m, row + m + k))
            row += m + k
            offset += m
            ends.append(row)
        self.break_points = np.array(ends, dtype=np.intc)
        #: the bound rows of the stacked equality rows and of the stacked set-based rows, in order
        self.equality_rows = np.array(
            [i for s in self.equality_slices[:-1] for i in range(s.start, s.stop)], dtype=np.int64
        )
        self.set_rows = np.array([i for s in self.set_slices for i in range(s.start, s.stop)], dtype=np.int64)
        self.model: Any = None  # the daqp.Model solving this layout's problem, set up on first use
        #: (W, b) (2 nv,), copies of what the template was built for: a step reuses the template
        #: only with these (taskqp.solvers.hqp.compiled_rows.evaluate_and_fill)
        self.key = np.concatenate((weights, limits)).astype(np.float64)
        #: (A, bupper, blower, equality_rows, set_rows, key): the arrays a stacked step is
        #: written into, and the template's key (evaluate_and_fill's last arguments)
        self.fill_arguments = (self.A, self.bupper, self.blower, self.equality_rows, self.set_rows, self.key)

    @property
    def problem(self) -> tuple:
        """(H, f, A, bupper, blower, sense, break_points), the arrays themselves."""
        return self.H, self.f, self.A, self.bupper, self.blower, self.sense, self.break_points

    def fill(self, levels: tuple[LevelRows, ...]) -> None:
        """Write this step's rows and bounds (the levels must have the template's layout)."""
        nv, A, upper, lower = self.nv, self.A, self.bupper, self.blower
        row = 0  # the y definitions' rows of A, level by level
        for index, rows in enumerate(levels):
            m = rows.m
            if m:
                np.negative(rows.A, out=A[row : row + m, :nv])
                eq = self.equality_slices[index]
                upper[eq] = rows.r
                lower[eq] = rows.r
                row += m
            if rows.k:
                rs = self.set_slices[index]
                A[rs.start - nv : rs.stop - nv, :nv] = rows.C
                np.minimum(rows.upper, DAQP_INF, out=upper[rs])
                np.maximum(rows.lower, -DAQP_INF, out=lower[rs])


def _fill_packed(
    A: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
    equality_rows: np.ndarray,
    set_rows: np.ndarray,
    A_eq: np.ndarray,
    r_eq: np.ndarray,
    C: np.ndarray,
    c_lower: np.ndarray,
    c_upper: np.ndarray,
) -> None:
    """:meth:`_Template.fill` from stacked rows: the y definitions' rows -A_eq (the first rows of
    A), the references r_eq as both bounds of their rows ``equality_rows``, the first
    len(set_rows) set-based rows of C with their bounds (within DAQP's infinity) at
    ``set_rows`` (A's row = bound row - nv)."""
    nv = A_eq.shape[1]
    n_bounds = upper.shape[0] - A.shape[0]
    for i in range(A_eq.shape[0]):
        for c in range(nv):
            A[i, c] = -A_eq[i, c]
        upper[equality_rows[i]] = r_eq[i]
        lower[equality_rows[i]] = r_eq[i]
    for j in range(set_rows.shape[0]):
        row = set_rows[j]
        for c in range(nv):
            A[row - n_bounds, c] = C[j, c]
        upper[row] = min(c_upper[j], DAQP_INF)
        lower[row] = max(c_lower[j], -DAQP_INF)


fill_packed = njit(_fill_packed)

#: Templates kept per hierarchy (one per layout met: the set-based rows kept vary with the
#: state, taskqp.solvers.hqp.rows); beyond this many the cache starts afresh.
MAX_TEMPLATES = 32


class DAQPHierarchy:
    """Builds and solves the single hierarchical problem; ``solve`` returns (zeta, status, ok).

    The problem is built in place in a :class:`_Template` per layout (rows per level), kept
    while the weights and the velocity limits stay the same; each template keeps its own
    ``daqp.Model`` (DAQP's workspace, allocated once), updated with the step's rows and solved
    from scratch (the working set is reset every step: the same answer as ``daqp.solve``)."""

    name = "daqp-hierarchical"

    def __init__(self) -> None:
        require(self.name)
        import daqp

        self._daqp = daqp
        self._templates: dict[tuple, _Template] = {}
        self._key: tuple[bytes, bytes] | None = None

    def _template(self, layout: tuple, weights: np.ndarray, limits: np.ndarray) -> _Template:
        key = (weights.tobytes(), limits.tobytes())
        if key != self._key or (len(self._templates) >= MAX_TEMPLATES and layout not in self._templates):
            self._templates.clear()
            self._key = key
        template = self._templates.get(layout)
        if template is None:
            template = self._templates[layout] = _Template(layout, weights, limits)
        return template

    def _filled(self, levels: tuple[LevelRows, ...], weights: np.ndarray, limits: np.ndarray) -> _Template:
        levels = tuple(rows for rows in levels if rows.m or rows.k)
        template = self._template(tuple((rows.m, rows.k) for rows in levels), weights, limits)
        template.fill(levels)
        return template

    def problem(self, levels: tuple[LevelRows, ...], weights: np.ndarray, limits: np.ndarray):
        """(H, f, A, bupper, blower, sense, break_points) of DAQP's problem (module doc); the
        arrays are the template's, overwritten by the next call with the same layout."""
        return self._filled(levels, weights, limits).problem

    def solve_problem(self, problem: tuple) -> tuple:
        """DAQP's own solve of a built :meth:`problem` (what ``taskqp bench hqp`` times raw).

        Args:
            problem: (H, f, A, bupper, blower, sense, break_points).

        Returns:
            daqp.solve's (x, fval, exitflag, info).
        """
        H, f, A, bupper, blower, sense, break_points = problem
        return self._daqp.solve(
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

    def _solve_in_model(self, template: _Template) -> tuple:
        """:meth:`solve_problem` of the template's problem in its reusable ``daqp.Model``
        (the same answer, bitwise: the model is updated with every row and the cold working set)."""
        t = template
        if t.model is None:
            model = self._daqp.Model()
            flag, _ = model.setup(t.H, t.f, t.A, t.bupper, t.blower, t.sense, break_points=t.break_points)
            if flag < 0:
                return self.solve_problem(t.problem)
            model.settings = {"primal_tol": DAQP_TOLERANCE, "dual_tol": DAQP_TOLERANCE}
            t.model = model
        # the model's arrays are the template's own (daqp.Model keeps contiguous float64 arrays
        # as given): ``bupper`` flags both bounds for the update (blower is the same array, filled)
        elif t.model.update(A=t.A, bupper=t.bupper, sense=t.sense) < 0:
            t.model = None
            return self.solve_problem(t.problem)
        return t.model.solve()

    def template_for(self, layout: tuple, weights: np.ndarray, limits: np.ndarray) -> _Template:
        """The problem template of a layout ((equality rows, set-based rows) per level that has
        any), built on first use and kept while the weights and velocity limits stay the same."""
        return self._template(layout, weights, limits)

    def fill_kept(self, template: _Template, table) -> None:
        """Write the compiled evaluation's step (a :class:`taskqp.solvers.hqp.compiled_rows.BoundsTable`
        holding rows of the template's layout) into the template, in one call: the numbers
        :meth:`solve` writes from the same rows."""
        t = template
        fill_packed(
            t.A,
            t.bupper,
            t.blower,
            t.equality_rows,
            t.set_rows,
            table.A,
            table.r,
            table.C,
            table.lower,
            table.upper,
        )

    def solve_template(self, template: _Template) -> tuple:
        """DAQP's solve of a filled template in its reusable ``daqp.Model`` (:meth:`solve`'s
        solve: the same answer as :meth:`solve_problem`, without allocating a workspace).

        Returns:
            DAQP's (x, fval, exitflag, info) (x: the lifted variable, zeta its first nv entries).
        """
        return self._solve_in_model(template)

    def solve(
        self, levels: tuple[LevelRows, ...], weights: np.ndarray, limits: np.ndarray
    ) -> tuple[np.ndarray, str, bool, int]:
        """(zeta, status, ok, iterations) for the evaluated levels."""
        x, _, flag, info = self._solve_in_model(self._filled(levels, weights, limits))
        return (
            x[: weights.size].copy(),
            exit_status(int(flag)),
            flag > 0,
            int(info["iterations"]),
        )


__all__ = ["STATUS_TEXTS", "DAQPHierarchy", "exit_status", "fill_packed"]
