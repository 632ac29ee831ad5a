"""Dynamic-control experiments (thesis ch. 3): adaptive control, thrusters, ROBUST."""
