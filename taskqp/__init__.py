"""taskqp: how a UVMS does what its tasks ask — solvers, hierarchy, control loop, planner, CLI."""

from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.hierarchy.toml_io import load_hierarchy
from taskqp.solvers.report import SolverReport
from taskqp.simulation import SimulationLog, simulate
from taskqp.solvers.stpik.solver import STPIK
from taskqp.solvers.hqp.cascade import HQP

__version__ = "0.1.0"

__all__ = ["Hierarchy", "STPIK", "SolverError", "SimulationLog", "SolverReport", "TaskqpError", "load_hierarchy", "simulate", "__version__", "HQP"]
