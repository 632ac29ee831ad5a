"""The compiled IK-check gives the Python check's verdicts (a small random set; the bench
``taskqp bench planner`` runs the larger campaign)."""

import pytest

from experiments.benchmarks.ik_agreement import verdicts
from taskqp.solvers.stpik import kernels


@pytest.mark.skipif(not kernels.available(), reason="numba is not installed")
def test_compiled_and_python_ik_checks_agree_on_random_problems():
    outcome = verdicts(3, seed=5, ik_dt=0.02)
    assert outcome["checks"] >= 3
    assert outcome["agree"] == outcome["problems"], outcome["disagreements"]
    assert outcome["compiled_loops"] == outcome["checks"]  # every compiled check ran the compiled loop
