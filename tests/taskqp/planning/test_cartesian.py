"""The motion planner: its paths never intersect an obstacle, checked densely with geometry
written here (independent of OMPL's checker and of the scene module), and a seed repeats."""

import numpy as np
import pytest
from planning_geometry import dense, min_distance

from taskqp.planning import Box, CartesianConfig, CartesianPlanner, KeepOut, Plane, Scene, Sphere, Workspace

WORKSPACE = Workspace([-0.2, -0.9, 0.0], [0.9, 0.9, 1.0])
TABLE = Plane("table", [0, 0, 0], [0, 0, 1])


def _random_scene(rng):
    start, goal = np.array([0.4, -0.5, 0.35]), np.array([0.4, 0.5, 0.35])
    obstacles = []
    for k in range(5):
        centre = start + rng.uniform(0.3, 0.7) * (goal - start) + rng.normal(0, 0.1, 3)
        obstacles.append(Sphere(f"s{k}", centre, 0.06) if k % 2 else Box(f"b{k}", centre, [0.05, 0.04, 0.08]))
    return start, goal, Scene(WORKSPACE, tuple(obstacles), (TABLE,))


@pytest.mark.parametrize("seed", range(6))
def test_returned_paths_never_intersect_an_obstacle(seed):
    """Every stage's path (raw, shortcut, smoothed) keeps the end-effector out of every obstacle
    and above the table, at 1 mm resolution; the smoothed one keeps the check margin away from
    the ends (near an end that lies closer, the margin shrinks to the room there)."""
    rng = np.random.default_rng(seed)
    start, goal, scene = _random_scene(rng)
    result = CartesianPlanner().plan(start, goal, scene, seed=seed + 1)
    if not result.ok:
        pytest.skip(f"no path for this random layout: {result.status}")
    for path in (result.raw, result.shortcut, result.smoothed):
        obstacle, table = min_distance(dense(path), scene)
        assert obstacle > 0.0 and table > 0.0
    points = dense(result.smoothed)
    away = (
        np.minimum(np.linalg.norm(points - start, axis=1), np.linalg.norm(points - goal, axis=1))
        > CartesianConfig().escape
    )
    obstacle, _ = min_distance(points[away], scene)
    assert obstacle >= result.check_margin - 1e-9
    assert np.allclose(result.smoothed[0], start) and np.allclose(result.smoothed[-1], goal)


def test_a_seed_gives_the_same_path_twice():
    """OMPL's RNG is seeded per call: the same seed gives the same path."""
    start, goal, scene = _random_scene(np.random.default_rng(0))
    planner = CartesianPlanner()
    a, b = planner.plan(start, goal, scene, seed=7), planner.plan(start, goal, scene, seed=7)
    assert a.ok and np.array_equal(a.smoothed, b.smoothed)


def test_keep_out_spheres_are_avoided_like_obstacles():
    """A keep-out sphere on the straight line pushes the path away from it."""
    start, goal = np.array([0.4, -0.4, 0.4]), np.array([0.4, 0.4, 0.4])
    scene = Scene(WORKSPACE, (), (TABLE,))
    keep_out = KeepOut((0.4, 0.0, 0.4), 0.05)
    result = CartesianPlanner().plan(start, goal, scene, seed=1, keep_out=(keep_out,))
    assert result.ok
    assert (
        np.linalg.norm(dense(result.smoothed) - np.array(keep_out.centre), axis=1).min()
        > keep_out.radius + 0.1
    )


def test_a_start_inside_an_obstacle_is_a_clear_failure():
    """A start within min_margin of an obstacle is refused with a reason, not an exception."""
    scene = Scene(WORKSPACE, (Sphere("s", [0.4, -0.4, 0.4], 0.05),), (TABLE,))
    result = CartesianPlanner(CartesianConfig()).plan([0.4, -0.4, 0.4], [0.4, 0.4, 0.4], scene)
    assert not result.ok and "closer than" in result.status
