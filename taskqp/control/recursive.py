"""The recursive regressor of the UVMS adaptive law, Eq. (3.34)-(3.43), in numpy and CasADi.

Bodies: 0 is the vehicle (body frame B), i = 1..n the arm links in their Pinocchio joint frames
(the frame of joint i after its motion, where the link's inertia is stored). ``U_i`` maps a
wrench [f; m] from frame i to frame i-1 (Eq. 3.35) and its transpose maps twists back, so the
velocity propagation is nu_i = U_i^T nu_{i-1} + qdot_i s_i (Eq. 3.34, s_i the joint's axis, a
rotational or prismatic unit twist), the wrench recursion h_{i-1} = Y_{i-1} theta_{i-1} + U_i h_i
(Eq. 3.36-3.40), and the vehicle wrench (Eq. 3.43)

    tau_v = h_0 = [Y_0, U_1 Y_1, U_1 U_2 Y_2, ..., U_1 ... U_n Y_n] theta = Y_bar theta.

Two per-body regressors:

- **reduced** (§3.2.1, the thesis' choice): Eq. (3.18) for the vehicle (9 parameters: GB in B,
  F and M in the inertial frame) and Eq. (3.22) for each link (6: GB_i in frame i, F_i inertial),
  9 + 6n in all; it needs no velocity or acceleration. theta_i = [W_i r_G,i - B_i r_B,i,
  0, 0, -(W_i - B_i)] for a link (restoring only).
- **full**: the rigid-body Newton-Euler regressor of every body with gravity entering as a base
  acceleration (10 inertial parameters [m, m c, I_xx, I_xy, I_xz, I_yy, I_yz, I_zz] about the
  frame origin) plus the buoyancy (4: [B, B r_B]); 14 (n + 1) parameters. It needs the body
  accelerations, propagated as a_i = U_i^T a_{i-1} + qddot_i s_i + nu_i x (qdot_i s_i). Used to
  check the recursion against RNEA (hydrodynamic damping and added mass are not in it).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

from robots.errors import TaskqpError
from robots.rotations import skew
from robots.uvms import UVMS
from robots.vehicle.parameters import VehicleParameters
from taskqp.control import symbolic as sx
from taskqp.control.regressors import (
    PERSISTENT_NAMES,
    further_reduced,
    further_reduced_sx,
    persistent,
    persistent_sx,
)

LINK_REDUCED_NAMES = ("GB_x", "GB_y", "GB_z", "F_x", "F_y", "F_z")
FULL_NAMES = (
    "m",
    "mc_x",
    "mc_y",
    "mc_z",
    "I_xx",
    "I_xy",
    "I_xz",
    "I_yy",
    "I_yz",
    "I_zz",
    "B",
    "Br_x",
    "Br_y",
    "Br_z",
)
E_Z = np.array([0.0, 0.0, 1.0])

_AXES = {
    "RX": (0, False),
    "RY": (1, False),
    "RZ": (2, False),
    "PX": (0, True),
    "PY": (1, True),
    "PZ": (2, True),
}


@dataclass(frozen=True, eq=False)
class Chain:
    """The arm as a serial chain hanging from the vehicle: for joint i, the placement (R, p) of its
    frame at q_i = 0 in the parent's frame (joint 1: in the vehicle frame B), its unit axis in its
    own frame, and whether it is prismatic."""

    rotations: np.ndarray
    translations: np.ndarray
    axes: np.ndarray
    prismatic: np.ndarray

    @property
    def n_joints(self) -> int:
        return self.axes.shape[0]

    @classmethod
    def from_uvms(cls, robot: UVMS) -> Chain:
        """The chain of a floating UVMS (Pinocchio joints 2..; serial, 1-DOF, revolute or prismatic)."""
        if not isinstance(robot, UVMS) or not robot.floating:
            raise TaskqpError("Chain.from_uvms needs a floating robots.UVMS")
        model = robot.model
        rotations, translations, axes, prismatic = [], [], [], []
        for j in range(2, model.njoints):
            if model.parents[j] != j - 1:
                raise TaskqpError(
                    f"joint {model.names[j]!r} is not in a serial chain: the recursion needs one"
                )
            short = model.joints[j].shortname().replace("JointModel", "")
            if short in _AXES:
                index, slides = _AXES[short]
                axis = np.eye(3)[index]
            elif short in ("RevoluteUnaligned", "PrismaticUnaligned"):
                axis, slides = np.array(model.joints[j].extract().axis, dtype=float), short.startswith("P")
            else:
                raise TaskqpError(
                    f"joint {model.names[j]!r} ({short}) is not a 1-DOF revolute/prismatic joint"
                )
            placement = model.jointPlacements[j]
            rotations.append(placement.rotation.copy())
            translations.append(placement.translation.copy())
            axes.append(axis)
            prismatic.append(bool(slides))
        return cls(np.array(rotations), np.array(translations), np.array(axes), np.array(prismatic))

    # ---------------------------------------------------------------- numpy
    def joint_transform(self, i: int, q_i: float) -> tuple[np.ndarray, np.ndarray]:
        """(R, p) of frame i in frame i-1 at joint position q_i."""
        axis = self.axes[i]
        if self.prismatic[i]:
            return self.rotations[i], self.translations[i] + self.rotations[i] @ axis * q_i
        c, s = np.cos(q_i), np.sin(q_i)
        S = skew(axis)
        return self.rotations[i] @ (np.eye(3) + s * S + (1.0 - c) * S @ S), self.translations[i]

    def unit_twist(self, i: int) -> np.ndarray:
        """s_i: the twist [v; w] of frame i per unit joint rate (Eq. 3.34's z)."""
        return np.r_[self.axes[i], np.zeros(3)] if self.prismatic[i] else np.r_[np.zeros(3), self.axes[i]]


def wrench_map(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """U of Eq. (3.35): [[R, 0], [S(p) R, R]], a wrench in the child frame to the parent frame."""
    U = np.zeros((6, 6))
    U[:3, :3] = R
    U[3:, :3] = skew(p) @ R
    U[3:, 3:] = R
    return U


def link_maps(chain: Chain, q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray], list[np.ndarray]]:
    """Per link i: U_i (frame i -> i-1), the cumulative U_1 ... U_i (frame i -> B) and R_B,i."""
    local, cumulative, rotations = [], [], []
    R_acc, p_acc = np.eye(3), np.zeros(3)
    for i in range(chain.n_joints):
        R, p = chain.joint_transform(i, q[i])
        local.append(wrench_map(R, p))
        p_acc = p_acc + R_acc @ p
        R_acc = R_acc @ R
        cumulative.append(wrench_map(R_acc, p_acc))
        rotations.append(R_acc)
    return local, cumulative, rotations


def reduced_regressor(chain: Chain, R_IB: np.ndarray, q: np.ndarray, arm: bool = True) -> np.ndarray:
    """Y_bar of Eq. (3.43) with the reduced regressors of §3.2.1: 6 x (9 + 6n), or 6 x 9 without the arm."""
    Y0 = persistent(R_IB.T)
    if not arm:
        return Y0
    _, cumulative, rotations = link_maps(chain, q)
    blocks = [Y0] + [X @ further_reduced((R_IB @ R_Bi).T) for X, R_Bi in zip(cumulative, rotations)]
    return np.hstack(blocks)


def _crm(twist: np.ndarray, motion: np.ndarray) -> np.ndarray:
    """twist x motion for twists [v; w] in body axes."""
    v, w = twist[:3], twist[3:]
    return np.r_[np.cross(w, motion[:3]) + np.cross(v, motion[3:]), np.cross(w, motion[3:])]


def body_regressor(twist: np.ndarray, accel: np.ndarray, down: np.ndarray) -> np.ndarray:
    """6 x 14 Newton-Euler regressor of one rigid body in its own frame (module docstring):
    accel includes gravity as a base acceleration; ``down`` is R^T e_z in the body's axes."""
    v, w = twist[:3], twist[3:]
    a_lin = accel[:3] + np.cross(w, v)
    alpha = accel[3:]
    Sw = skew(w)
    Y = np.zeros((6, 14))
    Y[:3, 0] = a_lin
    Y[:3, 1:4] = skew(alpha) + Sw @ Sw
    Y[3:, 1:4] = -skew(a_lin)
    Y[3:, 4:10] = _inertia_columns(alpha) + Sw @ _inertia_columns(w)
    Y[:3, 10] = down
    Y[3:, 11:14] = -skew(down)
    return Y


def _inertia_columns(w: np.ndarray) -> np.ndarray:
    """L(w) with I w = L(w) [I_xx, I_xy, I_xz, I_yy, I_yz, I_zz]."""
    x, y, z = w
    return np.array([[x, y, z, 0.0, 0.0, 0.0], [0.0, x, 0.0, y, z, 0.0], [0.0, 0.0, x, 0.0, y, z]])


def full_regressor(
    chain: Chain,
    R_IB: np.ndarray,
    q: np.ndarray,
    zeta: np.ndarray,
    zeta_dot: np.ndarray,
    gravity: float,
) -> np.ndarray:
    """Y_bar of Eq. (3.43) with the full rigid-body regressor per body, 6 x 14 (n + 1)."""
    local, cumulative, rotations = link_maps(chain, q)
    twist = zeta[:6].copy()
    accel = zeta_dot[:6] - np.r_[gravity * R_IB.T @ E_Z, np.zeros(3)]
    blocks = [body_regressor(twist, accel, R_IB.T @ E_Z)]
    n = chain.n_joints
    for i in range(n):
        s = chain.unit_twist(i)
        U = local[i]
        twist = U.T @ twist + zeta[6 + i] * s
        accel = U.T @ accel + zeta_dot[6 + i] * s + _crm(twist, zeta[6 + i] * s)
        down = (R_IB @ rotations[i]).T @ E_Z
        blocks.append(cumulative[i] @ body_regressor(twist, accel, down))
    return np.hstack(blocks)


def full_parameters(robot: UVMS, vehicle: VehicleParameters, link_volumes, link_cobs) -> np.ndarray:
    """The true theta of :func:`full_regressor` from the Pinocchio inertias, the vehicle's buoyancy
    and the links' volumes [m^3] and centres of buoyancy [m] (joint frames)."""
    rho_g = vehicle.rho * vehicle.gravity
    thetas = [_body_parameters(robot.model.inertias[1], vehicle.buoyancy, vehicle.r_b)]
    for j, volume, cob in zip(range(2, robot.model.njoints), link_volumes, link_cobs):
        thetas.append(_body_parameters(robot.model.inertias[j], rho_g * volume, np.asarray(cob, float)))
    return np.concatenate(thetas)


def _body_parameters(inertia: pin.Inertia, buoyancy: float, cob: np.ndarray) -> np.ndarray:
    m, c = float(inertia.mass), np.array(inertia.lever)
    I_o = np.array(inertia.inertia) + m * (c @ c * np.eye(3) - np.outer(c, c))
    return np.r_[
        m, m * c, I_o[0, 0], I_o[0, 1], I_o[0, 2], I_o[1, 1], I_o[1, 2], I_o[2, 2], buoyancy, buoyancy * cob
    ]


def reduced_parameters(
    robot: UVMS, vehicle: VehicleParameters, link_volumes, link_cobs, force_I=(0, 0, 0), moment_I=(0, 0, 0)
) -> np.ndarray:
    """The true theta of :func:`reduced_regressor` (restoring only, plus constant inertial
    disturbances on the vehicle): Eq. (3.21) for the vehicle, [GB_i, 0, 0, -(W_i - B_i)] per link."""
    gb_x, gb_y, gb_z, f_z = vehicle.restoring_parameters
    thetas = [np.array([gb_x, gb_y, gb_z, force_I[0], force_I[1], f_z + force_I[2], *moment_I])]
    g, rho = vehicle.gravity, vehicle.rho
    for j, volume, cob in zip(range(2, robot.model.njoints), link_volumes, link_cobs):
        inertia = robot.model.inertias[j]
        weight, buoyancy = inertia.mass * g, rho * g * volume
        gb = weight * np.array(inertia.lever) - buoyancy * np.asarray(cob, float)
        thetas.append(np.r_[gb, 0.0, 0.0, -(weight - buoyancy)])
    return np.concatenate(thetas)


# -------------------------------------------------------------------- CasADi
def _joint_transform_sx(chain: Chain, i: int, q_i):
    R0, p0, axis = ca.DM(chain.rotations[i]), ca.DM(chain.translations[i]), chain.axes[i]
    if chain.prismatic[i]:
        return R0, p0 + ca.mtimes(R0, ca.DM(axis)) * q_i
    S = ca.DM(skew(axis))
    return ca.mtimes(R0, ca.DM.eye(3) + ca.sin(q_i) * S + (1 - ca.cos(q_i)) * ca.mtimes(S, S)), p0


def _wrench_map_sx(R, p):
    Z = ca.SX.zeros(3, 3)
    return ca.vertcat(ca.horzcat(R, Z), ca.horzcat(ca.mtimes(sx.skew(p), R), R))


def reduced_regressor_sx(chain: Chain, R_IB, q, arm: bool = True):
    """CasADi twin of :func:`reduced_regressor`."""
    Y0 = persistent_sx(R_IB.T)
    if not arm:
        return Y0
    blocks = [Y0]
    R_acc, p_acc = ca.SX.eye(3), ca.SX.zeros(3, 1)
    for i in range(chain.n_joints):
        R, p = _joint_transform_sx(chain, i, q[i])
        p_acc = p_acc + ca.mtimes(R_acc, p)
        R_acc = ca.mtimes(R_acc, R)
        blocks.append(ca.mtimes(_wrench_map_sx(R_acc, p_acc), further_reduced_sx(ca.mtimes(R_IB, R_acc).T)))
    return ca.horzcat(*blocks)


def parameter_names(n_joints: int, arm: bool = True) -> tuple[str, ...]:
    """Names of the reduced theta: the vehicle's (3.21), then ``link{i}.GB_x`` ... per link."""
    names = tuple(PERSISTENT_NAMES)
    if arm:
        names += tuple(f"link{i + 1}.{name}" for i in range(n_joints) for name in LINK_REDUCED_NAMES)
    return names
