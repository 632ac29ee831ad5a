"""Set-based task-priority inverse kinematics (thesis §2.4.5, §4.1)."""

from taskqp.solvers.stpik.solver import STPIK

__all__ = ["STPIK"]
