"""Deprecated: moved to ``taskqp.tools.plots``; this alias goes in the next release."""

import warnings

from taskqp.tools.plots import *  # noqa: F403

warnings.warn("taskqp.plots moved to taskqp.tools.plots", DeprecationWarning, stacklevel=2)
