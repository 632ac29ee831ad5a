"""The motion planner, step 1 of the global planner (thesis §5.1.3, Fig. 5.2): OMPL RRT-Connect
on the end-effector position, shortcut, re-checked and B-spline smoothed; every check of the
result is dense and independent of OMPL's (:func:`path_clearance`); seeded (docs/planning.md).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from robots.validation import as_vector
from taskqp.planning.scene import Box, Scene, Sphere, densify

ou.setLogLevel(ou.LOG_WARN)

#: Spacing [m] of the dense, OMPL-independent clearance checks.
DENSE_STEP = 0.005


@dataclass(frozen=True)
class CartesianConfig:
    """Margins [m] are clearances of the end-effector point from obstacle / wall surfaces:
    ``margin`` inflates them for OMPL; ``check_margin`` (smaller) is what the dense check of the
    result requires. Within ``escape`` [m] of a start (or goal) that lies closer than that, e.g.
    a re-plan from a state the local planner is holding at an obstacle's safety distance, the
    margins shrink to the room there, never below ``min_margin`` (contact is 0.04 m).
    ``range`` is RRT-Connect's extension step [m], ``resolution`` OMPL's motion-check step [m]."""

    margin: float = 0.17
    check_margin: float = 0.15
    wall_margin: float = 0.12
    wall_check_margin: float = 0.10
    min_margin: float = 0.05
    escape: float = 0.2
    time_limit: float = 0.5
    range: float = 0.15
    resolution: float = 0.005
    bspline_steps: int = 3
    max_recoveries: int = 16


@dataclass(frozen=True)
class KeepOut:
    """A sphere the end-effector path must avoid (a region where an IK-check failed)."""

    centre: tuple[float, float, float]
    radius: float


@dataclass
class CartesianPath:
    """The motion planner's result: ``ok``; the paths (N, 3) after each stage; how many states
    were recovered after shortcutting / smoothing; the clearances actually enforced; timings [s]."""

    ok: bool
    status: str
    raw: np.ndarray | None = None
    shortcut: np.ndarray | None = None
    smoothed: np.ndarray | None = None
    recovered: int = 0
    smoothing_kept: bool = False
    margin: float = 0.0
    check_margin: float = 0.0
    times: dict = field(default_factory=dict)


@dataclass(frozen=True)
class _Margins:
    """Clearances [m] a point must keep from obstacles and walls: ``full`` ones, and smaller ones
    within ``escape`` of each end (start, goal) when that end lies closer (CartesianConfig)."""

    ends: tuple[tuple[float, float, float], ...]
    escape: float
    obstacle: tuple[float, ...]  # everywhere, then near each end
    wall: tuple[float, ...]

    def at(self, x: float, y: float, z: float) -> tuple[float, float]:
        """(obstacle, wall) margin at one point, in pure Python for OMPL's validity checker."""
        for k, (ex, ey, ez) in enumerate(self.ends, start=1):
            if (x - ex) ** 2 + (y - ey) ** 2 + (z - ez) ** 2 < self.escape**2:
                return self.obstacle[k], self.wall[k]
        return self.obstacle[0], self.wall[0]

    def deficit(self, points: np.ndarray, nearest: np.ndarray, wall: np.ndarray) -> np.ndarray:
        """How far each point's clearances are above its margins (negative: too close)."""
        obstacle_margin = np.full(points.shape[0], self.obstacle[0])
        wall_margin = np.full(points.shape[0], self.wall[0])
        for k, end in reversed(list(enumerate(self.ends, start=1))):
            near = np.linalg.norm(points - np.asarray(end), axis=1) < self.escape
            obstacle_margin[near], wall_margin[near] = self.obstacle[k], self.wall[k]
        return np.minimum(nearest - obstacle_margin, wall - wall_margin)


def _end_margins(
    full: float, check: float, rooms: list[float]
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(planning, check) margins: everywhere, then near each end with the room it has."""
    plan = (full, *(min(full, room - 1e-3) for room in rooms))
    return plan, (check, *(min(check, m - 0.01) for m in plan[1:]))


def _clearance_function(scene: Scene, keep_out=()):
    """Pure-Python clearance of one point from every obstacle (and keep-out sphere) and from
    every wall: ~1 us a call, since OMPL calls it thousands of times."""
    spheres = [(*o.centre.tolist(), o.radius) for o in scene.obstacles if isinstance(o, Sphere)]
    spheres += [(*k.centre, k.radius) for k in keep_out]
    boxes = [(*o.centre.tolist(), *o.half_extents.tolist()) for o in scene.obstacles if isinstance(o, Box)]
    walls = [(*w.point.tolist(), *w.normal.tolist()) for w in scene.walls]
    sqrt = math.sqrt

    def clearance(x: float, y: float, z: float) -> tuple[float, float]:
        nearest = math.inf
        for cx, cy, cz, r in spheres:
            d = sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) - r
            nearest = d if d < nearest else nearest
        for cx, cy, cz, hx, hy, hz in boxes:
            qx, qy, qz = abs(x - cx) - hx, abs(y - cy) - hy, abs(z - cz) - hz
            outside = sqrt(max(qx, 0.0) ** 2 + max(qy, 0.0) ** 2 + max(qz, 0.0) ** 2)
            d = outside + min(max(qx, qy, qz), 0.0)
            nearest = d if d < nearest else nearest
        wall = math.inf
        for px, py, pz, nx, ny, nz in walls:
            d = (x - px) * nx + (y - py) * ny + (z - pz) * nz
            wall = d if d < wall else wall
        return nearest, wall

    return clearance


def path_clearance(
    path, scene: Scene, keep_out=(), step: float = DENSE_STEP
) -> tuple[np.ndarray, np.ndarray]:
    """Dense, OMPL-independent clearances along a path.

    Args:
        path: (N, 3) way-points [m].
        scene: the obstacles and walls.
        keep_out: :class:`KeepOut` spheres counted as obstacles.
        step: resampling step [m].

    Returns:
        (obstacle clearance, wall clearance) [m], (M,) each: at every resampled point the minimum
        over the obstacles (and keep-out spheres) and over the walls.
    """
    points = densify(path, step)
    obstacles = scene.obstacle_clearances(points)
    if keep_out:
        centres = np.array([k.centre for k in keep_out])
        radii = np.array([k.radius for k in keep_out])
        extra = np.linalg.norm(points[:, None, :] - centres[None], axis=2) - radii
        obstacles = np.concatenate((obstacles, extra), axis=1)
    nearest = obstacles.min(axis=1) if obstacles.shape[1] else np.full(points.shape[0], np.inf)
    walls = scene.wall_clearances(points)
    wall = walls.min(axis=1) if walls.shape[1] else np.full(points.shape[0], np.inf)
    return nearest, wall


class CartesianPlanner:
    """``CartesianPlanner(config).plan(start, goal, scene, seed)`` -> :class:`CartesianPath`."""

    def __init__(self, config: CartesianConfig | None = None) -> None:
        self.config = config or CartesianConfig()

    def plan(self, start, goal, scene: Scene, *, seed: int = 1, keep_out=()) -> CartesianPath:
        """Plan, shortcut, re-check and smooth an end-effector path (module doc).

        Args:
            start: start position (3,) [m].
            goal: goal position (3,) [m].
            scene: the obstacles, walls and workspace.
            seed: OMPL's random seed (a seed gives the same path).
            keep_out: :class:`KeepOut` spheres the path must avoid.

        Returns:
            The :class:`CartesianPath`; ``ok`` False with ``status`` saying why when no path is found.
        """
        cfg = self.config
        start, goal = as_vector(start, 3, "start"), as_vector(goal, 3, "goal")
        clearance = _clearance_function(scene, keep_out)
        workspace = scene.workspace
        for name, p in (("start", start), ("goal", goal)):
            if not bool(workspace.contains(p)):
                return CartesianPath(
                    False, f"{name} {np.round(p, 3).tolist()} is outside the workspace bounds"
                )
        rooms = [clearance(*start), clearance(*goal)]
        if min(min(room) for room in rooms) < cfg.min_margin:
            return CartesianPath(
                False, f"start or goal closer than {cfg.min_margin} m to an obstacle or wall"
            )
        ends = (tuple(start), tuple(goal))
        plan_obstacle, check_obstacle = _end_margins(cfg.margin, cfg.check_margin, [r[0] for r in rooms])
        plan_wall, check_wall = _end_margins(cfg.wall_margin, cfg.wall_check_margin, [r[1] for r in rooms])
        plan = _Margins(ends, cfg.escape, plan_obstacle, plan_wall)
        check = _Margins(ends, cfg.escape, check_obstacle, check_wall)

        def valid(state) -> bool:
            x, y, z = state[0], state[1], state[2]
            nearest, wall = clearance(x, y, z)
            obstacle_margin, wall_margin = plan.at(x, y, z)
            return bool(nearest >= obstacle_margin and wall >= wall_margin)  # OMPL needs a Python bool

        times = {}
        begin = time.perf_counter()
        ou.setLogLevel(ou.LOG_NONE)  # setSeed logs an error once sampling has started: harmless here
        ou.RNG.setSeed(max(int(seed), 1))
        ou.setLogLevel(ou.LOG_WARN)
        space = ob.RealVectorStateSpace(3)
        bounds = ob.RealVectorBounds(3)
        for axis in range(3):
            bounds.setLow(axis, float(workspace.low[axis]))
            bounds.setHigh(axis, float(workspace.high[axis]))
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        setup.setStateValidityChecker(valid)
        si = setup.getSpaceInformation()
        si.setStateValidityCheckingResolution(cfg.resolution / space.getMaximumExtent())
        planner = og.RRTConnect(si)
        planner.setRange(cfg.range)
        setup.setPlanner(planner)
        setup.setStartAndGoalStates(self._state(space, start), self._state(space, goal))
        status = setup.solve(cfg.time_limit)
        times["rrt_connect_s"] = time.perf_counter() - begin
        if not setup.haveExactSolutionPath():
            return CartesianPath(
                False, f"RRT-Connect found no path in {cfg.time_limit} s ({status})", times=times
            )
        path = setup.getSolutionPath()
        raw = self._array(path)

        begin = time.perf_counter()
        simplifier = og.PathSimplifier(si)
        simplifier.ropeShortcutPath(path)
        simplifier.partialShortcutPath(path)
        shortcut, recovered = self._recover(self._array(path), raw, scene, keep_out, check)
        times["shortcut_s"] = time.perf_counter() - begin

        begin = time.perf_counter()
        smooth_path = self._path(si, space, shortcut)
        simplifier.smoothBSpline(smooth_path, cfg.bspline_steps)
        smoothed = self._array(smooth_path)
        kept = self._clear(smoothed, scene, keep_out, check)
        if not kept:  # smoothing cut a corner: recover from the shortcut path
            smoothed, extra = self._recover(smoothed, shortcut, scene, keep_out, check)
            recovered += extra
        times["smoothing_s"] = time.perf_counter() - begin
        ok = self._clear(smoothed, scene, keep_out, check)
        status = "ok" if ok else "no path kept the clearance after shortcut and smoothing"
        return CartesianPath(
            ok, status, raw, shortcut, smoothed, recovered, kept, plan.obstacle[0], check.obstacle[0], times
        )

    @staticmethod
    def _clear(path: np.ndarray, scene, keep_out, margins: _Margins) -> bool:
        """The dense, OMPL-independent check of a path against the margins."""
        nearest, wall = path_clearance(path, scene, keep_out)
        return bool(margins.deficit(densify(path, DENSE_STEP), nearest, wall).min() >= 0.0)

    def _recover(
        self, path: np.ndarray, reference: np.ndarray, scene, keep_out, margins: _Margins
    ) -> tuple[np.ndarray, int]:
        """Re-check each segment of ``path`` densely; where one breaks the clearance, insert the
        state of ``reference`` (an earlier, valid stage) nearest to the worst point, and
        re-check the two halves; after ``max_recoveries`` insertions fall back to ``reference``."""
        dense_reference = densify(reference, DENSE_STEP)
        result, recovered = [path[0]], 0
        pending = [(path[i], path[i + 1]) for i in range(len(path) - 1)][::-1]
        while pending:
            a, b = pending.pop()
            segment = np.array([a, b])
            nearest, wall = path_clearance(segment, scene, keep_out)
            dense = densify(segment, DENSE_STEP)
            bad = margins.deficit(dense, nearest, wall)
            if bad.min() >= 0.0:
                result.append(b)
                continue
            recovered += 1
            if recovered > self.config.max_recoveries:
                return reference.copy(), recovered
            worst = dense[int(np.argmin(bad))]
            state = dense_reference[int(np.argmin(np.linalg.norm(dense_reference - worst, axis=1)))]
            if np.allclose(state, a) or np.allclose(state, b):
                return reference.copy(), recovered
            pending += [(state, b), (a, state)]
        return np.array(result), recovered

    @staticmethod
    def _state(space, p):
        state = space.allocState()
        for axis in range(3):
            state[axis] = float(p[axis])
        return state

    @classmethod
    def _path(cls, si, space, points: np.ndarray):
        path = og.PathGeometric(si)
        for p in points:
            path.append(cls._state(space, p))
        return path

    @staticmethod
    def _array(path) -> np.ndarray:
        return np.array([[path.getState(i)[k] for k in range(3)] for i in range(path.getStateCount())])
