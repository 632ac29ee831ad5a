"""Damped least squares at one level of the hierarchy: the pluggable damping interface.

Every strategy works from one thin SVD A = U diag(s) V^T of the level's (projected, weighted)
Jacobian A = J_i N_{i-1}, and returns the step of the damped pseudo-inverse of Eq. (4.8),

    step = sum_i s_i / (s_i^2 + lambda^2) v_i u_i^T residual,

with the damping factor lambda it chose. The thesis' six strategies live beside these in
:mod:`taskqp.solvers.damping.strategies`; here are the interface, no damping, constant damping and the robust default.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from taskqp.errors import TaskqpError

#: Singular values below RANK_TOLERANCE * max(1, s_max) count as zero (rank decisions and
#: the null-space projector update).
RANK_TOLERANCE = 1e-10


@dataclass(frozen=True, slots=True)
class DampingInput:
    """What a strategy sees at one level.

    ``U`` (m, k), ``s`` (k,), ``Vt`` (k, nv): thin SVD of the level matrix A. ``residual``
    (m,): the level's reference rate minus what the levels above already achieve.
    ``max_norm``: the bound ||zeta||_max on the norm of the solution base + step (inf if
    none; a level's share of it is :attr:`norm_budget`). ``base`` (nv,): the solution of the
    levels above (None at the first level); ``max_abs`` (nv,): per-component bounds on
    |base + step| (inf if none). All in the solver's weighted coordinates.
    """

    U: np.ndarray
    s: np.ndarray
    Vt: np.ndarray
    residual: np.ndarray
    max_norm: float = np.inf
    base: np.ndarray | None = None
    max_abs: np.ndarray | None = None
    level: int = 0
    _gamma: np.ndarray | None = field(default=None, repr=False)

    @property
    def gamma(self) -> np.ndarray:
        """U^T residual: the residual in the output singular basis (gamma_i of Eq. 4.15)."""
        if self._gamma is None:
            gamma = self.U.T @ self.residual
            object.__setattr__(self, "_gamma", gamma)
            return gamma
        return self._gamma

    @property
    def s_min(self) -> float:
        return float(self.s[-1]) if self.s.size else 0.0

    @property
    def norm_budget(self) -> float:
        """The part of ``max_norm`` left for this level's step: sqrt(max_norm^2 - ||base||^2).

        Exact for the recursive scheme of Eq. (2.48), whose step lies in the null space of the
        levels above and is therefore orthogonal to their solution ``base``; equal to
        ``max_norm`` at the first level (no base). inf when there is no bound, 0 when the
        levels above already use it all.
        """
        return remaining_norm(self.max_norm, self.base)


def remaining_norm(max_norm: float, base: np.ndarray | None) -> float:
    """sqrt(max_norm^2 - ||base||^2), floored at 0; ``max_norm`` itself without a base or bound."""
    if not np.isfinite(max_norm) or base is None:
        return float(max_norm)
    return float(np.sqrt(max(max_norm * max_norm - float(base @ base), 0.0)))


@dataclass(frozen=True, slots=True)
class DampedStep:
    """The step of one level, the damping factor used, and iterations (for iterative methods)."""

    step: np.ndarray
    damping: float
    iterations: int = 0


def damping_factors(s: np.ndarray, damping: float) -> np.ndarray:
    """The filter s_i / (s_i^2 + lambda^2) of Eq. (4.8); for lambda = 0 the truncated 1 / s_i of
    Eq. (4.4) (0 for singular values below RANK_TOLERANCE * max(1, s_max))."""
    if damping > 0.0:
        return s / (s * s + damping * damping)
    if not s.size:
        return s.copy()
    threshold = RANK_TOLERANCE * max(1.0, float(s[0]))
    if s[-1] > threshold:  # singular values come sorted: all kept
        return 1.0 / s
    return np.divide(1.0, s, out=np.zeros_like(s), where=s > threshold)


def damped_step(inp: DampingInput, damping: float) -> np.ndarray:
    """sum_i s_i / (s_i^2 + lambda^2) v_i gamma_i (Eq. 4.8); undamped: truncated pseudo-inverse."""
    return inp.Vt.T @ (damping_factors(inp.s, damping) * inp.gamma)


class DampingStrategy(ABC):
    """Chooses lambda for one level; ``solve`` returns the damped step."""

    name: str = "damping"

    @abstractmethod
    def damping_factor(self, inp: DampingInput) -> float:
        """lambda >= 0 for this level."""

    def solve(self, inp: DampingInput) -> DampedStep:
        damping = float(self.damping_factor(inp))
        return DampedStep(damped_step(inp, damping), damping)

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in vars(self).items() if not k.startswith("_"))
        return f"{type(self).__name__}({params})"


class NoDamping(DampingStrategy):
    """The plain (rank-truncated) Moore-Penrose pseudo-inverse, Eq. (4.4)."""

    name = "none"

    def damping_factor(self, inp: DampingInput) -> float:
        return 0.0


class ConstantDamping(DampingStrategy):
    """A fixed lambda at every configuration, Eq. (2.44)."""

    name = "constant"

    def __init__(self, damping: float = 0.01) -> None:
        if not np.isfinite(damping) or damping < 0:
            raise TaskqpError(f"ConstantDamping: damping must be >= 0 and finite, got {damping!r}")
        self.damping = float(damping)

    def damping_factor(self, inp: DampingInput) -> float:
        return self.damping


class SingularRegionDamping(DampingStrategy):
    """The robust default: lambda^2 = (1 - (s_min / epsilon)^2) lambda_max^2 inside the
    singular region s_min < epsilon, 0 outside (the smooth quarter-ellipse of Eq. 4.17,
    Caccavale-Chiaverini-Siciliano, with defaults sized for arms with links of ~0.1-1 m)."""

    name = "singular-region"

    def __init__(self, epsilon: float = 0.04, lambda_max: float = 0.04) -> None:
        if not (np.isfinite(epsilon) and epsilon > 0 and np.isfinite(lambda_max) and lambda_max >= 0):
            raise TaskqpError(
                f"SingularRegionDamping: need epsilon > 0 and lambda_max >= 0, got {epsilon!r}, {lambda_max!r}"
            )
        self.epsilon = float(epsilon)
        self.lambda_max = float(lambda_max)

    def damping_factor(self, inp: DampingInput) -> float:
        s_min = inp.s_min
        if s_min >= self.epsilon:
            return 0.0
        return float(np.sqrt(1.0 - (s_min / self.epsilon) ** 2) * self.lambda_max)


def default_damping() -> DampingStrategy:
    return SingularRegionDamping()
