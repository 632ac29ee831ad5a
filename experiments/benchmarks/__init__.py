"""Timing benchmarks (``taskqp bench``): medians, ratios measured side by side."""
