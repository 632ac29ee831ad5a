"""Scene geometry: clearances against brute force, gradients, snapshots, perception."""

import numpy as np
import pytest

from taskqp.errors import TaskqpError
from taskqp.planning import Box, ObstacleTrack, Plane, Scene, ScriptedPerception, Sphere, Workspace, densify

WORKSPACE = Workspace([-1, -1, 0], [1, 1, 1])
FD = 1e-6


def _box_distance_brute(p, centre, half, n=41):
    """Distance to the box by sampling its surface densely (outside points only)."""
    grid = np.linspace(-1, 1, n)
    faces = []
    for axis in range(3):
        for sign in (-1, 1):
            u, v = np.meshgrid(grid, grid)
            pts = np.zeros((u.size, 3))
            others = [a for a in range(3) if a != axis]
            pts[:, axis] = sign
            pts[:, others[0]], pts[:, others[1]] = u.ravel(), v.ravel()
            faces.append(centre + pts * half)
    return np.linalg.norm(np.vstack(faces) - p, axis=1).min()


def test_box_clearance_matches_dense_surface_sampling():
    """An axis-aligned box's clearance equals the distance to its densely sampled surface."""
    rng = np.random.default_rng(0)
    box = Box("b", [0.1, -0.2, 0.5], [0.1, 0.05, 0.2])
    for p in rng.uniform(-0.5, 0.8, (20, 3)):
        d = box.clearance(p[None])[0]
        if d > 0:
            assert d == pytest.approx(_box_distance_brute(p, box.centre, box.half_extents), abs=5e-3)


def test_inside_a_box_the_clearance_is_minus_the_nearest_face_distance():
    """A point inside a box is at minus its distance to the nearest face."""
    box = Box("b", [0, 0, 0], [0.1, 0.2, 0.3])
    assert box.clearance(np.array([[0.07, 0.0, 0.0]]))[0] == pytest.approx(-0.03)


@pytest.mark.parametrize(
    "shape",
    [
        Sphere("s", [0.2, 0.1, 0.4], 0.1),
        Box("b", [0.2, 0.1, 0.4], [0.1, 0.05, 0.2]),
        Plane("p", [0, 0, 0.1], [0.2, 0.1, 1.0]),
    ],
)
def test_clearance_gradient_is_the_finite_difference_of_the_clearance(shape):
    """Each shape's unit gradient matches central differences of its clearance."""
    rng = np.random.default_rng(1)
    for p in rng.uniform(-0.4, 0.9, (15, 3)):
        value, gradient = shape.clearance_gradient(p)
        assert value == pytest.approx(shape.clearance(p[None])[0])
        numeric = [
            (shape.clearance((p + FD * e)[None])[0] - shape.clearance((p - FD * e)[None])[0]) / (2 * FD)
            for e in np.eye(3)
        ]
        assert np.allclose(gradient, numeric, atol=1e-5)


def test_a_wall_through_three_points_has_the_normal_of_eq_4_38():
    """Plane.through orients n = (p2 - p1) x (p3 - p1) / |.|; clearance is n^T (p - p1)."""
    wall = Plane.through("floor", [0, 0, 0.1], [1, 0, 0.1], [0, 1, 0.1])
    assert np.allclose(wall.normal, [0, 0, 1]) and wall.clearance(np.array([[0.3, 0.2, 0.5]]))[
        0
    ] == pytest.approx(0.4)
    with pytest.raises(TaskqpError, match="collinear"):
        Plane.through("bad", [0, 0, 0], [1, 0, 0], [2, 0, 0])


def test_moved_returns_a_new_snapshot_and_keeps_the_old():
    """Scene.moved changes one obstacle in a copy; unknown names are a clear error."""
    scene = Scene(WORKSPACE, (Sphere("a", [0, 0, 0.5], 0.1),))
    moved = scene.moved("a", [0.3, 0, 0.5])
    assert np.allclose(scene.obstacle("a").centre, [0, 0, 0.5]) and np.allclose(
        moved.obstacle("a").centre, [0.3, 0, 0.5]
    )
    with pytest.raises(TaskqpError, match="obstacles: a"):
        scene.moved("b", [0, 0, 0])


def test_densify_keeps_vertices_and_bounds_the_spacing():
    """densify keeps every vertex and no two consecutive points are farther than the step."""
    path = np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.33, 0]])
    dense = densify(path, 0.01)
    assert np.linalg.norm(np.diff(dense, axis=0), axis=1).max() <= 0.01 + 1e-12
    assert all(np.min(np.linalg.norm(dense - v, axis=1)) < 1e-12 for v in path)


def test_perception_hides_an_obstacle_until_it_appears_and_interpolates_its_motion():
    """An obstacle is absent before appears_at, then moves linearly between its keyframes."""
    base = Scene(WORKSPACE, (Sphere("static", [0, 0, 0.5], 0.1),))
    track = ObstacleTrack(
        Sphere("late", [0.5, 0, 0.5], 0.05), ((2.0, (0.5, 0, 0.5)), (4.0, (0.5, 0.4, 0.5))), appears_at=1.0
    )
    perception = ScriptedPerception(base, (track,))
    assert perception.scene_at(0.5).obstacle("late") is None
    assert np.allclose(perception.scene_at(1.5).obstacle("late").centre, [0.5, 0, 0.5])
    assert np.allclose(perception.scene_at(3.0).obstacle("late").centre, [0.5, 0.2, 0.5])
    assert np.allclose(perception.scene_at(9.0).obstacle("late").centre, [0.5, 0.4, 0.5])
    assert perception.all_obstacle_names == ("static", "late")
