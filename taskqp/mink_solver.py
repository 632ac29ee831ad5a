"""Deprecated: moved to ``taskqp.solvers.mink.adapter``; this alias goes in the next release."""

import warnings

from taskqp.solvers.mink.adapter import *  # noqa: F403

warnings.warn("taskqp.mink_solver moved to taskqp.solvers.mink.adapter", DeprecationWarning, stacklevel=2)
