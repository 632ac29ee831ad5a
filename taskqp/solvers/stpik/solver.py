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
   (:mod:`taskqp.solvers.stpik.saturation`);
4. with a control period dt (constructor or ``solve(..., dt=)``), the one-step safety check
   (:mod:`taskqp.solvers.safety`): the exactly integrated step may deepen no set-based task
   past its safety threshold, else it is shrunk.

The defaults improve on the thesis (docs/stpik.md): ``admissibility="barrier-residual"``,
``saturation="null-space"``, default vehicle velocity limits, the safety check. The thesis'
STPIK is ``STPIK(hierarchy, **THESIS_OPTIONS)``, which the thesis reproductions use.

Weighted pseudo-inverse (Eq. 2.41): with ``weights`` W = diag(w), the hierarchy is solved in
y = W^(1/2) zeta, i.e. with Jacobians J W^(-1/2); norms ("highest-norm") are ||y||.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence

import numpy as np

from robots.validation import as_scalar, as_vector
from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.base import velocity_bounds
from taskqp.solvers.damping.base import DampingStrategy, default_damping
from taskqp.solvers.evaluation import ActiveRow, Evaluator
from taskqp.solvers.report import STPIKReport
from taskqp.solvers.safety import OneStepSafety
from taskqp.solvers.stpik import fused, kernels, tree_kernel
from taskqp.solvers.stpik.compiled_evaluation import CompiledEvaluation
from taskqp.solvers.stpik.fused import AT_LIMIT
from taskqp.solvers.stpik.levels import Block, LevelRecursion
from taskqp.solvers.stpik.packed import SIDE_NAMES, PackedStep, pack
from taskqp.solvers.stpik.saturation import SATURATIONS, over_limits, saturate_in_null_space, uniform_scale
from taskqp.solvers.stpik.tree import (
    ADMISSIBILITY,
    FAST_ENUMERATION_LIMIT,
    NORM_TIE_TOLERANCE,
    ActivationTree,
    search_exhaustive,
    search_fast,
)

SEARCHES = ("fast", "exhaustive")
#: The admissibility rules the compiled search covers (taskqp.solvers.stpik.tree_kernel): all.
COMPILED_RULES = ("barrier", "thesis", "barrier-residual")
#: The thesis' STPIK (§4.1): Eq. 4.2/4.3 admissibility, uniform scaling, vehicle unbounded, no
#: one-step check. ``STPIK(hierarchy, **THESIS_OPTIONS)``; the thesis reproductions use it.
THESIS_OPTIONS: dict = {
    "admissibility": "thesis",
    "saturation": "scale",
    "velocity_limits": "arm",
    "safety_check": False,
}


class STPIK:
    """``STPIK(hierarchy, ...).solve(state, t) -> STPIKReport`` (``report.zeta``, shape (nv,)).

    Parameters: ``damping`` a :class:`~taskqp.solvers.damping.base.DampingStrategy` or a
    registered name ("none", "deo-walker", "per-joint", ... see
    ``taskqp.solvers.damping.strategies.STRATEGIES``) for every level, or a sequence of one per
    level (default: the robust singular-region damping); ``weights`` the diagonal of W in
    Eq. (2.41) (nv,), e.g. larger on the vehicle to make the arm do the work; ``search`` "fast"
    or "exhaustive" (:mod:`taskqp.solvers.stpik.tree`); ``velocity_limits`` bounds on |zeta|
    (nv,) [m/s, rad/s] (default: the vehicle's preset limits and the arm's joint limits,
    :func:`taskqp.solvers.base.velocity_bounds`; "arm": vehicle unbounded, as the thesis; np.inf
    disables); ``max_norm`` the bound ||zeta||_max that norm-based damping strategies read;
    ``saturation`` "null-space" (default) or "scale" (the thesis)
    (:mod:`taskqp.solvers.stpik.saturation`); ``admissibility`` "barrier-residual" (default), "barrier"
    or "thesis" (:mod:`taskqp.solvers.stpik.tree`); ``dt`` the control period [s] of the one-step safety
    check (:mod:`taskqp.solvers.safety`; ``solve(..., dt=)`` overrides it; with neither, no
    check), ``safety_check`` False to skip it.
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
        saturation: str = "null-space",
        admissibility: str = "barrier-residual",
        dt: float | None = None,
        safety_check: bool = True,
    ) -> None:
        if not isinstance(hierarchy, Hierarchy):
            raise TaskqpError(f"STPIK needs a taskqp.Hierarchy, got {type(hierarchy).__name__}")
        if search not in SEARCHES:
            raise TaskqpError(f"search must be one of {SEARCHES}, got {search!r}")
        if saturation not in SATURATIONS:
            raise TaskqpError(f"saturation must be one of {SATURATIONS}, got {saturation!r}")
        if admissibility not in ADMISSIBILITY:
            raise TaskqpError(f"admissibility must be one of {ADMISSIBILITY}, got {admissibility!r}")
        if dt is not None and not dt > 0:
            raise TaskqpError(f"dt must be > 0 [s] or None, got {dt!r}")
        self.saturation = saturation
        self.admissibility = admissibility
        self.dt = dt
        self._safety = OneStepSafety(hierarchy) if safety_check else None
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        nv = self.robot.nv
        self.search = search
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
        # the compiled evaluation (tasks.compiled) where it covers the hierarchy, else None
        self._compiled = (
            CompiledEvaluation(hierarchy, self._w_inv_sqrt if self._weighted else None)
            if kernels.enabled()
            else None
        )
        self._label = f"{self.name}-{self.search}"
        # the compiled search + saturation (tree_kernel) when the level kernel is on; per
        # number of levels its configuration, None when a level's damping is not covered
        self._compiled_configs: dict[int, tree_kernel.CompiledConfig | None] = {}
        #: whether a covered step runs as one compiled call (taskqp.solvers.stpik.fused); False:
        #: the evaluation and the search as separate compiled calls (bitwise the same results)
        self.fused = True
        # the fused step of the current task table (rebuilt with the table)
        self._fused_step: fused.FusedStep | None = None

    def use_control_period(self, dt: float) -> None:
        """Take the control period of the loop running this solver (:func:`taskqp.simulate`
        calls it): the one-step safety check then judges each step over ``dt`` unless
        ``solve(..., dt=)`` says otherwise. Without the check (``safety_check=False``, the
        thesis' STPIK) the control period changes nothing.

        Args:
            dt: the control period [s] (> 0).
        """
        self.dt = as_scalar(dt, "dt", positive=True)

    def _compiled_config(self, n_levels: int) -> tree_kernel.CompiledConfig | None:
        """The compiled step's configuration for ``n_levels`` levels, None for the Python path."""
        if n_levels in self._compiled_configs:
            return self._compiled_configs[n_levels]
        config = None
        if self._recursion.compiled and self.admissibility in COMPILED_RULES:
            try:
                modes = [kernels.damping_mode(self._recursion.strategy(i)) for i in range(n_levels)]
            except TaskqpError:  # a per-level list too short: the Python path raises it
                modes = [None]
            if all(mode is not None for mode in modes):
                config = tree_kernel.make_config(
                    modes,
                    self._limits_y,
                    self._inverse_limits,
                    self._w_inv_sqrt,
                    self._weighted,
                    self.admissibility,
                    self.search,
                    self.saturation,
                )
        self._compiled_configs[n_levels] = config
        return config

    def _search_compiled(self, equality, active, packed: PackedStep | None = None) -> tuple | None:
        """The compiled search + saturation (:func:`tree_kernel.solve_packed`) of a step, as
        :func:`search_and_saturate` returns it; None when it does not cover the step (no
        compiled configuration, or no set-based task active: then packing costs more than the
        recursion's few compiled level calls). ``packed``: the step already packed (a compiled
        evaluation's), else packed here from ``equality`` and ``active``."""
        config = self._compiled_config(len(equality)) if active else None
        if config is None or not tree_kernel.covers(len(equality), len(active), config):
            return None
        result = tree_kernel.solve_packed(packed or pack(equality, active, self.robot.nv), config)
        if not result.finite:
            raise SolverError(_NOT_FINITE)
        return (
            result.flags,
            result.damping,
            result.evaluated,
            result.admissible,
            result.zeta,
            result.held,
            result.scale,
        )

    def _weigh(self, evaluation) -> tuple[Sequence[Block], Sequence[ActiveRow]]:
        """The equality blocks per level and the active rows, in y coordinates (Eq. 2.41)."""
        active = evaluation.active_rows
        if not self._weighted:
            return evaluation.equality, active
        w = self._w_inv_sqrt
        equality = [None if block is None else (block[0] * w, block[1]) for block in evaluation.equality]
        return equality, [ActiveRow(a.level, a.name, a.row * w, a.rate, a.side) for a in active]

    def _evaluate(
        self, state, t: float
    ) -> tuple[Sequence[Block], Sequence[ActiveRow], tuple, dict, PackedStep | None]:
        """Every task once (Eq. 2.43, 4.1), weighted: (equality blocks, active rows, active
        (name, side), task errors, the packed step or None); compiled where
        :class:`CompiledEvaluation` covers the hierarchy and the state, else (and to name a
        non-finite task) the Python evaluator (no packed step)."""
        compiled = self._compiled.evaluate_packed(state, t) if self._compiled is not None else None
        if compiled is not None:
            return (
                compiled.equality,
                compiled.active_rows,
                compiled.active,
                compiled.task_errors,
                compiled.packed,
            )
        evaluation = self._evaluator.evaluate(state, t)
        equality, active = self._weigh(evaluation)
        return equality, active, evaluation.active, evaluation.task_errors, None

    def solve(self, state, t: float = 0.0, dt: float | None = None) -> STPIKReport:
        """One STPIK step.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.
            dt: the control period [s] the step is applied for (the one-step safety check);
                None: the constructor's.

        Returns:
            The :class:`~taskqp.solvers.report.STPIKReport` (``zeta`` (nv,) [m/s, rad/s]).

        Raises:
            SolverError: a task is malformed (non-finite, wrong Jacobian shape) or the solution
                is not finite.
        """
        start = time.perf_counter()
        fused = self._solve_fused(state, t)
        if fused is not None:
            zeta, fields = fused
            return self._report(state, zeta, dt, start, fields)
        equality, active, active_names, task_errors, packed = self._evaluate(state, t)
        found = self._search_compiled(equality, active, packed)
        if found is None:
            found = search_and_saturate(
                self._recursion,
                equality,
                active,
                search=self.search,
                admissibility=self.admissibility,
                saturation=self.saturation,
                inverse_limits=self._inverse_limits,
                w_inv_sqrt=self._w_inv_sqrt if self._weighted else None,
            )
        flags, damping, evaluated, admissible, zeta, held, scale = found
        fields = {
            "active": active_names,
            "branch": tuple(a.name for a, on in zip(active, flags) if on),
            "branches_evaluated": evaluated,
            "admissible": admissible,
            "task_errors": task_errors,
            "damping": damping,
            "scale": scale,
            "held_at_limit": held,
            "at_limit": tuple(np.flatnonzero(np.abs(zeta) * self._inverse_limits >= AT_LIMIT).tolist()),
        }
        return self._report(state, zeta, dt, start, fields)

    def _solve_fused(self, state, t: float) -> tuple[np.ndarray, dict] | None:
        """The step before the safety check in one compiled call (:mod:`taskqp.solvers.stpik.fused`):
        (zeta, the report's fields), or None where it does not cover the step (the evaluation
        or the search not compiled for this hierarchy, a fault the Python path must name, more
        active tasks than the compiled search's flags hold).

        Raises:
            SolverError: the solution is not finite.
        """
        table = self._compiled.prepare(state, t) if self._compiled is not None and self.fused else None
        if table is None:
            return None
        step = self._fused_step
        if step is None or step.table is not table:
            config = self._compiled_config(table.eq_start.shape[0] - 1)
            if config is None or not kernels.available():
                return None
            step = self._fused_step = fused.FusedStep(table, config)
        n, _, status, mask, evaluated, admissible, n_damping, n_held, n_at_limit, scale = step(
            state.configuration
        )
        if status == tree_kernel.STATUS_NOT_FINITE:
            raise SolverError(_NOT_FINITE)
        if status != tree_kernel.STATUS_OK:
            return None
        names = table.names
        if n:
            active_names = [names[i] for i in table.active[:n].tolist()]
            active = tuple(zip(active_names, [SIDE_NAMES[side] for side in table.sides[:n].tolist()]))
            branch = tuple([name for k, name in enumerate(active_names) if (mask >> k) & 1])
        else:
            active, branch = (), ()
        return step.zeta.copy(), {
            "active": active,
            "branch": branch,
            "branches_evaluated": evaluated,
            "admissible": admissible,
            "task_errors": dict(zip(names, table.errors.tolist())),
            "damping": tuple(step.damping[:n_damping].tolist()),
            "scale": scale,
            "held_at_limit": tuple(step.held[:n_held].tolist()) if n_held else (),
            "at_limit": tuple(step.at_limit[:n_at_limit].tolist()) if n_at_limit else (),
        }

    def _report(self, state, zeta: np.ndarray, dt: float | None, start: float, fields: dict) -> STPIKReport:
        """The one-step safety check (with a control period), then the report."""
        step = self.dt if dt is None else dt
        factor = 1.0
        deepened: tuple[str, ...] = ()
        if self._safety is not None and step is not None:
            outcome = self._safety.check(state, zeta, step)
            zeta, factor, deepened = outcome.zeta, outcome.factor, outcome.deepened
        fields["zeta"] = zeta
        fields["solver"] = self._label
        fields["time_s"] = time.perf_counter() - start
        fields["safety_factor"] = factor
        fields["safety_deepened"] = deepened
        return STPIKReport.trusted(fields)


def search_and_saturate(
    recursion: LevelRecursion,
    equality: Sequence[Block],
    active: Sequence[ActiveRow],
    *,
    search: str,
    admissibility: str,
    saturation: str,
    inverse_limits: np.ndarray,
    w_inv_sqrt: np.ndarray | None,
) -> tuple:
    """The Python path of a step after the evaluation (the reference of
    :func:`taskqp.solvers.stpik.tree_kernel.solve_packed`): the activation-tree search, then the
    velocity limits.

    Args:
        recursion: the level recursion (its ``limits_y``: the limits in y coordinates).
        equality: per level, the equality (rows, rates) or None (y coordinates).
        active: the active set-based rows (y coordinates).
        search: "fast" or "exhaustive".
        admissibility: "barrier", "thesis" or "barrier-residual".
        saturation: "null-space" or "scale".
        inverse_limits: 1/b (nv,) [s/m, s/rad], 0 where unbounded.
        w_inv_sqrt: W^(-1/2) (nv,), or None when unweighted.

    Returns:
        (flags, damping per level solved, branches evaluated, admissible, zeta (nv,), held
        components, uniform scale).

    Raises:
        SolverError: the branch's solution is not finite.
    """
    if active:
        tree = ActivationTree(recursion, equality, active, admissibility)
        flags, node, evaluated, admissible = (search_exhaustive if search == "exhaustive" else search_fast)(
            tree
        )
    else:
        flags, node, evaluated, admissible = (), recursion.solve(equality), 1, True
    zeta = node.y * w_inv_sqrt if w_inv_sqrt is not None else node.y.copy()
    if not math.isfinite(zeta.sum()):
        raise SolverError(_NOT_FINITE)
    held: tuple[int, ...] = ()
    if saturation == "null-space" and over_limits(zeta, inverse_limits):
        zeta, held = saturate_in_null_space(
            recursion, equality, active, flags, zeta, inverse_limits, w_inv_sqrt, admissibility
        )
    zeta, scale = uniform_scale(zeta, inverse_limits)
    return flags, node.damping, evaluated, admissible, zeta, held, scale


_NOT_FINITE = "STPIK produced a non-finite solution; check the tasks' Jacobians and gains"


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


__all__ = [
    "COMPILED_RULES",
    "FAST_ENUMERATION_LIMIT",
    "NORM_TIE_TOLERANCE",
    "SEARCHES",
    "STPIK",
    "THESIS_OPTIONS",
    "search_and_saturate",
]
