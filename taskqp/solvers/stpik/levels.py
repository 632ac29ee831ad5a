"""The multi-task-priority recursion of STPIK, one level at a time (thesis Eq. 2.48-2.50), each
level's pseudo-inverse damped by its DLS strategy (Eq. 2.44, §4.1.1).

In the weighted coordinates y = W^(1/2) zeta (Eq. 2.41), level i with rows J_i and reference
rates r_i updates the solution and the null-space projector of the levels above:

    y_i = y_{i-1} + (J_i N_{i-1})^{+lambda} (r_i - J_i y_{i-1}),    N_i = N_{i-1} - V_r V_r^T

(V_r the right singular vectors of J_i N_{i-1} with nonzero singular values).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import lapack

from taskqp.errors import SolverError, TaskqpError
from taskqp.solvers.damping.base import RANK_TOLERANCE, DampingInput, DampingStrategy
from taskqp.solvers.stpik import kernels

_ONE = np.ones((1, 1))
_ONE.setflags(write=False)

#: A level's rows and reference rates (J_i (m, nv), r_i (m,)), or None for a level with none.
Block = tuple[np.ndarray, np.ndarray] | None


@dataclass
class Node:
    """The solution after a level: y (nv,), the projector N (None = identity), lambda per level."""

    y: np.ndarray
    N: np.ndarray | None
    damping: tuple[float, ...]


def stack_level(block: Block, on: Sequence) -> Block:
    """One level's rows and rates: its equality block and the set-based rows kept on there.

    Args:
        block: the level's equality (rows, rates), or None.
        on: the activated set-based tasks kept on at this level (objects with ``row`` (nv,)
            and ``rate`` [task units/s]).

    Returns:
        (rows, rates) stacked, or None when the level has nothing.
    """
    if not on:
        return block
    if block is None and len(on) == 1:
        return on[0].row[None, :], np.array([on[0].rate])
    rows = ([block[0]] if block is not None else []) + [a.row[None, :] for a in on]
    rates = ([block[1]] if block is not None else []) + [np.array([a.rate]) for a in on]
    return np.vstack(rows), np.concatenate(rates)


class LevelRecursion:
    """Eq. (2.48) with a damping strategy per level.

    Args (constructor):
        damping: one strategy for every level, or a sequence of one per level.
        nv: the number of variables.
        max_norm: ||zeta||_max read by norm-based strategies.
        limits_y: velocity limits in y coordinates (nv,) read by the strategies.
        compiled: use the compiled kernel (:mod:`taskqp.solvers.stpik.kernels`) for the
            strategies it covers; None (default) follows :func:`kernels.enabled`. The Python
            path below is the reference and serves every other strategy.
    """

    def __init__(
        self,
        damping: DampingStrategy | Sequence[DampingStrategy],
        nv: int,
        max_norm: float,
        limits_y: np.ndarray,
        compiled: bool | None = None,
    ) -> None:
        self._damping = damping
        self._single: DampingStrategy | None = damping if isinstance(damping, DampingStrategy) else None
        self.nv = nv
        self.max_norm = max_norm
        self.limits_y = limits_y
        self._identity = np.eye(nv)
        self.compiled = kernels.enabled() if compiled is None else bool(compiled) and kernels.available()
        self._modes: dict[int, tuple[int, float, float] | None] = {}

    def _kernel_mode(self, level: int) -> tuple[int, float, float] | None:
        """The compiled kernel's damping mode for ``level``, None when Python must solve it."""
        if not self.compiled:
            return None
        mode = self._modes.get(level, False)
        if mode is False:
            mode = self._modes[level] = kernels.damping_mode(self.strategy(level))
        return mode  # type: ignore[return-value]

    def strategy(self, level: int) -> DampingStrategy:
        """The damping strategy of ``level``.

        Args:
            level: the level index.

        Returns:
            Its strategy.

        Raises:
            TaskqpError: a per-level list shorter than the hierarchy.
        """
        damping = self._damping
        if isinstance(damping, DampingStrategy):
            return damping
        if level >= len(damping):
            raise TaskqpError(f"damping gives {len(damping)} strategies but the hierarchy has level {level}")
        return damping[level]

    def root(self, y: np.ndarray | None = None, N: np.ndarray | None = None) -> Node:
        """The node above the first level: y = 0 (or ``y``), N = I (None) or ``N``.

        Args:
            y: a starting solution (nv,) or None for zero.
            N: a starting projector (nv, nv) or None for the identity.

        Returns:
            The node.
        """
        return Node(np.zeros(self.nv) if y is None else y, N, ())

    def step(
        self, level: int, rows: np.ndarray, rates: np.ndarray, parent: Node, need_projector: bool
    ) -> Node:
        """One level of Eq. (2.48).

        Args:
            level: its index (selects the damping strategy).
            rows: J_i (m, nv), in y coordinates.
            rates: r_i (m,) [task units/s].
            parent: the solution of the levels above.
            need_projector: False for the last level (N_i is not needed).

        Returns:
            The node after this level.
        """
        mode = self._kernel_mode(level)
        if mode is not None:
            has_projector = parent.N is not None
            y_k, N_k, lam, path = kernels.level_step(
                np.ascontiguousarray(rows, dtype=float),
                np.ascontiguousarray(rates, dtype=float),
                parent.y,
                parent.N if has_projector else self._identity,  # type: ignore[arg-type]
                has_projector,
                mode,
                need_projector,
            )
            if path == 0:  # no rank at this level: nothing changes
                return Node(parent.y, parent.N, parent.damping + (0.0,))
            return Node(y_k, N_k if need_projector else parent.N, parent.damping + (lam,))
        if parent.N is None:  # nothing above: N = I, y = 0
            A, residual = rows, rates
        else:
            A, residual = rows @ parent.N, rates - rows @ parent.y
        strategy = self._single if self._single is not None else self.strategy(level)
        if A.shape[0] == 1:  # one row: the SVD in closed form
            s0 = math.sqrt(A[0] @ A[0])
            if s0 <= RANK_TOLERANCE:
                return Node(parent.y, parent.N, parent.damping + (0.0,))
            U, s, Vt = _ONE, np.array([s0]), A / s0
            if type(strategy).solve is DampingStrategy.solve:  # Eq. (4.8) with one singular triplet
                inp = DampingInput(U, s, Vt, residual, self.max_norm, parent.y, self.limits_y, level)
                lam = float(strategy.damping_factor(inp))
                v = Vt[0]
                y = parent.y + v * (s0 / (s0 * s0 + lam * lam) * float(residual[0]))
                N = parent.N
                if need_projector:
                    N = (self._identity if N is None else N) - v[:, None] * v[None, :]
                return Node(y, N, parent.damping + (lam,))
        else:
            U, s, Vt, info = lapack.dgesdd(A, full_matrices=0)
            if info != 0:
                raise SolverError(f"SVD failed at level {level} (LAPACK dgesdd info={info})", level=level)
        result = strategy.solve(
            DampingInput(U, s, Vt, residual, self.max_norm, parent.y, self.limits_y, level)
        )
        y = parent.y + result.step
        N = parent.N
        if need_projector:
            rank = int(np.count_nonzero(s > RANK_TOLERANCE * max(1.0, s[0])))
            Vr = Vt[:rank]
            N = (self._identity if N is None else N) - Vr.T @ Vr
        return Node(y, N, parent.damping + (result.damping,))

    def solve(self, blocks: Sequence[Block], start: Node | None = None) -> Node:
        """The recursion over every level with rows (no activation tree).

        Args:
            blocks: per level, (rows, rates) or None.
            start: the node to start from (default: the root).

        Returns:
            The node after the last level.
        """
        levels = [i for i, block in enumerate(blocks) if block is not None]
        node = self.root() if start is None else start
        for i in levels:
            rows, rates = blocks[i]  # type: ignore[misc]
            node = self.step(i, rows, rates, node, need_projector=i != levels[-1])
        return node


__all__ = ["Block", "LevelRecursion", "Node", "stack_level"]
