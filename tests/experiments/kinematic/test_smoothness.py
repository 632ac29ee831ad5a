"""The chatter index of compare-solvers (experiments.kinematic.smoothness)."""

import numpy as np
import pytest

from experiments.kinematic.smoothness import chatter_index

BOUNDS = np.array([0.5, 0.5, np.inf])


def test_a_settled_or_smooth_reference_has_an_index_near_zero():
    assert chatter_index(np.zeros((100, 3)), BOUNDS) == 0.0
    ramp = np.outer(np.linspace(0.0, 0.4, 100), [1.0, -1.0, 5.0])  # 0.4 / 99 per step
    assert chatter_index(ramp, BOUNDS) == pytest.approx(0.4 / 99 / 0.5)


def test_bang_bang_between_the_bounds_gives_two_and_unbounded_components_do_not_count():
    flips = np.zeros((100, 3))
    flips[:, 0] = 0.5 * (-1.0) ** np.arange(100)
    flips[:, 2] = 100.0 * (-1.0) ** np.arange(100)  # no bound: left out
    assert chatter_index(flips, BOUNDS) == pytest.approx(2.0)
    flips[:75, 0] = 0.0  # only the last quarter counts
    assert chatter_index(flips, BOUNDS) == pytest.approx(2.0)
    flips[75:, 0] = 0.0
    flips[:75, 0] = 0.5 * (-1.0) ** np.arange(75)
    assert chatter_index(flips, BOUNDS) == 0.0


def test_short_runs_and_unbounded_robots_give_zero():
    assert chatter_index(np.ones((3, 3)), BOUNDS) == 0.0
    assert chatter_index(np.random.default_rng(0).normal(size=(50, 3)), np.full(3, np.inf)) == 0.0


def test_the_singular_floor_settles_an_unreachable_uvms_target_that_the_default_chatters_on():
    """Seed 6 scene 63 (a UVMS, the target below the seabed, 10 s): STPIK's default reference
    jumps between the velocity bounds every step at the end; with damping="singular-floor" the
    run settles (docs/stpik.md, "Chattering")."""
    from experiments.kinematic.solver_scenes import build_hierarchy, make_robot, make_scene, start_state
    from taskqp import make_solver, simulate
    from taskqp.solvers.base import velocity_bounds

    scene = make_scene(63, 6)
    assert scene.robot == "uvms" and not scene.reachable
    robot = make_robot(scene.robot, scene.arm)
    index = {}
    for name in ("stpik-fast", "stpik-singular-floor"):  # the latter: STPIK, damping="singular-floor"
        solver = make_solver(name, build_hierarchy(scene, robot))
        log = simulate(solver, start_state(scene, robot), 10.0)
        index[name] = chatter_index(log.zeta, velocity_bounds(robot))
    assert index["stpik-fast"] > 1.0 and index["stpik-singular-floor"] < 0.01, index
