"""Each level's QP is solved about the solution of the levels above (problem.shifted): the shift
changes nothing but the coordinates, and it ends proxsuite's false "primal infeasible" on the
attitude level of compare-solvers' held-out scene 7 (seed 1, reach, t = 0.04 s)."""

import numpy as np

from experiments.kinematic.solver_scenes import build_hierarchy, make_robot, make_scene
from taskqp import HQP
from taskqp.solvers.hqp.backends import make_backend
from taskqp.solvers.hqp.problem import LevelQP, kkt_residuals, shifted

#: The state compare-solvers' hqp-proxqp reached at t = 0.04 s on scene 7 of seed 1 (reach
#: protocol, default vehicle velocity limits), where proxsuite declared the attitude level
#: (12 equality rows on 13 variables) primal infeasible; clarabel, daqp, osqp solve it to 1e-16.
SCENE, SEED = 7, 1
POSITION = [0.007951712272210216, 0.014587247235697242, 5.012488741578174]
QUATERNION = [0.8256382491310219, 0.002177046544493244, 0.05820926781601286, -0.5611848386944603]
Q = [
    -0.5900588591667145,
    -1.3108414721490032,
    0.4473080262582674,
    1.3095514162143338,
    -1.7636436484340783,
    -0.26756102860760095,
    1.0580119668131278,
]


def test_shifted_qp_has_the_same_solution_and_multipliers():
    """On random feasible QPs, the shifted QP's solution plus the origin is the original's, its
    multipliers are the same, and the KKT residuals of both agree."""
    rng = np.random.default_rng(2)
    backend = make_backend("daqp")
    for _ in range(20):
        n, n_eq, n_in = 6, 2, 3
        M = rng.normal(size=(n, n))
        x_feasible = rng.uniform(-0.5, 0.5, n)
        A, C = rng.normal(size=(n_eq, n)), rng.normal(size=(n_in, n))
        qp = LevelQP(
            H=M @ M.T + 1e-3 * np.eye(n),
            g=rng.normal(size=n),
            A=A,
            b=A @ x_feasible,
            C=C,
            l=C @ x_feasible - rng.uniform(0, 1, n_in),
            u=C @ x_feasible + rng.uniform(0, 1, n_in),
            lb=-np.ones(n),
            ub=np.ones(n),
        )
        origin = rng.uniform(-1, 1, n)
        want = backend.solve(qp, 0, cold=True)
        got = backend.solve(shifted(qp, origin), 0, cold=True)
        np.testing.assert_allclose(got.x + origin, want.x, atol=1e-9)
        np.testing.assert_allclose(got.z, want.z, atol=1e-8)
        np.testing.assert_allclose(got.z_box, want.z_box, atol=1e-8)
        assert max(kkt_residuals(shifted(qp, origin), got)) < 1e-8


def test_scene_7_attitude_level_solves_on_proxqp_without_fallback():
    """The state of the failing run: HQP on proxqp (no fallback allowed) solves every level, each
    level's QP has d = 0 feasible (equality right-hand sides 0, bounds around 0), and zeta is
    clarabel's (to the backends' tolerance)."""
    scene = make_scene(SCENE, SEED)
    robot = make_robot(scene.robot, scene.arm)
    state = robot.state(position=POSITION, quaternion=QUATERNION, q=Q)
    proxqp = HQP(build_hierarchy(scene, robot), "proxqp", dt=0.01, fallback=None)
    solved = []
    solve_level = proxqp._solve_level

    def recording(rows, qp):
        solved.append((rows.index, qp))
        return solve_level(rows, qp)

    proxqp._solve_level = recording
    report = proxqp.solve(state)
    assert report.fallbacks == () and all(s == "PROXQP_SOLVED" for s in report.status)
    assert 3 in [index for index, _ in solved]  # the attitude level was solved
    attitude = next(qp for index, qp in solved if index == 3)
    assert attitude.A.shape == (12, 13)  # the degenerate level: a line of feasible points
    for _, qp in solved:
        assert np.max(np.abs(qp.b), initial=0.0) <= 1e-12
        assert np.all(qp.lb <= 0.0) and np.all(qp.ub >= 0.0)
        assert np.all(qp.l <= 1e-12) and np.all(qp.u >= -1e-12)
    clarabel = HQP(build_hierarchy(scene, robot), "clarabel", dt=0.01, fallback=None).solve(state)
    np.testing.assert_allclose(report.zeta, clarabel.zeta, atol=1e-6)
