"""daqp-hierarchical's templates and reused daqp.Model: bitwise daqp.solve's answer."""

import numpy as np

from experiments.benchmarks.problems import bench_problems
from taskqp import HQP


def test_model_reuse_gives_daqp_solve_bitwise_and_templates_are_kept_per_layout():
    """Along the bench problems' states, every other one with joint 4 moved within a step's
    reach of its safety threshold (its row kept: the layout changes and comes back), the
    solution from the template's reused daqp.Model is bitwise daqp.solve's on the same
    problem; a layout met again reuses its template."""
    layouts = set()
    for problem in bench_problems(steps=24):
        solver = HQP(problem.hierarchy, "daqp-hierarchical")
        native = solver._native
        robot = problem.robot
        joint4 = problem.hierarchy.levels[0][3]
        reach = solver.velocity_limits[robot.nv - robot.n_joints + 3] * solver.dt
        for k, state in enumerate(problem.states):
            if k % 2:
                q = state.q.copy()
                q[3] = joint4.thresholds.upper_safety - 0.5 * reach
                if robot.floating:
                    state = robot.state(position=state.position, quaternion=state.quaternion, q=q)
                else:
                    state = robot.state(q=q)
            levels = solver.evaluate(state).levels
            zeta, _, ok, _ = native.solve(levels, solver.weights, solver.velocity_limits)
            x, _, flag, _ = native.solve_problem(
                native.problem(levels, solver.weights, solver.velocity_limits)
            )
            assert ok and flag > 0
            np.testing.assert_array_equal(zeta, x[: zeta.size])
            layout = tuple((rows.m, rows.k) for rows in levels if rows.m or rows.k)
            template = native._templates[layout]
            native.solve(levels, solver.weights, solver.velocity_limits)
            assert native._templates[layout] is template and template.model is not None
            layouts.add((problem.name, layout))
    assert len({name for name, _ in layouts}) < len(layouts)  # some problem met two layouts


def test_template_model_sees_lower_bounds_written_in_place():
    """The reused daqp.Model is updated with the rows, upper bounds and working set only: it
    reads the template's own lower-bound array, which fill_packed rewrites in place. 100 random
    fills, many with a set-based lower bound binding: bitwise daqp.solve's answer on copies."""
    from taskqp.solvers.hqp.daqp_native import DAQPHierarchy, fill_packed

    rng = np.random.default_rng(5)
    nv = 6
    hierarchy = DAQPHierarchy()
    template = hierarchy.template_for(((3, 2), (0, 2), (2, 0)), np.ones(nv), np.full(nv, 0.5))
    lower_binding = 0
    for _ in range(100):
        A_eq, r_eq = rng.normal(size=(5, nv)), rng.normal(size=5)
        C = rng.normal(size=(4, nv))
        cz = C @ rng.uniform(-0.3, 0.3, size=nv)
        lo = cz - rng.uniform(0, 0.2, size=4) * (rng.random(4) < 0.7) - 100 * (rng.random(4) < 0.3)
        hi = cz + rng.uniform(0, 0.2, size=4) + 100 * (rng.random(4) < 0.5)
        t = template
        fill_packed(t.A, t.bupper, t.blower, t.equality_rows, t.set_rows, A_eq, r_eq, C, lo, hi)
        reference = hierarchy.solve_problem(tuple(a.copy() for a in t.problem))
        got = hierarchy.solve_template(t)
        assert got[2] == reference[2]
        np.testing.assert_array_equal(got[0], reference[0])
        lower_binding += bool(np.any(np.abs(C @ reference[0][:nv] - lo) < 1e-7))
    assert lower_binding >= 10  # the lower bounds mattered
