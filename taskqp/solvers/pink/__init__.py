"""pink (differential IK on Pinocchio) behind STPIK's interface: :class:`PinkIK`."""

from taskqp.solvers.pink.adapter import PinkIK

__all__ = ["PinkIK"]
