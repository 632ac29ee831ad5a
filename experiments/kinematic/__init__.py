"""Kinematic-control experiments (thesis ch. 4): DexROV, DLS, solver comparisons."""
