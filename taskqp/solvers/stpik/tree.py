"""The activation tree of STPIK and its search (thesis §4.1, Algorithm 1).

With j set-based tasks past an activation threshold, a branch is one on/off choice per task:
the tasks kept on join the hierarchy at their level (driven to their safety threshold, Eq. 4.1),
the others are let go. Which branches are admissible, and which admissible one wins, is the
*admissibility rule* (:data:`ADMISSIBILITY`):

- ``"thesis"`` (Eq. 4.2/4.3 as written): a branch is admissible when its solution moves every
  active task, kept on or let go, away from the bound it crossed (J_k y <= 0 on an upper side;
  a rate of exactly zero counts as admissible); the highest-norm admissible branch wins, a tie
  going to fewer tasks kept on.
- ``"barrier"`` (a deviation from Eq. 4.2/4.3, velocity-damper / control-barrier form):
  task k's outward rate s_k J_k y (s_k = +1 upper side, -1 lower) may be at most
  max(s_k K_k (sigma_s,k - sigma_k), 0): inside the activation band the task may approach its
  safety threshold no faster than its own activated reference would drive it (exponentially,
  never crossing it), past the safety threshold it must not move further out. The thesis' rule
  asks J_k y <= 0 in the band too, and since the kept-on task's reference K (sigma_s - sigma)
  points outward there, keeping it on is never admissible: when the motion without it points
  outward as well no branch is, the all-on fallback drags every active task to its safety
  threshold and holds it there (the *band lock*). A rate is judged with the tolerance
  :data:`RATE_TOLERANCE` (relative to ||J_k|| ||y||), so the verdict does not jump under
  round-off. The admissible branch with the fewest tasks kept on wins (a constraint never
  lowers the minimum norm, so "highest norm" alone always prefers keeping tasks on), then the
  highest norm. The fast search then visits the branches by number of tasks kept on and stops
  at the first count with an admissible branch.
- ``"barrier-residual"`` (default; the barrier rule's admissibility, another preference): among the
  admissible branches with the fewest tasks kept on, the one that best fulfils the equality
  tasks, level by level (lexicographically smaller residuals ||A_i y - r_i||, a difference
  within :data:`RESIDUAL_TIE_TOLERANCE` of ||r_i|| a tie), then the highest norm. The norm
  says nothing of the tasks: with two count-1 branches admissible, one holding a joint limit at
  its band rate with the end-effector task met, one holding an obstacle distance at its band
  rate at the cost of the end-effector, "highest norm" picks by a ~1 % difference in ||y||
  that flips from step to step, and the two branches' opposite steps make a period-2 cycle
  that stops the end-effector (docs/stpik.md §1). HQP, which minimises the residuals level by
  level, takes the first.

When no branch is admissible the all-active one is used.

:class:`ActivationTree` computes a branch's solution level by level and remembers each node (a
level with the choices made down to it), so branches share the levels of their common prefix.
:func:`search_exhaustive` visits all 2^j leaves; :func:`search_fast` (thesis rule) enumerates
the subsets of the "eligible" tasks (those whose activated rate already points inside, the only
ones a kept-on task can be) when there are few, grows/prunes greedily when there are many, and
falls back to a bounded grow/prune over all active tasks. It is a heuristic; its agreement with
the exhaustive search is measured by tests/taskqp/solvers/stpik/test_stpik_search.py.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np

from taskqp.errors import TaskqpError
from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik.levels import Block, LevelRecursion, Node, stack_level
from tasks import SetBasedTask, Side

#: Two solution norms closer than this (relative) are a tie, broken by fewer tasks kept on.
NORM_TIE_TOLERANCE = 1e-9
#: The fast search enumerates all subsets of at most this many eligible tasks, else goes greedy.
FAST_ENUMERATION_LIMIT = 5
#: The admissibility rules (module doc): the default first.
ADMISSIBILITY = ("barrier", "thesis", "barrier-residual")
#: The rules with the barrier's admissibility (the allowance max(s_k r_k, 0)).
BARRIER_RULES = ("barrier", "barrier-residual")
#: ``"barrier-residual"``: two branches' residuals at a level are a tie when they differ by at
#: most this times the level's reference norm ||r_i|| (+ RATE_FLOOR).
RESIDUAL_TIE_TOLERANCE = 1e-6
#: ``"barrier"``: a task is pushed out when s J y > allowance + RATE_TOLERANCE (||J|| ||y|| + allowance)
#: + RATE_FLOOR; a rate within round-off of its allowance (or of zero) is not.
RATE_TOLERANCE = 1e-9
RATE_FLOOR = 1e-12

Flags = tuple[bool, ...]
#: (flags chosen, their node, branches evaluated, admissible).
SearchResult = tuple[Flags, Node, int, bool]
#: What the preference compares: (||y||, tasks kept on) or, for "barrier-residual",
#: (||y||, tasks kept on, the equality levels' residuals scaled by their tie tolerance).
Key = tuple


class ActivationTree:
    """The branches' solutions for one step: ``tree.leaf(flags) -> Node``.

    Args (constructor):
        recursion: the level recursion (Eq. 2.48).
        equality: per level, the equality (rows, rates) or None.
        active: the active set-based rows, in level order (flags index them).
    """

    def __init__(
        self,
        recursion: LevelRecursion,
        equality: Sequence[Block],
        active: Sequence[ActiveRow],
        admissibility: str = "barrier",
    ) -> None:
        if admissibility not in ADMISSIBILITY:
            raise TaskqpError(f"admissibility must be one of {ADMISSIBILITY}, got {admissibility!r}")
        self.admissibility = admissibility
        self.recursion = recursion
        self.equality = equality
        self.active = active
        levels = len(equality)
        self.levels = levels
        self.by_level = [[k for k, a in enumerate(active) if a.level == level] for level in range(levels)]
        # active tasks are listed in level order, so the choices made down to a level are a prefix
        self.upto = np.cumsum([len(ks) for ks in self.by_level]).tolist()
        self.last = max([i for i in range(levels) if equality[i] is not None or self.by_level[i]], default=-1)
        self.root = recursion.root()
        self._memo: dict[tuple[int, Flags], Node] = {}
        self._residual_levels = [
            (block[0], block[1], RESIDUAL_TIE_TOLERANCE * float(np.linalg.norm(block[1])) + RATE_FLOOR)
            for block in equality
            if block is not None
        ]

    def key(self, flags: Flags, y: np.ndarray) -> Key:
        """What the rule's preference (:func:`better`) compares for the branch ``flags`` with
        solution ``y``: (||y||, tasks kept on), and for "barrier-residual" the equality levels'
        residuals ||A_i y - r_i|| divided by their tie tolerance.

        Args:
            flags: on/off per active task.
            y: the branch's solution (nv,).

        Returns:
            The key.
        """
        norm, on = float(np.linalg.norm(y)), sum(flags)
        if self.admissibility != "barrier-residual":
            return (norm, on)
        return (
            norm,
            on,
            tuple(float(np.linalg.norm(A @ y - r)) / tie for A, r, tie in self._residual_levels),
        )

    def _step(self, level: int, flags: Flags, parent: Node) -> Node:
        """Level ``level`` for the on/off choices ``flags`` after the solution ``parent``."""
        active = self.active
        stacked = stack_level(self.equality[level], [active[k] for k in self.by_level[level] if flags[k]])
        if stacked is None:
            return parent
        return self.recursion.step(level, stacked[0], stacked[1], parent, level < self.last)

    def leaf(self, flags: Flags) -> Node:
        """The branch's solution: the deepest node already computed for this prefix of choices
        is reused, the levels below it are computed and remembered.

        Args:
            flags: on/off per active task.

        Returns:
            The node after the last level.
        """
        levels, upto, memo = self.levels, self.upto, self._memo
        keys = [(level, flags[: upto[level]]) for level in range(levels)]
        start, node = 0, self.root
        for level in range(levels - 1, -1, -1):
            found = memo.get(keys[level])
            if found is not None:
                start, node = level + 1, found
                break
        for level in range(start, levels):
            node = self._step(level, flags, node)
            memo[keys[level]] = node
        return node


def admissibility_check(
    active: Sequence[ActiveRow], admissibility: str = "thesis"
) -> Callable[[np.ndarray], tuple[bool, list[int]]]:
    """Algorithm 1 for all active tasks at once, under one rule (module doc).

    ``"thesis"``: task k is pushed out when its rate J_k y moves it towards the bound it crossed
    (the negation of :meth:`tasks.SetBasedTask.pushes_inside`, Eq. 4.2/4.3). ``"barrier"`` (and
    ``"barrier-residual"``, the same admissibility): when its outward rate exceeds max(outward
    part of its activated rate K (sigma_s - sigma), 0), beyond :data:`RATE_TOLERANCE`.

    Args:
        active: the active set-based rows (weighted coordinates).
        admissibility: "thesis", "barrier" or "barrier-residual".

    Returns:
        ``check(y) -> (admissible, indices pushed out)``.
    """
    if not active:
        return lambda y: (True, [])
    rows = np.array([a.row for a in active])
    outward = np.array([1.0 if a.side is Side.UPPER else -1.0 for a in active])
    if admissibility == "thesis":

        def check(y: np.ndarray) -> tuple[bool, list[int]]:
            pushed_out = np.flatnonzero(outward * (rows @ y) > 0.0)
            return pushed_out.size == 0, pushed_out.tolist()

        return check
    if admissibility not in BARRIER_RULES:
        raise TaskqpError(f"admissibility must be one of {ADMISSIBILITY}, got {admissibility!r}")
    allowance = outward_allowance(active)
    row_norms = np.sqrt((rows * rows).sum(axis=1))

    def check_barrier(y: np.ndarray) -> tuple[bool, list[int]]:
        margin = RATE_TOLERANCE * (row_norms * float(np.sqrt(y @ y)) + allowance) + RATE_FLOOR
        pushed_out = np.flatnonzero(outward * (rows @ y) > allowance + margin)
        return pushed_out.size == 0, pushed_out.tolist()

    return check_barrier


def outward_allowance(active: Sequence[ActiveRow]) -> np.ndarray:
    """The barrier rule's bound on each task's outward rate: max(s_k K_k (sigma_s,k - sigma_k), 0).

    Args:
        active: the active set-based rows (``rate`` = K (sigma_s - sigma) [task units/s]).

    Returns:
        (j,) [task units/s], >= 0 (0 past the safety threshold).
    """
    outward = np.array([1.0 if a.side is Side.UPPER else -1.0 for a in active])
    return np.maximum(outward * np.array([a.rate for a in active]), 0.0)


def better(candidate: Key, best: Key | None, admissibility: str = "thesis") -> bool:
    """Whether (norm, tasks on[, scaled residuals]) beats ``best`` (:meth:`ActivationTree.key`).

    ``"thesis"``: higher norm wins; a tie (within NORM_TIE_TOLERANCE) goes to fewer tasks kept
    on. ``"barrier"``: fewer tasks kept on wins; among as many, the higher norm.
    ``"barrier-residual"``: fewer tasks kept on; among as many, the smaller residual at the
    first equality level where the two differ by more than a tie (1 in the scaled residuals);
    then the higher norm.

    Args:
        candidate: (||y||, number of tasks kept on) or, for "barrier-residual", (||y||, number
            kept on, residuals per equality level / their tie tolerance).
        best: the best so far, or None.
        admissibility: the rule.

    Returns:
        True when ``candidate`` is better.
    """
    if best is None:
        return True
    norm, on = candidate[0], candidate[1]
    best_norm, best_on = best[0], best[1]
    if admissibility in BARRIER_RULES and on != best_on:
        return on < best_on
    if admissibility == "barrier-residual":
        for residual, best_residual in zip(candidate[2], best[2]):
            if abs(residual - best_residual) > 1.0:
                return residual < best_residual
    scale = max(norm, best_norm, 1e-12)
    if abs(norm - best_norm) <= NORM_TIE_TOLERANCE * scale:
        return on < best_on
    return norm > best_norm


def search_exhaustive(tree: ActivationTree) -> SearchResult:
    """All 2^j leaves.

    Args:
        tree: the step's activation tree.

    Returns:
        (flags, node, branches evaluated, admissible).
    """
    active = tree.active
    rule = tree.admissibility
    admissible = admissibility_check(active, rule)
    best, best_key, evaluated = None, None, 0
    for flags in itertools.product((False, True), repeat=len(active)):
        node = tree.leaf(flags)
        evaluated += 1
        ok, _ = admissible(node.y)
        key = tree.key(flags, node.y)
        if ok and better(key, best_key, rule):
            best, best_key = (flags, node), key
    if best is None:
        flags = (True,) * len(active)
        return flags, tree.leaf(flags), evaluated, False
    return best[0], best[1], evaluated, True


class _Visits:
    """The branches the fast search has evaluated: flags -> (admissible, preference key
    (:meth:`ActivationTree.key`), node, pushed out)."""

    def __init__(self, tree: ActivationTree) -> None:
        self.tree = tree
        self.rule = tree.admissibility
        self.check = admissibility_check(tree.active, tree.admissibility)
        self.seen: dict[Flags, tuple[bool, Key, Node, list[int]]] = {}

    def __call__(self, flags: Flags) -> tuple[bool, Key, Node, list[int]]:
        seen = self.seen
        if flags not in seen:
            node = self.tree.leaf(flags)
            ok, pushed_out = self.check(node.y)
            seen[flags] = (ok, self.tree.key(flags, node.y), node, pushed_out)
        return seen[flags]

    def best_of(self, candidates) -> Flags | None:
        best, best_key = None, None
        for flags in candidates:
            ok, key, _, _ = self(flags)
            if ok and better(key, best_key, self.rule):
                best, best_key = flags, key
        return best


def search_fast(tree: ActivationTree) -> SearchResult:
    """The eligible subsets (or greedy over them), then a bounded grow/prune over all tasks.

    Args:
        tree: the step's activation tree.

    Returns:
        (flags, node, branches evaluated, admissible).
    """
    active = tree.active
    visit = _Visits(tree)
    j = len(active)
    if tree.admissibility in BARRIER_RULES:
        return _search_by_count(tree, visit)
    eligible = [k for k, a in enumerate(active) if SetBasedTask.pushes_inside(a.side, a.rate)]
    if len(eligible) <= FAST_ENUMERATION_LIMIT:
        candidates = []
        for choice in itertools.product((False, True), repeat=len(eligible)):
            flags = [False] * j
            for k, on in zip(eligible, choice):
                flags[k] = on
            candidates.append(tuple(flags))
        found = visit.best_of(candidates)
    else:  # greedy from both ends: grow from none on; prune from all eligible on (or,
        # if that is not admissible, from its best admissible neighbour with one task off)
        all_eligible = tuple(k in eligible for k in range(j))
        starts = [[False] * j]
        if visit(all_eligible)[0]:
            starts.append(list(all_eligible))
        else:
            neighbour = visit.best_of(
                [tuple(False if i == k else f for i, f in enumerate(all_eligible)) for k in eligible]
            )
            if neighbour is not None:
                starts.append(list(neighbour))
        found = visit.best_of(
            [f for f in (_grow_and_prune(visit, start, eligible) for start in starts) if f is not None]
        )
    if found is None:
        found = _grow_and_prune(visit, [False] * j, list(range(j)))
    if found is None:
        everything = (True,) * j
        return everything, tree.leaf(everything), len(visit.seen) + (everything not in visit.seen), False
    return found, visit.seen[found][2], len(visit.seen), True


def _search_by_count(tree: ActivationTree, visit: _Visits) -> SearchResult:
    """The barrier rules' fast search: branches by number of tasks kept on (0, 1, ...), all of
    them, stopping at the first count with an admissible branch (fewer kept on always wins);
    when the next count would take the visits past 2^(FAST_ENUMERATION_LIMIT + 2), greedy
    grow/prune from none instead."""
    j = len(tree.active)
    found: Flags | None = None
    budget = 2 ** (FAST_ENUMERATION_LIMIT + 2)
    for count in range(j + 1):
        if len(visit.seen) + math.comb(j, count) > budget:
            found = _grow_and_prune(visit, [False] * j, list(range(j)))
            break
        candidates = []
        for on in itertools.combinations(range(j), count):
            flags = [False] * j
            for k in on:
                flags[k] = True
            candidates.append(tuple(flags))
        found = visit.best_of(candidates)
        if found is not None:
            break
    if found is None:
        everything = (True,) * j
        return everything, tree.leaf(everything), len(visit.seen) + (everything not in visit.seen), False
    return found, visit.seen[found][2], len(visit.seen), True


def _grow_and_prune(visit: _Visits, start: list[bool], allowed: list[int]) -> Flags | None:
    """From ``start``, turn on the allowed tasks the solution pushes out until admissible;
    then let tasks go one at a time while the branch stays admissible and gains norm."""
    flags = list(start)
    j = len(flags)
    allowed_set = set(allowed)
    while True:
        ok, key, _, pushed_out = visit(tuple(flags))
        if ok:
            break
        grow = [k for k in pushed_out if k in allowed_set and not flags[k]]
        if not grow:
            return None
        for k in grow:
            flags[k] = True
    current = key
    while True:
        best: tuple[Key, Flags] | None = None
        for k in [k for k in range(j) if flags[k]]:
            trial = tuple(False if i == k else f for i, f in enumerate(flags))
            t_ok, key, _, _ = visit(trial)
            rule = visit.rule
            if t_ok and better(key, current, rule) and (best is None or better(key, best[0], rule)):
                best = (key, trial)
        if best is None:
            return tuple(flags)
        current, flags = best[0], list(best[1])


SEARCHES: dict[str, Callable[[ActivationTree], SearchResult]] = {
    "fast": search_fast,
    "exhaustive": search_exhaustive,
}

__all__ = [
    "ADMISSIBILITY",
    "BARRIER_RULES",
    "FAST_ENUMERATION_LIMIT",
    "NORM_TIE_TOLERANCE",
    "RATE_TOLERANCE",
    "RESIDUAL_TIE_TOLERANCE",
    "SEARCHES",
    "ActivationTree",
    "admissibility_check",
    "better",
    "outward_allowance",
    "search_exhaustive",
    "search_fast",
]
