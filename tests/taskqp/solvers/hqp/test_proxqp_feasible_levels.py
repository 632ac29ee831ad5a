"""proxsuite never declares a level of the cascade infeasible (backends.INFEASIBILITY_TOLERANCE):
the state where compare-solvers' hqp-proxqp failed (held-out seed 1, scene 7, reach, t = 0.04 s)."""

import numpy as np

from experiments.kinematic.solver_scenes import build_hierarchy, make_robot, make_scene
from taskqp import HQP
from taskqp.solvers.hqp.backends import make_backend
from taskqp.solvers.hqp.problem import kkt_residuals

#: The state compare-solvers' hqp-proxqp reached at t = 0.04 s on scene 7 of seed 1 (default
#: vehicle velocity limits), where proxsuite declared the attitude level primal infeasible.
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
#: The attitude level's index in compare-solvers' hierarchy (limits, obstacles, EE pose, attitude).
ATTITUDE_LEVEL = 3


def test_the_failing_attitude_level_is_feasible_and_proxqp_solves_it_without_fallback():
    """At that state the attitude level's QP (12 equality rows on 13 variables: a segment of a
    line is feasible) is solved by clarabel and daqp to 1e-9, so it is feasible; HQP on proxqp
    with no fallback allowed now solves every level (PROXQP_SOLVED, KKT check passed) and its
    step is clarabel's to the backends' tolerance."""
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
    attitude = [qp for index, qp in solved if index == ATTITUDE_LEVEL]
    assert len(attitude) == 1 and attitude[0].A.shape == (12, 13)
    for name in ("clarabel", "daqp"):
        result = make_backend(name).solve(attitude[0], ATTITUDE_LEVEL, cold=True)
        assert max(kkt_residuals(attitude[0], result)) < 1e-9, name
    clarabel = HQP(build_hierarchy(scene, robot), "clarabel", dt=0.01, fallback=None).solve(state)
    np.testing.assert_allclose(report.zeta, clarabel.zeta, atol=1e-6)
