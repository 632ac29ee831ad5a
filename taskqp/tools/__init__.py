"""Tools around the library: command line, registry, campaign runner, progress, timing, plots."""
