"""The DexROV manipulation loop (thesis §4.4.2, Fig. 4.25), kinematic: admittance -> STPIK -> robot -> contact.

Each sample (``dt``, 100 Hz by default):

1. the environment advances over the last sample: the gripper moves from the previous to the
   current pose in ``substeps`` (the kinematic robot applies zeta exactly), the contact of
   :mod:`taskqp.interaction.contact` acts on the valve, whose stem turns under its friction
   and stops; the wrist sensor reads the mean contact wrench of the sample;
2. the admittance filter (Eq. 4.40-4.41) turns the requested pose x_r(t) of the schedule and
   the measured wrench into the desired pose x_d, with K_f set by the phase ("rotating": stiff
   about the valve axis); without the filter x_d = x_r;
3. STPIK solves the DexROV hierarchy (:func:`dexrov_hierarchy`) for x_d; the manipulability
   task is disabled while grasping and rotating (§4.4.6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import taskqp
from robots import UVMS
from robots.rotations import rotation_to_quaternion
from robots.validation import as_scalar
from taskqp.errors import TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.interaction.admittance import AdmittanceFilter
from taskqp.interaction.contact import GripperPanelContact
from taskqp.interaction.panel import Panel
from taskqp.interaction.schedule import PHASES, ValveTurningSchedule, rotation_exp
from taskqp.interaction.sensor import WrenchSensor
from taskqp.solvers.stpik.solver import THESIS_OPTIONS
from tasks import EndEffectorPose, ManipulabilityLimit, VehiclePose, VirtualWall, joint_limits
from tasks.end_effector import rotation_vector


@dataclass(frozen=True)
class DexrovWalls:
    """Virtual walls (Eq. 4.36-4.39) of the DexROV set-up.

    Attributes:
        foam_point: a point of the buoyancy-foam face [m], vehicle body frame.
        foam_normal: the face's normal towards the arm's side (body frame; x or y or z axis).
        foam_clearance: minimum distance of the wrist from the foam face [m].
        wrist_offset: the wrist point watched by the foam wall, in EE coordinates [m].
        panel_clearance: minimum distance of the EE origin from the estimated panel plane [m].
    """

    foam_point: tuple[float, float, float] = (0.0, 0.05, 0.0)
    foam_normal: tuple[float, float, float] = (0.0, 1.0, 0.0)
    foam_clearance: float = 0.10
    wrist_offset: tuple[float, float, float] = (0.0, 0.0, -0.15)
    panel_clearance: float = 0.012


def _plane_points(point: np.ndarray, normal: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Three points of the plane through ``point`` with unit ``normal``, ordered so Eq. (4.38) gives +normal."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a = np.cross(normal, helper)
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    return point, point + a, point + b  # a x b = normal


def dexrov_hierarchy(
    robot: UVMS,
    panel_estimate: Panel,
    station: tuple[np.ndarray, np.ndarray],
    *,
    walls: DexrovWalls | None = None,
    joint_margin: float = 0.1,
    manipulability_minimum: float = 0.03,
    ee_gain: float = 4.0,
) -> Hierarchy:
    """The DexROV hierarchy on a floating UVMS (§4.4.3): safety, station keeping, end-effector pose.

    Level 0 (safety): a joint limit per bounded joint (safety ``joint_margin`` rad inside the
    arm's limits, which are the physical ones), the buoyancy-foam wall (attached to the vehicle,
    on the wrist point) and the panel wall (the estimated panel plane, on the EE origin), and
    the manipulability minimum ``manipulability_minimum`` (Eq. 4.33; the loop disables it while
    turning). Level 1: the vehicle holding ``station`` = (position, quaternion). Level 2: the
    end-effector pose ``ee_pose`` (its target is set by the loop).
    """
    if not robot.floating:
        raise TaskqpError("dexrov_hierarchy needs a floating UVMS (the arm on a vehicle holding station)")
    walls = walls or DexrovWalls()
    foam_normal = np.asarray(walls.foam_normal, dtype=float)
    foam = VirtualWall(
        robot,
        *_plane_points(np.asarray(walls.foam_point, dtype=float), foam_normal / np.linalg.norm(foam_normal)),
        frame="ee",
        point=walls.wrist_offset,
        attached_to="vehicle",
        minimum=walls.foam_clearance,
        activation_margin=0.03,
        name="foam_wall",
    )
    panel_wall = VirtualWall(
        robot,
        *_plane_points(panel_estimate.centre, panel_estimate.normal),
        frame="ee",
        minimum=walls.panel_clearance,
        activation_margin=0.004,
        name="panel_wall",
    )
    manipulability = ManipulabilityLimit(robot, manipulability_minimum, name="manipulability")
    safety = [*joint_limits(robot, joint_margin), foam, panel_wall, manipulability]
    station_task = VehiclePose(robot, station, gain=1.0, name="station_keeping")
    p, R = robot.frame_pose(robot.neutral_state())
    ee = EndEffectorPose(robot, (p.copy(), R.copy()), gain=ee_gain, name="ee_pose")
    return Hierarchy([safety, station_task, ee])


#: Gap [m] beyond which the environment step skips the contact (broad phase): more than the
#: gripper can travel in one sample at the arm's speeds.
FAR_GAP = 0.02


class _DesiredPose:
    """The EE task's reference: the loop writes x_d and its twist here every sample."""

    def __init__(self, pose: np.ndarray) -> None:
        self.pose = pose
        self.twist = np.zeros(6)

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        return self.pose, self.twist


@dataclass
class InteractionLog:
    """Per-sample arrays of one manipulation run (the kinematic log is ``simulation``)."""

    t: np.ndarray
    phase: np.ndarray  # index into PHASES
    requested: np.ndarray  # x_r [p, Q] (n x 7)
    desired: np.ndarray  # x_d [p, Q]
    actual: np.ndarray  # EE [p, Q]
    reading: np.ndarray  # sensor frame [f, tau] (n x 6)
    valve_angle: np.ndarray
    valve_torque: np.ndarray
    panel_penetration: np.ndarray
    handle_penetration: np.ndarray
    manipulability_enabled: np.ndarray  # bool: the manipulability task in the hierarchy (§4.4.6)
    simulation: taskqp.SimulationLog | None = None

    def kinematics(self) -> taskqp.SimulationLog:
        """The kinematic log of the run (task values, joints, activation)."""
        if self.simulation is None:
            raise TaskqpError(
                "this InteractionLog has no kinematic log yet: it is filled by ManipulationLoop.run"
            )
        return self.simulation

    @classmethod
    def allocate(cls, steps: int) -> InteractionLog:
        return cls(
            t=np.zeros(steps),
            phase=np.zeros(steps, dtype=int),
            requested=np.zeros((steps, 7)),
            desired=np.zeros((steps, 7)),
            actual=np.zeros((steps, 7)),
            reading=np.zeros((steps, 6)),
            valve_angle=np.zeros(steps),
            valve_torque=np.zeros(steps),
            panel_penetration=np.zeros(steps),
            handle_penetration=np.zeros(steps),
            manipulability_enabled=np.zeros(steps, dtype=bool),
        )


class ManipulationLoop:
    """One "turn the valve" run: see the module doc.

    Args:
        robot: the floating UVMS.
        hierarchy: from :func:`dexrov_hierarchy` (task names ``ee_pose``, ``manipulability``).
        panel: the real panel (contact and valve dynamics).
        schedule: the requested trajectory, built on the estimated panel.
        admittance: the filter, or None to pass x_r straight to STPIK.
        sensor: the wrist sensor.
        dt: sampling time [s]; substeps: environment sub-steps per sample.
        damping: STPIK damping strategy (name or object).
    """

    def __init__(
        self,
        robot: UVMS,
        hierarchy: Hierarchy,
        panel: Panel,
        schedule: ValveTurningSchedule,
        *,
        admittance: AdmittanceFilter | None,
        sensor: WrenchSensor | None = None,
        dt: float = 0.01,
        substeps: int = 5,
        damping=None,
    ) -> None:
        self.robot = robot
        self.hierarchy = hierarchy
        self.panel = panel
        self.schedule = schedule
        self.admittance = admittance
        self.sensor = sensor or WrenchSensor()
        self.dt = as_scalar(dt, "dt", positive=True)
        if admittance is not None and abs(admittance.dt - self.dt) > 1e-12:
            raise TaskqpError(f"admittance dt {admittance.dt} must equal the loop's dt {self.dt}")
        if not isinstance(substeps, int) or substeps < 1:
            raise TaskqpError(f"substeps must be an integer >= 1, got {substeps!r}")
        self.substeps = substeps
        self.contact = GripperPanelContact(panel)
        self.solver = taskqp.STPIK(hierarchy, damping=damping, **THESIS_OPTIONS)  # thesis §4.4.2
        ee = hierarchy.task("ee_pose")
        if not isinstance(ee, EndEffectorPose):
            raise TaskqpError(f"the hierarchy's 'ee_pose' task must be a tasks.EndEffectorPose, got {ee!r}")
        self._ee = ee

    def _advance_environment(self, previous, current, opening: tuple[float, float]) -> np.ndarray:
        """Step the valve over one sample with the gripper moving from ``previous`` to ``current``
        (EE (p, R) pairs); returns the mean contact wrench on the gripper and the last contact."""
        p0, R0 = previous
        p1, R1 = current
        gap = min(self.contact.clearance(p0, max(opening)), self.contact.clearance(p1, max(opening)))
        if gap > FAR_GAP:  # broad phase: out of reach, the valve is left to its friction
            self.contact.release()
            self.panel.valve.step(0.0, self.dt)
            return np.concatenate((np.zeros(7), [-gap, -gap]))
        rotation = rotation_vector(R1 @ R0.T)
        twist = np.concatenate(((p1 - p0) / self.dt, rotation / self.dt))
        h = self.dt / self.substeps
        force, torque = np.zeros(3), np.zeros(3)
        panel_pen = handle_pen = -np.inf
        valve_torque = 0.0
        for i in range(1, self.substeps + 1):
            s = i / self.substeps
            p = p0 + s * (p1 - p0)
            R = rotation_exp(s * rotation) @ R0
            opening_now = opening[0] + s * (opening[1] - opening[0])
            result = self.contact.evaluate(p, R, twist, opening_now, (opening[1] - opening[0]) / self.dt)
            self.panel.valve.step(result.valve_torque, h)
            # the wrench about the current EE origin
            force += result.force / self.substeps
            torque += (result.torque + np.cross(p - p1, result.force)) / self.substeps
            valve_torque += result.valve_torque / self.substeps
            panel_pen = max(panel_pen, result.panel_penetration)
            handle_pen = max(handle_pen, result.handle_penetration)
        return np.concatenate((force, torque, [valve_torque, panel_pen, handle_pen]))

    def run(self, state, *, progress=None, label: str = "valve-turning") -> InteractionLog:
        """Run the whole schedule from ``state``; returns the :class:`InteractionLog`."""
        schedule = self.schedule
        steps = int(round(schedule.duration / self.dt))
        log = InteractionLog.allocate(steps)
        pose_r = schedule.requested(0.0)[0]
        desired = _DesiredPose(pose_r)
        self._ee.set_target(desired)
        previous: dict = {}
        manipulability_on = True

        def on_step(t: float, state) -> None:
            nonlocal manipulability_on
            k = int(round(t / self.dt))
            p, R = self.robot.frame_pose(state)
            p, R = p.copy(), R.copy()
            pose_r, twist_r, opening, _ = schedule.requested(t)
            if previous:
                env = self._advance_environment(previous["pose"], (p, R), (previous["opening"], opening))
            else:
                env = np.concatenate((np.zeros(7), [-np.inf, -np.inf]))
            reading = self.sensor.measure(env[:3], env[3:6], p, R)
            phase = schedule.phase(t)
            if self.admittance is not None:
                self.admittance.set_selection("rotating" if phase == "rotating" else "approach")
                output = self.admittance.step(pose_r, twist_r, self.sensor.to_end_effector(reading, p, R))
                desired.pose, desired.twist = output.pose, output.twist
            else:
                desired.pose, desired.twist = pose_r, twist_r
            wanted = phase in ("approach", "release")
            if wanted != manipulability_on:
                (self.hierarchy.enable if wanted else self.hierarchy.disable)("manipulability")
                manipulability_on = wanted
            log.t[k] = t
            log.phase[k] = PHASES.index(phase)
            log.requested[k] = pose_r
            log.desired[k] = desired.pose
            log.actual[k] = np.concatenate((p, rotation_to_quaternion(R)))
            log.reading[k] = reading
            log.valve_angle[k] = self.panel.valve.angle
            log.valve_torque[k] = env[6]
            log.panel_penetration[k] = env[7]
            log.handle_penetration[k] = env[8]
            log.manipulability_enabled[k] = manipulability_on
            previous["pose"], previous["opening"] = (p, R), opening

        log.simulation = taskqp.simulate(
            self.solver, state, schedule.duration, dt=self.dt, on_step=on_step, progress=progress, label=label
        )
        return log


__all__ = [
    "DexrovWalls",
    "InteractionLog",
    "ManipulationLoop",
    "dexrov_hierarchy",
]
