"""Deprecated: moved to ``taskqp.solvers.damping.base``; this alias goes in the next release."""

import warnings

from taskqp.solvers.damping.base import *  # noqa: F403

warnings.warn("taskqp.damping moved to taskqp.solvers.damping.base", DeprecationWarning, stacklevel=2)
