"""What a solver is: the :class:`Solver` protocol, the control period it defaults to, velocity
bounds, and the registry behind :func:`make_solver` (entry-point group ``taskqp.solvers``).

Every consumer (:func:`taskqp.simulate`, the planner's IK-check, the campaigns) relies on
``solver.robot``, ``solver.hierarchy`` and ``solver.solve(state, t) -> SolverReport``, nothing
else. A package registers a solver by declaring, in its ``pyproject.toml``::

    [project.entry-points."taskqp.solvers"]
    my-solver = "my_package.module:make_my_solver"

where ``make_my_solver(hierarchy, *, dt, **options)`` returns an object satisfying
:class:`Solver` (``dt`` is the control period [s]; a solver that needs none ignores it).
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from taskqp.errors import TaskqpError

if TYPE_CHECKING:
    from robots import UVMS
    from taskqp.hierarchy.levels import Hierarchy
    from taskqp.solvers.report import SolverReport

#: Sampling time of the kinematic loop [s] (100 Hz, as in the thesis).
DEFAULT_DT = 0.01
#: The entry-point group solvers are registered in.
ENTRY_POINT_GROUP = "taskqp.solvers"


@runtime_checkable
class Solver(Protocol):
    """What the control loop, the IK-check and the campaigns may rely on."""

    @property
    def robot(self) -> UVMS:
        """The robot the hierarchy's tasks are defined on."""
        ...

    @property
    def hierarchy(self) -> Hierarchy:
        """The task hierarchy solved (enabling/disabling its tasks takes effect next step)."""
        ...

    def solve(self, state, t: float = 0.0) -> SolverReport:
        """One control step.

        Args:
            state: the robot state (robots.State).
            t: time [s] on the references' clock.

        Returns:
            The :class:`~taskqp.solvers.report.SolverReport`; ``report.zeta`` (robot.nv,) is the
            reference velocity [m/s, rad/s].
        """
        ...


#: ``factory(hierarchy, *, dt, **options) -> Solver``.
SolverFactory = Callable[..., Solver]


def velocity_bounds(robot: UVMS, velocity_limits=None) -> np.ndarray:
    """The bounds b on |zeta| shared by every solver.

    Args:
        robot: the robot (its arm gives the default joint limits).
        velocity_limits: None (default: the vehicle's own limits,
            robots.vehicle.parameters.default_velocity_limits, and the arm's joint limits),
            "arm" (the thesis: vehicle unbounded, joints from the arm), a scalar or an (nv,)
            array [m/s, rad/s]; np.inf disables a bound.

    Returns:
        b, shape (nv,), > 0 (inf where unbounded).
    """
    nv = robot.nv
    if velocity_limits is None or (isinstance(velocity_limits, str) and velocity_limits == "arm"):
        limits = np.full(nv, np.inf)
        limits[robot.arm_slice] = robot.arm.velocity_limits
        if velocity_limits is None and robot.floating:
            from robots.vehicle.parameters import default_velocity_limits

            limits[:6] = default_velocity_limits(robot.vehicle)
        return limits
    if isinstance(velocity_limits, str):
        raise TaskqpError(
            f"velocity_limits must be None, 'arm', a scalar or an array, got {velocity_limits!r}"
        )
    try:
        limits = np.broadcast_to(np.asarray(velocity_limits, dtype=float), (nv,)).copy()
    except ValueError as err:
        raise TaskqpError(
            f"velocity_limits must be a scalar or shape ({nv},), got {velocity_limits!r}"
        ) from err
    if np.any(np.isnan(limits)) or np.any(limits <= 0):
        raise TaskqpError(f"velocity_limits must be > 0 (inf allowed), got {velocity_limits!r}")
    return limits


def solver_names() -> tuple[str, ...]:
    """Returns: the names :func:`make_solver` accepts."""
    return tuple(ep.name for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda ep: ep.name))


def make_solver(name: str, hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> Solver:
    """A registered solver by name.

    Args:
        name: e.g. "stpik-fast", "stpik-exhaustive", "stpik-sns", "hqp-proxqp", "mink" (see
            :func:`solver_names`).
        hierarchy: the task hierarchy to solve.
        dt: the control period [s] (HQP's next-step constraints, mink's gains; STPIK ignores it).
        **options: passed to the solver's constructor (e.g. ``damping``, ``weights``).

    Returns:
        The solver.

    Raises:
        TaskqpError: unknown name (the message lists the valid ones).
    """
    factory = _FACTORIES.get(name)
    if factory is None:
        matches = entry_points(group=ENTRY_POINT_GROUP, name=name)
        if not matches:
            raise TaskqpError(f"unknown solver {name!r}; valid solvers: {', '.join(solver_names())}")
        factory = _FACTORIES[name] = next(iter(matches)).load()
    return factory(hierarchy, dt=dt, **options)


#: Factories loaded so far, by name (an entry point is looked up and imported once).
_FACTORIES: dict[str, SolverFactory] = {}


__all__ = [
    "DEFAULT_DT",
    "ENTRY_POINT_GROUP",
    "Solver",
    "SolverFactory",
    "make_solver",
    "solver_names",
    "velocity_bounds",
]
