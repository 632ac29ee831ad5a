"""Damped least squares at one level: the strategy interface and the §4.2 strategies."""
