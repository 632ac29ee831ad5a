"""Simulated sensors of the §4.3.2 vehicle, each a small model with optional seeded Gaussian noise.

- :class:`PlanarLaserScanner`: the frontal scanner, rays in the body x-y plane cast against the
  spherical obstacles and the panel (it does not see the seabed: the altimeter does);
- :class:`Altimeter`: the bottom laser, one ray along body z against the height map; its range
  rotated into the inertial frame gives the altitude the auto-altitude tasks use;
- :class:`DepthMeter`: the pressure depth z [m];
- :class:`Camera`: the front camera's pose and pinhole projection (the page renders its view).

``noise_std`` is the standard deviation of additive noise on each reading [m]; ``seed`` makes it
reproducible. Ranges past ``max_range`` read ``inf`` (no return).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from robots.validation import as_scalar, as_vector
from taskqp.errors import TaskqpError
from tasks import HeightMap, Seabed

#: Ray-marching step [m] of the altimeter against the seabed, and the finer sampling of the
#: bracketing step before the secant root.
MARCH_STEP = 0.25
FINE_SAMPLES = 64


def ray_sphere(origin: np.ndarray, direction: np.ndarray, centre: np.ndarray, radius: float) -> float:
    """Distance t >= 0 along a unit ``direction`` to the first hit of a sphere, inf if missed
    (a ray starting inside the sphere hits it at t = 0)."""
    oc = origin - centre
    b = float(oc @ direction)
    c = float(oc @ oc) - radius * radius
    if c <= 0.0:
        return 0.0
    disc = b * b - c
    if disc < 0.0 or b > 0.0:
        return math.inf
    return -b - math.sqrt(disc)


def ray_box(origin: np.ndarray, direction: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Distance t >= 0 to an axis-aligned box by the slab method, inf if missed (0 from inside)."""
    t_near, t_far = 0.0, math.inf
    for k in range(3):
        if abs(direction[k]) < 1e-15:
            if origin[k] < lower[k] or origin[k] > upper[k]:
                return math.inf
            continue
        t1 = (lower[k] - origin[k]) / direction[k]
        t2 = (upper[k] - origin[k]) / direction[k]
        t_near = max(t_near, min(t1, t2))
        t_far = min(t_far, max(t1, t2))
        if t_near > t_far:
            return math.inf
    return t_near


def rays_sphere(origin: np.ndarray, directions: np.ndarray, centre: np.ndarray, radius: float) -> np.ndarray:
    """:func:`ray_sphere` for many unit directions (k, 3) at once."""
    oc = origin - centre
    b = directions @ oc
    c = float(oc @ oc) - radius * radius
    if c <= 0.0:
        return np.zeros(directions.shape[0])
    disc = b * b - c
    hit = (disc >= 0.0) & (b <= 0.0)
    out = np.full(directions.shape[0], math.inf)
    out[hit] = -b[hit] - np.sqrt(disc[hit])
    return out


def rays_box(origin: np.ndarray, directions: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """:func:`ray_box` for many unit directions (k, 3) at once."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inverse = 1.0 / directions
        t1 = (lower - origin) * inverse
        t2 = (upper - origin) * inverse
    parallel = np.abs(directions) < 1e-15
    outside = (origin < lower) | (origin > upper)
    t1 = np.where(parallel, -math.inf, t1)
    t2 = np.where(parallel, math.inf, t2)
    t_near = np.maximum(np.max(np.minimum(t1, t2), axis=1), 0.0)
    t_far = np.min(np.maximum(t1, t2), axis=1)
    missed = (t_near > t_far) | np.any(parallel & outside, axis=1)
    return np.where(missed, math.inf, t_near)


def ray_seabed(origin: np.ndarray, direction: np.ndarray, seabed: Seabed, max_range: float) -> float:
    """Distance along a unit ``direction`` to the seabed z = d(x, y), inf if missed within
    ``max_range``: g(t) = z(t) - d(x(t), y(t)) sampled every :data:`MARCH_STEP`, the first
    bracketing step sampled :data:`FINE_SAMPLES` times more finely, then the secant root there
    (exact where the seabed is planar along the ray)."""
    if origin[2] - seabed.depth(origin[0], origin[1]) >= 0.0:
        return 0.0
    coarse = max(int(math.ceil(max_range / MARCH_STEP)), 1)
    bracket = _bracket(origin, direction, seabed, np.linspace(0.0, max_range, coarse + 1))
    if bracket is None:
        return math.inf
    t0, t1, _, _ = bracket
    t0, t1, g0, g1 = _bracket(origin, direction, seabed, np.linspace(t0, t1, FINE_SAMPLES + 1))
    return t1 if g1 == g0 else t0 + (t1 - t0) * (-g0) / (g1 - g0)


def _bracket(origin, direction, seabed, steps: np.ndarray):
    """(t0, t1, g(t0), g(t1)) around the first sign change of g on ``steps``, None if none."""
    points = origin + steps[:, None] * direction
    g = points[:, 2] - seabed_depths(seabed, points[:, 0], points[:, 1])
    under = np.nonzero(g >= 0.0)[0]
    if under.size == 0:
        return None
    k = max(int(under[0]), 1)
    return float(steps[k - 1]), float(steps[k]), float(g[k - 1]), float(g[k])


def seabed_depths(seabed: Seabed, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """d(x, y) [m] at many points: bilinear in one pass for a HeightMap, else point by point."""
    if not isinstance(seabed, HeightMap):
        return np.array([seabed.depth(a, b) for a, b in zip(x, y)])
    gx, gy, d = seabed.x, seabed.y, seabed.depths
    if seabed.outside == "error" and (
        np.any(x < gx[0]) or np.any(x > gx[-1]) or np.any(y < gy[0]) or np.any(y > gy[-1])
    ):
        return np.array([seabed.depth(a, b) for a, b in zip(x, y)])  # raises naming the point
    x = np.clip(x, gx[0], gx[-1])
    y = np.clip(y, gy[0], gy[-1])
    i = np.clip(np.searchsorted(gx, x, side="right") - 1, 0, gx.size - 2)
    j = np.clip(np.searchsorted(gy, y, side="right") - 1, 0, gy.size - 2)
    tx = (x - gx[i]) / (gx[i + 1] - gx[i])
    ty = (y - gy[j]) / (gy[j + 1] - gy[j])
    return (
        (1 - tx) * (1 - ty) * d[i, j]
        + tx * (1 - ty) * d[i + 1, j]
        + (1 - tx) * ty * d[i, j + 1]
        + tx * ty * d[i + 1, j + 1]
    )


class _Noisy:
    def __init__(self, noise_std: float, seed: int | None) -> None:
        self.noise_std = as_scalar(noise_std, "noise_std", nonnegative=True)
        self._rng = np.random.default_rng(seed)

    def _noise(self, size: int | None = None):
        if self.noise_std == 0.0:
            return 0.0 if size is None else np.zeros(size)
        return self._rng.normal(0.0, self.noise_std, size)


@dataclass(frozen=True)
class LaserScan:
    """One scan: ray angles [rad] about body z, ranges [m] (inf: no return), hit points (inertial)."""

    angles: np.ndarray
    ranges: np.ndarray
    hits: np.ndarray
    origin: np.ndarray

    @property
    def nearest(self) -> int | None:
        """Index of the shortest finite range, None without a return."""
        if not np.any(np.isfinite(self.ranges)):
            return None
        return int(np.argmin(self.ranges))


class PlanarLaserScanner(_Noisy):
    """Frontal planar scanner: ``n_rays`` rays over ``fov`` [rad] in the body x-y plane, centred on
    body x, from ``offset`` [m] on the body; ``max_range`` [m]."""

    def __init__(
        self,
        fov: float = math.radians(120.0),
        n_rays: int = 31,
        max_range: float = 12.0,
        *,
        offset=(0.5, 0.0, 0.0),
        noise_std: float = 0.0,
        seed: int | None = None,
    ) -> None:
        super().__init__(noise_std, seed)
        self.fov = as_scalar(fov, "fov", positive=True)
        if int(n_rays) < 1:
            raise TaskqpError(f"n_rays must be >= 1, got {n_rays}")
        self.max_range = as_scalar(max_range, "max_range", positive=True)
        self.offset = as_vector(offset, 3, "offset")
        self.angles = (
            np.zeros(1) if int(n_rays) == 1 else np.linspace(-self.fov / 2, self.fov / 2, int(n_rays))
        )
        self._directions_B = np.stack(
            [np.cos(self.angles), np.sin(self.angles), np.zeros_like(self.angles)], axis=1
        )

    def scan(self, state, obstacles, boxes=()) -> LaserScan:
        """Cast every ray against spheres (tasks.Obstacle) and boxes (scenario.Box)."""
        R = state.R_IB
        origin = state.position + R @ self.offset
        directions = self._directions_B @ R.T
        ranges = np.full(self.angles.size, math.inf)
        for obstacle in obstacles:
            ranges = np.minimum(ranges, rays_sphere(origin, directions, obstacle.centre, obstacle.radius))
        for box in boxes:
            ranges = np.minimum(ranges, rays_box(origin, directions, box.lower, box.upper))
        ranges[ranges > self.max_range] = math.inf
        seen = np.isfinite(ranges)
        ranges[seen] = np.maximum(ranges[seen] + self._noise(int(seen.sum())), 0.0)
        hits = np.full((self.angles.size, 3), np.nan)
        hits[seen] = origin + ranges[seen, None] * directions[seen]
        return LaserScan(self.angles, ranges, hits, origin)


@dataclass(frozen=True)
class AltimeterReading:
    """Slant range along body z [m], the altitude it gives (its inertial vertical component) [m],
    and the hit point (NaN without a return)."""

    range: float
    altitude: float
    hit: np.ndarray


class Altimeter(_Noisy):
    """Bottom laser/altimeter: one ray along body +z from ``offset`` [m], against the seabed.

    altitude = range * (R_IB e_z)_z: the measurement "rotated in the inertial frame" (§4.3.2).
    """

    def __init__(
        self, max_range: float = 60.0, *, offset=(0.0, 0.0, 0.0), noise_std: float = 0.0, seed=None
    ) -> None:
        super().__init__(noise_std, seed)
        self.max_range = as_scalar(max_range, "max_range", positive=True)
        self.offset = as_vector(offset, 3, "offset")

    def measure(self, state, seabed: Seabed, boxes=(), obstacles=()) -> AltimeterReading:
        """The first return along body z from the seabed, boxes (the panel) or spheres."""
        R = state.R_IB
        origin = state.position + R @ self.offset
        direction = R[:, 2]
        t = ray_seabed(origin, direction, seabed, self.max_range)
        for box in boxes:
            t = min(t, ray_box(origin, direction, box.lower, box.upper))
        for obstacle in obstacles:
            t = min(t, ray_sphere(origin, direction, obstacle.centre, obstacle.radius))
        if t > self.max_range:
            t = math.inf
        if not math.isfinite(t):
            return AltimeterReading(math.inf, math.inf, np.full(3, np.nan))
        t = max(t + float(self._noise()), 0.0)
        return AltimeterReading(t, t * float(direction[2]), origin + t * direction)


class DepthMeter(_Noisy):
    """Pressure depth meter: z [m] below the surface (NED), plus noise."""

    def measure(self, state) -> float:
        return float(state.position[2]) + float(self._noise())

    def __init__(self, *, noise_std: float = 0.0, seed=None) -> None:
        super().__init__(noise_std, seed)


class Camera:
    """Front camera: pinhole at ``offset`` [m] on the body looking along body x, image u to body y
    (right), v to body z (down); ``fov`` is the horizontal field of view [rad]."""

    def __init__(
        self, *, offset=(0.5, 0.0, 0.0), fov: float = math.radians(70.0), width: int = 320, height: int = 200
    ) -> None:
        self.offset = as_vector(offset, 3, "offset")
        self.fov = as_scalar(fov, "fov", positive=True)
        if not self.fov < math.pi:
            raise TaskqpError(f"camera fov must be in (0, pi) rad, got {fov}")
        self.width, self.height = int(width), int(height)
        self.focal = 0.5 * self.width / math.tan(0.5 * self.fov)

    def pose(self, state) -> tuple[np.ndarray, np.ndarray]:
        """(eye [m], R_IB): the camera centre and its axes (x forward, y right, z down) in I."""
        R = state.R_IB
        return state.position + R @ self.offset, R

    def project(self, state, point) -> tuple[float, float] | None:
        """Pixel (u, v) of an inertial point, None when behind the camera."""
        eye, R = self.pose(state)
        p = R.T @ (as_vector(point, 3, "point") - eye)
        if p[0] <= 1e-9:
            return None
        return 0.5 * self.width + self.focal * p[1] / p[0], 0.5 * self.height + self.focal * p[2] / p[0]
