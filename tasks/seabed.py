"""Altitude above the seabed: seabed models and the auto-altitude / minimum-altitude tasks (§4.3.1).

The seabed is a surface z = d(x, y) in the inertial NED frame (d is the seabed's depth, positive
down). The altitude of a robot point p is measured vertically, h = d(p_x, p_y) - p_z, so its
Jacobian includes the seabed slope: J_h = [dd/dx, dd/dy, -1] J_pos. On a flat seabed this is
the thesis' altitude task (minus the third row of J_pos).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.validation import as_scalar, as_vector
from tasks.base import EqualityTask, SetBasedTask, Thresholds

#: Default activation margin of :class:`MinimumAltitude` above its minimum [m].
DEFAULT_ALTITUDE_ACTIVATION_MARGIN = 0.5

_OUTSIDE = ("error", "clamp")


class Seabed(ABC):
    """A seabed model: depth d(x, y) [m] (NED) and its gradient [dd/dx, dd/dy]."""

    @abstractmethod
    def depth(self, x: float, y: float) -> float:
        """Seabed depth below a point.

        Args:
            x, y: horizontal position [m], inertial NED frame.

        Returns:
            The depth d(x, y) [m] (NED z of the seabed).
        """

    @abstractmethod
    def gradient(self, x: float, y: float) -> np.ndarray:
        """The depth's horizontal gradient.

        Args:
            x, y: horizontal position [m].

        Returns:
            [dd/dx, dd/dy] (2,) [m/m].
        """


class FlatSeabed(Seabed):
    """A horizontal seabed at a constant depth [m]."""

    def __init__(self, depth: float) -> None:
        self._depth = as_scalar(depth, "seabed depth")

    def depth(self, x: float, y: float) -> float:
        """The constant depth [m] (``x``, ``y`` [m] ignored).

        Args:
            x, y: horizontal position [m].

        Returns:
            The depth [m].
        """
        return self._depth

    def gradient(self, x: float, y: float) -> np.ndarray:
        """Zero: a flat seabed.

        Args:
            x, y: horizontal position [m].

        Returns:
            [0, 0].
        """
        return np.zeros(2)

    def __repr__(self) -> str:
        return f"FlatSeabed(depth={self._depth})"


class HeightMap(Seabed):
    """A gridded seabed, bilinear in each cell: ``depths[i, j]`` is d(x[i], y[j]) [m].

    ``x`` and ``y`` are strictly increasing grid coordinates (at least two each). Outside the
    grid, ``outside="error"`` (default) raises a TaskqpError naming the point and the grid's
    extent; ``outside="clamp"`` evaluates at the nearest point of the grid's edge, so the depth
    is constant across the border and the gradient's component across it is zero.
    The gradient is the cell's own (one-sided on a grid line, where bilinear
    interpolation has a kink).
    """

    def __init__(self, x, y, depths, *, outside: str = "error") -> None:
        self.x = _grid_axis(x, "x")
        self.y = _grid_axis(y, "y")
        depths = np.asarray(depths, dtype=float)
        if depths.shape != (self.x.size, self.y.size):
            raise TaskqpError(
                f"height map depths must have shape (len(x), len(y)) = {(self.x.size, self.y.size)}, got {depths.shape}"
            )
        if not np.all(np.isfinite(depths)):
            raise TaskqpError("height map depths must be finite (no NaN or inf)")
        if outside not in _OUTSIDE:
            raise TaskqpError(f"outside must be one of {', '.join(_OUTSIDE)}, got {outside!r}")
        self.depths = depths.copy()
        self.depths.setflags(write=False)
        self.outside = outside

    def _cell(self, x: float, y: float) -> tuple[int, int, float, float, bool, bool]:
        """Cell indices, local coordinates in [0, 1], and whether x / y were clamped."""
        inside_x = self.x[0] <= x <= self.x[-1]
        inside_y = self.y[0] <= y <= self.y[-1]
        if not (inside_x and inside_y) and self.outside == "error":
            raise TaskqpError(
                f"point (x={x:.6g}, y={y:.6g}) is outside the height map: x in [{self.x[0]:g}, {self.x[-1]:g}], "
                f"y in [{self.y[0]:g}, {self.y[-1]:g}] (extend the grid, or build it with outside='clamp')"
            )
        x = min(max(x, self.x[0]), self.x[-1])
        y = min(max(y, self.y[0]), self.y[-1])
        i = int(np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, self.x.size - 2))
        j = int(np.clip(np.searchsorted(self.y, y, side="right") - 1, 0, self.y.size - 2))
        tx = (x - self.x[i]) / (self.x[i + 1] - self.x[i])
        ty = (y - self.y[j]) / (self.y[j + 1] - self.y[j])
        return i, j, tx, ty, not inside_x, not inside_y

    def depth(self, x: float, y: float) -> float:
        """Bilinear interpolation of the grid (clamped to its edges).

        Args:
            x, y: horizontal position [m].

        Returns:
            The depth [m].
        """
        i, j, tx, ty, _, _ = self._cell(x, y)
        d = self.depths
        return float(
            (1 - tx) * (1 - ty) * d[i, j]
            + tx * (1 - ty) * d[i + 1, j]
            + (1 - tx) * ty * d[i, j + 1]
            + tx * ty * d[i + 1, j + 1]
        )

    def gradient(self, x: float, y: float) -> np.ndarray:
        """Gradient of the bilinear interpolation (0 along an axis clamped at the edge).

        Args:
            x, y: horizontal position [m].

        Returns:
            [dd/dx, dd/dy] (2,) [m/m].
        """
        i, j, tx, ty, clamped_x, clamped_y = self._cell(x, y)
        d = self.depths
        ddx = ((1 - ty) * (d[i + 1, j] - d[i, j]) + ty * (d[i + 1, j + 1] - d[i, j + 1])) / (
            self.x[i + 1] - self.x[i]
        )
        ddy = ((1 - tx) * (d[i, j + 1] - d[i, j]) + tx * (d[i + 1, j + 1] - d[i + 1, j])) / (
            self.y[j + 1] - self.y[j]
        )
        return np.array([0.0 if clamped_x else ddx, 0.0 if clamped_y else ddy])

    def __repr__(self) -> str:
        x, y = self.x, self.y
        return f"HeightMap({x.size}x{y.size}, x in [{x[0]:g}, {x[-1]:g}], y in [{y[0]:g}, {y[-1]:g}])"


def _grid_axis(values, name: str) -> np.ndarray:
    axis = as_vector(values, None, f"height map {name}")
    if axis.size < 2 or not np.all(np.diff(axis) > 0):
        raise TaskqpError(f"height map {name} must be strictly increasing with at least 2 values, got {axis}")
    axis = axis.copy()
    axis.setflags(write=False)
    return axis


class _AltitudeValue:
    """h = d(p_x, p_y) - p_z of a point fixed on a robot frame, J = [grad d, -1] J_pos."""

    robot: UVMS

    def _init_altitude(self, robot: UVMS, seabed: Seabed, frame: str, point) -> None:
        if not isinstance(seabed, Seabed):
            raise TaskqpError(
                f"seabed must be a tasks.Seabed (FlatSeabed, HeightMap), got {type(seabed).__name__}"
            )
        robot.frame_id(frame)
        self.seabed = seabed
        self.frame = frame
        self.point = None if point is None else as_vector(point, 3, "point")

    def value(self, state) -> np.ndarray:
        p = self.robot.point_position(state, self.frame, self.point)
        return np.array([self.seabed.depth(p[0], p[1]) - p[2]])

    def jacobian(self, state) -> np.ndarray:
        p = self.robot.point_position(state, self.frame, self.point)
        direction = np.append(self.seabed.gradient(p[0], p[1]), -1.0)
        return (direction @ self.robot.point_jacobian(state, self.frame, self.point))[None, :]


def _default_frame(robot: UVMS, frame: str | None) -> str:
    return frame if frame is not None else ("vehicle" if robot.floating else "ee")


class Altitude(_AltitudeValue, EqualityTask):
    """Altitude above the seabed [m] of a robot point, m = 1, equality (auto-altitude, §4.3.1).

    ``frame`` defaults to the vehicle frame (the end-effector on a fixed base); ``point`` is an
    offset on it (e.g. the vehicle's bottom). ``target`` is the desired altitude.
    """

    def __init__(
        self,
        robot: UVMS,
        seabed: Seabed,
        target,
        *,
        frame: str | None = None,
        point=None,
        gain=1.0,
        name: str | None = None,
    ) -> None:
        frame = _default_frame(robot, frame)
        self._init_altitude(robot, seabed, frame, point)
        super().__init__(robot, 1, name or f"{frame}_altitude", target, gain)


class MinimumAltitude(_AltitudeValue, SetBasedTask):
    """Minimum altitude above the seabed [m], set-based, m = 1 (vehicle altitude limit, §4.3.1).

    ``minimum`` is the safety threshold; the activation threshold is ``activation_margin``
    above it and the physical one at ``physical`` (default 0: touching the seabed).
    """

    def __init__(
        self,
        robot: UVMS,
        seabed: Seabed,
        minimum: float = 1.0,
        *,
        frame: str | None = None,
        point=None,
        activation_margin: float = DEFAULT_ALTITUDE_ACTIVATION_MARGIN,
        physical: float = 0.0,
        gain: float = 1.0,
        name: str | None = None,
    ) -> None:
        frame = _default_frame(robot, frame)
        self._init_altitude(robot, seabed, frame, point)
        thresholds = Thresholds.from_safety(
            lower=minimum, activation_margin=activation_margin, lower_physical=physical
        )
        super().__init__(robot, name or f"{frame}_minimum_altitude", thresholds, gain)
