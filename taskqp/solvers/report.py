"""What a solver returns: the reference velocity zeta_d and what it decided on the way."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class SolverReport:
    """One solver step.

    ``zeta``: reference velocity (robot.nv,) [nu1, nu2, qdot]. ``active``: set-based tasks past
    an activation threshold, as (name, side). ``branch``: the active set-based tasks the chosen
    solution keeps in the hierarchy (the others it lets go, Eq. 4.2/4.3). ``admissible``: False
    when no branch was admissible and the all-active one was used. ``task_errors``: norm of each
    equality task's error and each set-based task's depth past its safety threshold.
    ``damping``: lambda per processed level of the chosen branch. ``scale``: factor (<= 1)
    applied to respect velocity limits.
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
    extra: dict = field(default_factory=dict)

    @property
    def saturated(self) -> bool:
        """True when the solution was scaled down to respect velocity limits."""
        return self.scale < 1.0
