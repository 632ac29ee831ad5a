"""What the robot SHOULD DO: the task library shared by both solvers.

Equality tasks (a desired value and rate, Eq. 2.43) and set-based tasks (bounds with the
thresholds of Fig. 4.1, Eq. 4.1). Nothing here imports a solver.
"""

from tasks.base import EqualityTask, SetBasedTask, Side, Task, Thresholds
from tasks.commands import COMMAND_FRAMES, VehicleVelocity
from tasks.distance import ObstacleDistance, SelfHit, VirtualWall, distance_thresholds, self_hits
from tasks.end_effector import (
    EndEffectorOrientation,
    EndEffectorPose,
    EndEffectorPosition,
    FrameOrientation,
    FramePose,
    FramePosition,
)
from tasks.field_of_view import FieldOfView, FieldOfViewCone
from tasks.geometry import FALLBACK_DIRECTION, INERTIAL, Obstacle
from tasks.joints import JointLimit, joint_limits
from tasks.manipulability import ManipulabilityGradient, ManipulabilityLimit
from tasks.points import PointKinematics, RobotPoint, WatchedPoint
from tasks.references import Constant, Reference
from tasks.seabed import Altitude, FlatSeabed, HeightMap, MinimumAltitude, Seabed
from tasks.shapes import Box, Plane, Shape, Solid, Sphere
from tasks.vehicle import (
    PitchLimit,
    RollLimit,
    VehicleAngleLimit,
    VehicleAttitude,
    VehicleDepth,
    VehicleHeading,
    VehicleOrientation,
    VehiclePose,
    VehiclePosition,
    YawLimit,
)

__all__ = [
    "COMMAND_FRAMES",
    "FALLBACK_DIRECTION",
    "INERTIAL",
    "Altitude",
    "Box",
    "Constant",
    "EndEffectorOrientation",
    "EndEffectorPose",
    "EndEffectorPosition",
    "EqualityTask",
    "FieldOfView",
    "FieldOfViewCone",
    "FlatSeabed",
    "FrameOrientation",
    "FramePose",
    "FramePosition",
    "HeightMap",
    "JointLimit",
    "ManipulabilityGradient",
    "ManipulabilityLimit",
    "MinimumAltitude",
    "Obstacle",
    "ObstacleDistance",
    "PitchLimit",
    "Plane",
    "PointKinematics",
    "Reference",
    "RobotPoint",
    "RollLimit",
    "Seabed",
    "SelfHit",
    "SetBasedTask",
    "Shape",
    "Side",
    "Solid",
    "Sphere",
    "Task",
    "Thresholds",
    "VehicleAngleLimit",
    "VehicleAttitude",
    "VehicleDepth",
    "VehicleHeading",
    "VehicleOrientation",
    "VehiclePose",
    "VehiclePosition",
    "VehicleVelocity",
    "VirtualWall",
    "WatchedPoint",
    "YawLimit",
    "distance_thresholds",
    "joint_limits",
    "self_hits",
]
