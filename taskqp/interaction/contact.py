"""Compliant contact between the gripper and the panel/handle: spring-damper normal force, Coulomb-like friction.

The gripper is a set of spheres fixed in the end-effector frame (two fingers of two pads each,
which slide along the EE y axis as the gripper opens, and a palm). Each sphere meets the
panel plane and the handle box of :class:`taskqp.interaction.panel.Panel`. For a penetration
depth delta >= 0 along the contact normal n (from the obstacle to the sphere):

    f_n = max(0, k delta + d delta_dot) n                        (no adhesion)
    f_t = -k_t s_t,  |f_t| <= mu |f_n|                           (Coulomb with stiction)

where s_t is the tangential displacement of the contact point from its *stick anchor*, the
point where it first touched (a spring-slider: while |k_t s_t| <= mu |f_n| the contact
sticks; beyond, it slides and the anchor is dragged so that |f_t| = mu |f_n|). Anchors live
in the obstacle's frame (the handle's rotates with the valve) and are forgotten when the
contact opens. A stateful model, so :meth:`GripperPanelContact.evaluate` is called once per
time step; a rate-regularised Coulomb law would chatter with the admittance loop at 100 Hz.
The force acts on the gripper at the contact point; its reaction on the handle gives the
torque about the valve axis. Out of contact (delta < 0) both are zero.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.validation import as_scalar
from taskqp.interaction.panel import Panel


@dataclass(frozen=True)
class ContactParameters:
    """One contact pair's law (module doc).

    Attributes:
        stiffness: k [N/m].
        damping: d [N s/m].
        friction: mu, Coulomb coefficient [-].
        tangential_stiffness: k_t [N/m] of the stick spring.
    """

    stiffness: float
    damping: float
    friction: float = 0.3
    tangential_stiffness: float = 2.0e3

    def __post_init__(self) -> None:
        as_scalar(self.stiffness, "stiffness", positive=True)
        as_scalar(self.damping, "damping", nonnegative=True)
        as_scalar(self.friction, "friction", nonnegative=True)
        as_scalar(self.tangential_stiffness, "tangential_stiffness", positive=True)


#: Gripper pads against the steel panel through the rubber of the pads [N/m, N s/m].
PANEL_CONTACT = ContactParameters(stiffness=2.0e3, damping=40.0, friction=0.4)
#: Gripper pads clamping the handle (stiffer: the grip) [N/m, N s/m].
HANDLE_CONTACT = ContactParameters(stiffness=2.0e4, damping=150.0, friction=0.5)


@dataclass(frozen=True)
class Gripper:
    """Sphere model of a parallel gripper in the end-effector frame (origin between the fingers).

    Attributes:
        pad_radius: radius of each pad sphere [m].
        pad_spacing: the two pads of a finger sit at x = +-pad_spacing/2 [m].
        palm_offset: palm sphere centre at z = -palm_offset [m] (behind the fingers).
        palm_radius: [m].
        open_width: opening between the fingers' pad centres when open [m].
    """

    pad_radius: float = 0.01
    pad_spacing: float = 0.06
    palm_offset: float = 0.05
    palm_radius: float = 0.025
    open_width: float = 0.09

    def spheres(self, opening: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(centres in EE coordinates (k x 3), radii (k,), opening-rate factors (k,)): a pad's
        centre moves along y at factor * opening_rate."""
        half, gap = 0.5 * self.pad_spacing, 0.5 * opening
        centres = np.array(
            [
                [half, gap, 0.0],
                [-half, gap, 0.0],
                [half, -gap, 0.0],
                [-half, -gap, 0.0],
                [0.0, 0.0, -self.palm_offset],
            ]
        )
        radii = np.array([self.pad_radius] * 4 + [self.palm_radius])
        factors = np.array([0.5, 0.5, -0.5, -0.5, 0.0])
        return centres, radii, factors


@dataclass(frozen=True)
class ContactResult:
    """The contact wrench on the gripper and on the valve.

    Attributes:
        force: total force on the gripper [N], inertial frame.
        torque: total torque on the gripper about the end-effector origin [N m], inertial frame.
        valve_torque: torque on the handle about the valve axis [N m].
        panel_penetration: deepest penetration into the panel plane [m] (<= 0: no contact).
        handle_penetration: deepest penetration into the handle [m] (<= 0: no contact).
    """

    force: np.ndarray
    torque: np.ndarray
    valve_torque: float
    panel_penetration: float
    handle_penetration: float


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of (k x 3) arrays (or a 3-vector against rows); np.cross is ~10x slower here."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


def normal_forces(
    penetration: np.ndarray, normal: np.ndarray, relative_velocity: np.ndarray, parameters: ContactParameters
) -> np.ndarray:
    """|f_n| (k,) of the spring-damper law (module doc) from penetrations (k,), unit normals
    (k x 3) and relative velocities (k x 3) at the contact points; 0 where delta < 0."""
    normal_speed = np.einsum("ij,ij->i", relative_velocity, normal)
    magnitude = parameters.stiffness * penetration - parameters.damping * normal_speed
    return np.where(penetration > 0.0, np.maximum(magnitude, 0.0), 0.0)


def friction_forces(
    contact_points: np.ndarray,
    normal: np.ndarray,
    magnitude: np.ndarray,
    anchors: np.ndarray,
    parameters: ContactParameters,
) -> tuple[np.ndarray, np.ndarray]:
    """Spring-slider Coulomb friction (module doc): (forces (k x 3), updated anchors (k x 3)).

    ``anchors`` are the stick points in the same frame as ``contact_points`` (NaN: no contact
    yet, the contact sticks where it is); rows with ``magnitude`` 0 get no force and a NaN anchor.
    """
    touching = magnitude > 0.0
    anchors = np.where(np.isnan(anchors) & touching[:, None], contact_points, anchors)
    displacement = np.where(touching[:, None], contact_points - anchors, 0.0)
    displacement -= np.einsum("ij,ij->i", displacement, normal)[:, None] * normal
    trial = -parameters.tangential_stiffness * displacement
    size = np.linalg.norm(trial, axis=1)
    limit = parameters.friction * magnitude
    slide = size > limit
    scale = np.where(slide, limit / np.where(size > 0.0, size, 1.0), 1.0)
    force = trial * scale[:, None]
    # sliding: drag the anchor so that the spring force equals the Coulomb limit
    anchors = np.where(slide[:, None], contact_points + force / parameters.tangential_stiffness, anchors)
    anchors = np.where(touching[:, None], anchors, np.nan)
    return force, anchors


def sphere_plane(centres: np.ndarray, radii: np.ndarray, point: np.ndarray, normal: np.ndarray):
    """(penetration (k,), normals (k x 3), contact points (k x 3)) of spheres against a half-space
    whose surface passes through ``point`` with outward unit ``normal``."""
    distance = (centres - point) @ normal
    penetration = radii - distance
    normals = np.broadcast_to(normal, centres.shape)
    return penetration, normals, centres - radii[:, None] * normals


def sphere_box(
    centres: np.ndarray, radii: np.ndarray, box_centre: np.ndarray, R: np.ndarray, half: np.ndarray
):
    """(penetration (k,), normals (k x 3), contact points (k x 3)) of spheres against a box
    (centre, axes R as columns, half extents). A centre inside the box is pushed out through
    its nearest face."""
    local = (centres - box_centre) @ R
    closest = np.clip(local, -half, half)
    gap = local - closest
    distance = np.linalg.norm(gap, axis=1)
    outside = distance > 1e-12
    safe = np.where(outside, distance, 1.0)
    normal_out = gap / safe[:, None]
    # inside: the face with the least depth
    depth_to_face = half - np.abs(local)
    face = np.argmin(depth_to_face, axis=1)
    rows = np.arange(len(local))
    normal_in = np.zeros_like(local)
    normal_in[rows, face] = np.where(local[rows, face] >= 0.0, 1.0, -1.0)
    normal_local = np.where(outside[:, None], normal_out, normal_in)
    penetration = np.where(outside, radii - distance, radii + depth_to_face[rows, face])
    normals = normal_local @ R.T
    return penetration, normals, centres - radii[:, None] * normals


class GripperPanelContact:
    """The gripper against a :class:`Panel`: the wrench on the gripper and the torque on the valve.

    Args:
        panel: the real panel (its valve state is read, not changed here).
        gripper: the sphere model.
        panel_contact, handle_contact: the contact laws of the two pairs.
    """

    def __init__(
        self,
        panel: Panel,
        gripper: Gripper | None = None,
        *,
        panel_contact: ContactParameters = PANEL_CONTACT,
        handle_contact: ContactParameters = HANDLE_CONTACT,
    ) -> None:
        self.panel = panel
        self.gripper = gripper or Gripper()
        self.panel_contact = panel_contact
        self.handle_contact = handle_contact
        count = len(self.gripper.spheres(self.gripper.open_width)[1])
        self._panel_anchors = np.full((count, 3), np.nan)  # inertial frame
        self._handle_anchors = np.full((count, 3), np.nan)  # handle frame (rotates with the valve)

    def clearance(self, position: np.ndarray, opening: float) -> float:
        """A lower bound [m] on the gap between the gripper and the panel with its handle: the
        distance of the gripper's bounding sphere from the plane raised by the handle height."""
        local, radii, _ = self.gripper.spheres(opening)
        reach = float(np.max(np.linalg.norm(local, axis=1) + radii))
        height = 2.0 * self.panel.half_extents[2]
        return float(self.panel.normal @ (position - self.panel.centre)) - reach - height

    def release(self) -> None:
        """Forget every stick anchor (the gripper is out of reach)."""
        self._panel_anchors[:] = np.nan
        self._handle_anchors[:] = np.nan

    def evaluate(
        self,
        position: np.ndarray,
        R: np.ndarray,
        twist: np.ndarray,
        opening: float,
        opening_rate: float = 0.0,
    ) -> ContactResult:
        """Contact at the gripper pose (EE ``position`` [m], rotation ``R``), EE ``twist`` [v; omega]
        (inertial) and finger ``opening`` [m] (rate [m/s]); updates the stick anchors (module doc)."""
        local, radii, factors = self.gripper.spheres(opening)
        centres = position + local @ R.T
        arms = centres - position
        omega = twist[3:]
        velocity = twist[:3] + cross_rows(omega, arms) + (factors * opening_rate)[:, None] * R[:, 1]
        panel = self.panel
        pen_p, n_p, c_p = sphere_plane(centres, radii, panel.centre, panel.normal)
        v_p = velocity + cross_rows(omega, c_p - centres)
        magnitude_p = normal_forces(pen_p, n_p, v_p, self.panel_contact)
        friction_p, self._panel_anchors = friction_forces(
            c_p, n_p, magnitude_p, self._panel_anchors, self.panel_contact
        )
        f_p = magnitude_p[:, None] * n_p + friction_p
        axes, box_centre = panel.handle_axes(), panel.handle_centre()
        pen_h, n_h, c_h = sphere_box(centres, radii, box_centre, axes, panel.half_extents)
        handle_velocity = panel.valve.rate * cross_rows(panel.normal, c_h - panel.centre)
        v_h = velocity + cross_rows(omega, c_h - centres) - handle_velocity
        magnitude_h = normal_forces(pen_h, n_h, v_h, self.handle_contact)
        friction_local, self._handle_anchors = friction_forces(
            (c_h - box_centre) @ axes, n_h @ axes, magnitude_h, self._handle_anchors, self.handle_contact
        )
        f_h = magnitude_h[:, None] * n_h + friction_local @ axes.T
        force = f_p.sum(axis=0) + f_h.sum(axis=0)
        torque = cross_rows(c_p - position, f_p).sum(axis=0) + cross_rows(c_h - position, f_h).sum(axis=0)
        valve_torque = float(panel.normal @ cross_rows(c_h - panel.centre, -f_h).sum(axis=0))
        return ContactResult(force, torque, valve_torque, float(pen_p.max()), float(pen_h.max()))
