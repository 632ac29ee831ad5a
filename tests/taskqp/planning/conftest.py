"""Fixtures of the planner tests: the Jaco2 scenes of experiments/planner_scenes.py."""

import pytest

from experiments.planning.planner_scenes import jaco2


@pytest.fixture(scope="session")
def arm():
    """The fixed-base Jaco2 of Table 5.1 (the planner's robot)."""
    return jaco2()
