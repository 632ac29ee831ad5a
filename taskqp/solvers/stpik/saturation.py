"""Velocity limits on STPIK's solution (thesis §4.1: the solution scaled to the limits).

``"scale"`` (the thesis): the whole solution scaled by one factor, direction kept.
``"null-space"`` (after Flacco, De Luca, Khatib 2012, simplified; a deviation from the thesis,
available by name): the component furthest over its limit is held at the limit and the chosen
branch re-solved with the others, repeatedly; kept only if it still moves every active
set-based task away from its bound (Algorithm 1), then scaled if still needed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik.levels import Block, LevelRecursion, Node, stack_level
from taskqp.solvers.stpik.tree import admissibility_check

SATURATIONS = ("scale", "null-space")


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


def saturate_in_null_space(
    recursion: LevelRecursion,
    equality: Sequence[Block],
    active: Sequence[ActiveRow],
    flags,
    zeta: np.ndarray,
    inverse_limits: np.ndarray,
    w_inv_sqrt: np.ndarray | None,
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

    Returns:
        (zeta, components held at their limits); (the input zeta, ()) when the re-solved
        branch is not admissible or not finite (the caller then scales uniformly).
    """
    held: dict[int, float] = {}
    limits_y = recursion.limits_y
    check = admissibility_check(active)
    blocks = _branch_blocks(equality, active, flags)
    best = zeta
    for _ in range(recursion.nv):
        ratios = np.abs(zeta) * inverse_limits
        j = int(np.argmax(ratios))
        if ratios[j] <= 1.0 + 1e-12:
            break
        held[j] = float(np.sign(zeta[j]) * limits_y[j])
        node = branch_with_held(recursion, blocks, held)
        zeta = node.y * w_inv_sqrt if w_inv_sqrt is not None else node.y
        if not math.isfinite(zeta.sum()) or not check(node.y)[0]:
            return best, ()
    return zeta, tuple(sorted(held))


__all__ = ["SATURATIONS", "branch_with_held", "over_limits", "saturate_in_null_space", "uniform_scale"]
