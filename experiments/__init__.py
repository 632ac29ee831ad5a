"""Reproductions of the thesis' experiments, solver comparisons and benchmarks.

Each module exposes an ``EXPERIMENT`` (taskqp.tools.registry.Experiment) or ``BENCHMARK``, registered
in pyproject.toml; ``taskqp run NAME`` / ``taskqp bench NAME`` find them by entry point.
"""
