"""What an arm is: a Pinocchio model built from a DH table or loaded from a URDF.

Frames of every arm model (the names other modules rely on):

- ``joint{i}`` (i = 1..n): the frame of joint i after its motion, origin on the joint axis;
  for a DH arm this is DH frame i-1 rotated by q_i about its z axis.
- ``link{i}`` (i = 1..n): DH frame i (carried by joint i); for a URDF arm, joint i's child link.
- ``ee``: the end-effector, ``link{n}`` composed with the arm's tool transform.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from robots.errors import TaskqpError
from robots.validation import as_vector

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
JOINT_TYPES = (REVOLUTE, PRISMATIC)

#: Mass [kg] and radius [m] of the default link body (a solid sphere at the link's midpoint).
DEFAULT_LINK_MASS = 1.0
DEFAULT_LINK_RADIUS = 0.05


@dataclass(frozen=True)
class LinkInertia:
    """Mass [kg], centre of mass [m] and rotational inertia about it [kg m^2], in DH frame i."""

    mass: float
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.eye(3) * 1e-3)

    def to_pinocchio(self) -> pin.Inertia:
        return pin.Inertia(float(self.mass), np.asarray(self.com, float), np.asarray(self.inertia, float))


def dh_transform(a: float, alpha: float, d: float, theta: float) -> pin.SE3:
    """Standard DH transform A = Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    rotation = np.array([[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0.0, sa, ca]])
    return pin.SE3(rotation, np.array([a * ct, a * st, d]))


def _limits(values, n: int, name: str, *, default: float) -> tuple[np.ndarray, np.ndarray]:
    """Read ``n`` (lower, upper) pairs; ``None`` for a pair means unbounded (continuous)."""
    if values is None:
        return np.full(n, -default), np.full(n, default)
    values = list(values)
    if len(values) != n:
        raise TaskqpError(f"{name} must give {n} (lower, upper) pairs, one per joint, got {len(values)}")
    lower, upper = np.empty(n), np.empty(n)
    for i, pair in enumerate(values):
        if pair is None:
            lower[i], upper[i] = -np.inf, np.inf
            continue
        try:
            lo, hi = (float(x) for x in pair)
        except (TypeError, ValueError) as err:
            raise TaskqpError(f"{name}[{i}] must be a (lower, upper) pair or None, got {pair!r}") from err
        if np.isnan(lo) or np.isnan(hi) or not lo < hi:
            raise TaskqpError(f"{name}[{i}] must satisfy lower < upper, got ({lo}, {hi})")
        lower[i], upper[i] = lo, hi
    return lower, upper


@dataclass(frozen=True, eq=False)
class Arm:
    """A serial arm: its fixed-base Pinocchio model and the limits the tasks read.

    Build with :meth:`from_dh`, :meth:`from_urdf` or :meth:`from_model`. ``lower``/``upper`` are joint position
    limits [rad or m] (+-inf for continuous joints), ``velocity_limits`` [rad/s or m/s].
    """

    name: str
    model: pin.Model
    lower: np.ndarray
    upper: np.ndarray
    velocity_limits: np.ndarray
    joint_types: tuple[str, ...]
    dh_rows: np.ndarray | None = None
    #: URDF visual and collision geometry on ``model``'s joints (None for DH arms).
    visual_model: pin.GeometryModel | None = field(default=None, repr=False)
    collision_model: pin.GeometryModel | None = field(default=None, repr=False)
    #: The URDF file the arm was loaded from, and the frame that became ``ee``.
    source: str | None = None
    ee_source: str | None = None

    @property
    def n_joints(self) -> int:
        return self.model.nv

    @classmethod
    def from_dh(
        cls,
        rows: Sequence[Sequence[float]],
        joint_limits: Sequence[tuple[float, float] | None] | None = None,
        velocity_limits: Sequence[float] | None = None,
        *,
        joint_types: Sequence[str] | None = None,
        links: Sequence[LinkInertia] | None = None,
        tool: pin.SE3 | None = None,
        name: str = "arm",
    ) -> Arm:
        """Build an arm from standard DH rows (a [m], alpha [rad], d [m], theta_offset [rad]).

        Joint i moves about (revolute) or along (prismatic) the z axis of DH frame i-1;
        for a prismatic joint q adds to d. ``joint_limits`` holds one (lower, upper) pair per
        joint or None for a continuous joint (default: all continuous). ``links`` gives each
        link's inertia in DH frame i (default: a 1 kg sphere at the link's midpoint).
        """
        table = _dh_table(rows)
        n = table.shape[0]
        types = tuple(joint_types) if joint_types is not None else (REVOLUTE,) * n
        if len(types) != n or any(t not in JOINT_TYPES for t in types):
            raise TaskqpError(f"joint_types must list {n} entries from {JOINT_TYPES}, got {joint_types!r}")
        lower, upper = _limits(joint_limits, n, "joint_limits", default=np.inf)
        vmax = _velocity_limits(velocity_limits, n)
        if links is not None and len(links) != n:
            raise TaskqpError(f"links must give one LinkInertia per joint ({n}), got {len(links)}")

        model = pin.Model()
        model.name = name
        parent, placement = 0, pin.SE3.Identity()
        for i, (a, alpha, d, offset) in enumerate(table):
            joint_model = pin.JointModelRZ() if types[i] == REVOLUTE else pin.JointModelPZ()
            joint_id = model.addJoint(parent, joint_model, placement, f"joint{i + 1}")
            model.lowerPositionLimit[joint_id - 1] = max(lower[i], -1e10)
            model.upperPositionLimit[joint_id - 1] = min(upper[i], 1e10)
            row = dh_transform(a, alpha, d, offset)
            body = links[i] if links is not None else _default_link(row)
            model.appendBodyToJoint(
                joint_id, body.to_pinocchio(), row if links is not None else pin.SE3.Identity()
            )
            model.addFrame(pin.Frame(f"joint{i + 1}", joint_id, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
            model.addFrame(pin.Frame(f"link{i + 1}", joint_id, row, pin.FrameType.OP_FRAME))
            parent, placement = joint_id, row
        _set_velocity_limits(model, vmax)
        tool_placement = placement * (tool if tool is not None else pin.SE3.Identity())
        model.addFrame(pin.Frame("ee", parent, tool_placement, pin.FrameType.OP_FRAME))
        return cls(name, model, lower, upper, vmax, types, table)

    @classmethod
    def from_urdf(
        cls,
        path: str | Path,
        *,
        ee_frame: str | None = None,
        lock: Sequence[str] | Mapping[str, float] = (),
        name: str | None = None,
        geometry: bool = True,
    ) -> Arm:
        """Load a fixed-base arm from a URDF through Pinocchio.

        Args:
            path: the URDF file; meshes it names must be reachable (shipped arms use primitives).
            ee_frame: the URDF frame (link) that becomes ``ee``. When omitted the arm's tip link
                is used if there is exactly one; otherwise TaskqpError names the candidates.
            lock: joints held fixed (gripper fingers): names locked at 0, or {name: value [rad or m]};
                Pinocchio's reduced model removes them, so n_joints counts the arm's joints only.
            name: the arm's name (default: the URDF robot name).
            geometry: keep the URDF's visual and collision geometry (``visual_model``,
                ``collision_model``).

        Returns:
            The arm. Continuous joints become unbounded revolute joints (one coordinate, the angle
            [rad], limits +-inf); joint and velocity limits come from the URDF.
        """
        path = Path(path)
        if not path.is_file():
            raise TaskqpError(f"URDF file not found: {path}")
        try:
            model = pin.buildModelFromUrdf(str(path))
            geometries = (
                [pin.buildGeomFromUrdf(model, str(path), kind) for kind in _GEOMETRY_TYPES]
                if geometry
                else []
            )
        except (RuntimeError, ValueError) as err:
            raise TaskqpError(f"could not load URDF {path}: {err}") from err
        arm = cls.from_model(
            model,
            ee_frame=ee_frame,
            lock=lock,
            name=name or model.name or path.stem,
            visual_model=geometries[0] if geometries else None,
            collision_model=geometries[1] if geometries else None,
            source=str(path),
        )
        return arm

    @classmethod
    def from_model(
        cls,
        model: pin.Model,
        *,
        ee_frame: str | None = None,
        lock: Sequence[str] | Mapping[str, float] = (),
        name: str | None = None,
        visual_model: pin.GeometryModel | None = None,
        collision_model: pin.GeometryModel | None = None,
        source: str | None = None,
    ) -> Arm:
        """An arm from a fixed-base Pinocchio model (1-DOF joints, continuous ones allowed).

        Args:
            model: the Pinocchio model (not modified: the arm works on a copy).
            ee_frame, lock, name: as in :meth:`from_urdf`.
            visual_model, collision_model: optional geometry attached to ``model``'s joints.
            source: where the model came from (a URDF path), kept for the MuJoCo builder.

        Returns:
            The arm, with frames ``joint{i}``/``link{i}`` added on joint i where the model has no
            frame of that name, and ``ee``.
        """
        if not isinstance(model, pin.Model):
            raise TaskqpError(f"model must be a pinocchio.Model, got {type(model).__name__}")
        label = name or model.name or "arm"
        geometries = [g for g in (visual_model, collision_model) if g is not None]
        model, geometries = _lock_joints(model, geometries, lock, label)
        model = _unbounded_continuous(model)
        geometries_iter = iter(geometries)
        visual_model = next(geometries_iter) if visual_model is not None else None
        collision_model = next(geometries_iter) if collision_model is not None else None
        for joint_id in range(1, model.njoints):
            if model.joints[joint_id].nv != 1:
                raise TaskqpError(
                    f"{label}: joint {model.names[joint_id]!r} has {model.joints[joint_id].nv} DOF; only 1-DOF "
                    f"joints are supported (lock it or use a 1-DOF joint)"
                )
        source_frame = _end_effector_frame(model, ee_frame, label)
        for joint_id in range(1, model.njoints):
            for alias in (f"joint{joint_id}", f"link{joint_id}"):
                if not model.existFrame(alias):  # the model's own names win
                    model.addFrame(
                        pin.Frame(alias, joint_id, pin.SE3.Identity(), pin.FrameType.OP_FRAME), False
                    )
        frame = model.frames[model.getFrameId(source_frame)]
        model.addFrame(pin.Frame("ee", frame.parentJoint, frame.placement, pin.FrameType.OP_FRAME), False)
        types = tuple(
            PRISMATIC if "P" in model.joints[j].shortname().replace("JointModel", "") else REVOLUTE
            for j in range(1, model.njoints)
        )
        lower = np.array(model.lowerPositionLimit, dtype=float)
        upper = np.array(model.upperPositionLimit, dtype=float)
        lower[lower <= -1e10], upper[upper >= 1e10] = -np.inf, np.inf
        vmax = np.array(model.velocityLimit, dtype=float)
        vmax[~(vmax > 0)] = np.inf
        _set_velocity_limits(model, vmax)
        return cls(
            label,
            model,
            lower,
            upper,
            vmax,
            types,
            None,
            visual_model=visual_model,
            collision_model=collision_model,
            source=source,
            ee_source=source_frame,
        )


_GEOMETRY_TYPES = (pin.GeometryType.VISUAL, pin.GeometryType.COLLISION)


def _lock_joints(
    model: pin.Model, geometries: list[pin.GeometryModel], lock, label: str
) -> tuple[pin.Model, list[pin.GeometryModel]]:
    """Pinocchio's reduced model with the ``lock`` joints fixed at their given values."""
    values = dict(lock) if isinstance(lock, Mapping) else {joint: 0.0 for joint in lock}
    if not values:
        return pin.Model(model), [g.copy() for g in geometries]
    names = [model.names[j] for j in range(1, model.njoints)]
    unknown = sorted(set(values) - set(names))
    if unknown:
        raise TaskqpError(f"{label}: lock names unknown joints {unknown}; joints: {names}")
    reference = pin.neutral(model)
    for joint, value in values.items():
        joint_id = model.getJointId(joint)
        index, nq = model.joints[joint_id].idx_q, model.joints[joint_id].nq
        try:
            value = float(value)
        except (TypeError, ValueError) as err:
            raise TaskqpError(f"{label}: lock[{joint!r}] must be a number, got {value!r}") from err
        reference[index : index + nq] = [np.cos(value), np.sin(value)] if nq == 2 else [value]
    ids = [model.getJointId(joint) for joint in values]
    if geometries:
        reduced, reduced_geometries = pin.buildReducedModel(model, geometries, ids, reference)
        return reduced, list(reduced_geometries)
    return pin.buildReducedModel(model, ids, reference), []


_UNBOUNDED_AXES = {"JointModelRUBX": pin.JointModelRX, "JointModelRUBY": pin.JointModelRY}
_UNBOUNDED_AXES["JointModelRUBZ"] = pin.JointModelRZ


def _unbounded_continuous(model: pin.Model) -> pin.Model:
    """``model`` with each continuous joint (cos, sin coordinates) replaced by a revolute joint
    about the same axis with one coordinate and no limits, so that nq = nv; frames, inertias
    and joint ids unchanged (geometry models stay valid)."""
    kinds = [model.joints[j].shortname() for j in range(1, model.njoints)]
    if not any(k.startswith("JointModelRUB") or k == "JointModelRevoluteUnboundedUnaligned" for k in kinds):
        return model
    rebuilt = pin.Model()
    rebuilt.name = model.name
    rebuilt.gravity = model.gravity
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        kind = joint.shortname()
        lower = model.lowerPositionLimit[joint.idx_q : joint.idx_q + joint.nq]
        upper = model.upperPositionLimit[joint.idx_q : joint.idx_q + joint.nq]
        if kind in _UNBOUNDED_AXES:
            joint, lower, upper = _UNBOUNDED_AXES[kind](), np.array([-1e10]), np.array([1e10])
        elif kind == "JointModelRevoluteUnboundedUnaligned":
            axis = np.asarray(joint.extract().axis, dtype=float)
            joint, lower, upper = pin.JointModelRevoluteUnaligned(axis), np.array([-1e10]), np.array([1e10])
        new_id = rebuilt.addJoint(
            model.parents[joint_id],
            joint,
            model.jointPlacements[joint_id],
            model.names[joint_id],
            model.effortLimit[model.joints[joint_id].idx_v : model.joints[joint_id].idx_v + 1],
            model.velocityLimit[model.joints[joint_id].idx_v : model.joints[joint_id].idx_v + 1],
            lower,
            upper,
        )
        rebuilt.appendBodyToJoint(new_id, model.inertias[joint_id], pin.SE3.Identity())
    for frame in list(model.frames)[1:]:
        rebuilt.addFrame(
            pin.Frame(frame.name, frame.parentJoint, frame.parentFrame, frame.placement, frame.type), False
        )
    return rebuilt


def _end_effector_frame(model: pin.Model, ee_frame: str | None, label: str) -> str:
    """The frame named ``ee_frame``, or the model's single tip link (TaskqpError naming the
    candidates when there are several)."""
    if ee_frame is not None:
        if not model.existFrame(ee_frame):
            names = sorted({f.name for f in model.frames})
            raise TaskqpError(f"{label}: ee_frame {ee_frame!r} is not a frame of the model; frames: {names}")
        return ee_frame
    parents = {frame.parentFrame for frame in model.frames}
    tips = [
        frame.name
        for i, frame in enumerate(model.frames)
        if frame.type == pin.FrameType.BODY and i not in parents and i > 0
    ]
    if len(tips) == 1:
        return tips[0]
    raise TaskqpError(
        f"{label}: the end-effector is ambiguous ({len(tips)} tip links); pass ee_frame= one of {tips}"
    )


def _dh_table(rows) -> np.ndarray:
    rows = list(rows)
    if not rows:
        raise TaskqpError("a DH table needs at least one row")
    table = np.empty((len(rows), 4))
    for i, row in enumerate(rows):
        row = list(row) if not isinstance(row, np.ndarray) else row.tolist()
        if len(row) != 4:
            raise TaskqpError(
                f"DH row {i} must have 4 entries (a [m], alpha [rad], d [m], theta_offset [rad]), got "
                f"{len(row)}: {row!r}"
            )
        table[i] = as_vector(row, 4, f"DH row {i}")
    return table


def _velocity_limits(values, n: int) -> np.ndarray:
    if values is None:
        return np.full(n, np.inf)
    vmax = np.atleast_1d(np.asarray(values, dtype=float))
    if vmax.shape != (n,) or np.any(np.isnan(vmax)) or np.any(vmax <= 0):
        raise TaskqpError(f"velocity_limits must be {n} positive numbers (inf allowed), got {values!r}")
    return vmax


def _set_velocity_limits(model: pin.Model, vmax: np.ndarray) -> None:
    """Symmetric velocity limits in Pinocchio's model (inf stored as a large finite number)."""
    finite = np.minimum(vmax, 1e10)
    model.velocityLimit = finite
    if hasattr(model, "lowerVelocityLimit"):  # Pinocchio >= 4 keeps both sides
        model.lowerVelocityLimit = -finite
        model.upperVelocityLimit = finite


def _default_link(row: pin.SE3) -> LinkInertia:
    """A sphere of DEFAULT_LINK_MASS halfway between joint i and DH frame i (joint frame coords)."""
    inertia = 0.4 * DEFAULT_LINK_MASS * DEFAULT_LINK_RADIUS**2 * np.eye(3)
    return LinkInertia(DEFAULT_LINK_MASS, 0.5 * row.translation, inertia)
