"""One STPIK step as flat arrays: the format the compiled task evaluation writes and the
compiled activation-tree search reads (docs/performance.md).

The arrays carry what :class:`taskqp.solvers.evaluation.Evaluation` gives the solver with
``set_based="activated"``, in the weighted coordinates y = W^(1/2) zeta (Eq. 2.41): every
level's equality rows stacked in level order, and the set-based tasks past an activation
threshold (Eq. 4.1) in level order. :func:`pack` builds it from an evaluation (the reference
path); :func:`unpack` turns it back into the objects the Python search reads, so either side
can be checked against the other.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from taskqp.solvers.evaluation import ActiveRow
from taskqp.solvers.stpik.levels import Block
from tasks import Side

#: ``sides`` entries: the bound crossed (+1 upper, -1 lower).
UPPER, LOWER = 1, -1
#: The sides' names as reports give them (``Evaluation.active``).
SIDE_NAMES = {UPPER: "upper", LOWER: "lower"}


@dataclass(slots=True)
class PackedStep:
    """One step's rows, weighted coordinates.

    ``A`` (M, nv), ``r`` (M,) [task units/s]: the equality rows and CLIK reference rates
    (Eq. 2.43) of every enabled level, stacked in level order; level i owns rows
    ``eq_start[i]:eq_start[i + 1]`` (``eq_start`` (L + 1,) int64; an empty range: no equality
    task there). ``rows`` (a, nv), ``rates`` (a,) [task units/s], ``levels`` (a,) int64,
    ``sides`` (a,) int64 (UPPER/LOWER): the active set-based tasks' Jacobian rows, activated
    rates K (sigma_s - sigma) (Eq. 4.1), levels and crossed sides, in level order.
    """

    A: np.ndarray
    r: np.ndarray
    eq_start: np.ndarray
    rows: np.ndarray
    rates: np.ndarray
    levels: np.ndarray
    sides: np.ndarray

    @property
    def n_levels(self) -> int:
        return int(self.eq_start.shape[0]) - 1

    @property
    def n_active(self) -> int:
        return int(self.rows.shape[0])


def pack(equality: Sequence[Block], active: Sequence[ActiveRow], nv: int) -> PackedStep:
    """The packed form of per-level equality blocks and active rows.

    Args:
        equality: per enabled level, its (A_i (m_i, nv), r_i (m_i,)) or None.
        active: the active set-based rows, in level order.
        nv: the robot's velocity dimension.

    Returns:
        The :class:`PackedStep`.
    """
    sizes = [0 if block is None else block[0].shape[0] for block in equality]
    eq_start = np.zeros(len(equality) + 1, dtype=np.int64)
    eq_start[1:] = np.cumsum(sizes)
    present = [block for block in equality if block is not None]
    A = np.vstack([block[0] for block in present]) if present else np.zeros((0, nv))
    r = np.concatenate([block[1] for block in present]) if present else np.zeros(0)
    return PackedStep(
        A=np.ascontiguousarray(A, dtype=float),
        r=np.ascontiguousarray(r, dtype=float),
        eq_start=eq_start,
        rows=np.array([a.row for a in active], dtype=float).reshape(len(active), nv),
        rates=np.array([a.rate for a in active], dtype=float),
        levels=np.array([a.level for a in active], dtype=np.int64),
        sides=np.array([UPPER if a.side is Side.UPPER else LOWER for a in active], dtype=np.int64),
    )


def unpack(step: PackedStep, names: Sequence[str] | None = None) -> tuple[list[Block], list[ActiveRow]]:
    """The per-level blocks and active rows of a packed step (the inverse of :func:`pack`).

    Args:
        step: the packed step.
        names: the active tasks' names (default ``active0``, ``active1``, ...).

    Returns:
        (equality blocks per level, active rows).
    """
    equality: list[Block] = []
    for i in range(step.n_levels):
        lo, hi = int(step.eq_start[i]), int(step.eq_start[i + 1])
        equality.append(None if hi == lo else (step.A[lo:hi], step.r[lo:hi]))
    labels = list(names) if names is not None else [f"active{k}" for k in range(step.n_active)]
    active = [
        ActiveRow(
            int(step.levels[k]),
            labels[k],
            step.rows[k],
            float(step.rates[k]),
            Side.UPPER if step.sides[k] == UPPER else Side.LOWER,
        )
        for k in range(step.n_active)
    ]
    return equality, active


__all__ = ["LOWER", "SIDE_NAMES", "UPPER", "PackedStep", "pack", "unpack"]
