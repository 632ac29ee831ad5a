"""The robot as a MuJoCo model, built in code with ``mujoco.MjSpec`` from the arm's Pinocchio
model (a DH table, a URDF or any model), for the outside check against mink and for rendering
(docs/architecture.md: mink is the outside reference).

Bodies: ``joint{i}`` is the body joint i moves, placed as Pinocchio's joint i (its frame is
taskqp's ``joint{i}`` frame), with the same hinge or slide axis, so the chain is exactly the
arm's. The site ``ee`` is the end-effector frame. A floating robot adds the body ``vehicle``
with a free joint (its hull a box when the vehicle has one), and the arm base at its mount.
Geometry: :func:`robots.geometry.robot_shapes` (the URDF's visual shapes, a capsule per DH
link, the hull box) as visual-only geoms (contype 0). Collision spheres for mink's distance
limits are the only colliding geoms.

Velocities: MuJoCo's free joint takes [linear velocity in the world frame, angular velocity
in the body frame]; taskqp's zeta = [nu1, nu2, qdot] has both in the body frame (Eq. 2.15),
so ``qvel_from_zeta`` / ``zeta_from_qvel`` rotate the linear part.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots import UVMS
from robots.geometry import Shape, robot_shapes
from robots.rotations import rotation_to_quaternion
from taskqp.errors import TaskqpError

#: Inertia given to every body (MuJoCo wants mass on moving bodies; kinematics ignore it).
BODY_MASS = 1.0
BODY_INERTIA = 0.01


@dataclass(frozen=True)
class CollisionSphere:
    """A sphere for MuJoCo's collision queries: on a robot frame (``frame``, ``point`` in its
    coordinates) or fixed in the world (``frame`` None, ``point`` the centre)."""

    name: str
    radius: float
    point: Sequence[float] = (0.0, 0.0, 0.0)
    frame: str | None = None


def _set_pose(element, placement: pin.SE3) -> None:
    element.pos = np.asarray(placement.translation, dtype=float)
    element.quat = rotation_to_quaternion(placement.rotation)


def _mujoco():
    try:
        import mujoco
    except ImportError as err:  # pragma: no cover - mujoco comes with mink
        raise TaskqpError("the MuJoCo model needs mujoco: pip install mujoco") from err
    return mujoco


def _joint_axis(model: pin.Model, joint_id: int) -> tuple[str, np.ndarray]:
    """("hinge" | "slide", axis in the joint frame) of a 1-DOF Pinocchio joint."""
    joint = model.joints[joint_id]
    data = joint.createData()
    joint.calc(data, pin.neutral(model))
    motion = np.asarray(data.S, dtype=float).reshape(6, -1)[:, 0]  # [v; w] of a unit joint rate
    if np.linalg.norm(motion[3:]) > 1e-12:
        return "hinge", motion[3:] / np.linalg.norm(motion[3:])
    return "slide", motion[:3] / np.linalg.norm(motion[:3])


def _add_inertial(body) -> None:
    body.mass = BODY_MASS
    body.inertia = [BODY_INERTIA] * 3
    body.explicitinertial = True


def _add_shape(mujoco, body, shape: Shape) -> None:
    """One :class:`robots.geometry.Shape` as a visual-only geom of ``body``."""
    types = mujoco.mjtGeom
    if shape.kind == "box":
        kind, size = types.mjGEOM_BOX, [0.5 * v for v in shape.size]
    elif shape.kind in ("cylinder", "capsule"):
        kind = types.mjGEOM_CYLINDER if shape.kind == "cylinder" else types.mjGEOM_CAPSULE
        size = [shape.size[0], 0.5 * shape.size[1], 0.0]
    else:
        kind, size = types.mjGEOM_SPHERE, [shape.size[0], 0.0, 0.0]
    geom = body.add_geom(
        name=shape.name, type=kind, size=size, rgba=list(shape.rgba), contype=0, conaffinity=0
    )
    _set_pose(geom, shape.placement)


def _add_sphere(mujoco, body, sphere: CollisionSphere, point) -> None:
    body.add_geom(
        name=sphere.name,
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[sphere.radius, 0.0, 0.0],
        pos=np.asarray(point, dtype=float),
        contype=1,
        conaffinity=1,
        rgba=[0.9, 0.2, 0.2, 0.4],
    )


def robot_spec(
    robot: UVMS,
    *,
    joint_ranges=None,
    spheres: Sequence[CollisionSphere] = (),
    environment_mjcf: str = "",
    geometry: bool = True,
):
    """``mujoco.MjSpec`` of ``robot`` (any arm, fixed-base or on its vehicle).

    Args:
        robot: the UVMS.
        joint_ranges: one (lower, upper) pair [rad or m] or None (unlimited) per joint (default:
            the arm's limits).
        spheres: collision spheres on robot frames (any frame of ``robot``) or in the world.
        environment_mjcf: MJCF body elements (text) added to the world body, e.g. obstacles.
        geometry: add the arm's (and hull's) visual geoms.

    Returns:
        The spec; ``.compile()`` gives the MjModel.
    """
    mujoco = _mujoco()
    arm = robot.arm
    n = arm.n_joints
    if joint_ranges is None:
        joint_ranges = [
            None if not (np.isfinite(lo) and np.isfinite(hi)) else (lo, hi)
            for lo, hi in zip(arm.lower, arm.upper)
        ]
    if len(joint_ranges) != n:
        raise TaskqpError(f"joint_ranges must give {n} (lower, upper) pairs or None, got {len(joint_ranges)}")
    frames = set(robot.frame_names)
    unknown = {s.frame for s in spheres if s.frame is not None} - frames
    if unknown:
        raise TaskqpError(
            f"collision spheres on unknown frames {sorted(unknown)}; valid frames: {sorted(frames)} or None (world)"
        )
    spec = mujoco.MjSpec()
    spec.modelname = arm.name
    spec.compiler.degree = False
    world = spec.worldbody
    for sphere in spheres:
        if sphere.frame is None:
            _add_sphere(mujoco, world, sphere, sphere.point)
    parent = world
    if robot.floating:
        vehicle = world.add_body(name="vehicle")
        vehicle.add_freejoint(name="vehicle")
        _add_inertial(vehicle)
        parent = vehicle
    base = parent.add_body(name="base")
    _set_pose(base, robot.mount)
    _add_inertial(base)
    bodies = {0: base}
    model = arm.model
    for joint_id in range(1, model.njoints):
        body = bodies[model.parents[joint_id]].add_body(name=f"joint{joint_id}")
        _set_pose(body, model.jointPlacements[joint_id])
        _add_inertial(body)
        kind, axis = _joint_axis(model, joint_id)
        limits = joint_ranges[joint_id - 1]
        joint = body.add_joint(
            name=f"joint{joint_id}",
            type=mujoco.mjtJoint.mjJNT_HINGE if kind == "hinge" else mujoco.mjtJoint.mjJNT_SLIDE,
            axis=axis,
        )
        if limits is not None:
            joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            joint.range = [float(limits[0]), float(limits[1])]
        bodies[joint_id] = body
    if geometry:
        for shape in robot_shapes(robot):
            _add_shape(mujoco, parent if shape.arm_joint is None else bodies[shape.arm_joint], shape)
    ee = model.frames[model.getFrameId("ee")]
    site = bodies[ee.parentJoint].add_site(name="ee")
    _set_pose(site, ee.placement)
    for sphere in spheres:
        if sphere.frame is None:
            continue
        if sphere.frame == "vehicle":
            _add_sphere(mujoco, parent, sphere, sphere.point)
        elif sphere.frame == "base":
            _add_sphere(mujoco, base, sphere, sphere.point)
        else:
            frame = model.frames[model.getFrameId(sphere.frame)]
            point = frame.placement.act(np.asarray(sphere.point, dtype=float))
            _add_sphere(mujoco, bodies[frame.parentJoint], sphere, point)
    if environment_mjcf:
        scene = mujoco.MjSpec.from_string(f"<mujoco><worldbody>{environment_mjcf}</worldbody></mujoco>")
        for child in scene.worldbody.bodies:  # copied, so names stay as written
            body = world.add_body(name=child.name, mocap=child.mocap, pos=child.pos, quat=child.quat)
            for geom in child.geoms:
                body.add_geom(
                    name=geom.name,
                    type=geom.type,
                    size=geom.size,
                    pos=geom.pos,
                    quat=geom.quat,
                    fromto=geom.fromto,
                    rgba=geom.rgba,
                    contype=geom.contype,
                    conaffinity=geom.conaffinity,
                )
    return spec


def robot_model(robot: UVMS, **kwargs):
    """The compiled ``mujoco.MjModel`` of :func:`robot_spec` (same arguments)."""
    return robot_spec(robot, **kwargs).compile()


def qpos_of(robot: UVMS, state) -> np.ndarray:
    """MuJoCo's qpos for ``state``: [position, quaternion (w, x, y, z), q] floating, q fixed-base."""
    if not robot.floating:
        return np.array(state.q, dtype=float)
    return np.concatenate((state.position, state.quaternion, state.q))


def zeta_from_qvel(robot: UVMS, state, qvel: np.ndarray) -> np.ndarray:
    """taskqp's zeta from MuJoCo's qvel at ``state`` (the free joint's linear part is in the world frame)."""
    zeta = np.array(qvel, dtype=float)
    if robot.floating:
        zeta[:3] = state.R_IB.T @ zeta[:3]
    return zeta


def qvel_from_zeta(robot: UVMS, state, zeta: np.ndarray) -> np.ndarray:
    """MuJoCo's qvel from taskqp's zeta at ``state``."""
    qvel = np.array(zeta, dtype=float)
    if robot.floating:
        qvel[:3] = state.R_IB @ qvel[:3]
    return qvel


__all__ = [
    "CollisionSphere",
    "qpos_of",
    "qvel_from_zeta",
    "robot_model",
    "robot_spec",
    "zeta_from_qvel",
]
