"""The assistive control framework of thesis §4.3: operator commands, task toggles and their rules.

The hierarchy (level 0 highest), every task built once and enabled/disabled at run time (§4.3.2:
enabling is not set-based activation, which STPIK decides each step):

0. roll and pitch limits (set-based, always on);  1. tether yaw limit on the unwrapped yaw
   (set-based, always on: the tether allows ``tether_turns`` turns either way);
2. obstacle avoidance (SB), fed by the frontal laser scanner's nearest return;
3. minimum altitude (auto-altitude SB), fed by the altimeter;
4. auto-altitude (EB);  5. auto-depth (EB);  6. attitude (EB);  7. field of view (EB);
8. heading (EB);  9. the operator's velocity command in the inertial, body or yaw-only frame
   (exactly one of the three enabled).

Rules (§4.3.2-4.3.3): attitude and field of view both act on the angular components, so
enabling one disables the other; auto-depth and auto-altitude act on the same component, so
enabling one disables the other; and while auto-depth is requested, the framework switches to
auto-altitude on its own when holding the desired depth would bring the vehicle below the
minimum altitude over the seabed it measures, and back when the seabed falls away again
(Fig. 4.14). Roll/pitch/yaw limits cannot be disabled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import taskqp
from robots.validation import as_vector
from taskqp.errors import TaskqpError
from taskqp.operator.scenario import Scenario, default_scenario, vehicle_only
from taskqp.operator.sensors import (
    Altimeter,
    AltimeterReading,
    Camera,
    DepthMeter,
    LaserScan,
    PlanarLaserScanner,
)
from taskqp.operator.telemetry import SpinCounter, TaskClock
from tasks import (
    COMMAND_FRAMES,
    Altitude,
    FieldOfView,
    MinimumAltitude,
    Obstacle,
    ObstacleDistance,
    PitchLimit,
    RollLimit,
    Seabed,
    Thresholds,
    VehicleAngleLimit,
    VehicleAttitude,
    VehicleDepth,
    VehicleHeading,
    VehicleVelocity,
)

#: Operator-toggled tasks: key -> (hierarchy task name, "EB" equality-based or "SB" set-based).
TOGGLES = {
    "obstacle_avoidance": ("obstacle_avoidance", "SB"),
    "minimum_altitude": ("minimum_altitude", "SB"),
    "auto_altitude": ("auto_altitude", "EB"),
    "auto_depth": ("auto_depth", "EB"),
    "attitude": ("attitude", "EB"),
    "field_of_view": ("field_of_view", "EB"),
    "heading": ("heading", "EB"),
}
#: Pairs that are never enabled together (enabling one disables the other).
EXCLUSIVE = {
    "attitude": "field_of_view",
    "field_of_view": "attitude",
    "auto_depth": "auto_altitude",
    "auto_altitude": "auto_depth",
}
ALWAYS_ON = ("roll_limit", "pitch_limit", "yaw_limit")
#: Names of the operator command tasks, one per command frame.
COMMAND_TASKS = {frame: f"operator_{frame}" for frame in COMMAND_FRAMES}

#: Gains of the equality tasks [1/s] and the vehicle velocity limits [m/s, rad/s].
GAIN = 0.6
VELOCITY_LIMITS = np.array([1.0, 1.0, 0.8, 0.6, 0.6, 0.6])
#: Margins [m]: safety below the minimum-altitude / obstacle activation thresholds, the altitude
#: the auto-switch holds above the minimum, and the hysteresis of switching back to depth.
ALTITUDE_SAFETY_MARGIN = 1.0
ALTITUDE_PHYSICAL = 0.5
OBSTACLE_SAFETY_MARGIN = 0.5
OBSTACLE_PHYSICAL = 0.5
SWITCH_MARGIN = 1.0
SWITCH_HYSTERESIS = 1.0
#: Angle-limit margins [rad]: activation inside the limit, physical outside it.
ANGLE_ACTIVATION_MARGIN = 0.05
ANGLE_PHYSICAL_MARGIN = 0.1


@dataclass(frozen=True)
class Parameter:
    """An operator-settable parameter: default, valid range [lo, hi], unit."""

    default: float
    lo: float
    hi: float
    unit: str
    help: str


PARAMETERS = {
    "depth_target": Parameter(100.0, 0.0, 500.0, "m", "auto-depth desired depth"),
    "altitude_target": Parameter(2.0, 0.5, 50.0, "m", "auto-altitude (EB) desired altitude"),
    "minimum_altitude": Parameter(5.0, 2.0, 30.0, "m", "auto-altitude (SB) activation threshold"),
    "obstacle_distance": Parameter(2.0, 1.0, 10.0, "m", "obstacle avoidance activation threshold"),
    "heading_deg": Parameter(0.0, -180.0, 180.0, "deg", "auto-heading desired yaw"),
    "roll_limit_deg": Parameter(45.0, 5.0, 80.0, "deg", "roll limit |phi|"),
    "pitch_limit_deg": Parameter(45.0, 5.0, 80.0, "deg", "pitch limit |theta|"),
    "tether_turns": Parameter(3.0, 1.0, 10.0, "turns", "tether yaw limit either way"),
}


@dataclass(frozen=True)
class OperatorCommand:
    """A joystick command: velocity [m/s, rad/s] (6,) in ``frame`` (tasks.COMMAND_FRAMES)."""

    velocity: np.ndarray
    frame: str = "body"


class SensedSeabed(Seabed):
    """The seabed as the altimeter sees it: locally flat at the depth of the last return [m]."""

    def __init__(self, depth: float) -> None:
        self.measured_depth = float(depth)

    def depth(self, x: float, y: float) -> float:
        return self.measured_depth

    def gradient(self, x: float, y: float) -> np.ndarray:
        return np.zeros(2)


class TetherYawLimit(VehicleAngleLimit):
    """Yaw limit on the unwrapped yaw [rad] (a :class:`SpinCounter` keeps the turns), set-based, m = 1:
    the tether allows ``turns`` full turns either way (§4.3.1: the yaw's only limit is the tether)."""

    def __init__(self, robot, counter: SpinCounter, turns: float, **options) -> None:
        limit = 2.0 * math.pi * turns
        super().__init__(robot, "yaw", -limit, limit, **options)
        self.counter = counter

    def value(self, state) -> np.ndarray:
        return np.array([self.counter.unwrapped(float(state.rpy[2]))])


class AssistiveFramework:
    """The §4.3 framework on a :class:`Scenario`: ``step(state, t)`` senses, applies the switching
    rule, and returns STPIK's report (``report.zeta`` the body-frame reference velocity)."""

    def __init__(
        self,
        scenario: Scenario | None = None,
        *,
        scanner: PlanarLaserScanner | None = None,
        altimeter: Altimeter | None = None,
        depth_meter: DepthMeter | None = None,
        camera: Camera | None = None,
    ) -> None:
        self.scenario = default_scenario() if scenario is None else scenario
        self.robot = vehicle_only(self.scenario.vehicle)
        self.scanner = PlanarLaserScanner() if scanner is None else scanner
        self.altimeter = Altimeter() if altimeter is None else altimeter
        self.depth_meter = DepthMeter() if depth_meter is None else depth_meter
        self.camera = Camera() if camera is None else camera
        self.parameters = {name: p.default for name, p in PARAMETERS.items()}
        self.spins = SpinCounter(float(self.scenario.start_rpy[2]))
        self.clock = TaskClock()
        self.scan: LaserScan | None = None
        self.altitude_reading: AltimeterReading | None = None
        self.depth = float(self.scenario.start_position[2])
        self.frame = "body"
        self.requested: set[str] = set()
        self.switched_to_altitude = False
        self.events: list[tuple[float, str]] = []
        self._sensed_seabed = SensedSeabed(self.scenario.start_position[2] + 10.0)
        self._laser_point = self.scenario.start_position + np.array([1e3, 0.0, 0.0])
        self._build_tasks()
        self.solver = taskqp.STPIK(self.hierarchy, velocity_limits=VELOCITY_LIMITS)
        self._t = 0.0

    # ------------------------------------------------------------------ construction
    def _build_tasks(self) -> None:
        r, p = self.robot, self.parameters
        roll = math.radians(p["roll_limit_deg"])
        pitch = math.radians(p["pitch_limit_deg"])
        margins = {"activation_margin": ANGLE_ACTIVATION_MARGIN, "physical_margin": ANGLE_PHYSICAL_MARGIN}
        self.roll_limit = RollLimit(r, -roll, roll, name="roll_limit", **margins)
        self.pitch_limit = PitchLimit(r, -pitch, pitch, name="pitch_limit", **margins)
        self.yaw_limit = TetherYawLimit(r, self.spins, p["tether_turns"], name="yaw_limit", **margins)
        laser = Obstacle(lambda: self._laser_point, 0.0, name="laser")
        self.obstacle_task = ObstacleDistance(
            r, laser, "vehicle", point=self.scanner.offset, name="obstacle_avoidance", minimum=1.0
        )
        self.minimum_altitude_task = MinimumAltitude(r, self._sensed_seabed, 1.0, name="minimum_altitude")
        self._set_thresholds()
        self.altitude_task = Altitude(
            r, self._sensed_seabed, p["altitude_target"], gain=GAIN, name="auto_altitude"
        )
        self.depth_task = VehicleDepth(r, p["depth_target"], gain=GAIN, name="auto_depth")
        self.attitude_task = VehicleAttitude(r, gain=GAIN, name="attitude")
        self.fov_task = FieldOfView(
            r, lambda: self._fov_point, camera_point=self.camera.offset, gain=GAIN, name="field_of_view"
        )
        self.heading_task = VehicleHeading(r, (0.0, 0.0), gain=GAIN, name="heading")
        self.command_tasks = {f: VehicleVelocity(r, frame=f, name=n) for f, n in COMMAND_TASKS.items()}
        self.fov_target = self.scenario.panel.name
        self.hierarchy = taskqp.Hierarchy(
            [
                [self.roll_limit, self.pitch_limit],
                self.yaw_limit,
                self.obstacle_task,
                self.minimum_altitude_task,
                self.altitude_task,
                self.depth_task,
                self.attitude_task,
                self.fov_task,
                self.heading_task,
                list(self.command_tasks.values()),
            ]
        )
        for name, _ in TOGGLES.values():
            self.hierarchy.disable(name)
        for frame, name in COMMAND_TASKS.items():
            if frame != self.frame:
                self.hierarchy.disable(name)

    @property
    def _fov_point(self) -> np.ndarray:
        return self.scenario.target(getattr(self, "fov_target", self.scenario.panel.name))

    def _set_thresholds(self) -> None:
        h = self.parameters["minimum_altitude"]
        self.minimum_altitude_task.thresholds = Thresholds(
            lower_physical=ALTITUDE_PHYSICAL, lower_safety=h - ALTITUDE_SAFETY_MARGIN, lower_activation=h
        )
        d = self.parameters["obstacle_distance"]
        self.obstacle_task.thresholds = Thresholds(
            lower_physical=min(OBSTACLE_PHYSICAL, d - OBSTACLE_SAFETY_MARGIN),
            lower_safety=d - OBSTACLE_SAFETY_MARGIN,
            lower_activation=d,
        )
        for task, key in ((self.roll_limit, "roll_limit_deg"), (self.pitch_limit, "pitch_limit_deg")):
            limit = math.radians(self.parameters[key])
            task.thresholds = Thresholds.from_safety(
                -limit,
                limit,
                activation_margin=ANGLE_ACTIVATION_MARGIN,
                physical_margin=ANGLE_PHYSICAL_MARGIN,
            )
        if hasattr(self, "yaw_limit"):
            limit = 2.0 * math.pi * self.parameters["tether_turns"]
            self.yaw_limit.thresholds = Thresholds.from_safety(
                -limit,
                limit,
                activation_margin=ANGLE_ACTIVATION_MARGIN,
                physical_margin=ANGLE_PHYSICAL_MARGIN,
            )

    # ------------------------------------------------------------------ operator input
    def enabled(self, key: str) -> bool:
        """Whether the toggle ``key`` (TOGGLES) is in the hierarchy now."""
        return self.hierarchy.is_enabled(_toggle(key)[0])

    def toggle(self, key: str, on: bool) -> list[str]:
        """Enable or disable a task by its toggle key; returns what changed, rules included."""
        name = _toggle(key)[0]
        if not isinstance(on, bool):
            raise TaskqpError(f"toggle {key!r}: 'on' must be true or false, got {on!r}")
        changes = []
        if on:
            other = EXCLUSIVE.get(key)
            if other is not None and (self.enabled(other) or other in self.requested):
                self.requested.discard(other)
                self.hierarchy.disable(_toggle(other)[0])
                changes.append(f"{other} disabled ({key} and {other} are never enabled together)")
            self.requested.add(key)
            if key == "heading" and not self.enabled("heading"):
                self.heading_task.set_target((0.0, math.radians(self.parameters["heading_deg"])))
            if key == "auto_altitude":
                self.altitude_task.set_target(self.parameters["altitude_target"])
            if key in ("auto_depth", "auto_altitude"):
                self.switched_to_altitude = False
            self.hierarchy.enable(name)
            changes.append(f"{key} enabled")
        else:
            self.requested.discard(key)
            if key == "auto_depth" and self.switched_to_altitude:
                self.hierarchy.disable("auto_altitude")
                self.switched_to_altitude = False
                changes.append("auto_altitude disabled (it was holding in place of auto_depth)")
            self.hierarchy.disable(name)
            changes.append(f"{key} disabled")
        self._note(", ".join(changes))
        return changes

    def set_parameter(self, name: str, value) -> str:
        """Set an operator parameter (PARAMETERS), or ``fov_target`` to a scenario target's name."""
        if name == "fov_target":
            self.scenario.target(str(value))  # raises naming the valid targets
            self.fov_target = str(value)
            return self._note(f"field-of-view target: {value}")
        if name not in PARAMETERS:
            raise TaskqpError(f"unknown parameter {name!r}; parameters: {', '.join(PARAMETERS)}, fov_target")
        spec = PARAMETERS[name]
        number = _number(value, name)
        if not spec.lo <= number <= spec.hi:
            raise TaskqpError(f"{name} must be in [{spec.lo:g}, {spec.hi:g}] {spec.unit}, got {number:g}")
        self.parameters[name] = number
        if name == "depth_target":
            self.depth_task.set_target(number)
        elif name == "altitude_target" and not self.switched_to_altitude:
            self.altitude_task.set_target(number)
        elif name == "heading_deg":
            self.heading_task.set_target((0.0, math.radians(number)))
        else:
            self._set_thresholds()
        return self._note(f"{name} = {number:g} {spec.unit}")

    def set_command(self, velocity, frame: str | None = None) -> None:
        """The joystick: a velocity [m/s, rad/s] (6,) in ``frame`` (default: the current frame)."""
        velocity = as_vector(velocity, 6, "command velocity")
        if frame is not None:
            self.set_frame(frame)
        self.command_tasks[self.frame].set_command(velocity)

    def set_frame(self, frame: str) -> None:
        """Switch the command frame (inertial, body, yaw_inertial); the command carries over."""
        if frame not in COMMAND_TASKS:
            raise TaskqpError(f"command frame must be one of {', '.join(COMMAND_TASKS)}, got {frame!r}")
        if frame == self.frame:
            return
        command = self.command_tasks[self.frame].command()
        self.hierarchy.disable(COMMAND_TASKS[self.frame])
        self.frame = frame
        self.command_tasks[frame].set_command(command)
        self.hierarchy.enable(COMMAND_TASKS[frame])
        self._note(f"command frame: {frame}")

    # ------------------------------------------------------------------ the loop
    def sense(self, state) -> None:
        """Read every sensor at ``state`` and feed the tasks (laser -> obstacle, altimeter -> altitude)."""
        sc = self.scenario
        scan = self.scanner.scan(state, sc.obstacles, [sc.panel])
        nearest = scan.nearest
        if nearest is None:
            self._laser_point = state.position + state.R_IB[:, 0] * 1e3
        else:
            self._laser_point = scan.hits[nearest].copy()
        reading = self.altimeter.measure(state, sc.seabed, [sc.panel], sc.obstacles)
        self.scan, self.altitude_reading = scan, reading
        altitude = reading.altitude
        if not math.isfinite(altitude):
            altitude = self.altimeter.max_range
        self._sensed_seabed.measured_depth = float(state.position[2]) + altitude
        self.depth = self.depth_meter.measure(state)

    def _apply_switching(self, t: float) -> None:
        """Fig. 4.14: auto-depth -> auto-altitude when the desired depth would pass the minimum
        altitude over the measured seabed, and back beyond a hysteresis."""
        if "auto_depth" not in self.requested:
            return
        seabed_depth = self._sensed_seabed.measured_depth
        clearance_at_target = seabed_depth - self.parameters["depth_target"]
        minimum = self.parameters["minimum_altitude"]
        if not self.switched_to_altitude and clearance_at_target < minimum + SWITCH_MARGIN:
            self.switched_to_altitude = True
            self.altitude_task.set_target(minimum + SWITCH_MARGIN)
            self.hierarchy.disable("auto_depth")
            self.hierarchy.enable("auto_altitude")
            self._note(
                f"auto-depth -> auto-altitude at {minimum + SWITCH_MARGIN:g} m (seabed {seabed_depth:.1f} m)",
                t,
            )
        elif self.switched_to_altitude and clearance_at_target > minimum + SWITCH_MARGIN + SWITCH_HYSTERESIS:
            self.switched_to_altitude = False
            self.hierarchy.disable("auto_altitude")
            self.hierarchy.enable("auto_depth")
            self.altitude_task.set_target(self.parameters["altitude_target"])
            self._note(f"auto-altitude -> auto-depth at {self.parameters['depth_target']:g} m", t)

    def step(self, state, t: float, dt: float = 0.01):
        """Sense, switch, solve: STPIK's report for ``state`` at time ``t`` [s]; ``dt`` [s] advances
        the time-in-task clocks."""
        self._t = t
        self.spins.update(float(state.rpy[2]))
        self.sense(state)
        self._apply_switching(t)
        report = self.solver.solve(state, t)
        active = {name for name, _ in report.active}
        enabled = [t_.name for level in self.hierarchy.enabled_levels() for t_ in level]
        self.clock.tick(dt, enabled, active)
        self._t = t + dt  # requests until the next step are stamped with its time
        return report

    def _note(self, message: str, t: float | None = None) -> str:
        self.events.append((self._t if t is None else t, message))
        del self.events[:-50]
        return message

    def command_error(self, state, zeta: np.ndarray) -> float:
        """|J zeta - command| of the operator's command task [m/s, rad/s] (how much the assistance
        overrides the pilot: the analogue of Fig. 4.20's position/orientation errors)."""
        task = self.command_tasks[self.frame]
        return float(np.linalg.norm(task.jacobian(state) @ zeta - task.command()))


def _toggle(key: str) -> tuple[str, str]:
    if key not in TOGGLES:
        raise TaskqpError(f"unknown task {key!r}; tasks: {', '.join(TOGGLES)}")
    return TOGGLES[key]


def _number(value, name: str) -> float:
    if isinstance(value, bool):
        raise TaskqpError(f"{name} must be a number, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise TaskqpError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(number):
        raise TaskqpError(f"{name} must be a finite number, got {value!r}")
    return number
