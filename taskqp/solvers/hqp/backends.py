"""QP backends for the HQP cascade: proxsuite dense (warm-started, one QP object per level) and
osqp / clarabel / daqp through qpsolvers. Each returns a :class:`~taskqp.solvers.hqp.problem.QPResult`
in one dual convention so that the cascade can check KKT residuals the same way for all.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import os
import sys
import warnings
from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from taskqp.errors import TaskqpError
from taskqp.solvers.hqp.problem import LevelQP, QPResult

#: Absolute tolerance asked of every backend (their defaults are too loose to compare solvers).
EPS_ABS = 1e-9

#: proxsuite's primal/dual infeasibility thresholds: 0, i.e. never declare either. Every QP of
#: the cascade is feasible by construction (the solution of the levels above satisfies it) and
#: strictly convex (H >= rho I), so neither certificate can be right; proxsuite then stops on
#: convergence or its iteration limit, and the cascade's KKT check decides. Its tests on the
#: dual iterates' steps fire on feasible degenerate levels even at 1e-12 (its default is
#: 1e-4): compare-solvers, seed 1, scenes 7, 21, 63 (reach), the attitude level with 12
#: equality rows on 13 variables (a segment of a line feasible; clarabel, daqp and osqp solve
#: it to 1e-16): PROXQP_PRIMAL_INFEASIBLE after 7-9 iterations, PROXQP_SOLVED in 12-14 without
#: the test (docs/performance.md, "HQP runs that failed").
INFEASIBILITY_TOLERANCE = 0.0

#: backend name -> (module to import, pip package) for the install hint.
REQUIREMENTS = {
    "proxqp": ("proxsuite", "proxsuite"),
    "osqp": ("osqp", "osqp"),
    "clarabel": ("clarabel", "clarabel"),
    "daqp": ("daqp", "daqp"),
    "daqp-hierarchical": ("daqp", "daqp"),
}
BACKENDS = tuple(REQUIREMENTS)


def require(backend: str) -> None:
    """Raise a TaskqpError saying what to install when ``backend``'s package is missing."""
    if backend not in REQUIREMENTS:
        raise TaskqpError(f"unknown HQP backend {backend!r}; valid backends: {', '.join(BACKENDS)}")
    module, package = REQUIREMENTS[backend]
    try:
        importlib.import_module(module)
        if backend in ("osqp", "clarabel", "daqp"):
            importlib.import_module("qpsolvers")
    except ImportError as err:
        extra = " qpsolvers" if backend in ("osqp", "clarabel", "daqp") else ""
        raise TaskqpError(
            f"HQP backend {backend!r} needs the {package!r} package: pip install {package}{extra}"
        ) from err


_LIBC = ctypes.CDLL(None)


@contextlib.contextmanager
def _silenced_stdout():
    """Silence the C library's stdout (OSQP 1.x prints "Polishing not needed" even when not
    verbose) by pointing file descriptor 1 at /dev/null for the call."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            try:
                yield
            finally:
                _LIBC.fflush(None)  # C stdio buffers what it printed: flush it into /dev/null
    finally:
        os.dup2(saved, 1)
        os.close(saved)


class QPBackend(ABC):
    """Solves one level's QP; ``slot`` identifies the level so a backend may keep state."""

    name: str

    @abstractmethod
    def solve(self, qp: LevelQP, slot: int, *, cold: bool = False) -> QPResult:
        """Solve ``qp``; ``cold`` forbids reusing anything from previous solves."""

    def reset(self) -> None:
        """Forget any state kept between solves (called when the hierarchy changes)."""


class ProxQPBackend(QPBackend):
    """proxsuite's dense ProxQP: a QP object per level, built once for its dimensions
    (n, n_eq, n_in) and afterwards updated and warm-started from the previous step's result."""

    name = "proxqp"

    def __init__(self, eps_abs: float = EPS_ABS, max_iter: int = 1_000) -> None:
        require(self.name)
        from proxsuite import proxqp

        self._proxqp = proxqp
        self.eps_abs = eps_abs
        self.max_iter = max_iter
        self._qps: dict[int, tuple[tuple[int, int, int], Any]] = {}  # proxsuite dense QP models
        self.builds = 0  # how many QP objects were (re)built: a warm-start health counter

    def reset(self) -> None:
        self._qps.clear()

    def _build(self, qp: LevelQP):
        n, n_eq, n_in = qp.shape
        model = self._proxqp.dense.QP(n, n_eq, n_in, True)
        settings = model.settings
        settings.eps_abs = self.eps_abs
        settings.eps_rel = 0.0
        settings.max_iter = self.max_iter
        settings.verbose = False
        # the cascade's QPs are feasible and strictly convex: no infeasibility certificate
        # (INFEASIBILITY_TOLERANCE)
        settings.check_duality_gap = True  # else a warm start may stop at the previous optimum
        settings.eps_duality_gap_abs = self.eps_abs
        settings.eps_duality_gap_rel = 0.0
        settings.eps_primal_inf = INFEASIBILITY_TOLERANCE
        settings.eps_dual_inf = INFEASIBILITY_TOLERANCE
        settings.initial_guess = self._proxqp.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
        model.init(qp.H, qp.g, *self._data(qp))
        self.builds += 1
        return model

    @staticmethod
    def _data(qp: LevelQP) -> tuple:
        eq = (qp.A, qp.b) if qp.A.shape[0] else (None, None)
        ineq = (qp.C, qp.l, qp.u) if qp.C.shape[0] else (None, None, None)
        return (*eq, *ineq, qp.lb, qp.ub)

    def solve(self, qp: LevelQP, slot: int, *, cold: bool = False) -> QPResult:
        entry = self._qps.get(slot)
        if cold or entry is None or entry[0] != qp.shape:
            model = self._build(qp)
            self._qps[slot] = (qp.shape, model)
        else:
            model = entry[1]
            model.update(qp.H, qp.g, *self._data(qp))
        model.solve()
        results = model.results
        n_in = qp.C.shape[0]
        status = results.info.status
        return QPResult(
            x=np.array(results.x),
            y=np.array(results.y) if qp.A.shape[0] else np.zeros(0),
            z=np.array(results.z[:n_in]),
            z_box=np.array(results.z[n_in:]),
            status=status.name,
            solved=status == self._proxqp.QPSolverOutput.PROXQP_SOLVED,
            iterations=int(results.info.iter),
        )


#: Settings passed to each qpsolvers backend: tight tolerances, so backends can be compared.
QPSOLVERS_SETTINGS: dict[str, dict[str, Any]] = {
    # ADMM at 1e-9 runs into its iteration limit on ill-conditioned levels (compare-solvers);
    # 1e-8 with polishing stays within the cascade's residual check
    "osqp": {"eps_abs": 10 * EPS_ABS, "eps_rel": 0.0, "polish": True, "max_iter": 200_000, "verbose": False},
    "clarabel": {"tol_gap_abs": EPS_ABS, "tol_gap_rel": 0.0, "tol_feas": EPS_ABS, "verbose": False},
    "daqp": {},
}


class QPSolversBackend(QPBackend):
    """osqp, clarabel or daqp through qpsolvers (CSC matrices for the sparse solvers).

    Two-sided rows l <= C x <= u are passed as G x <= h with the infinite sides left out.
    """

    SPARSE = ("osqp", "clarabel")

    def __init__(self, name: str) -> None:
        if name not in QPSOLVERS_SETTINGS:
            raise TaskqpError(f"qpsolvers backend must be one of {tuple(QPSOLVERS_SETTINGS)}, got {name!r}")
        require(name)
        import qpsolvers
        import scipy.sparse

        self.name = name
        self._qpsolvers = qpsolvers
        self._csc = scipy.sparse.csc_matrix if name in self.SPARSE else (lambda M: M)

    def solve(self, qp: LevelQP, slot: int, *, cold: bool = False) -> QPResult:
        upper = np.flatnonzero(np.isfinite(qp.u))
        lower = np.flatnonzero(np.isfinite(qp.l))
        G = np.vstack((qp.C[upper], -qp.C[lower]))
        h = np.concatenate((qp.u[upper], -qp.l[lower]))
        has_eq, has_in = qp.A.shape[0] > 0, G.shape[0] > 0
        problem = self._qpsolvers.Problem(
            self._csc(qp.H),
            qp.g,
            self._csc(G) if has_in else None,
            h if has_in else None,
            self._csc(qp.A) if has_eq else None,
            qp.b if has_eq else None,
            qp.lb,
            qp.ub,
        )
        quiet = _silenced_stdout() if self.name == "osqp" else contextlib.nullcontext()
        with warnings.catch_warnings(), quiet:
            warnings.simplefilter("ignore")  # the status is reported through QPResult instead
            solution = self._qpsolvers.solve_problem(
                problem, solver=self.name, **QPSOLVERS_SETTINGS[self.name]
            )
        n = qp.H.shape[0]
        if not solution.found or solution.x is None:
            nan = np.full(n, np.nan)
            return QPResult(
                nan,
                np.zeros(qp.A.shape[0]),
                np.zeros(qp.C.shape[0]),
                np.zeros(n),
                self._status(solution),
                False,
            )
        z = np.zeros(qp.C.shape[0])
        z_rows = np.zeros(G.shape[0]) if solution.z is None else np.asarray(solution.z)
        np.add.at(z, upper, z_rows[: upper.size])
        np.subtract.at(z, lower, z_rows[upper.size :])
        return QPResult(
            x=np.asarray(solution.x, dtype=float),
            y=np.zeros(0) if not has_eq or solution.y is None else np.asarray(solution.y),
            z=z,
            z_box=np.zeros(n) if solution.z_box is None else np.asarray(solution.z_box),
            status=self._status(solution),
            solved=True,
        )

    def _status(self, solution) -> str:
        extras = solution.extras or {}
        if "info" in extras:  # osqp
            return str(extras["info"].status)
        if "status" in extras:  # clarabel
            return str(extras["status"])
        return "found" if solution.found else "not found"


def make_backend(name: str, **options) -> QPBackend:
    """A per-level backend by name: "proxqp", "osqp", "clarabel" or "daqp".

    Args:
        name: the backend.
        **options: keyword arguments of :class:`ProxQPBackend` (``eps_abs``, ``max_iter``);
            the qpsolvers backends take none.

    Returns:
        The backend.
    """
    if name == "proxqp":
        unknown = set(options) - {"eps_abs", "max_iter"}
        if unknown:
            raise TaskqpError(f"proxqp backend options are eps_abs and max_iter, got {sorted(unknown)}")
        return ProxQPBackend(**options)
    if options:
        raise TaskqpError(f"backend {name!r} takes no options, got {sorted(options)}")
    if name in QPSOLVERS_SETTINGS:
        return QPSolversBackend(name)
    require(name)  # raises for unknown names
    raise TaskqpError(f"backend {name!r} solves the whole hierarchy at once; it has no per-level QP")


__all__ = ["BACKENDS", "EPS_ABS", "ProxQPBackend", "QPBackend", "QPSolversBackend", "make_backend", "require"]
