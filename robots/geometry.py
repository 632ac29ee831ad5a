"""What the robot looks like: primitive shapes on the joints of a UVMS model, for drawing
(taskqp.viz) and for the MuJoCo model (taskqp.solvers.mink.mujoco_model).

A URDF arm brings its own visual shapes (``Arm.visual_model``); a DH arm gets a capsule along
each link (joint i to joint i+1, the last one to ``ee``); a vehicle with a ``hull`` gets a box.
Shapes are expressed in the frame of a joint of the arm's model (``arm_joint``: 0 is the arm
base frame 0) or of the vehicle (``arm_joint`` None).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

#: Radius [m] of the capsules drawn along a DH arm's links.
LINK_RADIUS = 0.035
ARM_RGBA = (0.55, 0.57, 0.6, 1.0)
HULL_RGBA = (0.95, 0.75, 0.2, 1.0)
SHAPE_KINDS = ("box", "cylinder", "sphere", "capsule")


@dataclass(frozen=True)
class Shape:
    """A primitive: ``kind`` in SHAPE_KINDS; ``size`` [m]: box (lx, ly, lz) full lengths,
    cylinder and capsule (radius, length of the axis segment along local z), sphere (radius,);
    ``placement`` in its parent frame; ``arm_joint`` the arm joint carrying it (0 = arm base,
    None = vehicle body)."""

    name: str
    kind: str
    size: tuple[float, ...]
    placement: pin.SE3
    arm_joint: int | None
    rgba: tuple[float, float, float, float] = ARM_RGBA


def _from_coal(name: str, geometry, placement: pin.SE3, joint: int, rgba) -> Shape | None:
    kind = type(geometry).__name__
    if kind == "Box":
        return Shape(name, "box", tuple(2.0 * np.asarray(geometry.halfSide, float)), placement, joint, rgba)
    if kind in ("Cylinder", "Capsule"):
        shape = kind.lower()
        return Shape(
            name, shape, (float(geometry.radius), 2.0 * float(geometry.halfLength)), placement, joint, rgba
        )
    if kind == "Sphere":
        return Shape(name, "sphere", (float(geometry.radius),), placement, joint, rgba)
    return None  # meshes and other shapes are not drawn


def _segment(name: str, end: np.ndarray, joint: int) -> Shape | None:
    """A capsule from the joint frame's origin to ``end`` (in that frame)."""
    length = float(np.linalg.norm(end))
    if length < 1e-9:
        return None
    z = end / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    rotation = np.column_stack((x, np.cross(z, x), z))
    return Shape(name, "capsule", (LINK_RADIUS, length), pin.SE3(rotation, 0.5 * end), joint)


def arm_shapes(arm) -> list[Shape]:
    """The arm's shapes, on the joints of ``arm.model``."""
    if arm.visual_model is not None:
        shapes = []
        for i, obj in enumerate(arm.visual_model.geometryObjects):
            rgba = tuple(float(c) for c in obj.meshColor) if obj.overrideMaterial else ARM_RGBA
            shape = _from_coal(f"visual{i}", obj.geometry, obj.placement, int(obj.parentJoint), rgba)
            if shape is not None:
                shapes.append(shape)
        return shapes
    model = arm.model
    shapes = []
    for joint in range(1, model.njoints):
        if joint < model.njoints - 1:
            end = model.jointPlacements[joint + 1].translation
        else:
            end = model.frames[model.getFrameId("ee")].placement.translation
        shape = _segment(f"link{joint}", np.asarray(end, dtype=float), joint)
        if shape is not None:
            shapes.append(shape)
    return shapes


def hull_shape(vehicle) -> Shape | None:
    """The vehicle's hull box (None when the vehicle has no ``hull``)."""
    hull = getattr(vehicle, "hull", None)
    if hull is None:
        return None
    placement = pin.SE3(np.eye(3), np.asarray(hull.centre, dtype=float))
    return Shape("hull", "box", tuple(float(v) for v in hull.size), placement, None, HULL_RGBA)


def robot_shapes(robot) -> list[Shape]:
    """Hull (floating robots with a hull) and arm shapes of a :class:`robots.UVMS`."""
    shapes = arm_shapes(robot.arm)
    hull = hull_shape(robot.vehicle) if robot.floating else None
    return ([hull] if hull is not None else []) + shapes
