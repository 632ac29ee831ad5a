"""Set-based Task-Priority Inverse Kinematics (thesis §2.4.5, §4.1): the solver tying the parts.

Each step:

1. every enabled task is evaluated once (:class:`taskqp.solvers.evaluation.Evaluator`):
   equality tasks give the CLIK reference of Eq. (2.43); a set-based task past an activation
   threshold becomes an equality task whose desired value is its safety threshold (Eq. 4.1);
   the others are left out;
2. with no set-based task active, the recursion of Eq. (2.48-2.50) with damped least squares
   (:mod:`taskqp.solvers.stpik.levels`); otherwise the activation tree and its search
   (Algorithm 1, :mod:`taskqp.solvers.stpik.tree`);
3. the solution is limited to the joint and vehicle velocity limits
   (:mod:`taskqp.solvers.stpik.saturation`).

Weighted pseudo-inverse (Eq. 2.41): with ``weights`` W = diag(w), the hierarchy is solved in
y = W^(1/2) zeta, i.e. with Jacobians J W^(-1/2); norms ("highest-norm") are ||y||.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from robots.validation import as_vector
from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.base import velocity_bounds
from taskqp.solvers.damping.base import DampingStrategy, default_damping
from taskqp.solvers.evaluation import ActiveRow, Evaluator
from taskqp.solvers.report import STPIKReport
from taskqp.solvers.stpik.levels import Block, LevelRecursion
from taskqp.solvers.stpik.saturation import SATURATIONS, over_limits, saturate_in_null_space, uniform_scale
from taskqp.solvers.stpik.tree import (
    FAST_ENUMERATION_LIMIT,
    NORM_TIE_TOLERANCE,
    ActivationTree,
    search_exhaustive,
    search_fast,
)

SEARCHES = ("fast", "exhaustive")


class STPIK:
    """``STPIK(hierarchy, ...).solve(state, t) -> STPIKReport`` (``report.zeta``, shape (nv,)).

    Parameters: ``damping`` a :class:`~taskqp.solvers.damping.base.DampingStrategy` or a
    registered name ("none", "deo-walker", "per-joint", ... see
    ``taskqp.solvers.damping.strategies.STRATEGIES``) for every level, or a sequence of one per
    level (default: the robust singular-region damping); ``weights`` the diagonal of W in
    Eq. (2.41) (nv,), e.g. larger on the vehicle to make the arm do the work; ``search`` "fast"
    or "exhaustive" (:mod:`taskqp.solvers.stpik.tree`); ``velocity_limits`` bounds on |zeta|
    (nv,) [m/s, rad/s] (default: vehicle unbounded, joints from the arm; pass np.inf to
    disable); ``max_norm`` the bound ||zeta||_max that norm-based damping strategies read;
    ``saturation`` "scale" (default, as the thesis) or "null-space"
    (:mod:`taskqp.solvers.stpik.saturation`).
    """

    name = "stpik"

    def __init__(
        self,
        hierarchy: Hierarchy,
        *,
        damping: DampingStrategy | str | Sequence[DampingStrategy | str] | None = None,
        weights=None,
        search: str = "fast",
        velocity_limits=None,
        max_norm: float = np.inf,
        saturation: str = "scale",
    ) -> None:
        if not isinstance(hierarchy, Hierarchy):
            raise TaskqpError(f"STPIK needs a taskqp.Hierarchy, got {type(hierarchy).__name__}")
        if search not in SEARCHES:
            raise TaskqpError(f"search must be one of {SEARCHES}, got {search!r}")
        if saturation not in SATURATIONS:
            raise TaskqpError(f"saturation must be one of {SATURATIONS}, got {saturation!r}")
        self.saturation = saturation
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        nv = self.robot.nv
        self.search = search
        self._search = search_exhaustive if search == "exhaustive" else search_fast
        strategies = _resolve_damping(damping)
        w = np.ones(nv) if weights is None else as_vector(weights, nv, "weights")
        if np.any(w <= 0):
            raise TaskqpError(f"weights must be > 0, got {w}")
        self._w_inv_sqrt = 1.0 / np.sqrt(w)
        self._weighted = weights is not None
        self.velocity_limits = velocity_bounds(self.robot, velocity_limits)
        self._limits_y = self.velocity_limits / self._w_inv_sqrt  # |zeta_i| <= b_i <=> |y_i| <= sqrt(w_i) b_i
        self.max_norm = float(max_norm)
        self._inverse_limits = 1.0 / self.velocity_limits
        self._recursion = LevelRecursion(strategies, nv, self.max_norm, self._limits_y)
        self._evaluator = Evaluator(hierarchy, set_based="activated")
        self._label = f"{self.name}-{self.search}"

    def _weigh(self, evaluation) -> tuple[Sequence[Block], Sequence[ActiveRow]]:
        """The equality blocks per level and the active rows, in y coordinates (Eq. 2.41)."""
        active = evaluation.active_rows
        if not self._weighted:
            return evaluation.equality, active
        w = self._w_inv_sqrt
        equality = [None if block is None else (block[0] * w, block[1]) for block in evaluation.equality]
        return equality, [ActiveRow(a.level, a.name, a.row * w, a.rate, a.side) for a in active]

    def solve(self, state, t: float = 0.0) -> STPIKReport:
        """One STPIK step.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.

        Returns:
            The :class:`~taskqp.solvers.report.STPIKReport` (``zeta`` (nv,) [m/s, rad/s]).

        Raises:
            SolverError: a task is malformed (non-finite, wrong Jacobian shape) or the solution
                is not finite.
        """
        start = time.perf_counter()
        evaluation = self._evaluator.evaluate(state, t)
        equality, active = self._weigh(evaluation)
        if active:
            tree = ActivationTree(self._recursion, equality, active)
            flags, node, evaluated, admissible = self._search(tree)
        else:
            flags, node, evaluated, admissible = (), self._recursion.solve(equality), 1, True
        zeta = node.y * self._w_inv_sqrt if self._weighted else node.y.copy()
        if not math.isfinite(zeta.sum()):
            raise SolverError("STPIK produced a non-finite solution; check the tasks' Jacobians and gains")
        held: tuple[int, ...] = ()
        if self.saturation == "null-space" and over_limits(zeta, self._inverse_limits):
            zeta, held = saturate_in_null_space(
                self._recursion,
                equality,
                active,
                flags,
                zeta,
                self._inverse_limits,
                self._w_inv_sqrt if self._weighted else None,
            )
        zeta, scale = uniform_scale(zeta, self._inverse_limits)
        return STPIKReport(
            zeta=zeta,
            solver=self._label,
            active=evaluation.active,
            branch=tuple(a.name for a, on in zip(active, flags) if on),
            branches_evaluated=evaluated,
            admissible=admissible,
            task_errors=evaluation.task_errors,
            damping=node.damping,
            scale=scale,
            time_s=time.perf_counter() - start,
            held_at_limit=held,
        )


def _resolve_damping(damping) -> DampingStrategy | list[DampingStrategy]:
    """A strategy, a registered name (``damping.strategies.STRATEGIES``), or a list of either per level."""
    from taskqp.solvers.damping.strategies import make_damping

    if damping is None:
        resolved: DampingStrategy | list = default_damping()
    elif isinstance(damping, str):
        resolved = make_damping(damping)
    elif isinstance(damping, (list, tuple)):
        resolved = [make_damping(d) if isinstance(d, str) else d for d in damping]
    else:
        resolved = damping
    for strategy in resolved if isinstance(resolved, list) else [resolved]:
        if not isinstance(strategy, DampingStrategy):
            raise TaskqpError(
                "damping must be a taskqp.solvers.damping.base.DampingStrategy (or one per level), got "
                f"{strategy!r}"
            )
    return resolved


__all__ = ["FAST_ENUMERATION_LIMIT", "NORM_TIE_TOLERANCE", "SEARCHES", "STPIK"]
