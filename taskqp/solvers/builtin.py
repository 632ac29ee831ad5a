"""The solvers taskqp registers under the entry-point group ``taskqp.solvers`` (pyproject.toml).

Each factory has the signature :data:`taskqp.solvers.base.SolverFactory`:
``factory(hierarchy, *, dt, **options) -> Solver``; ``dt`` [s] is the control period (STPIK's
one-step safety check, HQP's next-step constraints) and ``options`` go to the solver's constructor.
"""

from __future__ import annotations

from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.base import DEFAULT_DT
from taskqp.solvers.hqp.cascade import HQP
from taskqp.solvers.stpik.solver import STPIK, THESIS_OPTIONS


def stpik_fast(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> STPIK:
    """STPIK with the fast activation-tree search. Args: see :func:`taskqp.make_solver`. Returns: the solver."""
    return STPIK(hierarchy, search="fast", dt=dt, **options)


def stpik_exhaustive(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> STPIK:
    """STPIK visiting all 2^j leaves. Args: see :func:`taskqp.make_solver`. Returns: the solver."""
    return STPIK(hierarchy, search="exhaustive", dt=dt, **options)


def stpik_barrier(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> STPIK:
    """STPIK, fast search, the "barrier" admissibility (the default's, preferring the highest
    norm among the fewest kept on, not the residuals). Args: see :func:`taskqp.make_solver`.
    Returns: the solver."""
    return STPIK(hierarchy, search="fast", admissibility="barrier", dt=dt, **options)


def stpik_sns(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> STPIK:
    """STPIK, fast search, saturation in the null space. Args: see :func:`taskqp.make_solver`.
    Returns: the solver."""
    return STPIK(hierarchy, search="fast", saturation="null-space", dt=dt, **options)


def stpik_singular_floor(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> STPIK:
    """STPIK, fast search, ``damping="singular-floor"`` (settles at unreachable targets where the
    default's reference chatters, docs/stpik.md). Args: see :func:`taskqp.make_solver`.
    Returns: the solver."""
    return STPIK(hierarchy, **{"search": "fast", "damping": "singular-floor", "dt": dt, **options})


def stpik_thesis(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> STPIK:
    """The thesis' STPIK (``THESIS_OPTIONS``: Eq. 4.2/4.3 admissibility, uniform scaling, vehicle
    unbounded, no one-step check), fast search. Args: see :func:`taskqp.make_solver`. Returns: the solver."""
    return STPIK(hierarchy, **{"search": "fast", **THESIS_OPTIONS, **options})


def _hqp(backend: str):
    def factory(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options) -> HQP:
        return HQP(hierarchy, backend, dt=dt, **options)

    factory.__name__ = f"hqp_{backend.replace('-', '_')}"
    factory.__doc__ = f"HQP on the {backend!r} backend (dt [s]: next-step constraints)."
    return factory


hqp_proxqp = _hqp("proxqp")
hqp_osqp = _hqp("osqp")
hqp_clarabel = _hqp("clarabel")
hqp_daqp = _hqp("daqp")
hqp_daqp_hierarchical = _hqp("daqp-hierarchical")


def mink(hierarchy: Hierarchy, *, dt: float = DEFAULT_DT, **options):
    """mink's weighted QP (taskqp.solvers.mink.adapter.MinkIK). Args: see :func:`taskqp.make_solver`.
    Returns: the solver."""
    from taskqp.solvers.mink.adapter import MinkIK

    return MinkIK(hierarchy, dt=dt, **options)


__all__ = [
    "hqp_clarabel",
    "hqp_daqp",
    "hqp_daqp_hierarchical",
    "hqp_osqp",
    "hqp_proxqp",
    "mink",
    "stpik_exhaustive",
    "stpik_fast",
    "stpik_singular_floor",
    "stpik_sns",
    "stpik_thesis",
]
