"""Motion-planning experiments (thesis ch. 5)."""
