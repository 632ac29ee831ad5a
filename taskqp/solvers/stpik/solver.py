"""Set-based Task-Priority Inverse Kinematics (thesis §2.4.5, §4.1).

Each step:

1. every enabled task is evaluated once: equality tasks give the CLIK reference of Eq. (2.43);
   a set-based task past an activation threshold becomes an equality task whose desired value
   is its safety threshold (Eq. 4.1); the others are left out;
2. the **activation tree**: one branch per on/off combination of the j active set-based tasks.
   A branch is the multi-task-priority solution (Eq. 2.48-2.50) of the equality tasks plus the
   set-based tasks it keeps "on", level by level with damped least squares. Branches share the
   levels of their common prefix: each tree node (a level with the on/off choices made above
   it) is computed once;
3. a branch is admissible when its solution moves every active set-based task (kept on or let
   go) away from the bound it crossed, Eq. (4.2)/(4.3) (Algorithm 1); the highest-norm
   admissible solution wins; if none is admissible the all-active branch is used. A rate of
   exactly zero counts as admissible (the thesis writes strict inequalities): a task held at
   its safety threshold, or one the solution does not move, is then left as it is;
4. the solution is scaled (direction kept) to respect joint and vehicle velocity limits.

``search="exhaustive"`` visits all 2^j leaves. ``search="fast"`` (default) uses what an
admissible branch must look like: a task kept on tracks its safety threshold, so its rate
points inside only if it lies at or beyond that threshold ("eligible"); a task between its
activation and safety thresholds must be let go and pushed inside by the others. The fast
search enumerates the subsets of the eligible tasks (all others off) when there are few, or
grows/prunes such a subset greedily when there are many, and only if that finds nothing
admissible runs a bounded grow/prune over all active tasks. It is a heuristic: its agreement
with the exhaustive tree is measured by the tests (tests/taskqp/test_stpik_search.py).

Weighted pseudo-inverse (Eq. 2.41): with ``weights`` W = diag(w), the hierarchy is solved in
y = W^(1/2) zeta, i.e. with Jacobians J W^(-1/2); norms ("highest-norm") are ||y||.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from robots.validation import as_vector
from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.damping.base import RANK_TOLERANCE, DampingInput, DampingStrategy, default_damping
from taskqp.solvers.report import SolverReport
from tasks import EqualityTask, SetBasedTask, Side

SEARCHES = ("fast", "exhaustive")
SATURATIONS = ("scale", "null-space")
_ONE = np.ones((1, 1))
_ONE.setflags(write=False)
#: Two solution norms closer than this (relative) are a tie, broken by fewer tasks kept on.
NORM_TIE_TOLERANCE = 1e-9
#: The fast search enumerates all subsets of at most this many eligible tasks, else goes greedy.
FAST_ENUMERATION_LIMIT = 5


@dataclass(frozen=True)
class _ActiveSet:
    """An activated set-based task: its level, weighted Jacobian row, reference rate, side."""

    level: int
    name: str
    row: np.ndarray
    rate: float
    side: Side


def _stack_level(
    block: tuple[np.ndarray, np.ndarray] | None, on: list[_ActiveSet]
) -> tuple[np.ndarray, np.ndarray] | None:
    """(rows, rates) of one level: its equality block and the set-based tasks kept on there."""
    if not on:
        return block
    if block is None and len(on) == 1:
        return on[0].row[None, :], np.array([on[0].rate])
    rows = ([block[0]] if block is not None else []) + [a.row[None, :] for a in on]
    rates = ([block[1]] if block is not None else []) + [np.array([a.rate]) for a in on]
    return np.vstack(rows), np.concatenate(rates)


@dataclass
class _Node:
    """The solution after a level of one branch: y, the projector N (None = identity), lambdas."""

    y: np.ndarray
    N: np.ndarray | None
    damping: tuple[float, ...]


class STPIK:
    """``STPIK(hierarchy, ...).solve(state, t) -> SolverReport`` (``report.zeta``, shape (nv,)).

    Parameters: ``damping`` a :class:`~taskqp.solvers.damping.base.DampingStrategy` or a registered name
    ("none", "deo-walker", "per-joint", ... see ``taskqp.solvers.damping.strategies.STRATEGIES``) for every level, or
    a sequence of one per level (default: the robust singular-region damping); ``weights`` the
    diagonal of W in Eq. (2.41) (nv,), e.g. larger on the vehicle to make the arm do the work;
    ``search`` "fast" or "exhaustive"; ``velocity_limits`` bounds on |zeta| (nv,) (default:
    vehicle unbounded, joints from the arm; pass np.inf to disable); ``max_norm`` the bound
    ||zeta||_max that norm-based damping strategies read; ``saturation`` "scale" (default, as
    the thesis: the whole solution scaled to the limits, direction kept) or "null-space"
    (components over their limits held there one by one, the branch re-solved with the others,
    then scaled if still needed; see :meth:`_saturate_in_null_space`).
    """

    name = "stpik"

    def __init__(
        self,
        hierarchy: Hierarchy,
        *,
        damping: DampingStrategy | Sequence[DampingStrategy] | None = None,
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
        self._damping = self._resolve_damping(damping)
        self._per_level = isinstance(self._damping, (list, tuple))
        self._check_damping()
        w = np.ones(nv) if weights is None else as_vector(weights, nv, "weights")
        if np.any(w <= 0):
            raise TaskqpError(f"weights must be > 0, got {w}")
        self._w_inv_sqrt = 1.0 / np.sqrt(w)
        self._weighted = weights is not None
        if velocity_limits is None:
            limits = np.full(nv, np.inf)
            limits[self.robot.arm_slice] = self.robot.arm.velocity_limits
        else:
            limits = np.broadcast_to(np.asarray(velocity_limits, dtype=float), (nv,)).copy()
            if np.any(np.isnan(limits)) or np.any(limits <= 0):
                raise TaskqpError(f"velocity_limits must be > 0 (inf allowed), got {velocity_limits!r}")
        self.velocity_limits = limits
        self._limits_y = limits / self._w_inv_sqrt  # |zeta_i| <= b_i  <=>  |y_i| <= sqrt(w_i) b_i
        self.max_norm = float(max_norm)
        self._identity = np.eye(nv)
        self._inverse_limits = 1.0 / limits
        self._label = f"{self.name}-{self.search}"
        self._plan_version = -1
        self._plan_cache: list[list[tuple]] = []

    @staticmethod
    def _resolve_damping(damping):
        """A strategy, a registered name (``damping.strategies.STRATEGIES``), or a list of either per level."""
        from taskqp.solvers.damping.strategies import make_damping

        if damping is None:
            return default_damping()
        if isinstance(damping, str):
            return make_damping(damping)
        if isinstance(damping, (list, tuple)):
            return [make_damping(d) if isinstance(d, str) else d for d in damping]
        return damping

    def _check_damping(self) -> None:
        strategies = self._damping if isinstance(self._damping, (list, tuple)) else [self._damping]
        for strategy in strategies:
            if not isinstance(strategy, DampingStrategy):
                raise TaskqpError(
                    f"damping must be a taskqp.solvers.damping.base.DampingStrategy (or one per level), got "
                    f"{strategy!r}"
                )

    def _damping_for(self, level: int) -> DampingStrategy:
        if self._per_level:
            if level >= len(self._damping):
                raise TaskqpError(
                    f"damping gives {len(self._damping)} strategies but the hierarchy has level {level}"
                )
            return self._damping[level]
        return self._damping

    # ------------------------------------------------------------------ evaluation
    def _plan(self) -> list[list[tuple]]:
        """Per level, the enabled tasks as (task, is_set_based), rebuilt when the hierarchy changes."""
        if self._plan_version != self.hierarchy.version:
            self._plan_cache = [
                [(task, isinstance(task, SetBasedTask)) for task in level]
                for level in self.hierarchy.enabled_levels()
            ]
            self._plan_version = self.hierarchy.version
        return self._plan_cache

    def _evaluate(self, state, t: float):
        """Evaluate every enabled task once: per-level equality blocks, active set-based rows."""
        equality: list[tuple[np.ndarray, np.ndarray] | None] = []
        active: list[_ActiveSet] = []
        errors: dict[str, float] = {}
        checksum = 0.0
        for level, entries in enumerate(self._plan()):
            rows, rates = [], []
            for task, set_based in entries:
                if set_based:  # its Jacobian is needed only when active
                    value = float(task.value(state)[0])
                    side, errors[task.name] = task.thresholds.classify(value)
                    if side is not None:
                        row = self._checked_jacobian(task, state, level)[0]
                        rate = task.activated_rate(value, side)
                        active.append(_ActiveSet(level, task.name, row, rate, side))
                        checksum += row.sum() + rate
                    continue
                J = self._checked_jacobian(task, state, level)
                error = task.error(state, t)
                _, desired_rate = task.reference(t)
                rate = desired_rate + task.gain * error  # Eq. (2.43)
                errors[task.name] = math.sqrt(error @ error)
                rows.append(J)
                rates.append(rate)
            if not rows:
                equality.append(None)
                continue
            block = (rows[0], rates[0]) if len(rows) == 1 else (np.vstack(rows), np.concatenate(rates))
            checksum += block[0].sum() + block[1].sum()
            equality.append(block)
        if not math.isfinite(checksum):
            self._raise_non_finite(state, t)
        return equality, active, errors

    def _checked_jacobian(self, task, state, level: int) -> np.ndarray:
        J = task.jacobian(state)
        if J.shape != (task.dim, self.robot.nv):
            raise SolverError(
                f"task {task.name!r} returned a Jacobian of shape {J.shape}, expected ({task.dim}, {self.robot.nv})",
                level=level,
            )
        return J * self._w_inv_sqrt if self._weighted else J

    def _raise_non_finite(self, state, t: float) -> None:
        """Name the first task whose value, Jacobian or reference is NaN/inf."""
        for level, tasks in enumerate(self.hierarchy.enabled_levels()):
            for task in tasks:
                parts = {"Jacobian": task.jacobian(state), "value": task.value(state)}
                if isinstance(task, EqualityTask):
                    parts["reference rate"] = task.reference_rate(state, t)
                for what, array in parts.items():
                    if not np.all(np.isfinite(array)):
                        raise SolverError(
                            f"task {task.name!r} (level {level}) has a non-finite {what}: {array}",
                            level=level,
                        )
        raise SolverError("a task produced NaN/inf (not reproducible on re-evaluation)")

    # ------------------------------------------------------------------ one level
    def _level_step(
        self, level: int, rows: np.ndarray, rates: np.ndarray, parent: _Node, need_projector: bool
    ) -> _Node:
        """Eq. (2.48): y_i = y_{i-1} + (J_i N_{i-1})^{+lambda} (r_i - J_i y_{i-1}); N_i = N_{i-1} - V_r V_r^T."""
        if parent.N is None:  # nothing above: N = I, y = 0
            A, residual = rows, rates
        else:
            A, residual = rows @ parent.N, rates - rows @ parent.y
        strategy = self._damping_for(level)
        if A.shape[0] == 1:  # one row: the SVD in closed form
            s0 = math.sqrt(A[0] @ A[0])
            if s0 <= RANK_TOLERANCE:
                return _Node(parent.y, parent.N, parent.damping + (0.0,))
            U, s, Vt = _ONE, np.array([s0]), A / s0
            if type(strategy).solve is DampingStrategy.solve:  # Eq. (4.8) with one singular triplet
                inp = DampingInput(U, s, Vt, residual, self.max_norm, parent.y, self._limits_y, level)
                lam = float(strategy.damping_factor(inp))
                v = Vt[0]
                y = parent.y + v * (s0 / (s0 * s0 + lam * lam) * float(residual[0]))
                N = parent.N
                if need_projector:
                    N = (self._identity if N is None else N) - v[:, None] * v[None, :]
                return _Node(y, N, parent.damping + (lam,))
        else:
            U, s, Vt, info = lapack.dgesdd(A, full_matrices=0)
            if info != 0:
                raise SolverError(f"SVD failed at level {level} (LAPACK dgesdd info={info})", level=level)
        result = strategy.solve(
            DampingInput(U, s, Vt, residual, self.max_norm, parent.y, self._limits_y, level)
        )
        y = parent.y + result.step
        N = parent.N
        if need_projector:
            rank = int(np.count_nonzero(s > RANK_TOLERANCE * max(1.0, s[0])))
            Vr = Vt[:rank]
            N = (self._identity if N is None else N) - Vr.T @ Vr
        return _Node(y, N, parent.damping + (result.damping,))

    def _solve_levels(self, equality) -> _Node:
        """The plain recursion of Eq. (2.48) when no set-based task is active (no tree)."""
        levels = [i for i, block in enumerate(equality) if block is not None]
        node = _Node(np.zeros(self.robot.nv), None, ())
        for i in levels:
            node = self._level_step(i, equality[i][0], equality[i][1], node, need_projector=i != levels[-1])
        return node

    # ------------------------------------------------------------------ the tree
    def _make_tree(self, equality, active):
        levels = len(equality)
        by_level = [[k for k, a in enumerate(active) if a.level == level] for level in range(levels)]
        # active tasks are listed in level order, so the choices made down to a level are a prefix
        upto = np.cumsum([len(ks) for ks in by_level]).tolist()
        last = max([i for i in range(levels) if equality[i] is not None or by_level[i]], default=-1)
        root = _Node(np.zeros(self.robot.nv), None, ())
        memo: dict[tuple, _Node] = {}

        def step(level: int, flags: tuple[bool, ...], parent: _Node) -> _Node:
            """Level ``level`` for the on/off choices ``flags`` after the solution ``parent``."""
            stacked = _stack_level(equality[level], [active[k] for k in by_level[level] if flags[k]])
            return parent if stacked is None else self._level_step(level, *stacked, parent, level < last)

        def leaf(flags: tuple[bool, ...]) -> _Node:
            """The branch's solution: the deepest tree node already computed for this prefix of
            choices is reused, the levels below it are computed and remembered."""
            keys = [(level, flags[: upto[level]]) for level in range(levels)]
            start, node = 0, root
            for level in range(levels - 1, -1, -1):
                found = memo.get(keys[level])
                if found is not None:
                    start, node = level + 1, found
                    break
            for level in range(start, levels):
                node = step(level, flags, node)
                memo[keys[level]] = node
            return node

        return leaf

    @staticmethod
    def _admissibility_check(active: list[_ActiveSet]):
        """Algorithm 1 for all active tasks at once: y -> (admissible, indices pushed out).

        Task k is pushed out when its rate J_k zeta moves it towards the bound it crossed,
        i.e. the negation of :meth:`tasks.SetBasedTask.pushes_inside` (Eq. 4.2/4.3)."""
        rows = np.array([a.row for a in active])
        outward = np.array([1.0 if a.side is Side.UPPER else -1.0 for a in active])

        def check(y: np.ndarray) -> tuple[bool, list[int]]:
            pushed_out = np.flatnonzero(outward * (rows @ y) > 0.0)
            return pushed_out.size == 0, pushed_out.tolist()

        return check

    @staticmethod
    def _better(candidate: tuple[float, int], best: tuple[float, int] | None) -> bool:
        """Higher norm wins; a tie (within NORM_TIE_TOLERANCE) goes to fewer tasks kept on."""
        if best is None:
            return True
        norm, on = candidate
        best_norm, best_on = best
        scale = max(norm, best_norm, 1e-12)
        if abs(norm - best_norm) <= NORM_TIE_TOLERANCE * scale:
            return on < best_on
        return norm > best_norm

    def _search_exhaustive(self, leaf, active):
        admissible = self._admissibility_check(active)
        best, best_key, evaluated = None, None, 0
        for flags in itertools.product((False, True), repeat=len(active)):
            node = leaf(flags)
            evaluated += 1
            ok, _ = admissible(node.y)
            key = (float(np.linalg.norm(node.y)), sum(flags))
            if ok and self._better(key, best_key):
                best, best_key = (flags, node), key
        if best is None:
            flags = (True,) * len(active)
            return flags, leaf(flags), evaluated, False
        return best[0], best[1], evaluated, True

    def _search_fast(self, leaf, active):
        admissible = self._admissibility_check(active)
        j = len(active)
        seen: dict[tuple[bool, ...], tuple[bool, float, _Node, list[int]]] = {}

        def visit(flags: tuple[bool, ...]):
            if flags not in seen:
                node = leaf(flags)
                ok, pushed_out = admissible(node.y)
                seen[flags] = (ok, float(np.linalg.norm(node.y)), node, pushed_out)
            return seen[flags]

        def best_of(candidates) -> tuple[bool, ...] | None:
            best, best_key = None, None
            for flags in candidates:
                ok, norm, _, _ = visit(flags)
                if ok and self._better((norm, sum(flags)), best_key):
                    best, best_key = flags, (norm, sum(flags))
            return best

        eligible = [k for k, a in enumerate(active) if SetBasedTask.pushes_inside(a.side, a.rate)]
        if len(eligible) <= FAST_ENUMERATION_LIMIT:
            candidates = []
            for choice in itertools.product((False, True), repeat=len(eligible)):
                flags = [False] * j
                for k, on in zip(eligible, choice):
                    flags[k] = on
                candidates.append(tuple(flags))
            found = best_of(candidates)
        else:  # greedy from both ends: grow from none on; prune from all eligible on (or,
            # if that is not admissible, from its best admissible neighbour with one task off)
            all_eligible = tuple(k in eligible for k in range(j))
            starts = [[False] * j]
            if visit(all_eligible)[0]:
                starts.append(list(all_eligible))
            else:
                neighbour = best_of(
                    [tuple(False if i == k else f for i, f in enumerate(all_eligible)) for k in eligible]
                )
                if neighbour is not None:
                    starts.append(list(neighbour))
            found = best_of(
                [
                    f
                    for f in (self._grow_and_prune(visit, start, eligible) for start in starts)
                    if f is not None
                ]
            )
        if found is None:
            found = self._grow_and_prune(visit, [False] * j, list(range(j)))
        if found is None:
            flags = (True,) * j
            return flags, leaf(flags), len(seen) + (flags not in seen), False
        return found, seen[found][2], len(seen), True

    def _grow_and_prune(self, visit, start: list[bool], allowed: list[int]) -> tuple[bool, ...] | None:
        """From ``start``, turn on the allowed tasks the solution pushes out until admissible;
        then let tasks go one at a time while the branch stays admissible and gains norm."""
        flags = list(start)
        j = len(flags)
        allowed_set = set(allowed)
        while True:
            ok, norm, _, pushed_out = visit(tuple(flags))
            if ok:
                break
            grow = [k for k in pushed_out if k in allowed_set and not flags[k]]
            if not grow:
                return None
            for k in grow:
                flags[k] = True
        current = (norm, sum(flags))
        while True:
            best = None
            for k in [k for k in range(j) if flags[k]]:
                trial = tuple(False if i == k else f for i, f in enumerate(flags))
                t_ok, t_norm, _, _ = visit(trial)
                key = (t_norm, sum(trial))
                if t_ok and self._better(key, current) and (best is None or self._better(key, best[0])):
                    best = (key, trial)
            if best is None:
                return tuple(flags)
            current, flags = best[0], list(best[1])

    # ------------------------------------------------------------------ velocity limits
    def _branch_with_saturation(self, equality, active, flags, saturated: dict[int, float]) -> _Node:
        """The chosen branch solved below a first level that holds the saturated components at
        their limits (y_j = value_j: identity rows, solved exactly, N = I with those axes removed)."""
        nv = self.robot.nv
        y = np.zeros(nv)
        keep = np.ones(nv)
        for j, value in saturated.items():
            y[j], keep[j] = value, 0.0
        node = _Node(y, np.diag(keep), ())
        on = [a for a, f in zip(active, flags) if f]
        blocks = [
            (i, _stack_level(equality[i], [a for a in on if a.level == i])) for i in range(len(equality))
        ]
        blocks = [(i, stacked) for i, stacked in blocks if stacked is not None]
        for i, (rows, rates) in blocks:
            node = self._level_step(i, rows, rates, node, need_projector=i != blocks[-1][0])
        return node

    def _saturate_in_null_space(
        self, equality, active, flags, zeta: np.ndarray
    ) -> tuple[np.ndarray, tuple[int, ...]]:
        """Saturation in the null space (after Flacco, De Luca, Khatib 2012, simplified): hold the
        component furthest over its limit at the limit, re-solve the chosen branch with the
        remaining components, repeat. The result is kept only if it still moves every active
        set-based task away from its bound (Algorithm 1); otherwise the caller scales uniformly."""
        saturated: dict[int, float] = {}
        limits_y = self._limits_y
        check = self._admissibility_check(active) if active else (lambda y: (True, []))
        best = zeta
        for _ in range(self.robot.nv):
            ratios = np.abs(zeta) * self._inverse_limits
            j = int(np.argmax(ratios))
            if ratios[j] <= 1.0 + 1e-12:
                break
            saturated[j] = float(np.sign(zeta[j]) * limits_y[j])
            node = self._branch_with_saturation(equality, active, flags, saturated)
            zeta = node.y * self._w_inv_sqrt if self._weighted else node.y
            if not math.isfinite(zeta.sum()) or not check(node.y)[0]:
                return best, ()
        return zeta, tuple(sorted(saturated))

    # ------------------------------------------------------------------ public
    def solve(self, state, t: float = 0.0) -> SolverReport:
        """zeta_d for ``state`` at time ``t`` [s] (the references' clock)."""
        start = time.perf_counter()
        equality, active, errors = self._evaluate(state, t)
        if active:
            leaf = self._make_tree(equality, active)
            search = self._search_exhaustive if self.search == "exhaustive" else self._search_fast
            flags, node, evaluated, admissible = search(leaf, active)
        else:
            flags, node, evaluated, admissible = (), self._solve_levels(equality), 1, True
        zeta = node.y * self._w_inv_sqrt if self._weighted else node.y.copy()
        if not math.isfinite(zeta.sum()):
            raise SolverError("STPIK produced a non-finite solution; check the tasks' Jacobians and gains")
        saturated: tuple[int, ...] = ()
        if self.saturation == "null-space" and float((np.abs(zeta) * self._inverse_limits).max()) > 1.0:
            zeta, saturated = self._saturate_in_null_space(equality, active, flags, zeta)
        ratio = float((np.abs(zeta) * self._inverse_limits).max())
        scale = 1.0 if ratio <= 1.0 else 1.0 / ratio
        if scale < 1.0:
            zeta = zeta * scale
        return SolverReport(
            zeta=zeta,
            solver=self._label,
            active=tuple((a.name, a.side.value) for a in active),
            branch=tuple(a.name for a, on in zip(active, flags) if on),
            branches_evaluated=evaluated,
            admissible=admissible,
            task_errors=errors,
            damping=node.damping,
            scale=scale,
            time_s=time.perf_counter() - start,
            extra={"saturated": saturated} if saturated else {},
        )
