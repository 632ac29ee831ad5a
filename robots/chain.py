"""The UVMS kinematics as arrays and compiled functions (numba), for the compiled solver paths.

:class:`KinematicChain` reads a :class:`robots.UVMS`'s Pinocchio model once (per joint: parent,
type, axis, placement in the parent; the free-flying vehicle, the mount and the arm's joints
alike) into two arrays; the ``@njit`` functions below then give what :class:`robots.UVMS` gives
through Pinocchio, in the same conventions (Eq. 2.32-2.35, ``docs/architecture.md``):

- :func:`joint_poses`: every joint's pose in the inertial frame, oMi = oMi[parent] M_place M(q);
- :func:`point_jacobian`: the (6, nv) Jacobian [J_pos; J_or] of a point fixed on a joint,
  mapping zeta = [nu1, nu2, qdot] (vehicle twist in the body frame, Pinocchio's free-flyer
  velocity) to the point's inertial linear and angular velocity (``LOCAL_WORLD_ALIGNED``).

The functions take and return plain arrays, so other compiled code (the task kernels of
:mod:`tasks.compiled`, a compiled IK-check loop) calls them without Python in between.
Checked against Pinocchio and finite differences in ``tests/robots/test_chain.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.errors import TaskqpError
from robots.jit import njit
from robots.state import State
from robots.uvms import UVMS

#: Joint kinds of :attr:`KinematicChain.joints` column ``KIND``.
ROOT, FREE_FLYER, REVOLUTE, PRISMATIC = 0, 1, 2, 3
#: Columns of :attr:`KinematicChain.joints` (int64): parent joint, kind, first q index, first v index.
PARENT, KIND, IDX_Q, IDX_V = 0, 1, 2, 3
#: Columns of :attr:`KinematicChain.geometry` (float64): placement rotation (row-major), translation, axis.
ROTATION, TRANSLATION, AXIS = slice(0, 9), slice(9, 12), slice(12, 15)

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def _joint_kind(joint) -> tuple[int, tuple[float, float, float]]:
    """(kind, axis) of a Pinocchio joint model; TaskqpError for a type the chain does not cover."""
    short = joint.shortname()
    if short == "JointModelFreeFlyer":
        return FREE_FLYER, (0.0, 0.0, 0.0)
    if short in ("JointModelRX", "JointModelRY", "JointModelRZ"):
        return REVOLUTE, _AXES[short[-1]]
    if short in ("JointModelPX", "JointModelPY", "JointModelPZ"):
        return PRISMATIC, _AXES[short[-1]]
    if short in ("JointModelRevoluteUnaligned", "JointModelPrismaticUnaligned"):
        axis = np.asarray(joint.extract().axis, dtype=float)
        kind = REVOLUTE if short.startswith("JointModelRevolute") else PRISMATIC
        return kind, (float(axis[0]), float(axis[1]), float(axis[2]))
    raise TaskqpError(f"the compiled kinematics cover free-flyer, revolute and prismatic joints, not {short}")


@dataclass(frozen=True, eq=False)
class KinematicChain:
    """A UVMS's joint tree as arrays: ``joints`` (nj, 4) int64 (PARENT, KIND, IDX_Q, IDX_V per
    joint, joint 0 the inertial frame) and ``geometry`` (nj, 15) float64 (each joint's placement
    in its parent [m], row-major rotation then translation, then its unit axis)."""

    robot: UVMS
    joints: np.ndarray
    geometry: np.ndarray

    @classmethod
    def of(cls, robot: UVMS) -> KinematicChain:
        """The chain of a robot.

        Args:
            robot: the :class:`robots.UVMS`.

        Returns:
            The :class:`KinematicChain`; a joint type it does not cover raises a TaskqpError.
        """
        model = robot.model
        joints = np.zeros((model.njoints, 4), dtype=np.int64)
        geometry = np.zeros((model.njoints, 15))
        geometry[0, ROTATION] = np.eye(3).ravel()
        for j in range(1, model.njoints):
            kind, axis = _joint_kind(model.joints[j])
            placement = model.jointPlacements[j]
            joints[j] = (model.parents[j], kind, model.joints[j].idx_q, model.joints[j].idx_v)
            geometry[j, ROTATION] = np.asarray(placement.rotation).ravel()
            geometry[j, TRANSLATION] = placement.translation
            geometry[j, AXIS] = axis
        joints.setflags(write=False)
        geometry.setflags(write=False)
        return cls(robot, joints, geometry)

    @property
    def n_joints(self) -> int:
        """Joints of the tree, the inertial frame (joint 0) included."""
        return int(self.joints.shape[0])

    def frame_point(self, frame: str, point=None) -> tuple[int, np.ndarray, np.ndarray]:
        """Where a frame (or a point on it) sits on the chain.

        Args:
            frame: a frame name of the robot.
            point: an offset (3,) [m] in the frame's coordinates, or None.

        Returns:
            (parent joint, rotation (3, 3) of the frame in the joint, position (3,) [m] of the
            point in the joint's coordinates).
        """
        placement = self.robot.model.frames[self.robot.frame_id(frame)].placement
        R = np.array(placement.rotation, dtype=float)
        p = np.array(placement.translation, dtype=float)
        if point is not None:
            p = p + R @ np.asarray(point, dtype=float)
        return int(self.robot.model.frames[self.robot.frame_id(frame)].parentJoint), R, p

    def poses(self, state: State) -> tuple[np.ndarray, np.ndarray]:
        """Every joint's inertial pose (:func:`joint_poses`).

        Args:
            state: a state of the robot.

        Returns:
            (R (nj, 3, 3), p (nj, 3) [m]).
        """
        R = np.empty((self.n_joints, 3, 3))
        p = np.empty((self.n_joints, 3))
        joint_poses(state.configuration, self.joints, self.geometry, R, p)
        return R, p

    def frame_pose(self, state: State, frame: str = "ee", point=None) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`robots.UVMS.frame_pose` through the compiled functions.

        Args:
            state: the robot state.
            frame: the frame's name.
            point: an offset (3,) [m] in the frame, or None.

        Returns:
            (p_I (3,) [m], R_I (3, 3)).
        """
        joint, R_local, p_local = self.frame_point(frame, point)
        R, p = self.poses(state)
        return p[joint] + R[joint] @ p_local, R[joint] @ R_local

    def frame_jacobian(self, state: State, frame: str = "ee", point=None) -> np.ndarray:
        """:meth:`robots.UVMS.frame_jacobian` through the compiled functions.

        Args:
            state: the robot state.
            frame: the frame's name.
            point: an offset (3,) [m] in the frame, or None.

        Returns:
            (6, nv) [J_pos; J_or].
        """
        joint, _, p_local = self.frame_point(frame, point)
        R, p = self.poses(state)
        J = np.empty((6, self.robot.nv))
        point_jacobian(self.joints, self.geometry, R, p, joint, p[joint] + R[joint] @ p_local, J)
        return J


def _joint_poses(
    configuration: np.ndarray, joints: np.ndarray, geometry: np.ndarray, R: np.ndarray, p: np.ndarray
) -> None:
    """Inertial poses of every joint: oMi = oMi[parent] M_place,i M_i(q) (Pinocchio's forward pass).

    Args:
        configuration: Pinocchio configuration (nq,) (vehicle [x, y, z, eps, eta] then q).
        joints, geometry: :class:`KinematicChain` arrays.
        R: (nj, 3, 3) output rotations (joint frame to inertial).
        p: (nj, 3) output origins [m].
    """
    for a in range(3):
        p[0, a] = 0.0
        for b in range(3):
            R[0, a, b] = 1.0 if a == b else 0.0
    local = np.empty((3, 3))
    for j in range(1, joints.shape[0]):
        parent, kind, iq = joints[j, 0], joints[j, 1], joints[j, 2]
        g = geometry[j]
        # M_parent M_place
        for a in range(3):
            p[j, a] = (
                p[parent, a] + R[parent, a, 0] * g[9] + R[parent, a, 1] * g[10] + R[parent, a, 2] * g[11]
            )
            for b in range(3):
                R[j, a, b] = R[parent, a, 0] * g[b] + R[parent, a, 1] * g[3 + b] + R[parent, a, 2] * g[6 + b]
        if kind == 2:  # revolute: rotation about the axis by q (Rodrigues)
            q = configuration[iq]
            c, s = np.cos(q), np.sin(q)
            x, y, z = g[12], g[13], g[14]
            t = 1.0 - c
            local[0, 0], local[0, 1], local[0, 2] = c + t * x * x, t * x * y - s * z, t * x * z + s * y
            local[1, 0], local[1, 1], local[1, 2] = t * x * y + s * z, c + t * y * y, t * y * z - s * x
            local[2, 0], local[2, 1], local[2, 2] = t * x * z - s * y, t * y * z + s * x, c + t * z * z
        elif kind == 3:  # prismatic: translation along the axis by q
            q = configuration[iq]
            for a in range(3):
                p[j, a] += q * (R[j, a, 0] * g[12] + R[j, a, 1] * g[13] + R[j, a, 2] * g[14])
            continue
        elif kind == 1:  # free flyer: [x, y, z, eps_x, eps_y, eps_z, eta]
            for a in range(3):
                p[j, a] += (
                    R[j, a, 0] * configuration[iq]
                    + R[j, a, 1] * configuration[iq + 1]
                    + R[j, a, 2] * configuration[iq + 2]
                )
            ex, ey, ez, eta = (
                configuration[iq + 3],
                configuration[iq + 4],
                configuration[iq + 5],
                configuration[iq + 6],
            )
            local[0, 0] = 2 * (eta**2 + ex**2) - 1
            local[0, 1] = 2 * (ex * ey - eta * ez)
            local[0, 2] = 2 * (ex * ez + eta * ey)
            local[1, 0] = 2 * (ex * ey + eta * ez)
            local[1, 1] = 2 * (eta**2 + ey**2) - 1
            local[1, 2] = 2 * (ey * ez - eta * ex)
            local[2, 0] = 2 * (ex * ez - eta * ey)
            local[2, 1] = 2 * (ey * ez + eta * ex)
            local[2, 2] = 2 * (eta**2 + ez**2) - 1
        else:
            continue
        for a in range(3):
            r0, r1, r2 = R[j, a, 0], R[j, a, 1], R[j, a, 2]
            for b in range(3):
                R[j, a, b] = r0 * local[0, b] + r1 * local[1, b] + r2 * local[2, b]


def _point_jacobian(
    joints: np.ndarray,
    geometry: np.ndarray,
    R: np.ndarray,
    p: np.ndarray,
    joint: int,
    point: np.ndarray,
    J: np.ndarray,
) -> None:
    """[J_pos; J_or] (6, nv) of a point fixed on ``joint`` (Eq. 2.33-2.35, LOCAL_WORLD_ALIGNED).

    Per supporting joint k with inertial axis w = R_k a: revolute [w x (point - p_k); w],
    prismatic [w; 0], free flyer (body twist) [R_k, -S(point - p_k) R_k; 0, R_k].

    Args:
        joints, geometry: :class:`KinematicChain` arrays.
        R, p: the joint poses of :func:`joint_poses`.
        joint: the joint the point is fixed on (0: the inertial frame, a zero Jacobian).
        point: the point (3,) [m], inertial frame.
        J: (6, nv) output.
    """
    J[:, :] = 0.0
    k = joint
    while k > 0:
        kind, iv = joints[k, 1], joints[k, 3]
        d0, d1, d2 = point[0] - p[k, 0], point[1] - p[k, 1], point[2] - p[k, 2]
        if kind == 1:
            for c in range(3):
                w0, w1, w2 = R[k, 0, c], R[k, 1, c], R[k, 2, c]
                J[0, iv + c], J[1, iv + c], J[2, iv + c] = w0, w1, w2
                J[0, iv + 3 + c] = w1 * d2 - w2 * d1
                J[1, iv + 3 + c] = w2 * d0 - w0 * d2
                J[2, iv + 3 + c] = w0 * d1 - w1 * d0
                J[3, iv + 3 + c], J[4, iv + 3 + c], J[5, iv + 3 + c] = w0, w1, w2
        else:
            g = geometry[k]
            w0 = R[k, 0, 0] * g[12] + R[k, 0, 1] * g[13] + R[k, 0, 2] * g[14]
            w1 = R[k, 1, 0] * g[12] + R[k, 1, 1] * g[13] + R[k, 1, 2] * g[14]
            w2 = R[k, 2, 0] * g[12] + R[k, 2, 1] * g[13] + R[k, 2, 2] * g[14]
            if kind == 2:
                J[0, iv] = w1 * d2 - w2 * d1
                J[1, iv] = w2 * d0 - w0 * d2
                J[2, iv] = w0 * d1 - w1 * d0
                J[3, iv], J[4, iv], J[5, iv] = w0, w1, w2
            else:
                J[0, iv], J[1, iv], J[2, iv] = w0, w1, w2
        k = joints[k, 0]


joint_poses = njit(_joint_poses)
point_jacobian = njit(_point_jacobian)

__all__ = [
    "FREE_FLYER",
    "PRISMATIC",
    "REVOLUTE",
    "ROOT",
    "KinematicChain",
    "joint_poses",
    "point_jacobian",
]
