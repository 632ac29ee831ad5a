"""The robot as a MuJoCo model (MJCF), generated from the arm's DH table, for the outside check
against mink (DESIGN.md, "Real components").

Bodies: ``joint{i}`` is the body joint i moves (its frame is taskqp's ``joint{i}`` frame: DH
frame i-1 rotated by q_i about its z axis); the next body sits at DH row i, so the chain is
exactly :meth:`robots.Arm.from_dh`'s. The site ``ee`` is the end-effector frame. A floating
robot adds the body ``vehicle`` with a free joint, and the arm base at its mount. Angles are
written in radians (``<compiler angle="radian"/>``: MJCF's default is degrees).

Velocities: MuJoCo's free joint takes [linear velocity in the world frame, angular velocity
in the body frame]; taskqp's zeta = [nu1, nu2, qdot] has both in the body frame (Eq. 2.15),
so ``qvel_from_zeta`` / ``zeta_from_qvel`` rotate the linear part.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin

from robots import UVMS
from robots.arm import dh_transform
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


def _pose_attributes(placement: pin.SE3) -> str:
    w, x, y, z = rotation_to_quaternion(placement.rotation)
    px, py, pz = placement.translation
    return f'pos="{px:.17g} {py:.17g} {pz:.17g}" quat="{w:.17g} {x:.17g} {y:.17g} {z:.17g}"'


def _inertial() -> str:
    return f'<inertial pos="0 0 0" mass="{BODY_MASS}" diaginertia="{BODY_INERTIA} {BODY_INERTIA} {BODY_INERTIA}"/>'


def _sphere(sphere: CollisionSphere) -> str:
    px, py, pz = sphere.point
    return (
        f'<geom name={quoteattr(sphere.name)} type="sphere" size="{sphere.radius:.17g}" '
        f'pos="{px:.17g} {py:.17g} {pz:.17g}" contype="1" conaffinity="1"/>'
    )


def robot_mjcf(robot: UVMS, *, joint_ranges=None, spheres: Sequence[CollisionSphere] = ()) -> str:
    """MJCF text of ``robot`` (a DH arm, fixed-base or on its vehicle).

    ``joint_ranges``: one (lower, upper) pair [rad] or None (unlimited) per joint (default: the
    arm's limits). ``spheres``: collision spheres on robot frames ("vehicle", "base",
    "joint{i}", "link{i}", "ee") or in the world.
    """
    arm = robot.arm
    if arm.dh_rows is None:
        raise TaskqpError(f"robot_mjcf needs an arm built from a DH table; {arm.name!r} came from a URDF")
    n = arm.n_joints
    if joint_ranges is None:
        joint_ranges = [
            None if not (np.isfinite(lo) and np.isfinite(hi)) else (lo, hi)
            for lo, hi in zip(arm.lower, arm.upper)
        ]
    if len(joint_ranges) != n:
        raise TaskqpError(f"joint_ranges must give {n} (lower, upper) pairs or None, got {len(joint_ranges)}")
    on_frame: dict[str | None, list[CollisionSphere]] = {}
    for sphere in spheres:
        on_frame.setdefault(sphere.frame, []).append(sphere)
    robot_frames = (
        {"vehicle", "base", "ee"}
        | {f"joint{i}" for i in range(1, n + 1)}
        | {f"link{i}" for i in range(1, n + 1)}
    )
    unknown = set(on_frame) - robot_frames - {None}
    if unknown:
        raise TaskqpError(
            f"collision spheres on unknown frames {sorted(unknown)}; valid frames: "
            f"{sorted(robot_frames)} or None (world)"
        )

    ee = robot.arm.model.frames[robot.arm.model.getFrameId("ee")].placement  # in joint n's frame
    lines = [
        f"<mujoco model={quoteattr(arm.name)}>",
        '<compiler angle="radian" autolimits="true"/>',
        "<worldbody>",
    ]
    lines += [_sphere(s) for s in on_frame.get(None, [])]
    closing = []
    if robot.floating:
        lines += [
            '<body name="vehicle">',
            '<freejoint name="vehicle"/>',
            _inertial(),
            *(_sphere(s) for s in on_frame.get("vehicle", [])),
        ]
        closing.append("</body>")
    lines += [
        f'<body name="base" {_pose_attributes(robot.mount)}>',
        _inertial(),
        *(_sphere(s) for s in on_frame.get("base", [])),
    ]
    closing.append("</body>")
    placement = pin.SE3.Identity()
    for i in range(n):
        name = f"joint{i + 1}"
        limits = joint_ranges[i]
        extent = "" if limits is None else f' range="{float(limits[0]):.17g} {float(limits[1]):.17g}"'
        lines += [
            f'<body name="{name}" {_pose_attributes(placement)}>',
            _inertial(),
            f'<joint name="{name}" type="hinge" axis="0 0 1"{extent}/>',
        ]
        lines += [_sphere(s) for s in on_frame.get(name, [])]
        row = dh_transform(*arm.dh_rows[i])
        for s in on_frame.get(f"link{i + 1}", []):  # a point of DH frame i+1, in joint i+1's body
            lines.append(_sphere(CollisionSphere(s.name, s.radius, row.act(np.asarray(s.point, float)))))
        placement = row
        closing.append("</body>")
    lines.append(f'<site name="ee" {_pose_attributes(ee)}/>')
    lines += [
        _sphere(CollisionSphere(s.name, s.radius, ee.act(np.asarray(s.point, float))))
        for s in on_frame.get("ee", [])
    ]
    lines += list(reversed(closing)) + ["</worldbody>", "</mujoco>"]
    return "\n".join(lines)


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


__all__ = ["CollisionSphere", "qpos_of", "qvel_from_zeta", "robot_mjcf", "zeta_from_qvel"]
