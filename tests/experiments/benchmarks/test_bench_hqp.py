"""`taskqp bench hqp` and the shared bench problems."""

from experiments.benchmarks.problems import jaco2_problem, uvms_problem
from taskqp import STPIK
from taskqp.solvers.hqp.backends import BACKENDS
from taskqp.tools import cli


def test_bench_problems_activate_a_joint_limit_on_part_of_the_run():
    """(a') and (b') start with joint 4's limit active and have 7 limit tasks."""
    for problem in (jaco2_problem(steps=8), uvms_problem(steps=8)):
        solver = STPIK(problem.hierarchy)
        assert len(problem.hierarchy.enabled_levels()[0]) == 7 and len(problem.states) == 8
        assert ("joint_limit_3", "upper") in solver.solve(problem.states[0]).active


def test_bench_hqp_prints_every_backend_beside_stpik(capsys):
    """The bench prints a row per problem and solver, with STPIK's ratio 1."""
    assert cli.main(["bench", "hqp", "--repeat", "3"]) == 0
    out = capsys.readouterr().out
    for name in ["stpik"] + [f"hqp-{b}" for b in BACKENDS]:
        assert out.count(f" {name} ") == 4, name
    assert "(a) Jaco2" in out and "(b) UVMS" in out and "(b') UVMS" in out and "ratio_to_stpik" in out


def test_bench_hqp_gives_every_backend_its_raw_solve(capsys):
    """Every HQP row carries the backend's raw solve and the ratio to it; daqp-hierarchical's
    also the raw solve of the problem with every set-based row."""
    from experiments.benchmarks.hqp import run

    rows = run(3)
    hqp = [row for row in rows if row["solver"].startswith("hqp-")]
    assert len(hqp) == 4 * len(BACKENDS)
    assert all(row["raw_us"] > 0 and row["ratio_to_raw"] > 0 for row in hqp)
    native = [row for row in hqp if row["solver"] == "hqp-daqp-hierarchical"]
    assert all(row["raw_all_rows_us"] > 0 for row in native)
    assert all(row["raw_model_us"] > 0 and row["ratio_to_raw_model"] > 0 for row in native)


def test_raw_model_baseline_solves_the_same_problems_as_daqp_solve():
    """The reused-workspace baseline answers each state's prebuilt problem as daqp.solve does,
    call after call (its cold working set is restored: no warm start from the previous solve)."""
    import numpy as np

    from experiments.benchmarks.hqp import raw_daqp, raw_daqp_model
    from taskqp import HQP

    for problem in (jaco2_problem(steps=6), uvms_problem(steps=6)):
        solver = HQP(problem.hierarchy, "daqp-hierarchical")
        plain, reused = raw_daqp(problem, solver), raw_daqp_model(problem, solver)
        for _ in range(2 * len(problem.states)):
            x, _, flag, _ = plain()
            x_model, _, flag_model, _ = reused()
            assert flag == flag_model and flag > 0
            np.testing.assert_array_equal(x_model, x)
