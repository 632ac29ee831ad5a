"""The planner's distance tasks: Jacobians by finite differences on the manifold, and the
culling of inactive set-based tasks, which must leave every STPIK solution unchanged."""

import numpy as np
from helpers import FD_STEP

from taskqp.planning import Box, Plane, Sphere, TaskSuite, Workspace, build_suite
from taskqp.planning.scene import Scene
from taskqp.solvers.stpik.solver import STPIK

SCENE = Scene(
    Workspace([-1, -1, -0.5], [1, 1, 1.5]),
    (Sphere("ball", [0.3, -0.2, 0.5], 0.08), Box("crate", [0.2, 0.3, 0.3], [0.06, 0.05, 0.1])),
    (Plane("table", [0, 0, 0], [0, 0, 1]),),
)


def _states(robot, count=8, seed=0):
    rng = np.random.default_rng(seed)
    return [robot.random_state(rng) for _ in range(count)]


def test_every_distance_task_jacobian_matches_finite_differences(arm):
    """J of each obstacle, wall and self-hit task equals central differences of its value."""
    built = build_suite(arm, TaskSuite(), SCENE, np.zeros(3))
    for state in _states(arm):
        for task in [*built.obstacle.values(), *built.wall.values(), *built.self_hit.values()]:
            J = task.jacobian(state).copy()
            numeric = np.zeros_like(J)
            for k in range(arm.nv):
                e = np.zeros(arm.nv)
                e[k] = FD_STEP
                numeric[0, k] = (
                    task.value(arm.integrate(state, e, 1.0))[0] - task.value(arm.integrate(state, -e, 1.0))[0]
                ) / (2 * FD_STEP)
            assert np.allclose(J, numeric, atol=1e-5), task.name


def test_unperceived_obstacle_tasks_are_disabled_and_nan(arm):
    """An obstacle absent from the perceived scene gives NaN and its tasks stay out of the hierarchy."""
    built = build_suite(arm, TaskSuite(), SCENE, np.zeros(3), obstacle_names=("ball", "crate", "ghost"))
    state = arm.state(q=[0.3, 0.5, 0, 1.2, 0, 0.4, 0])
    built.refresh(state)
    ghost = built.obstacle[("ee", "ghost")]
    assert np.isnan(ghost.value(state)[0]) and not built.hierarchy.is_enabled(ghost.name)


def test_culling_inactive_tasks_leaves_the_stpik_solution_unchanged(arm):
    """refresh (enable exactly the tasks past activation) gives the same zeta as the full hierarchy."""
    target = np.array([0.3, 0.0, 0.5])
    culled = build_suite(arm, TaskSuite(), SCENE, target)
    full = build_suite(arm, TaskSuite(), SCENE, target)
    culled_solver, full_solver = STPIK(culled.hierarchy), STPIK(full.hierarchy)
    active_seen = 0
    for state in _states(arm, 30, seed=3):
        culled.refresh(state)
        a, b = culled_solver.solve(state), full_solver.solve(state)
        active_seen += len(b.active)
        assert np.allclose(a.zeta, b.zeta, atol=1e-10)
        assert sorted(a.active) == sorted(b.active)
    assert active_seen > 0  # the random states do reach some activation thresholds


def test_tasks_read_the_viewed_scene_at_each_evaluation(arm):
    """A perception update between steps moves the obstacle the tasks see."""
    built = build_suite(arm, TaskSuite(), SCENE, np.zeros(3))
    state = arm.state(q=[0.3, 0.5, 0, 1.2, 0, 0.4, 0])
    before = built.obstacle[("ee", "ball")].value(state)[0]
    built.set_scene(SCENE.moved("ball", [0.9, 0.9, 0.9]))
    assert built.obstacle[("ee", "ball")].value(arm.integrate(state, np.zeros(arm.nv), 0.01))[0] > before
