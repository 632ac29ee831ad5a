"""What the robot IS: UVMS kinematics on Pinocchio, arms, vehicle parameters, the state."""

from robots import arms
from robots.actuation.actuators import DirectWrench, IdealThrusters, ThrusterDynamics
from robots.actuation.thrusters import (
    Allocation,
    Allocator,
    ThrusterLayout,
    YoergerThruster,
    bluerov2_heavy_layout,
    t200,
)
from robots.arm import Arm, LinkInertia
from robots.body import RigidBody
from robots.errors import TaskqpError
from robots.state import State
from robots.uvms import UVMS, mount_from
from robots.vehicle.current import OceanCurrent
from robots.vehicle.model import VehicleModel, rk4_step
from robots.vehicle.parameters import VehicleParameters, bluerov2_heavy, girona500, rexrov, vehicle_preset
from robots.vehicle.plant import Plant
from robots.vehicle.robust import robust_actuators, robust_auv, robust_layout, robust_thruster  # noqa: F401

__all__ = ["UVMS", "Arm", "LinkInertia", "RigidBody", "State", "TaskqpError", "arms", "mount_from"]
__all__ += [
    "Allocation",
    "Allocator",
    "DirectWrench",
    "IdealThrusters",
    "OceanCurrent",
    "Plant",
    "ThrusterDynamics",
    "ThrusterLayout",
    "VehicleModel",
    "VehicleParameters",
    "YoergerThruster",
    "bluerov2_heavy",
    "bluerov2_heavy_layout",
    "girona500",
    "rexrov",
    "rk4_step",
    "t200",
    "vehicle_preset",
]
