"""Velocity limits on STPIK's solution (thesis §4.1: the solution scaled to the limits).

``"scale"`` (the thesis): the whole solution scaled by one factor, direction kept.
``"null-space"`` (default; after Flacco, De Luca, Khatib 2012, simplified; a deviation from the
thesis): the component furthest over its limit is held at the limit and the chosen branch
re-solved with the others, repeatedly. A re-solved solution is accepted when it pushes no active
set-based task further out than the unsaturated branch did, beyond what the admissibility rule
allows anyway (:func:`no_further_out`): s_k J_k y_sat <= max(s_k J_k y, a_k) + tolerance, with a_k
the rule's allowance (0 for the thesis' rule, max(s_k K_k (sigma_s - sigma), 0) for the barrier
rule). Requiring admissibility instead (the first version of this option) discards the result
whenever the branch itself is inadmissible, which is always the case in the band lock. The last
accepted solution is kept; uniform scaling is the last resort for what is still over a limit
(scaling an accepted solution keeps it accepted: its outward rates shrink towards 0 <= a_k).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik.levels import Block, LevelRecursion, Node, stack_level
from taskqp.solvers.stpik.tree import BARRIER_RULES, RATE_FLOOR, RATE_TOLERANCE, outward_allowance
from tasks import Side

SATURATIONS = ("null-space", "scale")


def uniform_scale(zeta: np.ndarray, inverse_limits: np.ndarray) -> tuple[np.ndarray, float]:
    """Scale zeta so that |zeta_i| <= b_i, direction kept.

    Args:
        zeta: the solution (nv,) [m/s, rad/s].
        inverse_limits: 1/b (nv,) (0 where unbounded) [s/m, s/rad].

    Returns:
        (scaled zeta, factor <= 1).
    """
    ratio = float((np.abs(zeta) * inverse_limits).max())
    scale = 1.0 if ratio <= 1.0 else 1.0 / ratio
    if scale < 1.0:
        zeta = zeta * scale
    return zeta, scale


def over_limits(zeta: np.ndarray, inverse_limits: np.ndarray) -> bool:
    """Whether some |zeta_i| exceeds b_i.

    Args:
        zeta: the solution (nv,).
        inverse_limits: 1/b (nv,).

    Returns:
        True when a limit is exceeded.
    """
    return float((np.abs(zeta) * inverse_limits).max()) > 1.0


def _branch_blocks(equality: Sequence[Block], active: Sequence[ActiveRow], flags) -> list[Block]:
    on = [a for a, f in zip(active, flags) if f]
    return [stack_level(equality[i], [a for a in on if a.level == i]) for i in range(len(equality))]


def branch_with_held(recursion: LevelRecursion, blocks: Sequence[Block], held: dict[int, float]) -> Node:
    """The branch solved below a first level holding components at their limits (y_j = value_j:
    identity rows, solved exactly, N = I with those axes removed).

    Args:
        recursion: the level recursion.
        blocks: the branch's (rows, rates) per level.
        held: {component: value in y coordinates}.

    Returns:
        The node after the last level.
    """
    y = np.zeros(recursion.nv)
    keep = np.ones(recursion.nv)
    for j, value in held.items():
        y[j], keep[j] = value, 0.0
    return recursion.solve(blocks, start=recursion.root(y, np.diag(keep)))


def no_further_out(active: Sequence[ActiveRow], reference: np.ndarray, admissibility: str):
    """The acceptance rule of the null-space saturation (module doc).

    Args:
        active: the active set-based rows (weighted coordinates).
        reference: the unsaturated branch's solution y (nv,).
        admissibility: "barrier", "barrier-residual" or "thesis" (the allowance a_k).

    Returns:
        ``accept(y) -> bool``: True when no active task's outward rate exceeds
        max(its outward rate under ``reference``, a_k) + tolerance.
    """
    if not active:
        return lambda y: True
    rows = np.array([a.row for a in active])
    outward = np.array([1.0 if a.side is Side.UPPER else -1.0 for a in active])
    allowance = outward_allowance(active) if admissibility in BARRIER_RULES else np.zeros(len(active))
    bound = np.maximum(outward * (rows @ reference), allowance)
    row_norms = np.sqrt((rows * rows).sum(axis=1))

    def accept(y: np.ndarray) -> bool:
        margin = RATE_TOLERANCE * (row_norms * float(np.sqrt(y @ y)) + np.abs(bound)) + RATE_FLOOR
        return bool(np.all(outward * (rows @ y) <= bound + margin))

    return accept


def saturate_in_null_space(
    recursion: LevelRecursion,
    equality: Sequence[Block],
    active: Sequence[ActiveRow],
    flags,
    zeta: np.ndarray,
    inverse_limits: np.ndarray,
    w_inv_sqrt: np.ndarray | None,
    admissibility: str = "barrier",
) -> tuple[np.ndarray, tuple[int, ...]]:
    """Hold the worst component at its limit and re-solve the chosen branch, repeatedly.

    Args:
        recursion: the level recursion (its ``limits_y`` are the limits in y coordinates).
        equality: per level, the equality (rows, rates) or None.
        active: the active set-based rows.
        flags: the chosen branch (on/off per active task).
        zeta: its solution (nv,) [m/s, rad/s].
        inverse_limits: 1/b (nv,).
        w_inv_sqrt: W^(-1/2) diagonal (nv,), or None when unweighted.
        admissibility: the rule whose allowance :func:`no_further_out` uses.

    Returns:
        (zeta, components held at their limits): the last re-solved solution that
        :func:`no_further_out` accepts and is finite ((the input zeta, ()) if none is); the
        caller scales what is still over a limit.
    """
    held: dict[int, float] = {}
    limits_y = recursion.limits_y
    reference = zeta / w_inv_sqrt if w_inv_sqrt is not None else zeta
    accept = no_further_out(active, reference, admissibility)
    blocks = _branch_blocks(equality, active, flags)
    best: np.ndarray = zeta
    best_held: tuple[int, ...] = ()
    for _ in range(recursion.nv):
        ratios = np.abs(zeta) * inverse_limits
        j = int(np.argmax(ratios))
        if ratios[j] <= 1.0 + 1e-12:
            break
        held[j] = float(np.sign(zeta[j]) * limits_y[j])
        node = branch_with_held(recursion, blocks, held)
        zeta = node.y * w_inv_sqrt if w_inv_sqrt is not None else node.y
        if not math.isfinite(zeta.sum()) or not accept(node.y):
            break
        best, best_held = zeta, tuple(sorted(held))
    return best, best_held


__all__ = [
    "SATURATIONS",
    "branch_with_held",
    "no_further_out",
    "over_limits",
    "saturate_in_null_space",
    "uniform_scale",
]
