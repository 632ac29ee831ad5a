"""taskqp: how a UVMS does what its tasks ask — solvers, hierarchy, control loop, planner, CLI."""

from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.hierarchy.toml_io import load_hierarchy
from taskqp.simulation import SimulationLog, simulate
from taskqp.solvers.hqp.cascade import HQP
from taskqp.solvers.report import SolverReport
from taskqp.solvers.stpik.solver import STPIK

__version__ = "0.1.0"

__all__ = [
    "HQP",
    "STPIK",
    "Hierarchy",
    "SimulationLog",
    "SolverError",
    "SolverReport",
    "TaskqpError",
    "__version__",
    "load_hierarchy",
    "simulate",
]
