"""taskqp: how a UVMS does what its tasks ask — solvers, hierarchy, control loop, planner, CLI."""

from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.hierarchy.toml_io import load_hierarchy
from taskqp.simulation import SimulationLog, simulate
from taskqp.solvers.base import DEFAULT_DT, Solver, make_solver, solver_names
from taskqp.solvers.hqp.cascade import HQP
from taskqp.solvers.report import HQPReport, SolverReport, STPIKReport
from taskqp.solvers.stpik.solver import STPIK

__version__ = "0.1.0"

__all__ = [
    "DEFAULT_DT",
    "HQP",
    "STPIK",
    "HQPReport",
    "Hierarchy",
    "STPIKReport",
    "SimulationLog",
    "Solver",
    "SolverError",
    "SolverReport",
    "TaskqpError",
    "__version__",
    "load_hierarchy",
    "make_solver",
    "simulate",
    "solver_names",
]
