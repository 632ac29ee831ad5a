"""Hierarchical quadratic programming (thesis §2.4.6): the cascade, its backends, DAQP's native hierarchy."""

from taskqp.solvers.hqp.cascade import HQP

__all__ = ["HQP"]
