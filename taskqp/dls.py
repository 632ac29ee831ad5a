"""Deprecated: moved to ``taskqp.solvers.damping.strategies``; this alias goes in the next release."""

import warnings

from taskqp.solvers.damping.strategies import *  # noqa: F403

warnings.warn("taskqp.dls moved to taskqp.solvers.damping.strategies", DeprecationWarning, stacklevel=2)
