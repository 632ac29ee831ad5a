"""The hot-path tasks as a table of arrays and one compiled evaluation (numba).

:func:`task_row` turns a task into one row of a task table (``ints`` (COLUMNS_INT,) int64,
``floats`` (COLUMNS_FLOAT,) float64), or None when the compiled path does not cover it (any
other class, a subclass, a relative frame, a seabed other than flat): the solver then keeps
the Python evaluation, which stays the reference. Covered, with the formulas of their classes:

- :class:`~tasks.JointLimit` (Eq. 4.31-4.32);
- :class:`~tasks.FramePose`, :class:`~tasks.FramePosition`, :class:`~tasks.FrameOrientation`
  in the inertial frame, their end-effector and vehicle subclasses (Eq. 2.33-2.35, quaternion
  error of :func:`robots.rotations.quaternion_error_unchecked`);
- :class:`~tasks.VehicleAttitude`, :class:`~tasks.VehicleHeading` (Euler angles, T(eta2) of
  Eq. 2.13, errors wrapped), :class:`~tasks.VehicleDepth`, the roll/pitch/yaw limits;
- :class:`~tasks.ObstacleDistance` against a sphere, box or plane (Eq. 4.29-4.30), an inertial
  :class:`~tasks.VirtualWall` (Eq. 4.36-4.39), :class:`~tasks.SelfHit`, and
  :class:`~tasks.MinimumAltitude` on a :class:`~tasks.FlatSeabed`.

:func:`evaluate_activated` evaluates a whole table at one configuration the way
``taskqp.solvers.evaluation.Evaluator(set_based="activated")`` does: the equality tasks' rows
and CLIK reference rates (Eq. 2.43), every set-based task's value against its activation
thresholds and, for those past one, the row and rate K (sigma_s - sigma) driving it to its
safety threshold (Eq. 4.1); every task's error for the report. It calls the compiled
kinematics of :mod:`robots.chain` and takes arrays only, so a compiled loop (the planner's
IK-check) can call it without Python in between.
"""

from __future__ import annotations

import math

import numpy as np

from robots.chain import joint_poses, point_jacobian
from robots.jit import borrow, keep_alive, njit
from tasks.base import SetBasedTask, Task, Thresholds
from tasks.distance import ObstacleDistance, SelfHit, VirtualWall
from tasks.end_effector import (
    EndEffectorOrientation,
    EndEffectorPose,
    EndEffectorPosition,
    FrameOrientation,
    FramePose,
    FramePosition,
)
from tasks.geometry import DIRECTION_TOLERANCE, Obstacle
from tasks.joints import JointLimit
from tasks.seabed import FlatSeabed, MinimumAltitude
from tasks.shapes import Box, Plane, Sphere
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

#: Task kinds (``ints[KIND]``); the set-based ones are >= FIRST_SET_BASED.
FRAME_POSE, FRAME_POSITION, FRAME_ORIENTATION, EULER_ANGLES, DEPTH = 1, 2, 3, 4, 5
FIRST_SET_BASED = 10
JOINT_LIMIT, EULER_LIMIT, POINT_SHAPE, SELF_HIT = 10, 11, 12, 13
#: Shapes of POINT_SHAPE tasks (``ints[AUX]``): absent (a scene not holding it: NaN value).
ABSENT, SPHERE, BOX, PLANE, FLAT_SEABED = 0, 1, 2, 3, 4

#: ``ints`` columns: kind, level, first row in the stacked equality rows, rows, the joints
#: carrying points a and b, two auxiliary integers (joint limit: q index and zeta column;
#: Euler tasks: the angles' indices; shapes: the shape).
KIND, LEVEL, ROW, DIM, JOINT_A, JOINT_B, AUX, AUX2 = range(8)
COLUMNS_INT = 8
#: ``floats`` columns: thresholds (NaN where absent), gains, frame rotation in its joint
#: (row-major), points a and b in their joints [m], shape parameters [m].
LOWER_SAFETY, LOWER_ACTIVATION, UPPER_ACTIVATION, UPPER_SAFETY = 0, 1, 2, 3
GAIN = 4  # 6 entries
FRAME_ROTATION = 10  # 9 entries
POINT_A, POINT_B = 19, 22
SHAPE = 25  # 9 entries: centre or point, radius or half extents, normal
COLUMNS_FLOAT = 34
#: Reference columns: sigma_d (up to 7: position and quaternion) then sigma_dot_d (up to 6).
REFERENCE_RATE = 7
COLUMNS_REFERENCE = 13

#: Status codes of :func:`evaluate_activated`.
OK, NON_FINITE, EULER_SINGULAR = 0, 1, 2
#: :func:`evaluate_bounds` gives the kept rows as the bits of an int64 up to this many set-based tasks.
KEY_BITS = 62

_FRAME_KINDS = {
    FramePose: FRAME_POSE,
    EndEffectorPose: FRAME_POSE,
    VehiclePose: FRAME_POSE,
    FramePosition: FRAME_POSITION,
    EndEffectorPosition: FRAME_POSITION,
    VehiclePosition: FRAME_POSITION,
    FrameOrientation: FRAME_ORIENTATION,
    EndEffectorOrientation: FRAME_ORIENTATION,
    VehicleOrientation: FRAME_ORIENTATION,
}
_LIMITS = (VehicleAngleLimit, RollLimit, PitchLimit, YawLimit)
#: Snapshot shapes a point task can be evaluated against.
SHAPES = (Sphere, Box, Plane)


def _thresholds(floats: np.ndarray, th: Thresholds) -> None:
    for column, value in (
        (LOWER_SAFETY, th.lower_safety),
        (LOWER_ACTIVATION, th.lower_activation),
        (UPPER_ACTIVATION, th.upper_activation),
        (UPPER_SAFETY, th.upper_safety),
    ):
        floats[column] = math.nan if value is None else value


def write_parameters(task: Task, floats: np.ndarray) -> None:
    """Write a task's gain and (set-based) thresholds into its row of ``floats``.

    Args:
        task: a covered task.
        floats: its row (COLUMNS_FLOAT,).
    """
    floats[GAIN : GAIN + task.dim] = task.gain
    if isinstance(task, SetBasedTask):
        _thresholds(floats, task.thresholds)


def encode_shape(ints: np.ndarray, floats: np.ndarray, shape) -> bool:
    """Write a point task's obstacle into its row.

    Args:
        ints, floats: the task's row.
        shape: a :class:`~tasks.shapes.Sphere`, :class:`~tasks.shapes.Box`,
            :class:`~tasks.shapes.Plane`, a :class:`tasks.Obstacle` (read now), or None (absent).

    Returns:
        False when the shape is of another kind (not covered).
    """
    params = floats[SHAPE : SHAPE + 9]
    if shape is None:
        ints[AUX] = ABSENT
    elif type(shape) is Sphere or type(shape) is Obstacle:
        ints[AUX] = SPHERE
        params[0:3], params[3] = shape.centre, shape.radius
    elif type(shape) is Box:
        ints[AUX] = BOX
        params[0:3], params[3:6] = shape.centre, shape.half_extents
    elif type(shape) is Plane:
        ints[AUX] = PLANE
        params[0:3], params[6:9] = shape.point, shape.normal
    else:
        return False
    return True


def _point(robot, frame: str, offset, floats: np.ndarray, column: int) -> int:
    """The joint carrying a point of a frame; the point in that joint's coordinates into ``floats``."""
    frame_data = robot.model.frames[robot.frame_id(frame)]
    R = np.asarray(frame_data.placement.rotation, dtype=float)
    p = np.array(frame_data.placement.translation, dtype=float)
    if offset is not None:
        p = p + R @ np.asarray(offset, dtype=float)
    floats[column : column + 3] = p
    floats[FRAME_ROTATION : FRAME_ROTATION + 9] = R.ravel()
    return int(frame_data.parentJoint)


def task_row(task: Task, level: int, row: int) -> tuple[np.ndarray, np.ndarray] | None:
    """One task as a row of the compiled task table.

    Args:
        task: a task.
        level: its enabled level's index.
        row: for an equality task, its first row among the stacked equality rows.

    Returns:
        (ints (COLUMNS_INT,), floats (COLUMNS_FLOAT,)), or None when not covered.
    """
    kind_of = type(task)
    robot = task.robot
    ints = np.zeros(COLUMNS_INT, dtype=np.int64)
    floats = np.zeros(COLUMNS_FLOAT)
    ints[LEVEL], ints[ROW], ints[DIM] = level, row, task.dim
    write_parameters(task, floats)
    if kind_of in _FRAME_KINDS:
        if task.relative_to is not None:  # type: ignore[attr-defined]
            return None
        ints[KIND] = _FRAME_KINDS[kind_of]
        ints[JOINT_A] = _point(robot, task.frame, getattr(task, "point", None), floats, POINT_A)  # type: ignore[attr-defined]
        return ints, floats
    if kind_of in (VehicleAttitude, VehicleHeading):
        ints[KIND], (ints[AUX], ints[AUX2]) = EULER_ANGLES, task._rows  # type: ignore[attr-defined]
        return ints, floats
    if kind_of is VehicleDepth:
        ints[KIND] = DEPTH
        return ints, floats
    if kind_of is JointLimit:
        ints[KIND] = JOINT_LIMIT
        ints[AUX] = robot.model.nq - robot.n_joints + task.joint  # type: ignore[attr-defined]
        ints[AUX2] = robot.nv - robot.n_joints + task.joint  # type: ignore[attr-defined]
    elif kind_of in _LIMITS:
        ints[KIND], ints[AUX] = EULER_LIMIT, task._rows[0]  # type: ignore[attr-defined]
    elif kind_of is ObstacleDistance:
        ints[KIND] = POINT_SHAPE
        ints[JOINT_A] = _point(robot, task.frame, task.point, floats, POINT_A)  # type: ignore[attr-defined]
        if not encode_shape(ints, floats, task.obstacle):  # type: ignore[attr-defined]
            return None
    elif kind_of is VirtualWall:
        if task.attached_to is not None:  # type: ignore[attr-defined]
            return None
        ints[KIND], ints[AUX] = POINT_SHAPE, PLANE
        ints[JOINT_A] = _point(robot, task.frame, task.point, floats, POINT_A)  # type: ignore[attr-defined]
        floats[SHAPE : SHAPE + 3] = task.origin  # type: ignore[attr-defined]
        floats[SHAPE + 6 : SHAPE + 9] = task.normal  # type: ignore[attr-defined]
    elif kind_of is MinimumAltitude:
        if type(task.seabed) is not FlatSeabed:  # type: ignore[attr-defined]
            return None
        ints[KIND], ints[AUX] = POINT_SHAPE, FLAT_SEABED
        ints[JOINT_A] = _point(robot, task.frame, task.point, floats, POINT_A)  # type: ignore[attr-defined]
        floats[SHAPE] = task.seabed.depth(0.0, 0.0)  # type: ignore[attr-defined]
    elif kind_of is SelfHit:
        ints[KIND] = SELF_HIT
        ints[JOINT_A] = _point(robot, task.frame_a, task.point_a, floats, POINT_A)  # type: ignore[attr-defined]
        ints[JOINT_B] = _point(robot, task.frame_b, task.point_b, floats, POINT_B)  # type: ignore[attr-defined]
    else:
        return None
    return ints, floats


# ---------------------------------------------------------------------------- compiled helpers
def _rotation_to_quaternion(R: np.ndarray, out: np.ndarray) -> None:
    """:func:`robots.rotations.rotation_to_quaternion_unchecked` into ``out`` (4,) [eta, eps]."""
    r00, r11, r22 = R[0, 0], R[1, 1], R[2, 2]
    trace = r00 + r11 + r22
    if trace >= r00 and trace >= r11 and trace >= r22:
        s = 2.0 * np.sqrt(1.0 + trace)
        out[0], out[1] = 0.25 * s, (R[2, 1] - R[1, 2]) / s
        out[2], out[3] = (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif r00 >= r11 and r00 >= r22:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        out[0], out[1] = (R[2, 1] - R[1, 2]) / s, 0.25 * s
        out[2], out[3] = (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif r11 >= r22:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] + R[1, 1] - R[2, 2])
        out[0], out[1] = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s
        out[2], out[3] = 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 - R[0, 0] - R[1, 1] + R[2, 2])
        out[0], out[1] = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s
        out[2], out[3] = (R[1, 2] + R[2, 1]) / s, 0.25 * s
    norm = np.sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3])
    sign = -1.0 if out[0] / norm < 0.0 else 1.0
    for i in range(4):
        out[i] = sign * (out[i] / norm)


def _quaternion_error(qd: np.ndarray, q: np.ndarray, out: np.ndarray) -> None:
    """:func:`robots.rotations.quaternion_error_unchecked` into ``out`` (3,)."""
    sign = -1.0 if qd[0] * q[0] + qd[1] * q[1] + qd[2] * q[2] + qd[3] * q[3] < 0.0 else 1.0
    d0, d1, d2, d3 = sign * qd[0], sign * qd[1], sign * qd[2], sign * qd[3]
    out[0] = q[0] * d1 - d0 * q[1] - (d2 * q[3] - d3 * q[2])
    out[1] = q[0] * d2 - d0 * q[2] - (d3 * q[1] - d1 * q[3])
    out[2] = q[0] * d3 - d0 * q[3] - (d1 * q[2] - d2 * q[1])


def _vehicle_euler(configuration: np.ndarray, rpy: np.ndarray, T: np.ndarray) -> bool:
    """The vehicle's roll, pitch, yaw (``State.rpy``) and T(eta2) (Eq. 2.13); False at the
    representation singularity |cos(pitch)| < PITCH_SINGULARITY_TOLERANCE."""
    ex, ey, ez, eta = configuration[3], configuration[4], configuration[5], configuration[6]
    r00 = 2 * (eta**2 + ex**2) - 1
    r10 = 2 * (ex * ey + eta * ez)
    r20 = 2 * (ex * ez - eta * ey)
    r01 = 2 * (ex * ey - eta * ez)
    r11 = 2 * (eta**2 + ey**2) - 1
    r21 = 2 * (ey * ez + eta * ex)
    r22 = 2 * (eta**2 + ez**2) - 1
    horizontal = np.hypot(r00, r10)
    theta = np.arctan2(-r20, horizontal)
    if horizontal < 1e-9:
        rpy[0], rpy[1], rpy[2] = 0.0, theta, np.arctan2(-r01, r11)
    else:
        rpy[0], rpy[1], rpy[2] = np.arctan2(r21, r22), theta, np.arctan2(r10, r00)
    ct = np.cos(rpy[1])
    if abs(ct) < 1e-9:
        return False
    cf, sf, tt = np.cos(rpy[0]), np.sin(rpy[0]), np.tan(rpy[1])
    T[0, 0], T[0, 1], T[0, 2] = 1.0, sf * tt, cf * tt
    T[1, 0], T[1, 1], T[1, 2] = 0.0, cf, -sf
    T[2, 0], T[2, 1], T[2, 2] = 0.0, sf / ct, cf / ct
    return True


def _wrap(angle: float) -> float:
    """:func:`tasks.vehicle.wrap_angle` of one angle [rad]."""
    return (angle + np.pi) % (2.0 * np.pi) - np.pi


def _unit(v0: float, v1: float, v2: float, u: np.ndarray) -> float:
    """:func:`tasks.geometry.unit_direction`: u = v / |v| (the fallback direction below the
    tolerance), returns |v|."""
    norm = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    if norm < DIRECTION_TOLERANCE:
        u[0], u[1], u[2] = 0.0, 0.0, -1.0
    else:
        u[0], u[1], u[2] = v0 / norm, v1 / norm, v2 / norm
    return norm


def _clearance(kind: int, p: np.ndarray, params: np.ndarray, gradient: np.ndarray) -> float:
    """The signed clearance [m] of a point from a shape and its unit gradient (tasks.shapes,
    tasks.seabed: sphere ||p - c|| - r, box, plane n^T (p - point), flat seabed d - p_z)."""
    if kind == 1:
        return _unit(p[0] - params[0], p[1] - params[1], p[2] - params[2], gradient) - params[3]
    if kind == 2:
        outside = 0.0
        best, axis = -np.inf, 0
        for i in range(3):
            local = p[i] - params[i]
            q = abs(local) - params[3 + i]
            if q > best:
                best, axis = q, i
            gradient[i] = max(q, 0.0)
            outside += gradient[i] * gradient[i]
        outside = np.sqrt(outside)
        if outside > 0.0:
            for i in range(3):
                local = p[i] - params[i]
                sign = 1.0 if local > 0 else (-1.0 if local < 0 else 0.0)
                gradient[i] = sign * gradient[i] / outside
            return outside
        gradient[0], gradient[1], gradient[2] = 0.0, 0.0, 0.0
        gradient[axis] = 1.0 if p[axis] - params[axis] >= 0 else -1.0
        return best
    if kind == 3:
        gradient[0], gradient[1], gradient[2] = params[6], params[7], params[8]
        return (
            (p[0] - params[0]) * params[6] + (p[1] - params[1]) * params[7] + (p[2] - params[2]) * params[8]
        )
    if kind == 4:
        gradient[0], gradient[1], gradient[2] = 0.0, 0.0, -1.0
        return params[0] - p[2]
    gradient[0], gradient[1], gradient[2] = 0.0, 0.0, 0.0
    return np.nan


def _set_based_value(
    kind: int,
    ints: np.ndarray,
    f: np.ndarray,
    configuration: np.ndarray,
    R: np.ndarray,
    p: np.ndarray,
    rpy: np.ndarray,
    point: np.ndarray,
    point_b: np.ndarray,
    gradient: np.ndarray,
) -> float:
    """The value sigma of a set-based task (its row ``ints``, ``f``) at joint poses R, p; for
    point tasks also its point(s) and the unit gradient of the value in the point (into
    ``point``, ``point_b``, ``gradient``)."""
    if kind == 10:
        return configuration[ints[6]]
    if kind == 11:
        return rpy[ints[6]]
    joint = ints[4]
    for a in range(3):
        point[a] = p[joint, a] + R[joint, a, 0] * f[19] + R[joint, a, 1] * f[20] + R[joint, a, 2] * f[21]
    if kind == 12:
        return _clearance(ints[6], point, f[25:34], gradient)
    joint_b = ints[5]
    for a in range(3):
        point_b[a] = (
            p[joint_b, a] + R[joint_b, a, 0] * f[22] + R[joint_b, a, 1] * f[23] + R[joint_b, a, 2] * f[24]
        )
    return _unit(point[0] - point_b[0], point[1] - point_b[1], point[2] - point_b[2], gradient)


def _set_based_depths(
    configuration: np.ndarray,
    joints: np.ndarray,
    geometry: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    depths: np.ndarray,
) -> int:
    """Every set-based task's depth past its safety threshold (``Thresholds.classify``: 0
    inside the activation thresholds), as the one-step safety check reads them.

    Args:
        configuration: Pinocchio configuration (nq,).
        joints, geometry: the :class:`robots.chain.KinematicChain` arrays.
        ints, floats: a task table (equality rows are skipped).
        depths: (n,) output [task units]; equality tasks' entries are left alone.

    Returns:
        The number of set-based tasks.
    """
    nj = joints.shape[0]
    R = np.empty((nj, 3, 3))
    p = np.empty((nj, 3))
    joint_poses(configuration, joints, geometry, R, p)
    point, point_b, gradient = np.empty(3), np.empty(3), np.empty(3)
    rpy, T = np.empty(3), np.empty((3, 3))
    euler = False
    count = 0
    for i in range(ints.shape[0]):
        kind = ints[i, 0]
        if kind < 10:
            continue
        if kind == 11 and not euler:
            _vehicle_euler(configuration, rpy, T)  # the angles are defined at the singularity too
            euler = True
        f = floats[i]
        value = _set_based_value(kind, ints[i], f, configuration, R, p, rpy, point, point_b, gradient)
        depth = 0.0
        if value >= f[2] or value <= f[1]:
            if value - f[3] > depth:
                depth = value - f[3]
            if f[0] - value > depth:
                depth = f[0] - value
        depths[i] = depth
        count += 1
    return count


def _evaluate_activated(
    configuration: np.ndarray,
    joints: np.ndarray,
    geometry: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    references: np.ndarray,
    weights: np.ndarray,
    A: np.ndarray,
    r: np.ndarray,
    rows: np.ndarray,
    rates: np.ndarray,
    levels: np.ndarray,
    sides: np.ndarray,
    errors: np.ndarray,
    active: np.ndarray,
) -> tuple[int, int]:
    """A task table at one configuration, as the Evaluator's ``set_based="activated"`` mode.

    Args:
        configuration: Pinocchio configuration (nq,).
        joints, geometry: the :class:`robots.chain.KinematicChain` arrays.
        ints, floats: the task table (n, COLUMNS_INT), (n, COLUMNS_FLOAT), tasks in level order.
        references: (n, COLUMNS_REFERENCE) sigma_d and sigma_dot_d of the equality tasks.
        weights: W^(-1/2) (nv,) multiplying every Jacobian column (Eq. 2.41; ones: unweighted).
        A, r: (M, nv), (M,) outputs: the equality rows (weighted) and CLIK rates (Eq. 2.43).
        rows, rates, levels, sides: outputs with one slot per set-based task: the active
            tasks' rows (weighted), rates K (sigma_s - sigma) (Eq. 4.1), levels, sides
            (+1 upper, -1 lower), the first ``n_active`` slots filled, in table order.
        errors: (n,) output: ||sigma_tilde|| of equality tasks, the depth past the safety
            threshold of set-based ones.
        active: (n,) int64 output: the table indices of the active tasks (first ``n_active``).

    Returns:
        (n_active, status): status OK, NON_FINITE (a row, rate or reference is NaN/inf, or
        they overflow when summed) or EULER_SINGULAR (T(eta2) singular, Eq. 2.13).
    """
    nj, nv = joints.shape[0], A.shape[1]
    # the scratch in one allocation, borrowed (robots.jit.borrow; held to every return by
    # keep_alive): its views then cost no atomic reference counts
    owner = np.empty(12 * nj + 12 * nv + 40)
    work = borrow(owner)
    R = work[: 9 * nj].reshape((nj, 3, 3))
    p = work[9 * nj : 12 * nj].reshape((nj, 3))
    at = 12 * nj
    J = work[at : at + 6 * nv].reshape((6, nv))
    J_b = work[at + 6 * nv : at + 12 * nv].reshape((6, nv))
    at += 12 * nv
    point, point_b, Rf = work[at : at + 3], work[at + 3 : at + 6], work[at + 6 : at + 15].reshape((3, 3))
    quaternion, error, gradient = work[at + 15 : at + 19], work[at + 19 : at + 25], work[at + 25 : at + 28]
    rpy, T = work[at + 28 : at + 31], work[at + 31 : at + 40].reshape((3, 3))
    joint_poses(configuration, joints, geometry, R, p)
    euler = False
    checksum = 0.0
    n_active = 0
    for i in range(ints.shape[0]):
        kind, row, dim = ints[i, 0], ints[i, 2], ints[i, 3]
        f = floats[i]
        if (kind == 4 or kind == 11) and not euler:
            if not _vehicle_euler(configuration, rpy, T):
                keep_alive(owner)
                return n_active, 2
            euler = True
        if kind < 10:
            ref = references[i]
            if kind == 5:  # vehicle depth
                for c in range(nv):
                    A[row, c] = 0.0
                for c in range(3):
                    A[row, c] = R[1, 2, c] * weights[c]
                error[0] = ref[0] - configuration[2]
            elif kind == 4:  # Euler angles
                for k in range(2):
                    angle = ints[i, 6 + k]
                    for c in range(nv):
                        A[row + k, c] = 0.0
                    for c in range(3):
                        A[row + k, 3 + c] = T[angle, c] * weights[3 + c]
                    error[k] = _wrap(ref[k] - rpy[angle])
            else:  # frame pose, position, orientation
                joint = ints[i, 4]
                for a in range(3):
                    point[a] = (
                        p[joint, a] + R[joint, a, 0] * f[19] + R[joint, a, 1] * f[20] + R[joint, a, 2] * f[21]
                    )
                point_jacobian(joints, geometry, R, p, joint, point, J)
                first = 3 if kind == 3 else 0
                for k in range(dim):
                    for c in range(nv):
                        A[row + k, c] = J[first + k, c] * weights[c]
                if kind != 3:
                    for a in range(3):
                        error[a] = ref[a] - point[a]
                if kind != 2:
                    for a in range(3):
                        for b in range(3):
                            Rf[a, b] = (
                                R[joint, a, 0] * f[10 + b]
                                + R[joint, a, 1] * f[13 + b]
                                + R[joint, a, 2] * f[16 + b]
                            )
                    _rotation_to_quaternion(Rf, quaternion)
                    offset = 3 if kind == 1 else 0
                    _quaternion_error(ref[offset : offset + 4], quaternion, error[offset : offset + 3])
            squared = 0.0
            for k in range(dim):
                r[row + k] = ref[7 + k] + f[4 + k] * error[k]
                squared += error[k] * error[k]
                checksum += r[row + k]
                for c in range(nv):
                    checksum += A[row + k, c]
            errors[i] = np.sqrt(squared)
            continue
        # set-based: the value, and its row only when active (_set_based_value written out: the
        # call, with numba's reference counting of its array arguments, cost ~0.8 us on bench (b))
        if kind == 10:
            value = configuration[ints[i, 6]]
        elif kind == 11:
            value = rpy[ints[i, 6]]
        else:
            joint = ints[i, 4]
            for a in range(3):
                point[a] = (
                    p[joint, a] + R[joint, a, 0] * f[19] + R[joint, a, 1] * f[20] + R[joint, a, 2] * f[21]
                )
            if kind == 12:
                value = _clearance(ints[i, 6], point, f[25:34], gradient)
            else:
                joint_b = ints[i, 5]
                for a in range(3):
                    point_b[a] = (
                        p[joint_b, a]
                        + R[joint_b, a, 0] * f[22]
                        + R[joint_b, a, 1] * f[23]
                        + R[joint_b, a, 2] * f[24]
                    )
                value = _unit(point[0] - point_b[0], point[1] - point_b[1], point[2] - point_b[2], gradient)
        side = 0
        if value >= f[2]:
            side = 1
        elif value <= f[1]:
            side = -1
        if side == 0:
            errors[i] = 0.0
            continue
        depth = 0.0
        if value - f[3] > depth:
            depth = value - f[3]
        if f[0] - value > depth:
            depth = f[0] - value
        errors[i] = depth
        k = n_active
        n_active += 1
        active[k], levels[k], sides[k] = i, ints[i, 1], side
        rates[k] = f[4] * ((f[3] if side == 1 else f[0]) - value)
        if kind == 10:
            for c in range(nv):
                rows[k, c] = 0.0
            rows[k, ints[i, 7]] = weights[ints[i, 7]]
        elif kind == 11:
            for c in range(nv):
                rows[k, c] = 0.0
            for c in range(3):
                rows[k, 3 + c] = T[ints[i, 6], c] * weights[3 + c]
        else:
            point_jacobian(joints, geometry, R, p, ints[i, 4], point, J)
            if kind == 13:
                point_jacobian(joints, geometry, R, p, ints[i, 5], point_b, J_b)
                for c in range(nv):
                    for a in range(3):
                        J[a, c] -= J_b[a, c]
            for c in range(nv):
                rows[k, c] = (
                    gradient[0] * J[0, c] + gradient[1] * J[1, c] + gradient[2] * J[2, c]
                ) * weights[c]
        checksum += rates[k]
        for c in range(nv):
            checksum += rows[k, c]
    if not np.isfinite(checksum):
        keep_alive(owner)
        return n_active, 1
    keep_alive(owner)
    return n_active, 0


def _set_based_row(
    kind: int,
    ints: np.ndarray,
    joints: np.ndarray,
    geometry: np.ndarray,
    R: np.ndarray,
    p: np.ndarray,
    point: np.ndarray,
    point_b: np.ndarray,
    gradient: np.ndarray,
    T: np.ndarray,
    J: np.ndarray,
    J_b: np.ndarray,
    out: np.ndarray,
) -> None:
    """The Jacobian row c (nv,) of a set-based task (its row ``ints``), unweighted, into ``out``:
    e_i^T of a joint limit (Eq. 4.32), a row of T(eta2) for a roll/pitch/yaw limit (Eq. 2.13),
    g^T J_pos for a point task (Eq. 4.30, 4.39; ``SelfHit``: g^T (J_a - J_b)), with the
    point(s) and gradient g that :func:`_set_based_value` wrote. ``J``, ``J_b``: (6, nv) scratch."""
    nv = out.shape[0]
    for c in range(nv):
        out[c] = 0.0
    if kind == 10:
        out[ints[7]] = 1.0
    elif kind == 11:
        for c in range(3):
            out[3 + c] = T[ints[6], c]
    else:
        point_jacobian(joints, geometry, R, p, ints[4], point, J)
        if kind == 13:
            point_jacobian(joints, geometry, R, p, ints[5], point_b, J_b)
            for c in range(nv):
                for a in range(3):
                    J[a, c] -= J_b[a, c]
        for c in range(nv):
            out[c] = gradient[0] * J[0, c] + gradient[1] * J[1, c] + gradient[2] * J[2, c]


def _evaluate_bounds(
    configuration: np.ndarray,
    dt: float,
    limits: np.ndarray,
    margin: float,
    joints: np.ndarray,
    geometry: np.ndarray,
    ints: np.ndarray,
    floats: np.ndarray,
    references: np.ndarray,
    ones: np.ndarray,
    A: np.ndarray,
    r: np.ndarray,
    rows: np.ndarray,
    rates: np.ndarray,
    levels: np.ndarray,
    sides: np.ndarray,
    errors: np.ndarray,
    active: np.ndarray,
    C: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    kept: np.ndarray,
) -> tuple[int, int, int, int]:
    """A task table at one configuration as HQP's evaluation needs it: the equality rows and CLIK
    rates, every task's error and the activity of the set-based tasks (all three by
    :func:`evaluate_activated`, unweighted), and the rate bounds of the set-based rows that can
    bind within the velocity limits (``taskqp.solvers.hqp.rows``).

    A set-based task of value sigma gives the row lo <= c zeta <= hi with
    lo = (sigma_s,l - sigma) / dt, hi = (sigma_s,u - sigma) / dt (-inf/inf for an absent side;
    its next-step value within the safety thresholds, Fig. 4.1). With L = sum_i |c_i| b_i over
    the nonzero c_i (every b_i finite; for a joint limit L = b_i) the row is kept unless
    lo < -(L + margin) and hi > L + margin.

    Args:
        configuration: Pinocchio configuration (nq,).
        dt: the control period [s].
        limits: the velocity limits b (nv,) (inf: none).
        margin: the pruning margin [task units/s].
        joints, geometry: the :class:`robots.chain.KinematicChain` arrays.
        ints, floats, references: the task table, as :func:`evaluate_activated` takes it.
        ones: (nv,) ones (the unweighted columns).
        A, r, rows, rates, levels, sides, errors, active: :func:`evaluate_activated`'s outputs
            (``rows``, ``rates``: the activated rows, not HQP's; scratch here).
        C, lower, upper: outputs with one slot per set-based task: the kept rows (unweighted)
            and their rate bounds, the first ``n_kept`` slots filled, in table order.
        kept: (n,) int64 output: the table indices of the kept rows (first ``n_kept``).

    Returns:
        (n_active, n_kept, key, status): ``key`` the kept rows as bits (bit j: the j-th
        set-based task of the table kept; -1 with more than :data:`KEY_BITS` set-based tasks),
        status as :func:`evaluate_activated`'s (NON_FINITE also for a non-finite set-based
        value or row).
    """
    n_active, status = evaluate_activated(
        configuration,
        joints,
        geometry,
        ints,
        floats,
        references,
        ones,
        A,
        r,
        rows,
        rates,
        levels,
        sides,
        errors,
        active,
    )
    if status != 0:
        return n_active, 0, -1, status
    nj, nv = joints.shape[0], A.shape[1]
    R = np.empty((nj, 3, 3))
    p = np.empty((nj, 3))
    posed = False  # the joint poses are computed for the first point task (joint limits need none)
    J = np.empty((6, nv))
    J_b = np.empty((6, nv))
    point, point_b, gradient = np.empty(3), np.empty(3), np.empty(3)
    rpy, T = np.empty(3), np.empty((3, 3))
    euler = False
    checksum = 0.0
    n_kept = 0
    key = 0
    ordinal = -1
    for i in range(ints.shape[0]):
        kind = ints[i, 0]
        if kind < 10:
            continue
        ordinal += 1
        if kind == 11 and not euler:
            _vehicle_euler(configuration, rpy, T)  # not singular: evaluate_activated checked it
            euler = True
        elif kind > 11 and not posed:
            joint_poses(configuration, joints, geometry, R, p)
            posed = True
        # a joint limit (most of the set-based tasks) inline: its value is a coordinate and its
        # row e_i^T (what _set_based_value and _set_based_row give, without their views and calls)
        if kind == 10:
            value = configuration[ints[i, 6]]
        else:
            value = _set_based_value(
                kind, ints[i], floats[i], configuration, R, p, rpy, point, point_b, gradient
            )
        checksum += value
        safe_lower, safe_upper = floats[i, 0], floats[i, 3]
        lo = -np.inf if np.isnan(safe_lower) else (safe_lower - value) / dt
        hi = np.inf if np.isnan(safe_upper) else (safe_upper - value) / dt
        if kind == 10:
            reach = limits[ints[i, 7]] + margin
            keep = lo >= -reach or hi <= reach
            if keep:
                for c in range(nv):
                    C[n_kept, c] = 0.0
                C[n_kept, ints[i, 7]] = 1.0
        else:
            row = C[n_kept]
            _set_based_row(kind, ints[i], joints, geometry, R, p, point, point_b, gradient, T, J, J_b, row)
            keep = False
            reach = 0.0
            for c in range(nv):
                checksum += row[c]
                if row[c] != 0.0:
                    if not np.isfinite(limits[c]):
                        keep = True
                    reach += abs(row[c]) * limits[c]
            reach += margin
            keep = keep or lo >= -reach or hi <= reach
        if keep:
            lower[n_kept], upper[n_kept], kept[n_kept] = lo, hi, i
            n_kept += 1
            if key >= 0:
                key = key | (1 << ordinal) if ordinal < KEY_BITS else -1
    if not np.isfinite(checksum):
        return n_active, n_kept, key, 1
    return n_active, n_kept, key, 0


evaluate_activated = njit(_evaluate_activated)
evaluate_bounds = njit(_evaluate_bounds)
_set_based_row = njit(_set_based_row)
set_based_depths = njit(_set_based_depths)
_set_based_value = njit(_set_based_value)
_rotation_to_quaternion = njit(_rotation_to_quaternion)
_quaternion_error = njit(_quaternion_error)
_vehicle_euler = njit(_vehicle_euler)
_wrap = njit(_wrap)
_unit = njit(_unit)
_clearance = njit(_clearance)

__all__ = [
    "COLUMNS_FLOAT",
    "COLUMNS_INT",
    "COLUMNS_REFERENCE",
    "KEY_BITS",
    "SHAPES",
    "encode_shape",
    "evaluate_activated",
    "evaluate_bounds",
    "set_based_depths",
    "task_row",
    "write_parameters",
]
