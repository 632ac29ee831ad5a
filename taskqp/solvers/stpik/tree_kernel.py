"""The compiled STPIK step after the task evaluation (numba): the activation-tree search of
Algorithm 1 (thesis §4.1) and the velocity-limit saturation, one call per step.

The same algorithm as the Python reference, operation for operation: the tree and its
searches (:mod:`taskqp.solvers.stpik.tree`: the exhaustive tree, the fast search with the
eligible-subset enumeration / greedy grow-prune of the thesis rule and the by-count search of
the barrier rules, the three admissibility rules, ``better``), the null-space saturation with its
acceptance rule ``no_further_out`` and the uniform scaling
(:mod:`taskqp.solvers.stpik.saturation`), every level through the compiled level kernel
(:mod:`taskqp.solvers.stpik.kernels`, Eq. 2.48 / 4.8). It reads one step in the packed format
(:class:`taskqp.solvers.stpik.packed.PackedStep`) and a :class:`CompiledConfig`.

Differences in the bookkeeping only: flags are bits of an int64 (at most :data:`MAX_ACTIVE`
active tasks), and the tree's memo is flat arrays of bounded size (an open-addressing table
(level, prefix of flags) -> node; once full, further nodes are computed in scratch slots and
not remembered: the same nodes, recomputed when visited again).

Covered: the damping strategies :func:`kernels.damping_mode` maps (none, constant,
singular-region), every search, rule and saturation. :func:`covers` says whether a
configuration is; STPIK runs the Python path otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.jit import borrow, borrow_all, keep_alive
from taskqp.solvers.damping.base import RANK_TOLERANCE
from taskqp.solvers.stpik import kernels
from taskqp.solvers.stpik.packed import UPPER, PackedStep
from taskqp.solvers.stpik.tree import (
    FAST_ENUMERATION_LIMIT,
    NORM_TIE_TOLERANCE,
    RATE_FLOOR,
    RATE_TOLERANCE,
    RESIDUAL_TIE_TOLERANCE,
)

#: Flags are the bits of an int64: more active tasks than this run the Python path.
MAX_ACTIVE = 62
#: Codes of the configuration's choices.
RULE_THESIS, RULE_BARRIER, RULE_BARRIER_RESIDUAL = 0, 1, 2
SEARCH_FAST, SEARCH_EXHAUSTIVE = 0, 1
SATURATION_SCALE, SATURATION_NULL_SPACE = 0, 1
#: ``status``: the branch's solution is finite / not finite (STPIK raises SolverError).
STATUS_OK, STATUS_NOT_FINITE = 0, 1
_RULES = {"thesis": RULE_THESIS, "barrier": RULE_BARRIER, "barrier-residual": RULE_BARRIER_RESIDUAL}
_SEARCHES = {"fast": SEARCH_FAST, "exhaustive": SEARCH_EXHAUSTIVE}
_SATURATIONS = {"scale": SATURATION_SCALE, "null-space": SATURATION_NULL_SPACE}


@dataclass(frozen=True, slots=True)
class CompiledConfig:
    """What the compiled step needs besides the packed rows.

    ``modes`` (L, 3): per level the damping (mode, p1, p2) of :func:`kernels.damping_mode`;
    ``limits_y`` (nv,): the velocity limits in y coordinates; ``inverse_limits`` (nv,): 1/b in
    zeta coordinates [s/m, s/rad] (0 where unbounded); ``w_inv_sqrt`` (nv,): W^(-1/2) of
    Eq. (2.41) and ``weighted`` whether it is used; ``admissibility``, ``search``,
    ``saturation``: the STPIK options (names as STPIK takes them). ``max_norm`` is not needed:
    no covered damping strategy reads it.
    """

    modes: np.ndarray
    limits_y: np.ndarray
    inverse_limits: np.ndarray
    w_inv_sqrt: np.ndarray
    weighted: bool
    admissibility: str
    search: str
    saturation: str


@dataclass(frozen=True, slots=True)
class CompiledResult:
    """One step's outcome: ``zeta`` (nv,) [m/s, rad/s] saturated and scaled; ``y`` (nv,) the
    chosen branch's unsaturated solution (weighted coordinates); ``flags`` on/off per active
    task; ``evaluated`` branches; ``admissible``; ``damping`` lambda per level solved on the
    branch (as ``Node.damping``); ``held`` the components held at their limits; ``scale`` the
    uniform factor; ``finite`` whether the branch's solution was finite."""

    zeta: np.ndarray
    y: np.ndarray
    flags: tuple[bool, ...]
    evaluated: int
    admissible: bool
    damping: tuple[float, ...]
    held: tuple[int, ...]
    scale: float
    finite: bool


def make_config(
    modes,
    limits_y,
    inverse_limits,
    w_inv_sqrt,
    weighted: bool,
    admissibility: str,
    search: str,
    saturation: str,
) -> CompiledConfig:
    """A :class:`CompiledConfig` with its arrays as the kernel reads them (float64, contiguous).

    Args:
        modes: per level (mode, p1, p2) (sequence of L triples).
        limits_y: velocity limits in y coordinates (nv,).
        inverse_limits: 1/b (nv,), 0 where unbounded.
        w_inv_sqrt: W^(-1/2) diagonal (nv,).
        weighted: whether ``w_inv_sqrt`` applies.
        admissibility: "barrier", "thesis" or "barrier-residual".
        search: "fast" or "exhaustive".
        saturation: "null-space" or "scale".

    Returns:
        The configuration.
    """
    return CompiledConfig(
        _kernel_array(np.array(modes, dtype=float).reshape(-1, 3), float),
        _kernel_array(limits_y, float),
        _kernel_array(inverse_limits, float),
        _kernel_array(w_inv_sqrt, float),
        bool(weighted),
        admissibility,
        search,
        saturation,
    )


def covers(n_levels: int, n_active: int, config: CompiledConfig) -> bool:
    """Whether the compiled step handles a step of this shape under ``config``.

    Args:
        n_levels: the step's number of levels.
        n_active: its number of active set-based tasks.
        config: the configuration.

    Returns:
        True when numba is available, ``config.modes`` has a mode per level and
        ``n_active <= MAX_ACTIVE``.
    """
    return kernels.available() and config.modes.shape[0] >= n_levels and n_active <= MAX_ACTIVE


def kernel_arguments(step: PackedStep, config: CompiledConfig, memo_capacity: int = 0) -> tuple:
    """The compiled step's arguments for one packed step (:func:`solve_packed`'s call).

    Args:
        step: the packed rows (weighted coordinates).
        config: the configuration.
        memo_capacity: as :func:`solve_packed`'s.

    Returns:
        The argument tuple of the compiled ``_solve_step``.
    """
    nv = config.limits_y.shape[0]
    j = step.rows.shape[0]
    return (
        _kernel_array(step.A, float).reshape(-1, nv),
        _kernel_array(step.r, float),
        _kernel_array(step.eq_start, np.int64),
        _kernel_array(step.rows, float).reshape(j, nv),
        _kernel_array(step.rates, float),
        _kernel_array(step.levels, np.int64),
        _kernel_array(step.sides, np.int64),
        config.modes,
        config.limits_y,
        config.inverse_limits,
        config.w_inv_sqrt,
        config.weighted,
        _RULES[config.admissibility],
        _SEARCHES[config.search],
        _SATURATIONS[config.saturation],
        memo_capacity,
    )


def solve_packed(step: PackedStep, config: CompiledConfig, memo_capacity: int = 0) -> CompiledResult:
    """The activation-tree search and the saturation of one step, compiled (module doc).

    Args:
        step: the packed rows (weighted coordinates).
        config: the configuration (:func:`make_config`); :func:`covers` must hold.
        memo_capacity: nodes the fast search's tree remembers (0: sized from the step; beyond
            it nodes are recomputed, with the same results).

    Returns:
        The :class:`CompiledResult`.
    """
    j = step.rows.shape[0]
    zeta, y, mask, evaluated, admissible, damping, n_damping, held, scale, status = _solve_step(
        *kernel_arguments(step, config, memo_capacity)
    )
    return CompiledResult(
        zeta=zeta,
        y=y,
        flags=tuple(bool((int(mask) >> k) & 1) for k in range(j)),
        evaluated=int(evaluated),
        admissible=bool(admissible),
        damping=tuple(damping[:n_damping].tolist()),
        held=tuple(held.tolist()),
        scale=float(scale),
        finite=int(status) == STATUS_OK,
    )


def _kernel_array(x, dtype) -> np.ndarray:
    """C-contiguous and writable (one compiled specialisation: read-only arrays would be another)."""
    a = np.ascontiguousarray(x, dtype=dtype)
    return a if a.flags.writeable else a.copy()


# --- the compiled functions (plain Python below, compiled when numba imports) ---------------


def _dot(a, b):
    """a . b by a loop (BLAS' call overhead exceeds the work at these sizes)."""
    total = 0.0
    for i in range(a.shape[0]):
        total += a[i] * b[i]
    return total


def _popcount(mask):
    count = 0
    while mask:
        mask &= mask - 1
        count += 1
    return count


def _better(norm, on, best_norm, best_on, has_best, rule, tie, residual_order):
    """``tree.better`` on (norm, tasks on) against the best so far; ``residual_order`` (the
    barrier-residual rule: :func:`_residual_order` of the two, else 0) after the count."""
    if not has_best:
        return True
    if rule != 0 and on != best_on:  # the barrier rules: fewer kept on first
        return on < best_on
    if residual_order != 0:
        return residual_order < 0
    scale = max(norm, best_norm, 1e-12)
    if abs(norm - best_norm) <= tie * scale:
        return on < best_on
    return norm > best_norm


def _residuals(y, problem, ties, out):
    """The equality levels' residuals ||A_i y - r_i|| / tie_i into ``out`` (n_levels,), 0 for a
    level without equality rows (``ActivationTree.key`` of the barrier-residual rule)."""
    A, r, eq_start = problem[0], problem[1], problem[2]
    for level in range(eq_start.shape[0] - 1):
        total = 0.0
        for e in range(eq_start[level], eq_start[level + 1]):
            d = _dot(A[e], y) - r[e]
            total += d * d
        out[level] = np.sqrt(total) / ties[level]


def _residual_order(a, b):
    """-1 / 1 when residuals ``a`` are smaller / larger than ``b`` at the first level where they
    differ by more than a tie (1 in tie units), else 0 (``tree.better``)."""
    for level in range(a.shape[0]):
        if abs(a[level] - b[level]) > 1.0:
            return -1 if a[level] < b[level] else 1
    return 0


def _comb(n, k):
    result = 1
    for i in range(k):
        result = result * (n - i) // (i + 1)
    return result


def _level_size(eq_start, act_start, level, mask):
    """The rows of level ``level`` in the branch ``mask``: its equality rows and kept-on tasks."""
    m = eq_start[level + 1] - eq_start[level]
    for k in range(act_start[level], act_start[level + 1]):
        if (mask >> k) & 1:
            m += 1
    return m


def _level_rows(A, r, eq_start, rows, rates, act_start, level, mask, nv):
    """Level ``level``'s stacked rows and rates for the branch ``mask`` (equality rows first,
    then the kept-on set-based rows in index order); m = 0 when the level has none."""
    m = _level_size(eq_start, act_start, level, mask)
    J = np.empty((m, nv))
    v = np.empty(m)
    _stack_level_rows(A, r, eq_start, rows, rates, act_start, level, mask, J, v)
    return J, v, m


def _stack_level_rows(A, r, eq_start, rows, rates, act_start, level, mask, J, v):
    """:func:`_level_rows` into the first m rows of ``J`` and entries of ``v``; returns m."""
    i = 0
    for e in range(eq_start[level], eq_start[level + 1]):
        J[i, :] = A[e]
        v[i] = r[e]
        i += 1
    for k in range(act_start[level], act_start[level + 1]):
        if (mask >> k) & 1:
            J[i, :] = rows[k]
            v[i] = rates[k]
            i += 1
    return i


def _solve_level(J, v, y, N, has_projector, modes, level, need, tolerances):
    """The level kernel on level ``level``'s rows with its damping mode (kernels._level_step)."""
    rank_tol, condition, margin = tolerances
    return kernels._level_step(
        J,
        v,
        y,
        N,
        has_projector,
        int(modes[level, 0]),
        modes[level, 1],
        modes[level, 2],
        need,
        rank_tol,
        condition,
        margin,
    )


def _solve_level_into(J, v, y, N, has_projector, modes, level, need, tolerances, y_out, N_out, scratch):
    """:func:`_solve_level` into ``y_out`` / ``N_out`` with the level kernel's ``scratch``
    (kernels._level_step_into): (lambda, path)."""
    rank_tol, condition, margin = tolerances
    return kernels._level_step_into(
        J,
        v,
        y,
        N,
        has_projector,
        int(modes[level, 0]),
        modes[level, 1],
        modes[level, 2],
        need,
        rank_tol,
        condition,
        margin,
        y_out,
        N_out,
        scratch,
    )


def _new_memo(nv, width, n_levels, act_start, j, capacity, max_rows):
    """The fast search's tree memo (``ActivationTree._memo``) in flat arrays: nodes (y, index
    of their projector, has projector, damping, damping count), projectors, an open-addressing
    table (level, prefix of flags) -> node, the counts [nodes, projectors, table entries], per
    level the bits of its prefix, and room for one level's stacked rows and rates and scratch of
    the same size for the level kernel (``max_rows``). Node 0 and projector 0 are the root
    (y = 0, N = I). The last two slots of each store are scratch: once a store is full, further
    nodes are computed there and not remembered (the same results, recomputed when visited
    again). ``capacity`` > 0: that many nodes and projectors (tests), else sized from j and the
    levels. The level kernel writes a node's y and projector into their slots directly."""
    n_nodes = 2 + max(64, 2 * (j + 1) * max(n_levels, 1))
    n_projectors = 2 + max(16, (j + 1) * max(n_levels, 1))
    if capacity > 0:
        n_nodes = n_projectors = 2 + capacity
    size = 1
    while size < 2 * n_nodes:
        size *= 2
    projectors = np.empty((n_projectors, nv, nv))
    projectors[0] = 0.0
    for c in range(nv):
        projectors[0, c, c] = 1.0
    node_y = np.empty((n_nodes, nv))
    node_y[0] = 0.0
    node_damp = np.empty((n_nodes, width))
    node_damp[0] = 0.0
    prefix = np.zeros(n_levels, dtype=np.int64)
    for level in range(n_levels):
        prefix[level] = (np.int64(1) << act_start[level + 1]) - 1
    node_Ni = np.empty(n_nodes, dtype=np.int64)  # every store is read only where written
    node_has = np.empty(n_nodes, dtype=np.bool_)
    node_nd = np.empty(n_nodes, dtype=np.int64)
    node_Ni[0], node_has[0], node_nd[0] = 0, False, 0
    return (
        node_y,
        node_Ni,
        node_has,
        node_damp,
        node_nd,
        projectors,
        np.empty(size, dtype=np.int64),
        np.empty(size, dtype=np.int64),
        np.full(size, -1, dtype=np.int64),
        np.array([1, 1, 0], dtype=np.int64),
        prefix,
        np.empty((max_rows, nv)),
        np.empty(max_rows),
        np.empty(kernels.scratch_size(max_rows, nv)),
    )


def _slot(level, key, table_level, table_key, table_node):
    """The table slot of (level, key): where it is, or the empty slot where it would go."""
    size = table_node.shape[0]
    h = ((key % 1000003) * 31 + level) & (size - 1)
    while table_node[h] >= 0 and not (table_level[h] == level and table_key[h] == key):
        h = (h + 1) & (size - 1)
    return h


def _memo_leaf(mask, memo, problem):
    """``ActivationTree.leaf``: the deepest remembered node of the branch's prefix of choices is
    reused, the levels below are computed and remembered. Returns the leaf's node index."""
    (
        node_y,
        node_Ni,
        node_has,
        node_damp,
        node_nd,
        Ns,
        t_level,
        t_key,
        t_node,
        counts,
        prefix,
        J,
        v,
        scratch,
    ) = memo
    A, r, eq_start, rows, rates, act_start, modes, last, tolerances = problem
    n_levels = eq_start.shape[0] - 1
    cap_nodes, cap_projectors = node_y.shape[0] - 2, Ns.shape[0] - 2
    start, node = 0, 0
    for level in range(n_levels - 1, -1, -1):
        h = _slot(level, mask & prefix[level], t_level, t_key, t_node)
        if t_node[h] >= 0:
            start, node = level + 1, t_node[h]
            break
    for level in range(start, n_levels):
        full = counts[0] >= cap_nodes or counts[1] >= cap_projectors or 2 * counts[2] >= t_node.shape[0]
        if _level_size(eq_start, act_start, level, mask) > 0:
            m = _stack_level_rows(A, r, eq_start, rows, rates, act_start, level, mask, J, v)
            need = level < last
            parent_N = node_Ni[node]
            if full:  # scratch: the slots the parent does not use
                child = cap_nodes if node != cap_nodes else cap_nodes + 1
                slot = cap_projectors if parent_N != cap_projectors else cap_projectors + 1
            else:
                child = counts[0]
                counts[0] += 1
                slot = counts[1]
            lam, path = _solve_level_into(
                J[:m],
                v[:m],
                node_y[node],
                Ns[parent_N],
                node_has[node],
                modes,
                level,
                need,
                tolerances,
                node_y[child],
                Ns[slot],
                scratch,
            )
            nd = node_nd[node]
            node_damp[child, :] = node_damp[node]
            node_damp[child, nd] = 0.0 if path == 0 else lam
            node_nd[child] = nd + 1
            if path == 0:
                node_y[child, :] = node_y[node]
            if path == 0 or not need:
                node_Ni[child] = parent_N
                node_has[child] = node_has[node]
            else:  # the level kernel wrote the projector into the slot
                if not full:
                    counts[1] += 1
                node_Ni[child] = slot
                node_has[child] = True
            node = child
        if not full:
            h = _slot(level, mask & prefix[level], t_level, t_key, t_node)
            t_level[h], t_key[h], t_node[h] = level, mask & prefix[level], node
            counts[2] += 1
    return node


def _recursion(problem, nv, width):
    """The levels with rows from the root, no activation tree (``LevelRecursion.solve``, the
    step with no set-based task active): (y, damping per level solved, damping count). The same
    level-kernel calls on the same inputs as the tree's single leaf, without its memo."""
    A, r, eq_start, rows, rates, act_start, modes, last, tolerances = problem
    n_levels = eq_start.shape[0] - 1
    y = np.zeros(nv)
    N = np.eye(nv)
    has_projector = nv < 0  # False, typed bool (a literal would compile another level kernel)
    damping = np.zeros(width)
    n_damping = 0
    for level in range(n_levels):
        if _level_size(eq_start, act_start, level, np.int64(0)) == 0:
            continue
        J, v, _ = _level_rows(A, r, eq_start, rows, rates, act_start, level, np.int64(0), nv)
        need = level < last
        y_k, N_k, lam, path = _solve_level(J, v, y, N, has_projector, modes, level, need, tolerances)
        damping[n_damping] = 0.0 if path == 0 else lam
        n_damping += 1
        if path != 0:
            y = y_k
            if need:
                N = N_k
                has_projector = True
    return y, damping, n_damping


def _check(y, judge):
    """Algorithm 1 on every active task (``tree.admissibility_check``): the pushed-out bits.
    ``judge`` = (rows, outward, allowance, row norms, rule, residual ties per level)."""
    rows, outward, allowance, row_norms, rule, _ = judge
    pushed = np.int64(0)
    y_norm = np.sqrt(_dot(y, y))
    for k in range(rows.shape[0]):
        rate = outward[k] * _dot(rows[k], y)
        if rule == 0:  # RULE_THESIS
            out = rate > 0.0
        else:
            tolerance = _RATE_TOLERANCE * (row_norms[k] * y_norm + allowance[k]) + _RATE_FLOOR
            out = rate > allowance[k] + tolerance
        if out:
            pushed |= np.int64(1) << k
    return pushed


def _visit(mask, memo, problem, judge, seen):
    """``_Visits.__call__``: the index of branch ``mask`` among the visited ones, computing
    and judging it the first time. ``seen`` = (masks, admissible, norms, pushed-out bits,
    solutions, damping, damping counts, [count], residuals (the barrier-residual rule))."""
    seen_mask, seen_ok, seen_norm, seen_pushed, seen_y, seen_damp, seen_nd, count, seen_res = seen
    n = count[0]
    for i in range(n):
        if seen_mask[i] == mask:
            return i
    leaf = _memo_leaf(mask, memo, problem)
    y = memo[0][leaf]
    pushed = _check(y, judge)
    seen_mask[n] = mask
    seen_pushed[n] = pushed
    seen_ok[n] = pushed == 0
    seen_norm[n] = np.sqrt(_dot(y, y))
    seen_y[n, :] = y
    seen_damp[n, :] = memo[3][leaf]
    seen_nd[n] = memo[4][leaf]
    if judge[4] == 2 and pushed == 0:  # RULE_BARRIER_RESIDUAL; _beats compares admissible visits only
        _residuals(y, problem, judge[5], seen_res[n])
    count[0] = n + 1
    return n


def _beats(i, best, seen, rule):
    """Whether visit ``i`` is better than visit ``best`` (``tree.better``; both admissible)."""
    order = _residual_order(seen[8][i], seen[8][best]) if rule == 2 else 0
    return _better(
        seen[2][i], _popcount(seen[0][i]), seen[2][best], _popcount(seen[0][best]), True, rule, _TIE, order
    )


def _consider(i, best, seen, rule):
    """``best_of`` one candidate: visit ``i`` if admissible and better than ``best`` (-1: none)."""
    if not seen[1][i]:
        return best
    if best < 0 or _beats(i, best, seen, rule):
        return i
    return best


def _grow_and_prune(start, allowed, memo, problem, judge, seen):
    """``tree._grow_and_prune``: the index of the branch reached, -1 when growing fails."""
    rule = judge[4]
    j = judge[0].shape[0]
    flags = start
    i = _visit(flags, memo, problem, judge, seen)
    while not seen[1][i]:
        grow = seen[3][i] & allowed & ~flags
        if grow == 0:
            return -1
        flags |= grow
        i = _visit(flags, memo, problem, judge, seen)
    current = i
    while True:
        best = -1
        for k in range(j):
            if not (flags >> k) & 1:
                continue
            t = _visit(flags & ~(np.int64(1) << k), memo, problem, judge, seen)
            if not seen[1][t] or not _beats(t, current, seen, rule):
                continue
            if best < 0 or _beats(t, best, seen, rule):
                best = t
        if best < 0:
            return current
        current = best
        flags = seen[0][best]


def _search_exhaustive(memo, problem, judge):
    """All 2^j leaves in ``itertools.product`` order (flags[0] the slowest): (best leaf's
    mask, y, damping, damping count, found)."""
    rule = judge[4]
    j = judge[0].shape[0]
    nv = memo[0].shape[1]
    has_best = False
    best_norm = 0.0
    best_on = 0
    best_mask = np.int64(0)
    best_y = np.zeros(nv)
    best_damp = np.zeros(memo[3].shape[1])
    best_nd = 0
    n_levels = problem[2].shape[0] - 1
    residuals = np.zeros(n_levels)
    best_residuals = np.zeros(n_levels)
    for c in range(np.int64(1) << j):
        mask = np.int64(0)
        for k in range(j):
            if (c >> (j - 1 - k)) & 1:
                mask |= np.int64(1) << k
        leaf = _memo_leaf(mask, memo, problem)
        y = memo[0][leaf]
        if _check(y, judge) != 0:
            continue
        norm = np.sqrt(_dot(y, y))
        on = _popcount(mask)
        order = 0
        if rule == 2:  # RULE_BARRIER_RESIDUAL
            _residuals(y, problem, judge[5], residuals)
            order = _residual_order(residuals, best_residuals) if has_best else 0
        if _better(norm, on, best_norm, best_on, has_best, rule, _TIE, order):
            has_best, best_norm, best_on, best_mask = True, norm, on, mask
            best_residuals[:] = residuals
            best_y[:] = y
            best_damp[:] = memo[3][leaf]
            best_nd = memo[4][leaf]
    return best_mask, best_y, best_damp, best_nd, has_best


def _search_by_count(memo, problem, judge, seen):
    """``tree._search_by_count`` (barrier rule): the found visit's index or -1."""
    rule = judge[4]
    j = judge[0].shape[0]
    all_on = (np.int64(1) << j) - 1
    budget = 2 ** (FAST_ENUMERATION_LIMIT + 2)
    index = np.zeros(max(j, 1), dtype=np.int64)
    found = -1
    for kept in range(j + 1):
        if seen[7][0] + _comb(j, kept) > budget:
            return _grow_and_prune(np.int64(0), all_on, memo, problem, judge, seen)
        for t in range(kept):  # itertools.combinations(range(j), kept), lexicographic
            index[t] = t
        while True:
            mask = np.int64(0)
            for t in range(kept):
                mask |= np.int64(1) << index[t]
            found = _consider(_visit(mask, memo, problem, judge, seen), found, seen, rule)
            t = kept - 1
            while t >= 0 and index[t] == j - kept + t:
                t -= 1
            if t < 0:
                break
            index[t] += 1
            for u in range(t + 1, kept):
                index[u] = index[u - 1] + 1
        if found >= 0:
            return found
    return found


def _search_eligible(memo, problem, judge, seen, rates, sides):
    """``tree.search_fast`` under the thesis rule: the found visit's index or -1."""
    rule = judge[4]
    j = judge[0].shape[0]
    all_on = (np.int64(1) << j) - 1
    eligible = np.zeros(max(j, 1), dtype=np.int64)
    n_eligible = 0
    eligible_mask = np.int64(0)
    for k in range(j):  # SetBasedTask.pushes_inside(side, rate)
        inside = rates[k] <= 0.0 if sides[k] == _UPPER else rates[k] >= 0.0
        if inside:
            eligible[n_eligible] = k
            n_eligible += 1
            eligible_mask |= np.int64(1) << k
    found = -1
    if n_eligible <= FAST_ENUMERATION_LIMIT:
        for c in range(1 << n_eligible):  # itertools.product over the eligible tasks
            mask = np.int64(0)
            for t in range(n_eligible):
                if (c >> (n_eligible - 1 - t)) & 1:
                    mask |= np.int64(1) << eligible[t]
            found = _consider(_visit(mask, memo, problem, judge, seen), found, seen, rule)
    else:  # greedy from none on and from all eligible on (or its best neighbour)
        starts = np.zeros(2, dtype=np.int64)
        n_starts = 1
        i_all = _visit(eligible_mask, memo, problem, judge, seen)
        if seen[1][i_all]:
            starts[1] = eligible_mask
            n_starts = 2
        else:
            neighbour = -1
            for t in range(n_eligible):
                trial = eligible_mask & ~(np.int64(1) << eligible[t])
                neighbour = _consider(_visit(trial, memo, problem, judge, seen), neighbour, seen, rule)
            if neighbour >= 0:
                starts[1] = seen[0][neighbour]
                n_starts = 2
        results = np.full(2, -1, dtype=np.int64)
        for s in range(n_starts):
            results[s] = _grow_and_prune(starts[s], eligible_mask, memo, problem, judge, seen)
        for s in range(n_starts):
            if results[s] >= 0:
                found = _consider(results[s], found, seen, rule)
    if found < 0:
        found = _grow_and_prune(np.int64(0), all_on, memo, problem, judge, seen)
    return found


def _solve_step(
    A,
    r,
    eq_start,
    rows,
    rates,
    levels,
    sides,
    modes,
    limits_y,
    inverse_limits,
    w_inv_sqrt,
    weighted,
    rule,
    search,
    saturation,
    memo_capacity,
):
    """The search, then the saturation (module doc). Returns (zeta, y, flags mask, evaluated,
    admissible, damping, damping count, held components, scale, status)."""
    nv = limits_y.shape[0]
    j = rows.shape[0]
    n_levels = eq_start.shape[0] - 1
    act_start = np.zeros(n_levels + 1, dtype=np.int64)
    for k in range(j):
        act_start[levels[k] + 1] += 1
    for level in range(n_levels):
        act_start[level + 1] += act_start[level]
    last = np.int64(-1)  # not a literal: one specialisation of the callees
    for level in range(n_levels):
        if eq_start[level + 1] > eq_start[level] or act_start[level + 1] > act_start[level]:
            last = level
    outward = np.empty(j)
    allowance = np.empty(j)
    row_norms = np.empty(j)
    for k in range(j):
        outward[k] = 1.0 if sides[k] == _UPPER else -1.0
        allowance[k] = max(outward[k] * rates[k], 0.0)
        row_norms[k] = np.sqrt(_dot(rows[k], rows[k]))
    width = max(n_levels, 1)
    problem = (A, r, eq_start, rows, rates, act_start, modes, last, (_RANK_TOLERANCE, _CONDITION, _MARGIN))
    ties = np.ones(n_levels)  # the barrier-residual rule's tie per level: 1e-6 ||r_i|| + 1e-12
    if rule == 2:
        for level in range(n_levels):
            norm = 0.0
            for e in range(eq_start[level], eq_start[level + 1]):
                norm += r[e] * r[e]
            ties[level] = _RESIDUAL_TIE * np.sqrt(norm) + _RATE_FLOOR
    judge = (rows, outward, allowance, row_norms, rule, ties)
    everything = (np.int64(1) << j) - 1
    found = True
    if j == 0:  # no set-based task active: the recursion alone (LevelRecursion.solve)
        mask, evaluated = everything, 1
        y, damping, n_damping = _recursion(problem, nv, width)
    else:
        mask, y, damping, n_damping, found, evaluated = _tree_search(
            problem, judge, sides, nv, width, search, memo_capacity
        )
    admissible = found
    # the saturation (saturation.py), in zeta coordinates as the Python path computes it
    zeta = y * w_inv_sqrt if weighted else y.copy()
    held = np.zeros(0, dtype=np.int64)
    if not np.isfinite(zeta.sum()):
        return zeta, y, mask, evaluated, admissible, damping, n_damping, held, 1.0, 1
    worst = 0.0
    for c in range(nv):
        worst = max(worst, abs(zeta[c]) * inverse_limits[c])
    if saturation == 1 and worst > 1.0:
        zeta, held = _saturate_in_null_space(
            problem, mask, zeta, limits_y, inverse_limits, w_inv_sqrt, weighted, judge
        )
    ratio = 0.0
    for c in range(nv):
        ratio = max(ratio, abs(zeta[c]) * inverse_limits[c])
    scale = 1.0 if ratio <= 1.0 else 1.0 / ratio
    if scale < 1.0:
        zeta = zeta * scale
    return zeta, y, mask, evaluated, admissible, damping, n_damping, held, scale, 0


def _tree_search(owned_problem, owned_judge, owned_sides, nv, width, search, memo_capacity):
    """The activation-tree search of a step with j > 0 active tasks (``ActivationTree``):
    (mask, y, damping, damping count, found, evaluated), every array returned a fresh copy.

    The search runs on borrowed arrays (:func:`robots.jit.borrow`): the arguments' own (the
    caller holds them for the call) and the memo's and visits' (held here to the end by
    :func:`robots.jit.keep_alive`). Its views then cost no atomic reference counts, which were
    ~45% of a j = 10 step (docs/performance.md)."""
    problem = borrow_all(owned_problem)
    judge = borrow_all(owned_judge)
    sides = borrow(owned_sides)
    eq_start, rates, act_start = problem[2], problem[4], problem[5]
    rule = judge[4]
    j = judge[0].shape[0]
    n_levels = eq_start.shape[0] - 1
    everything = (np.int64(1) << j) - 1
    found = True
    if search == 1:  # SEARCH_EXHAUSTIVE: room for the whole tree up to j = 14
        if memo_capacity == 0 and j <= 14:
            memo_capacity = 2 ** (j + 1) + 2 * n_levels
        owned_memo = _new_memo(nv, width, n_levels, act_start, j, memo_capacity, problem[0].shape[0] + j)
        memo = borrow_all(owned_memo)
        mask, y, damping, n_damping, found = _search_exhaustive(memo, problem, judge)
        evaluated = np.int64(1) << j
    else:
        capacity = 4 * (j + 1) * (j + 1) + 2 ** (FAST_ENUMERATION_LIMIT + 2) + 64
        if j < 20:
            capacity = min(capacity, 2**j + 1)
        owned_seen = _new_seen(capacity, nv, width, n_levels, rule)
        seen = borrow_all(owned_seen)
        owned_memo = _new_memo(nv, width, n_levels, act_start, j, memo_capacity, problem[0].shape[0] + j)
        memo = borrow_all(owned_memo)
        if rule != 0:  # the barrier rules
            index = _search_by_count(memo, problem, judge, seen)
        else:
            index = _search_eligible(memo, problem, judge, seen, rates, sides)
        evaluated = seen[7][0]
        if index < 0:  # the all-on fallback below: counted once
            found = False
            for i in range(seen[7][0]):
                if seen[0][i] == everything:
                    evaluated -= 1
            evaluated += 1
            index = 0
        mask, y, damping, n_damping = (
            seen[0][index],
            seen[4][index].copy(),
            seen[5][index].copy(),
            seen[6][index],
        )
        keep_alive(owned_seen)
    if not found:  # no admissible branch: all on
        leaf = _memo_leaf(everything, memo, problem)
        mask, y, damping, n_damping = everything, memo[0][leaf].copy(), memo[3][leaf].copy(), memo[4][leaf]
    keep_alive(owned_memo)
    return mask, y, damping, n_damping, found, evaluated


def _new_seen(capacity, nv, width, n_levels, rule):
    """The visited branches (``_visit``'s ``seen``), read only below the count."""
    return (
        np.empty(capacity, dtype=np.int64),
        np.empty(capacity, dtype=np.bool_),
        np.empty(capacity),
        np.empty(capacity, dtype=np.int64),
        np.empty((capacity, nv)),
        np.empty((capacity, width)),
        np.empty(capacity, dtype=np.int64),
        np.zeros(1, dtype=np.int64),
        np.zeros((capacity if rule == 2 else 1, n_levels)),
    )


def _saturate_in_null_space(problem, mask, zeta, limits_y, inverse_limits, w_inv_sqrt, weighted, judge):
    """``saturation.saturate_in_null_space`` with ``no_further_out``: (zeta, held sorted)."""
    A, r, eq_start, rows, rates, act_start, modes, _, tolerances = problem
    _, outward, allowance, row_norms, rule, _ = judge
    nv = limits_y.shape[0]
    j = rows.shape[0]
    n_levels = eq_start.shape[0] - 1
    reference = zeta / w_inv_sqrt if weighted else zeta
    bound = np.empty(j)
    for k in range(j):
        a_k = allowance[k] if rule != 0 else 0.0
        bound[k] = max(outward[k] * _dot(rows[k], reference), a_k)
    last = -1  # the last level with rows on this branch
    for level in range(n_levels):
        m = eq_start[level + 1] - eq_start[level]
        for k in range(act_start[level], act_start[level + 1]):
            if (mask >> k) & 1:
                m += 1
        if m > 0:
            last = level
    held = np.zeros(nv, dtype=np.bool_)
    held_value = np.zeros(nv)
    best = zeta
    best_held = np.zeros(nv, dtype=np.bool_)
    for _ in range(nv):
        worst = 0
        worst_ratio = -1.0
        for c in range(nv):  # np.argmax: the first of the largest
            ratio = abs(zeta[c]) * inverse_limits[c]
            if ratio > worst_ratio:
                worst, worst_ratio = c, ratio
        if worst_ratio <= 1.0 + 1e-12:
            break
        held[worst] = True
        held_value[worst] = np.sign(zeta[worst]) * limits_y[worst]
        # branch_with_held: below an identity level holding the components
        y = np.zeros(nv)
        N = np.zeros((nv, nv))
        has_projector = nv > 0  # True, typed bool (a literal would compile another level kernel)
        for c in range(nv):
            if held[c]:
                y[c] = held_value[c]
            else:
                N[c, c] = 1.0
        for level in range(n_levels):
            if _level_size(eq_start, act_start, level, mask) == 0:
                continue
            J, v, _ = _level_rows(A, r, eq_start, rows, rates, act_start, level, mask, nv)
            need = level != last
            y_k, N_k, _, path = _solve_level(J, v, y, N, has_projector, modes, level, need, tolerances)
            if path != 0:
                y = y_k
                if need:
                    N = N_k
        zeta = y * w_inv_sqrt if weighted else y
        if not np.isfinite(zeta.sum()):
            break
        y_norm = np.sqrt(_dot(y, y))
        accepted = True
        for k in range(j):
            tolerance = _RATE_TOLERANCE * (row_norms[k] * y_norm + abs(bound[k])) + _RATE_FLOOR
            if not outward[k] * _dot(rows[k], y) <= bound[k] + tolerance:
                accepted = False
                break
        if not accepted:
            break
        best = zeta
        best_held[:] = held
    return best, np.flatnonzero(best_held).astype(np.int64)


_RANK_TOLERANCE, _CONDITION, _MARGIN = RANK_TOLERANCE, kernels.FAST_PATH_CONDITION, kernels.FAST_PATH_MARGIN
_RATE_TOLERANCE, _RATE_FLOOR, _TIE, _UPPER = RATE_TOLERANCE, RATE_FLOOR, NORM_TIE_TOLERANCE, UPPER
_RESIDUAL_TIE = RESIDUAL_TIE_TOLERANCE

if kernels.numba is not None:
    _njit = kernels.numba.njit(cache=True, fastmath=False, nogil=True)
    _dot = _njit(_dot)
    _popcount = _njit(_popcount)
    _better = _njit(_better)
    _comb = _njit(_comb)
    _residuals = _njit(_residuals)
    _residual_order = _njit(_residual_order)
    _level_size = _njit(_level_size)
    _stack_level_rows = _njit(_stack_level_rows)
    _level_rows = _njit(_level_rows)
    _check = _njit(_check)
    _new_memo = _njit(_new_memo)
    _solve_level = _njit(_solve_level)
    _solve_level_into = _njit(_solve_level_into)
    _slot = _njit(_slot)
    _memo_leaf = _njit(_memo_leaf)
    _recursion = _njit(_recursion)
    _visit = _njit(_visit)
    _beats = _njit(_beats)
    _consider = _njit(_consider)
    _grow_and_prune = _njit(_grow_and_prune)
    _search_exhaustive = _njit(_search_exhaustive)
    _search_by_count = _njit(_search_by_count)
    _search_eligible = _njit(_search_eligible)
    _saturate_in_null_space = _njit(_saturate_in_null_space)
    _new_seen = _njit(_new_seen)
    _tree_search = _njit(_tree_search)
    _solve_step = _njit(_solve_step)


def warm_up() -> None:
    """Compile (or load from the cache) the step's specialisation on a tiny problem."""
    nv = 3
    step = PackedStep(
        A=np.eye(nv)[:2].copy(),
        r=np.ones(2),
        eq_start=np.array([0, 0, 2], dtype=np.int64),
        rows=np.eye(nv)[2:].copy(),
        rates=np.ones(1),
        levels=np.zeros(1, dtype=np.int64),
        sides=np.ones(1, dtype=np.int64),
    )
    limits = np.ones(nv)
    config = make_config(
        [(2, 0.04, 0.04)] * 2, limits, limits, limits, False, "barrier", "fast", "null-space"
    )
    solve_packed(step, config)


__all__ = [
    "MAX_ACTIVE",
    "CompiledConfig",
    "CompiledResult",
    "covers",
    "make_config",
    "solve_packed",
    "warm_up",
]
