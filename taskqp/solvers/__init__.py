"""Kinematic solvers: STPIK (set-based task-priority IK), HQP (hierarchical QP), mink; damping."""
