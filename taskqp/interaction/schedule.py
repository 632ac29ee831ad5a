"""The "turn the valve" operation as a requested end-effector trajectory with phases (thesis §4.4.6).

Four steps, as in the DexROV trials: the end-effector reaches a pre-grasp pose aligned with the
(estimated) valve and moves in onto the handle ("approach"); the gripper closes ("grasp");
the valve is turned ``turn`` rad clockwise and back ("rotating"); the gripper opens and the
end-effector returns to its rest pose ("release"). Each motion is a pose segment with a
trapezoidal profile (position on a line, orientation about one fixed axis).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots.rotations import rotation_to_quaternion
from robots.validation import as_scalar
from taskqp.errors import TaskqpError
from taskqp.interaction.panel import Panel
from taskqp.trajectories import trapezoidal
from tasks.end_effector import rotation_vector

PHASES = ("approach", "grasp", "rotating", "release")


def rotation_exp(axis_angle: np.ndarray) -> np.ndarray:
    """exp of so(3): the rotation matrix of the rotation vector ``axis_angle`` [rad] (Pinocchio's exp3)."""
    return pin.exp3(np.asarray(axis_angle, dtype=float))


@dataclass(frozen=True)
class PoseSegment:
    """From (p0, R0) to (p1, R1) over ``duration`` [s] from ``t0``, trapezoidal in time."""

    t0: float
    duration: float
    p0: np.ndarray
    R0: np.ndarray
    p1: np.ndarray
    R1: np.ndarray
    phase: str
    opening: tuple[float, float]

    @property
    def end(self) -> float:
        return self.t0 + self.duration

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float]:
        """(position, R, twist [v; omega] inertial, opening [m], opening rate [m/s]) at ``t``."""
        s, rate = trapezoidal(t - self.t0, self.duration)
        rotation = rotation_vector(self.R1 @ self.R0.T)  # inertial-side rotation R0 -> R1
        position = self.p0 + s * (self.p1 - self.p0)
        R = rotation_exp(s * rotation) @ self.R0
        twist = np.concatenate((rate * (self.p1 - self.p0), rate * rotation))
        o0, o1 = self.opening
        return position, R, twist, o0 + s * (o1 - o0), rate * (o1 - o0)


class ValveTurningSchedule:
    """The requested trajectory x_r(t) of one valve-turning operation on the *estimated* panel.

    Args:
        panel: the panel as the vision system estimates it (the requested poses use it).
        rest: (position, R) of the end-effector at rest [m].
        turn: valve rotation [rad], clockwise seen from the robot (theta decreases).
        open_width, closed_width: gripper openings [m].
        standoff: pre-grasp distance from the grasp pose along the panel normal [m].
        time_scale: multiplies every duration below (1 = the default timeline, 64 s).
    """

    #: (label, phase, duration [s]) of the default timeline.
    TIMELINE = (
        ("to_pregrasp", "approach", 12.0),
        ("to_grasp", "approach", 6.0),
        ("settle", "approach", 2.0),
        ("close", "grasp", 3.0),
        ("turn_clockwise", "rotating", 10.0),
        ("hold", "rotating", 3.0),
        ("turn_back", "rotating", 10.0),
        ("hold_back", "rotating", 3.0),
        ("open", "release", 3.0),
        ("retreat", "release", 5.0),
        ("to_rest", "release", 7.0),
    )

    def __init__(
        self,
        panel: Panel,
        rest: tuple[np.ndarray, np.ndarray],
        *,
        turn: float = np.pi / 2,
        open_width: float = 0.09,
        closed_width: float = 0.044,
        standoff: float = 0.12,
        time_scale: float = 1.0,
    ) -> None:
        self.turn = as_scalar(turn, "turn", positive=True)
        scale = as_scalar(time_scale, "time_scale", positive=True)
        if not 0.0 < closed_width < open_width:
            raise TaskqpError(f"need 0 < closed_width < open_width [m], got {closed_width}, {open_width}")
        p_rest, R_rest = np.array(rest[0], dtype=float), np.array(rest[1], dtype=float)
        p_grasp, R_grasp = panel.grasp_pose(0.0)
        _, R_turned = panel.grasp_pose(-self.turn)
        p_pre = p_grasp + standoff * panel.normal
        poses = {
            "to_pregrasp": (p_rest, R_rest, p_pre, R_grasp, (open_width, open_width)),
            "to_grasp": (p_pre, R_grasp, p_grasp, R_grasp, (open_width, open_width)),
            "settle": (p_grasp, R_grasp, p_grasp, R_grasp, (open_width, open_width)),
            "close": (p_grasp, R_grasp, p_grasp, R_grasp, (open_width, closed_width)),
            "turn_clockwise": (p_grasp, R_grasp, p_grasp, R_turned, (closed_width, closed_width)),
            "hold": (p_grasp, R_turned, p_grasp, R_turned, (closed_width, closed_width)),
            "turn_back": (p_grasp, R_turned, p_grasp, R_grasp, (closed_width, closed_width)),
            "hold_back": (p_grasp, R_grasp, p_grasp, R_grasp, (closed_width, closed_width)),
            "open": (p_grasp, R_grasp, p_grasp, R_grasp, (closed_width, open_width)),
            "retreat": (p_grasp, R_grasp, p_pre, R_grasp, (open_width, open_width)),
            "to_rest": (p_pre, R_grasp, p_rest, R_rest, (open_width, open_width)),
        }
        self.segments: list[PoseSegment] = []
        self.labels: list[str] = []
        t = 0.0
        for label, phase, duration in self.TIMELINE:
            p0, R0, p1, R1, opening = poses[label]
            self.segments.append(PoseSegment(t, duration * scale, p0, R0, p1, R1, phase, opening))
            self.labels.append(label)
            t += duration * scale
        self.duration = t

    def segment(self, t: float) -> PoseSegment:
        for segment in self.segments:
            if t < segment.end:
                return segment
        return self.segments[-1]

    def window(self, label: str) -> tuple[float, float]:
        """(start, end) [s] of the timeline step ``label``."""
        segment = self.segments[self.labels.index(label)]
        return segment.t0, segment.end

    def phase(self, t: float) -> str:
        return self.segment(t).phase

    def requested(self, t: float) -> tuple[np.ndarray, np.ndarray, float, float]:
        """(pose [p, Q], twist [v; omega], opening [m], opening rate [m/s]) requested at ``t``."""
        position, R, twist, opening, opening_rate = self.segment(t)(t)
        return np.concatenate((position, rotation_to_quaternion(R))), twist, opening, opening_rate
