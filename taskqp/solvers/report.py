"""What a solver returns: the reference velocity zeta_d and what it decided on the way.

:class:`SolverReport` holds the fields every solver fills; :class:`STPIKReport` and
:class:`HQPReport` add their own typed fields.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class SolverReport:
    """One solver step.

    ``zeta``: reference velocity (robot.nv,) [nu1, nu2, qdot] [m/s, rad/s]. ``active``: set-based
    tasks past an activation threshold, as (name, side). ``branch``: the active set-based tasks
    the chosen solution keeps in the hierarchy (the others it lets go, Eq. 4.2/4.3).
    ``admissible``: False when no branch was admissible and the all-active one was used.
    ``task_errors``: norm of each equality task's error and each set-based task's depth past its
    safety threshold. ``damping``: lambda per processed level of the chosen branch. ``scale``:
    factor (<= 1) applied to respect velocity limits. ``time_s``: the solve's wall time [s].
    ``safety_factor``: the factor (<= 1) the one-step safety check (taskqp.solvers.safety)
    shrank zeta by, ``safety_deepened`` the set-based tasks the unshrunk step would have taken
    deeper past their safety thresholds.
    """

    zeta: np.ndarray
    solver: str
    active: tuple[tuple[str, str], ...] = ()
    branch: tuple[str, ...] = ()
    branches_evaluated: int = 1
    admissible: bool = True
    task_errors: dict[str, float] = field(default_factory=dict)
    damping: tuple[float, ...] = ()
    scale: float = 1.0
    time_s: float = 0.0
    safety_factor: float = 1.0
    safety_deepened: tuple[str, ...] = ()

    @property
    def saturated(self) -> bool:
        """True when the solution was scaled down to respect velocity limits."""
        return self.scale < 1.0

    @classmethod
    def trusted(cls, fields: dict):
        """A report from every one of its fields, without the frozen dataclass' per-field
        ``object.__setattr__`` (the solvers' hot path; ~4x cheaper than the constructor).

        Args:
            fields: a value for each field of the class (all of them, nothing else).

        Returns:
            The report, equal to ``cls(**fields)``.
        """
        report = object.__new__(cls)
        report.__dict__.update(fields)
        return report


@dataclass(frozen=True)
class STPIKReport(SolverReport):
    """An STPIK step; ``held_at_limit``: the components of zeta held at their velocity limits by
    ``saturation="null-space"`` (indices into zeta; empty otherwise); ``at_limit``: the
    components at their velocity limits in the returned zeta (held, or setting the scale)."""

    held_at_limit: tuple[int, ...] = ()
    at_limit: tuple[int, ...] = ()


@dataclass(frozen=True)
class HQPReport(SolverReport):
    """An HQP step; ``slacks``: each set-based task's slack v [task units/s]; ``qps``: QPs solved;
    ``iterations`` and ``status``: the backend's, per solved QP; ``fallbacks``: the levels
    re-solved cold or on the fallback backend this step (empty when none was needed)."""

    slacks: dict[str, float] = field(default_factory=dict)
    qps: int = 0
    iterations: tuple[int, ...] = ()
    status: tuple[str, ...] = ()
    fallbacks: tuple[str, ...] = ()


__all__ = ["HQPReport", "STPIKReport", "SolverReport"]
