"""Build the hierarchical QP (thesis §2.4.6): assemble one QP per level from the tasks' rows
(:mod:`taskqp.solvers.evaluation`), check a QP's KKT residuals. Building is kept apart from
solving (taskqp.solvers.hqp.cascade) so tests and benchmarks can inspect or replay the problems.

Per level i, with variables x = [zeta (nv); v (k_i)]:

    min  1/2 ||A_i zeta - r_i||^2 + 1/2 ||v||^2 + 1/2 zeta^T diag(rho) zeta
    s.t. E zeta = E zeta_{i-1}                      (task rates of the equality levels above)
         l_j + v*_j <= C_j zeta <= u_j + v*_j       (set-based rows above, optimal slacks kept,
                                                    widened by INHERITED_TOLERANCE)
         lo_i <= C_i zeta - v <= hi_i               (this level's set-based rows, slack v)
         -b <= zeta <= b                            (velocity limits, hard)

and, after the last level, min 1/2 zeta^T W zeta under all the levels' constraints (the
minimum-norm solution among the lexicographic optima, as STPIK's pseudo-inverses give it).

A_i stacks the level's equality-task Jacobians and r_i their CLIK references (Eq. 2.43). A
set-based task with value sigma is the inequality on its next-step value
sigma_s,l <= sigma + C zeta dt <= sigma_s,u (its safety thresholds, Fig. 4.1), written in
rate units: lo = (sigma_s,l - sigma)/dt, hi = (sigma_s,u - sigma)/dt. rho (small) keeps every
QP strictly convex; it need not pick anything, since what a level passes down (A_i zeta and
the slacks v*) is unique, and the last level picks the minimum-norm solution.

A constraint that binds at a level's optimum with a nonzero multiplier binds at all its optima,
so the levels below freeze it: its row joins E (and a frozen velocity bound joins E as e_j).
Without this, a level that saturates bounds leaves the next one a degenerate feasible set (more
active constraints than variables) on which solvers fail.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from taskqp.errors import SolverError
from taskqp.solvers.evaluation import Evaluation, LevelRows, evaluate, rate_bounds

#: The set-based rows passed down are widened by this [rate units] on both sides. The solution
#: of a level satisfies its constraints only to the solver's tolerance, and where a bound is
#: tight and its row lies in the span of the task rates fixed above, that rounding would make
#: the next QP infeasible; the widening keeps every QP feasible by construction.
INHERITED_TOLERANCE = 1e-9
#: A constraint within ACTIVE_TOLERANCE of its bound with a multiplier above DUAL_TOLERANCE
#: is strictly active (see :func:`strictly_active`).
ACTIVE_TOLERANCE = 1e-6
DUAL_TOLERANCE = 1e-7
#: Singular values of the stacked equality rows below this (relative to the largest) count as
#: zero: those directions are dropped from E.
DEPENDENCE_TOLERANCE = 1e-9


@dataclass
class LevelQP:
    """min 1/2 x^T H x + g^T x  s.t.  A x = b,  l <= C x <= u,  lb <= x <= ub  (dense)."""

    H: np.ndarray
    g: np.ndarray
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lb: np.ndarray
    ub: np.ndarray

    @property
    def shape(self) -> tuple[int, int, int]:
        """(n, n_eq, n_in): the dimensions a warm-started backend is built for."""
        return self.H.shape[0], self.A.shape[0], self.C.shape[0]


@dataclass(frozen=True)
class QPResult:
    """A backend's answer in one convention: H x + g + A^T y + C^T z + z_box = 0 at the optimum."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    z_box: np.ndarray
    status: str
    solved: bool
    iterations: int = 0


def _complementarity(value: np.ndarray, lower: np.ndarray, upper: np.ndarray, dual: np.ndarray) -> float:
    """max |dual| x (distance to the bound its sign names): a positive multiplier belongs to
    the upper bound, a negative one to the lower; on an infinite bound the multiplier counts
    whole (distance 1), so round-off multipliers there stay negligible."""
    gap = np.where(dual > 0, upper - value, value - lower)
    gap[~np.isfinite(gap)] = 1.0
    return float(np.max(np.abs(dual * gap), initial=0.0))


def kkt_residuals(qp: LevelQP, result: QPResult) -> tuple[float, float]:
    """(primal, dual) residuals in the infinity norm: constraint violation; and the larger of
    stationarity and complementarity (a warm start can return the previous optimum, feasible
    and stationary for the new data, with multipliers on constraints no longer active)."""
    x = result.x
    value = np.concatenate((qp.C @ x, x))
    lower = np.concatenate((qp.l, qp.lb))
    upper = np.concatenate((qp.u, qp.ub))
    primal = float(np.max(np.maximum(lower - value, value - upper), initial=0.0))
    if qp.A.shape[0]:
        primal = max(primal, float(np.max(np.abs(qp.A @ x - qp.b))))
    stationarity = qp.H @ x + qp.g + qp.A.T @ result.y + qp.C.T @ result.z + result.z_box
    complementarity = _complementarity(value, lower, upper, np.concatenate((result.z, result.z_box)))
    return primal, max(float(np.max(np.abs(stationarity), initial=0.0)), complementarity)


class Constraints:
    """What the levels above a level pass down: the equality rows E (task Jacobians, dependent
    rows dropped) and the set-based rows with their slack-shifted bounds."""

    def __init__(self, nv: int, singular_threshold: float = 0.0) -> None:
        self.nv = nv
        self.singular_threshold = singular_threshold
        self._equality_rows: list[np.ndarray] = []
        self.E = np.zeros((0, nv))
        self.C = np.zeros((0, nv))
        self.l = np.zeros(0)
        self.u = np.zeros(0)

    @property
    def rank(self) -> int:
        return self.E.shape[0]

    def add_equality(self, A: np.ndarray) -> None:
        """Keep A zeta fixed from now on. While the stacked rows are well conditioned they are
        kept as they are (smooth in time, good for warm starts); otherwise E becomes the
        orthonormal basis of their row space along singular values above
        ``singular_threshold`` (sqrt(rho): directions the Tikhonov term dominates were not
        tracked by the level anyway) and DEPENDENCE_TOLERANCE * s_max."""
        if not A.shape[0] or self.rank == self.nv:
            return
        stacked = np.vstack(self._equality_rows + [A])
        _, s, Vt, info = lapack.dgesdd(stacked, full_matrices=0)
        if info != 0:
            raise SolverError(f"SVD of the equality rows failed (LAPACK dgesdd info={info})")
        keep = s > max(DEPENDENCE_TOLERANCE * float(s[0]), self.singular_threshold)
        if np.all(keep) and s.size == stacked.shape[0]:
            self._equality_rows.append(A)
            self.E = stacked
        else:
            self.E = Vt[keep]
            self._equality_rows = [self.E]

    def add_inequality(self, C: np.ndarray, lower: np.ndarray, upper: np.ndarray, slack: np.ndarray) -> None:
        """Keep the set-based rows within their bounds shifted by the optimal slacks v*."""
        if not C.shape[0]:
            return
        self.C = np.vstack((self.C, C))
        self.l = np.concatenate((self.l, lower + slack - INHERITED_TOLERANCE))
        self.u = np.concatenate((self.u, upper + slack + INHERITED_TOLERANCE))

    def freeze(self, rows: np.ndarray, inequalities: np.ndarray) -> None:
        """Keep ``rows`` zeta at its current value (as equality rows) and drop the bounds of the
        inherited set-based rows ``inequalities`` (indices), which those rows now hold."""
        self.add_equality(rows)
        self.l[inequalities] = -np.inf
        self.u[inequalities] = np.inf


def strictly_active(qp: LevelQP, result: QPResult, nv: int) -> tuple[np.ndarray, np.ndarray]:
    """(rows of C, variables among the first nv) whose constraint binds with a nonzero
    multiplier: every optimum of the QP keeps them active (the multipliers of a convex QP hold
    for all its optimal points), so the levels below may freeze them."""
    x = result.x
    Cx = qp.C @ x
    at_bound = (np.abs(Cx - qp.l) <= ACTIVE_TOLERANCE) | (np.abs(Cx - qp.u) <= ACTIVE_TOLERANCE)
    rows = np.flatnonzero(at_bound & (np.abs(result.z) > DUAL_TOLERANCE))
    xz = x[:nv]
    at_box = (np.abs(xz - qp.lb[:nv]) <= ACTIVE_TOLERANCE) | (np.abs(xz - qp.ub[:nv]) <= ACTIVE_TOLERANCE)
    variables = np.flatnonzero(at_box & (np.abs(result.z_box[:nv]) > DUAL_TOLERANCE))
    return rows, variables


def slack_of(C: np.ndarray, lower: np.ndarray, upper: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """v = C zeta - clip(C zeta, lower, upper): how far each row lies outside its bounds."""
    Cz = C @ zeta
    return Cz - np.clip(Cz, lower, upper)


def minimum_norm_rows(nv: int, index: int) -> LevelRows:
    """The last level: zeta = 0 (the regularisation task; with H = W it picks the minimum
    W-norm solution among all the levels' optima)."""
    return LevelRows(
        index=index,
        equality_names=("minimum-norm",),
        A=np.zeros((0, nv)),
        r=np.zeros(0),
        set_names=(),
        C=np.zeros((0, nv)),
        lower=np.zeros(0),
        upper=np.zeros(0),
    )


def assemble(
    rows: LevelRows, above: Constraints, zeta: np.ndarray, regularization: np.ndarray, limits: np.ndarray
) -> LevelQP:
    """The QP of one level (module docstring), given the constraints of the levels above and
    their solution ``zeta``; ``regularization`` is rho (nv,), ``limits`` b (nv,) (inf = none).
    For the last, minimum-norm level pass its rows with ``regularization`` = W."""
    nv, k = above.nv, rows.k
    n = nv + k
    H = np.zeros((n, n))
    H[:nv, :nv] = rows.A.T @ rows.A
    H[:nv, :nv] += np.diag(regularization)
    H[nv:, nv:] = np.eye(k)
    g = np.zeros(n)
    g[:nv] = -(rows.A.T @ rows.r)
    A = np.zeros((above.rank, n))
    A[:, :nv] = above.E
    C = np.zeros((above.C.shape[0] + k, n))
    C[: above.C.shape[0], :nv] = above.C
    C[above.C.shape[0] :, :nv] = rows.C
    C[above.C.shape[0] :, nv:] = -np.eye(k)
    lb = np.concatenate((-limits, np.full(k, -np.inf)))
    ub = np.concatenate((limits, np.full(k, np.inf)))
    return LevelQP(
        H=H,
        g=g,
        A=A,
        b=above.E @ zeta,
        C=C,
        l=np.concatenate((above.l, rows.lower)),
        u=np.concatenate((above.u, rows.upper)),
        lb=lb,
        ub=ub,
    )


__all__ = [
    "Constraints",
    "Evaluation",
    "LevelQP",
    "LevelRows",
    "QPResult",
    "assemble",
    "evaluate",
    "kkt_residuals",
    "minimum_norm_rows",
    "rate_bounds",
    "slack_of",
    "strictly_active",
]
