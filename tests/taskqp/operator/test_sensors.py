"""Each sensor model against a case computed by hand."""

import math

import numpy as np
import pytest

from taskqp.operator.scenario import Box, vehicle_only
from taskqp.operator.sensors import (
    Altimeter,
    Camera,
    DepthMeter,
    PlanarLaserScanner,
    ray_box,
    ray_seabed,
    ray_sphere,
    rays_box,
    rays_sphere,
)
from tasks import FlatSeabed, HeightMap, Obstacle

TOL = 1e-9


@pytest.fixture(scope="module")
def rov():
    return vehicle_only()


def _plane(slope_x: float, depth0: float) -> HeightMap:
    x = np.linspace(-50.0, 50.0, 11)
    y = np.linspace(-50.0, 50.0, 11)
    return HeightMap(x, y, depth0 + slope_x * x[:, None] + 0.0 * y[None, :])


def test_ray_sphere_hits_the_near_surface():
    """A ray along x meets a unit sphere at (5, 0.6, 0) at 5 - sqrt(1 - 0.36) = 4.2 m."""
    o, d = np.zeros(3), np.array([1.0, 0.0, 0.0])
    assert ray_sphere(o, d, np.array([5.0, 0.6, 0.0]), 1.0) == pytest.approx(4.2, abs=TOL)
    assert math.isinf(ray_sphere(o, d, np.array([-5.0, 0.0, 0.0]), 1.0))  # behind
    assert math.isinf(ray_sphere(o, d, np.array([5.0, 1.5, 0.0]), 1.0))  # beside
    many = rays_sphere(o, np.array([d, [0.0, 1.0, 0.0]]), np.array([5.0, 0.6, 0.0]), 1.0)
    assert many[0] == pytest.approx(4.2, abs=TOL) and math.isinf(many[1])


def test_ray_box_slab_method():
    """From the origin along (1, 1, 0)/sqrt2 a box spanning x, y in [2, 3] is entered at 2 sqrt2."""
    d = np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0)
    lower, upper = np.array([2.0, 2.0, -1.0]), np.array([3.0, 3.0, 1.0])
    assert ray_box(np.zeros(3), d, lower, upper) == pytest.approx(2.0 * math.sqrt(2.0), abs=TOL)
    along_x = np.array([1.0, 0.0, 0.0])
    assert math.isinf(ray_box(np.zeros(3), along_x, lower, upper))  # parallel to y slab, outside it
    many = rays_box(np.zeros(3), np.array([d, along_x]), lower, upper)
    assert many[0] == pytest.approx(2.0 * math.sqrt(2.0), abs=TOL) and math.isinf(many[1])


def test_laser_scanner_on_a_yawed_vehicle(rov):
    """Yawed 90 deg (facing east): the middle ray meets a sphere 6 m east (r = 1) at 5 m, the
    +45 deg ray (direction (-1, 1)/sqrt2 in NED) a box corner at 3.5 sqrt2 m, the -45 deg one nothing."""
    scanner = PlanarLaserScanner(math.radians(90.0), 3, 20.0, offset=(0.0, 0.0, 0.0))
    state = rov.state(position=[0.0, 0.0, 50.0], rpy=[0.0, 0.0, math.pi / 2])
    sphere = Obstacle([0.0, 6.0, 50.0], 1.0, name="rock")
    # ray at +45 deg about body z from east points to (-1, 1)/sqrt2 in NED x-y
    panel = Box("panel", np.array([-4.0, 4.0, 50.0]), np.array([0.5, 0.5, 0.5]))
    scan = scanner.scan(state, [sphere], [panel])
    assert scan.ranges[1] == pytest.approx(5.0, abs=1e-9)
    np.testing.assert_allclose(scan.hits[1], [0.0, 5.0, 50.0], atol=1e-9)
    assert scan.ranges[2] == pytest.approx(3.5 * math.sqrt(2.0), abs=1e-9)
    assert math.isinf(scan.ranges[0]) and np.all(np.isnan(scan.hits[0]))
    assert scan.nearest == 2


def test_laser_scanner_range_limit_and_seeded_noise(rov):
    """Returns past max_range read inf; noise is reproducible with a seed and zero-mean."""
    state = rov.state(position=[0.0, 0.0, 50.0])
    far = Obstacle([30.0, 0.0, 50.0], 1.0)
    assert math.isinf(PlanarLaserScanner(0.1, 1, 10.0, offset=(0, 0, 0)).scan(state, [far]).ranges[0])
    near = Obstacle([6.0, 0.0, 50.0], 1.0)
    a = PlanarLaserScanner(0.1, 1, 10.0, offset=(0, 0, 0), noise_std=0.05, seed=3)
    b = PlanarLaserScanner(0.1, 1, 10.0, offset=(0, 0, 0), noise_std=0.05, seed=3)
    ra = [a.scan(state, [near]).ranges[0] for _ in range(400)]
    rb = [b.scan(state, [near]).ranges[0] for _ in range(400)]
    assert ra == rb
    assert np.mean(ra) == pytest.approx(5.0, abs=0.01) and np.std(ra) == pytest.approx(0.05, rel=0.15)


@pytest.mark.parametrize("pitch", [0.0, 0.3, -0.4])
def test_altimeter_on_a_flat_seabed(rov, pitch):
    """Seabed at 10 m, vehicle at 4 m pitched by theta: slant range 6 / cos(theta), altitude 6 m."""
    state = rov.state(position=[1.0, 2.0, 4.0], rpy=[0.0, pitch, 0.0])
    reading = Altimeter(50.0).measure(state, FlatSeabed(10.0))
    assert reading.range == pytest.approx(6.0 / math.cos(pitch), abs=1e-9)
    assert reading.altitude == pytest.approx(6.0, abs=1e-9)
    assert reading.hit[2] == pytest.approx(10.0, abs=1e-9)


def test_altimeter_on_a_sloped_height_map(rov):
    """Seabed d = 10 + 0.1 x, vehicle at the origin 4 m deep pitched 0.3 rad: the ray
    (t sin th, 0, 4 + t cos th) meets it at t = 6 / (cos th - 0.1 sin th)."""
    th = 0.3
    state = rov.state(position=[0.0, 0.0, 4.0], rpy=[0.0, th, 0.0])
    reading = Altimeter(50.0).measure(state, _plane(0.1, 10.0))
    t = 6.0 / (math.cos(th) - 0.1 * math.sin(th))
    assert reading.range == pytest.approx(t, abs=1e-9)
    assert reading.altitude == pytest.approx(t * math.cos(th), abs=1e-9)
    assert (
        ray_seabed(np.array([0.0, 0.0, 4.0]), np.array([0.0, 0.0, 1.0]), _plane(0.1, 10.0), 5.0) == math.inf
    )


def test_altimeter_sees_the_panel_top(rov):
    """Over a box whose top is at 8 m, a level vehicle at 4 m reads 4 m, not the seabed's 6."""
    state = rov.state(position=[0.0, 0.0, 4.0])
    box = Box("panel", np.array([0.0, 0.0, 9.0]), np.array([1.0, 1.0, 1.0]))
    assert Altimeter(50.0).measure(state, FlatSeabed(10.0), [box]).altitude == pytest.approx(4.0, abs=TOL)


def test_depth_meter_reads_z(rov):
    """The depth meter reads the NED z; its seeded noise repeats."""
    state = rov.state(position=[3.0, 4.0, 97.5])
    assert DepthMeter().measure(state) == 97.5
    assert DepthMeter(noise_std=0.1, seed=1).measure(state) == DepthMeter(noise_std=0.1, seed=1).measure(
        state
    )


def test_camera_pinhole_projection(rov):
    """A point 10 m ahead and 1 m right, 0.5 m down projects at (w/2 + f/10, h/2 + f/20), f = (w/2)/tan(fov/2)."""
    camera = Camera(offset=(0.0, 0.0, 0.0), fov=math.radians(70.0), width=320, height=200)
    state = rov.state(position=[0.0, 0.0, 50.0])
    f = 160.0 / math.tan(math.radians(35.0))
    u, v = camera.project(state, [10.0, 1.0, 50.5])
    assert (u, v) == (pytest.approx(160.0 + f / 10.0), pytest.approx(100.0 + f / 20.0))
    assert camera.project(state, [-1.0, 0.0, 50.0]) is None
    yawed = rov.state(position=[0.0, 0.0, 50.0], rpy=[0.0, 0.0, math.pi / 2])
    assert camera.project(yawed, [0.0, 10.0, 50.0]) == (pytest.approx(160.0), pytest.approx(100.0))
