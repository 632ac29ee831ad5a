"""Deprecated: moved to ``taskqp.tools.campaign``; this alias goes in the next release."""

import warnings

from taskqp.tools.campaign import *  # noqa: F403

warnings.warn("taskqp.campaign moved to taskqp.tools.campaign", DeprecationWarning, stacklevel=2)
