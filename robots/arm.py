"""What an arm is: a Pinocchio model built from a DH table or loaded from a URDF.

Frames of every arm model (the names other modules rely on):

- ``joint{i}`` (i = 1..n): the frame of joint i after its motion, origin on the joint axis;
  for a DH arm this is DH frame i-1 rotated by q_i about its z axis.
- ``link{i}`` (i = 1..n): DH frame i (carried by joint i); for a URDF arm, joint i's child link.
- ``ee``: the end-effector, ``link{n}`` composed with the arm's tool transform.
"""

from __future__ import annotations

from collections.abc import Sequence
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

    Build with :meth:`from_dh` or :meth:`from_urdf`. ``lower``/``upper`` are joint position
    limits [rad or m] (+-inf for continuous joints), ``velocity_limits`` [rad/s or m/s].
    """

    name: str
    model: pin.Model
    lower: np.ndarray
    upper: np.ndarray
    velocity_limits: np.ndarray
    joint_types: tuple[str, ...]
    dh_rows: np.ndarray | None = None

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
    def from_urdf(cls, path: str | Path, *, ee_frame: str | None = None, name: str | None = None) -> Arm:
        """Load a fixed-base arm from a URDF through Pinocchio.

        Joint limits and velocity limits come from the URDF. Frames ``joint{i}`` and
        ``link{i}`` are added on joint i where the URDF has no frame of that name, and ``ee``
        sits on ``ee_frame`` (default: the URDF's last frame).
        Continuous URDF joints (two configuration coordinates in Pinocchio) are not supported:
        give them limits.
        """
        path = Path(path)
        if not path.is_file():
            raise TaskqpError(f"URDF file not found: {path}")
        try:
            urdf_model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as err:
            raise TaskqpError(f"could not load URDF {path}: {err}") from err
        if urdf_model.nq != urdf_model.nv:
            raise TaskqpError(
                f"URDF {path} has continuous joints (nq={urdf_model.nq} != nv={urdf_model.nv}); "
                "give every joint position limits"
            )
        model = urdf_model
        last_frame = model.frames[model.nframes - 1].name
        for joint_id in range(1, model.njoints):
            if model.joints[joint_id].nv != 1:
                raise TaskqpError(
                    f"URDF joint {model.names[joint_id]!r} has {model.joints[joint_id].nv} DOF; only 1-DOF "
                    f"joints are supported"
                )
            for alias in (f"joint{joint_id}", f"link{joint_id}"):
                if not model.existFrame(alias):  # the URDF's own names win
                    model.addFrame(pin.Frame(alias, joint_id, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        source = ee_frame if ee_frame is not None else last_frame
        if not model.existFrame(source):
            names = sorted({f.name for f in model.frames})
            raise TaskqpError(f"ee_frame {source!r} is not a frame of {path}; frames: {names}")
        frame = model.frames[model.getFrameId(source)]
        model.addFrame(pin.Frame("ee", frame.parentJoint, frame.placement, pin.FrameType.OP_FRAME))
        types = tuple(
            PRISMATIC if "P" in model.joints[j].shortname() else REVOLUTE for j in range(1, model.njoints)
        )
        lower = np.array(model.lowerPositionLimit, dtype=float)
        upper = np.array(model.upperPositionLimit, dtype=float)
        vmax = np.array(model.velocityLimit, dtype=float)
        vmax[~(vmax > 0)] = np.inf
        _set_velocity_limits(model, vmax)
        return cls(name or model.name or path.stem, model, lower, upper, vmax, types, None)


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
