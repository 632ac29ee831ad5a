"""The shapes of the distance tasks: clearances against brute force, gradients by finite
differences, the plane of Eq. 4.38."""

import numpy as np
import pytest

from robots.errors import TaskqpError
from tasks.shapes import Box, Plane, Sphere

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
