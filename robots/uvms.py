"""The UVMS: a free-flying vehicle (Pinocchio free-flyer) carrying an arm, or the arm alone.

Velocity convention (Eq. 2.15): zeta = [nu1, nu2, qdot] with nu1, nu2 the body-frame linear
and angular vehicle velocity; for a fixed-base robot zeta = qdot. Jacobians map zeta to the
inertial-frame linear and angular velocity of a frame (Pinocchio LOCAL_WORLD_ALIGNED),
which is Eq. (2.32)-(2.35).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from robots.arm import Arm
from robots.body import RigidBody, vehicle_inertia
from robots.errors import TaskqpError
from robots.rotations import rpy_to_quaternion, rpy_to_rotation, skew
from robots.state import IDENTITY_QUATERNION, State
from robots.validation import as_scalar, as_unit_quaternion, as_vector

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class UVMS:
    """Kinematics of an underwater vehicle-manipulator system on Pinocchio.

    ``UVMS(arm, vehicle=..., mount=...)`` floats the vehicle (nv = 6 + n);
    ``UVMS.fixed_base(arm)`` is the arm alone (nv = n). ``mount`` is the arm base frame 0 in
    the body frame B (for a fixed base: in the inertial frame).
    """

    def __init__(
        self, arm: Arm, vehicle=None, mount: pin.SE3 | None = None, *, floating: bool = True
    ) -> None:
        if not isinstance(arm, Arm):
            raise TaskqpError(f"arm must be a robots.Arm, got {type(arm).__name__}")
        self.arm = arm
        self.floating = bool(floating)
        self.mount = _as_se3(mount)
        self.vehicle = (vehicle if vehicle is not None else RigidBody()) if self.floating else None
        root = pin.Model()
        if self.floating:
            joint_id = root.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "vehicle")
            root.appendBodyToJoint(joint_id, vehicle_inertia(self.vehicle), pin.SE3.Identity())
            root.addFrame(pin.Frame("vehicle", joint_id, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        else:
            joint_id = 0
        base_id = root.addFrame(pin.Frame("base", joint_id, self.mount, pin.FrameType.OP_FRAME))
        self.model: pin.Model = pin.appendModel(root, arm.model, base_id, pin.SE3.Identity())
        self.data: pin.Data = self.model.createData()
        self._frame_ids = {
            frame.name: i for i, frame in enumerate(self.model.frames) if frame.name != "universe"
        }
        self._oMf = self.data.oMf  # keep the container: indexing it is cheaper than data.oMf[...]
        self._cached_state: State | None = None
        #: (state, frame, dw/dq) of the last manipulability gradient: a task asks twice per step
        self._cached_gradient: tuple[State, str, np.ndarray] | None = None

    @classmethod
    def fixed_base(cls, arm: Arm, mount: pin.SE3 | None = None) -> UVMS:
        """The arm alone, its base frame 0 at ``mount`` in the inertial frame (the thesis' Jaco2 mock-up).

        Args:
            arm: the arm.
            mount: frame 0 in the inertial frame (a ``pinocchio.SE3`` or a 4x4 matrix [m]; identity).

        Returns:
            The fixed-base :class:`UVMS` (nv = n).
        """
        return cls(arm, mount=mount, floating=False)

    # ----------------------------------------------------------------- sizes and names
    @property
    def n_joints(self) -> int:
        return self.arm.n_joints

    @property
    def nv(self) -> int:
        """Size of zeta: 6 + n floating, n fixed-base."""
        return self.model.nv

    @property
    def arm_slice(self) -> slice:
        """Columns of zeta that are joint rates."""
        return slice(self.nv - self.n_joints, self.nv)

    @property
    def frame_names(self) -> list[str]:
        return list(self._frame_ids)

    def frame_id(self, frame: str) -> int:
        """Pinocchio's id of a frame.

        Args:
            frame: a frame name ("ee", "jointN", "linkN", "base", "vehicle").

        Returns:
            The id; an unknown name raises a TaskqpError listing the valid ones.
        """
        try:
            return self._frame_ids[frame]
        except (KeyError, TypeError):
            raise TaskqpError(
                f"unknown frame {frame!r}; valid frames: {', '.join(self._frame_ids)}"
            ) from None

    def __repr__(self) -> str:
        kind = "floating" if self.floating else "fixed-base"
        return f"UVMS({self.arm.name!r}, {kind}, nv={self.nv})"

    # ----------------------------------------------------------------- states
    def state(self, position=None, rpy=None, q=None, *, quaternion=None) -> State:
        """A state; any argument omitted means zero (identity attitude).

        Args:
            position: vehicle position (3,) [m], inertial NED (floating robots only).
            rpy: vehicle roll, pitch, yaw [rad] (or give ``quaternion``).
            q: joint positions (n,) [rad].
            quaternion: vehicle attitude [eta, eps].

        Returns:
            The :class:`robots.State`.
        """
        q = np.zeros(self.n_joints) if q is None else as_vector(q, self.n_joints, "q")
        if not self.floating:
            if position is not None or rpy is not None or quaternion is not None:
                raise TaskqpError("a fixed-base robot has no vehicle pose: give q only")
            return State(np.zeros(3), IDENTITY_QUATERNION, q, floating=False)
        if rpy is not None and quaternion is not None:
            raise TaskqpError("give the attitude as rpy or as quaternion, not both")
        position = np.zeros(3) if position is None else as_vector(position, 3, "position")
        if quaternion is not None:
            quaternion = as_unit_quaternion(quaternion)
        else:
            quaternion = IDENTITY_QUATERNION if rpy is None else rpy_to_quaternion(rpy)
        return State(position, quaternion, q, floating=True)

    def configuration(self, state: State) -> np.ndarray:
        """Pinocchio configuration vector of a state (quaternion stored x, y, z, w).

        Args:
            state: a state of this robot.

        Returns:
            The configuration (nq,).
        """
        self._check_state(state)
        return state.configuration

    def state_from_configuration(self, configuration) -> State:
        """Inverse of :meth:`configuration`.

        Args:
            configuration: a Pinocchio configuration (nq,).

        Returns:
            The :class:`robots.State`.
        """
        configuration = as_vector(configuration, self.model.nq, "configuration")
        if not self.floating:
            return State(np.zeros(3), IDENTITY_QUATERNION, configuration, floating=False)
        x, y, z, w = configuration[3:7]
        return State(configuration[:3], np.array([w, x, y, z]), configuration[7:], floating=True)

    def integrate(self, state: State, zeta, dt: float) -> State:
        """The state after applying a constant velocity, on SE(3) x R^n.

        Args:
            state: the start state.
            zeta: velocity (nv,) [m/s, rad/s] (body-frame vehicle twist, Eq. 2.15, then joint rates).
            dt: duration [s].

        Returns:
            The new state.
        """
        self._check_state(state)
        zeta = as_vector(zeta, self.nv, "zeta")
        dt = as_scalar(dt, "dt")
        configuration = pin.integrate(self.model, state.configuration, zeta * dt)
        if not self.floating:
            return State._trusted(state.position, state.quaternion, configuration, False, configuration)
        x, y, z, w = configuration[3:7]
        quaternion = np.array([w, x, y, z])
        quaternion /= np.linalg.norm(quaternion)
        if quaternion[0] < 0.0:
            quaternion = -quaternion
        return State._trusted(configuration[:3], quaternion, configuration[7:], True)

    def neutral_state(self) -> State:
        """The zero state (vehicle at the origin, identity attitude, joints at 0).

        Returns:
            The :class:`robots.State`.
        """
        return self.state()

    def random_state(
        self, rng: np.random.Generator, *, joint_range: float = np.pi, position_range: float = 1.0
    ) -> State:
        """A random state: joints uniform within their limits (or +-joint_range when continuous).

        Args:
            rng: the random generator.
            joint_range: the range of continuous joints [rad].
            position_range: the vehicle position's range per axis [m] (attitude uniform on SO(3)).

        Returns:
            The :class:`robots.State`.
        """
        lower = np.maximum(self.arm.lower, -joint_range)
        upper = np.minimum(self.arm.upper, joint_range)
        q = rng.uniform(lower, upper)
        if not self.floating:
            return self.state(q=q)
        quaternion = rng.normal(size=4)
        return self.state(
            rng.uniform(-position_range, position_range, 3),
            q=q,
            quaternion=quaternion / np.linalg.norm(quaternion),
        )

    def _check_state(self, state: State) -> None:
        if not isinstance(state, State):
            raise TaskqpError(f"state must be a robots.State, got {type(state).__name__}")
        if state.floating != self.floating or state.q.shape[0] != self.n_joints:
            raise TaskqpError(
                f"state does not belong to this robot: expected {'a floating' if self.floating else 'a fixed-base'} "
                f"state with {self.n_joints} joints, got floating={state.floating} with {state.q.shape[0]} joints"
            )

    # ----------------------------------------------------------------- kinematics
    def _update(self, state: State) -> None:
        """Forward kinematics and all joint Jacobians at ``state``, cached for the last state."""
        self._check_state(state)
        pin.computeJointJacobians(self.model, self.data, state.configuration)
        pin.updateFramePlacements(self.model, self.data)
        self._cached_state = state

    def frame_pose(self, state: State, frame: str = "ee", point=None) -> tuple[np.ndarray, np.ndarray]:
        """Pose of a frame, or of a point fixed on it, in the inertial frame.

        Args:
            state: the robot state.
            frame: the frame's name.
            point: an offset (3,) [m] in the frame's coordinates, or None (the origin).

        Returns:
            (p_I (3,) [m], R_I (3, 3)).
        """
        frame_id = self.frame_id(frame)
        if state is not self._cached_state:
            self._update(state)
        H = self._oMf[frame_id].homogeneous
        if point is None:
            return H[:3, 3], H[:3, :3]
        return H[:3, 3] + H[:3, :3] @ as_vector(point, 3, "point"), H[:3, :3]

    def frame_jacobian(self, state: State, frame: str = "ee", point=None) -> np.ndarray:
        """Jacobian [J_pos; J_or] of a frame (or a point on it) in the inertial frame, Eq. (2.33)-(2.35).

        Args:
            state: the robot state.
            frame: the frame's name.
            point: an offset (3,) [m] in the frame's coordinates, or None.

        Returns:
            (6, nv), mapping zeta to the inertial linear [m/s] and angular [rad/s] velocity.
        """
        frame_id = self.frame_id(frame)
        if state is not self._cached_state:
            self._update(state)
        jacobian = pin.getFrameJacobian(self.model, self.data, frame_id, _LWA)
        if point is not None:
            offset_I = self._oMf[frame_id].rotation @ as_vector(point, 3, "point")
            jacobian[:3] -= skew(offset_I) @ jacobian[3:]
        return jacobian

    def point_position(self, state: State, frame: str, point=None) -> np.ndarray:
        """Inertial position of a point fixed on a frame.

        Args:
            state: the robot state.
            frame: the frame's name.
            point: an offset (3,) [m], or None.

        Returns:
            The position (3,) [m].
        """
        return self.frame_pose(state, frame, point)[0]

    def point_jacobian(self, state: State, frame: str, point=None) -> np.ndarray:
        """Linear-velocity Jacobian of a point fixed on a frame.

        Args:
            state: the robot state.
            frame: the frame's name.
            point: an offset (3,) [m], or None.

        Returns:
            (3, nv).
        """
        return self.frame_jacobian(state, frame, point)[:3]

    def points_kinematics(
        self,
        state: State,
        frames: Sequence[str],
        offsets: Sequence[np.ndarray | Sequence[float] | None] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Positions and linear Jacobians of many points, each fixed on a frame, in one call.

        One forward-kinematics pass (cached for the last state), then per point p = p_F + R_F o
        and J = J_pos,F - S(R_F o) J_or,F (Eq. 2.33-2.35, inertial-frame aligned).

        Args:
            state: the robot state.
            frames: k frame names, one per point.
            offsets: k offsets [m] in each frame's own coordinates (None entries, or None for
                all: the frame origin).

        Returns:
            (positions, jacobians): (k, 3) inertial positions [m] and (k, 3, nv) Jacobians
            mapping zeta [m/s, rad/s] to the points' inertial velocities [m/s].
        """
        if offsets is not None and len(offsets) != len(frames):
            raise TaskqpError(f"offsets must have one entry per frame ({len(frames)}), got {len(offsets)}")
        frame_ids = [self.frame_id(frame) for frame in frames]
        vectors = [
            None if o is None else as_vector(o, 3, "offset") for o in (offsets or [None] * len(frames))
        ]
        positions = np.empty((len(frame_ids), 3))
        jacobians = np.empty((len(frame_ids), 3, self.nv))
        self.fill_points_kinematics(state, frame_ids, vectors, positions, jacobians)
        return positions, jacobians

    def fill_points_kinematics(
        self,
        state: State,
        frame_ids: Sequence[int],
        offsets: Sequence[np.ndarray | None],
        positions: np.ndarray,
        jacobians: np.ndarray,
    ) -> None:
        """:meth:`points_kinematics` into preallocated arrays, for callers that validated the
        frame ids (:meth:`frame_id`) and the float offsets [m] once (the per-step hot path).

        Args:
            state: the robot state.
            frame_ids: k frame ids.
            offsets: k offsets [m] (float64 3-vectors) or None.
            positions: (k, 3) output [m].
            jacobians: (k, 3, nv) output.
        """
        if state is not self._cached_state:
            self._update(state)
        model, data, oMf = self.model, self.data, self._oMf
        for i, (frame_id, offset) in enumerate(zip(frame_ids, offsets)):
            placement = oMf[frame_id]
            J = pin.getFrameJacobian(model, data, frame_id, _LWA)
            if offset is None:
                positions[i] = placement.translation
                jacobians[i] = J[:3]
            else:
                offset_I = placement.rotation @ offset
                positions[i] = placement.translation + offset_I
                jacobians[i] = J[:3] - skew(offset_I) @ J[3:]

    def arm_jacobian(self, state: State, frame: str = "ee") -> np.ndarray:
        """Arm-only Jacobian [J_pos,arm; J_or,arm] (Eq. 4.35), inertial-frame aligned.

        Args:
            state: the robot state.
            frame: the frame's name.

        Returns:
            (6, n).
        """
        return self.frame_jacobian(state, frame)[:, self.arm_slice]

    def manipulability(self, state: State, frame: str = "ee") -> float:
        """w = sqrt(det(J_arm J_arm^T)), Eq. (4.34), computed as the product of J_arm's singular
        values (also valid when the arm has fewer than 6 joints).

        Args:
            state: the robot state.
            frame: the frame whose arm Jacobian is used.

        Returns:
            w (>= 0; units of J_arm's singular values multiplied).
        """
        return float(np.prod(np.linalg.svd(self.arm_jacobian(state, frame), compute_uv=False)))

    def manipulability_gradient(self, state: State, frame: str = "ee") -> np.ndarray:
        """dw/dq, analytic: dw = sum_j (prod_{l != j} s_l) u_j^T dJ v_j over the singular triplets of
        J_arm, with dJ/dq_k from the kinematic Hessian. Finite at singular configurations (a one-sided
        derivative there).

        Args:
            state: the robot state.
            frame: the frame whose arm Jacobian is used.

        Returns:
            dw/dq (n,) [w per rad].
        """
        cached = self._cached_gradient
        if cached is not None and cached[0] is state and cached[1] == frame:
            return cached[2].copy()
        jacobian = self.arm_jacobian(state, frame)
        hessian = self.arm_jacobian_derivative(state, frame)
        U, s, Vt = np.linalg.svd(jacobian, full_matrices=False)
        r = s.shape[0]
        # others[j] = prod_{l != j} s_l, from prefix and suffix products (no division by s_j = 0)
        prefix = np.concatenate(([1.0], np.cumprod(s[: r - 1])))
        suffix = np.concatenate((np.cumprod(s[:0:-1])[::-1], [1.0]))
        others = prefix * suffix
        # d s_j / d q_k = u_j^T (dJ/dq_k) v_j
        ds = np.einsum("aj,kab,jb->kj", U, hessian, Vt)
        gradient = ds @ others
        self._cached_gradient = (state, frame, gradient)
        return gradient.copy()

    def arm_jacobian_derivative(self, state: State, frame: str = "ee") -> np.ndarray:
        """H[k] = d J_arm / d q_k for the world-aligned arm Jacobian of a frame.

        With S_i = (v_i, w_i) the world-frame screw of joint i: dS_i/dq_k = ad(S_k) S_i for k < i,
        else 0; the frame point p moves with dp/dq_k = v_k + w_k x p.

        Args:
            state: the robot state.
            frame: the frame's name.

        Returns:
            H (n, 6, n).
        """
        frame_id = self.frame_id(frame)
        if state is not self._cached_state:
            self._update(state)
        J_world = self.data.J[:, self.arm_slice]  # world-frame joint screws from computeJointJacobians
        V, W = J_world[:3], J_world[3:]  # (3, n): columns v_i, w_i
        p = self._oMf[frame_id].translation
        n = V.shape[1]
        S_W, S_V = _skew_stack(W.T), _skew_stack(V.T)  # (n, 3, 3): [w_k]x, [v_k]x
        Jp = V + (S_W @ p).T  # (3, n): dp/dq_i = v_i + w_i x p
        # layout [k, :, i] = d(column i)/dq_k; the screws of joints after k move with joint k
        before = np.triu(np.ones((n, n)), 1)[:, None, :]  # before[k, 0, i] = k < i
        dW = before * (S_W @ W)  # w_k x w_i
        dV = before * (S_W @ V + S_V @ W)  # w_k x v_i + v_k x w_i
        dJp = dV - _skew(p) @ dW - _skew_stack(Jp.T) @ W  # + dw_i x p + w_i x dp/dq_k
        return np.concatenate((dJp, dW), axis=1)


def _skew(v: np.ndarray) -> np.ndarray:
    """[v]x (3, 3) for one 3-vector."""
    return _skew_stack(v[None, :])[0]


def _skew_stack(vectors: np.ndarray) -> np.ndarray:
    """[v_k]x (k, 3, 3) for the rows v_k of a (k, 3) array: one matmul then does k cross products."""
    out = np.zeros((vectors.shape[0], 3, 3))
    out[:, 0, 1], out[:, 0, 2], out[:, 1, 2] = -vectors[:, 2], vectors[:, 1], -vectors[:, 0]
    out[:, 1, 0], out[:, 2, 0], out[:, 2, 1] = vectors[:, 2], -vectors[:, 1], vectors[:, 0]
    return out


def _as_se3(mount) -> pin.SE3:
    if mount is None:
        return pin.SE3.Identity()
    if isinstance(mount, pin.SE3):
        return mount.copy()
    try:
        matrix = np.asarray(mount, dtype=float)
    except (TypeError, ValueError) as err:
        raise TaskqpError(
            f"mount must be a pinocchio.SE3 or a 4x4 homogeneous matrix, got {mount!r}"
        ) from err
    if matrix.shape != (4, 4) or not np.allclose(matrix[3], [0, 0, 0, 1]):
        raise TaskqpError(
            f"mount must be a pinocchio.SE3 or a 4x4 homogeneous matrix, got shape {matrix.shape}"
        )
    R = matrix[:3, :3]
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
        raise TaskqpError("mount rotation must be a proper rotation matrix")
    return pin.SE3(R, matrix[:3, 3])


def mount_from(
    position: Sequence[float] = (0.0, 0.0, 0.0), rpy: Sequence[float] = (0.0, 0.0, 0.0)
) -> pin.SE3:
    """The arm base frame 0 in the body frame, from a position and roll-pitch-yaw.

    Args:
        position: frame 0's origin in the body frame (3,) [m].
        rpy: its roll, pitch, yaw [rad].

    Returns:
        The ``pinocchio.SE3``.
    """
    return pin.SE3(rpy_to_rotation(rpy), as_vector(position, 3, "mount position"))
