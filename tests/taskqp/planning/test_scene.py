"""Scenes: snapshots, dense path sampling, scripted perception (the shapes: tests/tasks/test_shapes.py)."""

import numpy as np
import pytest

from taskqp.errors import TaskqpError
from taskqp.planning import ObstacleTrack, Scene, ScriptedPerception, Sphere, Workspace, densify

WORKSPACE = Workspace([-1, -1, 0], [1, 1, 1])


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
