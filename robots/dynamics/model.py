"""The coupled UVMS model, Eq. (2.22): M(q) zeta_dot + C(q, zeta) zeta + D(q, zeta) zeta + g(q, R) = tau.

zeta = [nu1, nu2, qdot] is Pinocchio's free-flyer velocity (body-frame twist of the vehicle, then
the joint rates). The rigid part comes from Pinocchio: the mass matrix from CRBA, the rigid bias
C_RB zeta (and, through external forces, every body's weight, the links' buoyancy and drag) from
RNEA. The vehicle's hydrodynamics are added exactly as in :mod:`robots.vehicle.model` (Fossen 2011,
eq. 10.8): the added mass M_A acts on the relative twist nu_r = nu - [R^T nu_c^I, 0] (Eq. 2.19),
with its Coriolis term C_A(nu_r) nu_r, the damping D(nu_r) nu_r, the restoring g(R) of Eq. (3.13)
and, for a current constant in the inertial frame, - M_A nu_c_dot. With a massless arm and the link
terms off, the vehicle rows are the vehicle plant's own equation (tested to 1e-12).

Each term can be switched off (:class:`HydrodynamicSwitches`); with all of them off and gravity
on, the model is the rigid multibody system of Pinocchio (tested against ``pin.rnea``/``pin.aba``).
Forward dynamics solves M zeta_dot = tau - n rather than calling ABA, because a general 6x6 added
mass (e.g. different surge and sway terms) is not a rigid-body inertia ABA could carry.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from robots.dynamics.links import LinkHydrodynamics, default_link_hydrodynamics
from robots.errors import TaskqpError
from robots.uvms import UVMS
from robots.validation import as_vector
from robots.vehicle.hydrodynamics import coriolis_force, cross, damping_force, restoring_force
from robots.vehicle.model import rotation
from robots.vehicle.parameters import VehicleParameters

#: Water at rest [m/s].
NO_CURRENT = np.zeros(3)
NO_CURRENT.setflags(write=False)
#: First Pinocchio joint id of the arm (0 is the universe, 1 the vehicle's free flyer).
FIRST_ARM_JOINT = 2


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a x b of two (n, 3) arrays (np.cross costs ~30 us a call here)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


@dataclass(frozen=True)
class HydrodynamicSwitches:
    """Which terms act. ``gravity``: every body's weight; ``buoyancy``: the vehicle's;
    ``added_mass``, ``damping``: the vehicle's M_A, C_A and D; ``link_buoyancy``, ``link_drag``:
    the arm links' (:mod:`robots.dynamics.links`)."""

    gravity: bool = True
    buoyancy: bool = True
    added_mass: bool = True
    damping: bool = True
    link_buoyancy: bool = True
    link_drag: bool = True

    @classmethod
    def rigid(cls, gravity: bool = False) -> HydrodynamicSwitches:
        """Only the rigid multibody (and, with ``gravity``, the weights): the check against Pinocchio."""
        return cls(gravity, False, False, False, False, False)

    @classmethod
    def conservative(cls) -> HydrodynamicSwitches:
        """Rigid bodies plus the vehicle's added mass (no damping, restoring or drag): energy is conserved."""
        return cls(False, False, True, False, False, False)


class UVMSDynamics:
    """Mass matrix, bias forces and forward dynamics of a floating UVMS (Eq. 2.22).

    ``robot`` must be floating with ``vehicle``'s inertia on its free flyer (build it as
    ``robots.UVMS(arm, vehicle=vehicle, mount=...)``). ``links`` gives one
    :class:`LinkHydrodynamics` per arm joint (default :func:`default_link_hydrodynamics` of each
    link's inertia); ``armature`` the reflected rotor inertia of each joint motor [kg m^2], added
    to the diagonal of M (Pinocchio's ``model.armature``).
    """

    def __init__(
        self,
        robot: UVMS,
        vehicle: VehicleParameters,
        links: Sequence[LinkHydrodynamics] | None = None,
        *,
        switches: HydrodynamicSwitches | None = None,
        armature=None,
    ) -> None:
        if not isinstance(robot, UVMS) or not robot.floating:
            raise TaskqpError("UVMSDynamics needs a floating robots.UVMS (a vehicle carrying the arm)")
        if not isinstance(vehicle, VehicleParameters):
            raise TaskqpError(f"vehicle must be a VehicleParameters, got {type(vehicle).__name__}")
        self.robot = robot
        self.vehicle = vehicle
        self.switches = HydrodynamicSwitches() if switches is None else switches
        self.model: pin.Model = robot.model.copy()
        root = self.model.inertias[1]
        if abs(root.mass - vehicle.mass) > 1e-12 * vehicle.mass or not np.allclose(root.lever, vehicle.r_g):
            raise TaskqpError(
                f"the robot's free-flyer inertia (m = {root.mass:g} kg) is not {vehicle.name}'s: build the robot "
                "as robots.UVMS(arm, vehicle=vehicle)"
            )
        self.model.gravity = pin.Motion.Zero()  # weights enter as external forces, body by body
        self.data: pin.Data = self.model.createData()
        self.nv = self.model.nv
        self.n_joints = robot.n_joints
        self._joints = list(range(FIRST_ARM_JOINT, self.model.njoints))
        if len(self._joints) != self.n_joints or any(self.model.joints[j].nv != 1 for j in self._joints):
            raise TaskqpError("UVMSDynamics supports arms of 1-DOF joints only")
        if armature is not None:
            values = as_vector(
                np.broadcast_to(np.asarray(armature, float), (self.n_joints,)), self.n_joints, "armature"
            )
            if np.any(values < 0.0):
                raise TaskqpError(f"armature must be >= 0, got {values}")
            full = np.zeros(self.nv)
            full[6:] = values
            self.model.armature = full
        inertias = [self.model.inertias[j] for j in self._joints]
        if links is None:
            links = [default_link_hydrodynamics(inertia, rho=vehicle.rho) for inertia in inertias]
        links = list(links)
        if len(links) != self.n_joints or not all(isinstance(link, LinkHydrodynamics) for link in links):
            raise TaskqpError(f"links must give one LinkHydrodynamics per joint ({self.n_joints})")
        self.links = tuple(links)
        g, rho = vehicle.gravity, vehicle.rho
        sw = self.switches
        self._link_cob = np.array([link.cob for link in links])
        drag = float(sw.link_drag)
        self._d_lin = drag * np.array([link.linear_drag for link in links])
        self._d_quad = drag * np.array([link.quadratic_drag for link in links])
        self._a_lin = drag * np.array([link.angular_drag for link in links])
        self._a_quad = drag * np.array([link.quadratic_angular_drag for link in links])
        gravity = pin.Motion(np.array([0.0, 0.0, g]), np.zeros(3))
        self._weight_model = self.model.copy()
        self._weight_model.gravity = gravity
        self._weight_model.inertias[1] = pin.Inertia.Zero()  # the hull's weight is in g(R) of Eq. (3.13)
        self._weight_data = self._weight_model.createData()
        self._buoyancy_model = self.model.copy()
        self._buoyancy_model.gravity = gravity
        self._buoyancy_model.inertias[1] = pin.Inertia.Zero()
        for j, link in zip(self._joints, links):
            self._buoyancy_model.inertias[j] = pin.Inertia(rho * link.volume, link.cob, np.zeros((3, 3)))
        self._buoyancy_data = self._buoyancy_model.createData()
        self._M_A = vehicle.added_mass.copy() if sw.added_mass else np.zeros((6, 6))
        self._weight = vehicle.weight if sw.gravity else 0.0
        self._buoyancy = vehicle.buoyancy if sw.buoyancy else 0.0
        self._zero_acceleration = np.zeros(self.nv)
        self._fext = [pin.Force.Zero() for _ in range(self.model.njoints)]

    def __repr__(self) -> str:
        return f"UVMSDynamics({self.vehicle.name} + {self.robot.arm.name}, nv={self.nv})"

    # ------------------------------------------------------------------ pieces
    def mass_matrix(self, configuration: np.ndarray) -> np.ndarray:
        """M(q) of Eq. (2.22): CRBA (+ armature) plus the vehicle's added mass M_A [kg, kg m, kg m^2]."""
        M = pin.crba(self.model, self.data, configuration)
        M = np.triu(M) + np.triu(M, 1).T
        M[:6, :6] += self._M_A
        return M

    def link_restoring(self, configuration: np.ndarray) -> np.ndarray:
        """Generalized force of the links' weights and buoyancy, on the left-hand side of Eq. (2.22):
        g_links = -sum_i J_i^T [f_i; m_i] (6 + n,) [N, N m]. Computed as the generalized gravity of two
        copies of the chain: one holding the links' masses at their centres of mass, one holding the
        displaced water masses rho V_i at the centres of buoyancy (with the sign of a lift)."""
        g = np.zeros(self.nv)
        if self.switches.gravity:
            g += pin.computeGeneralizedGravity(self._weight_model, self._weight_data, configuration)
        if self.switches.link_buoyancy:
            g -= pin.computeGeneralizedGravity(self._buoyancy_model, self._buoyancy_data, configuration)
        return g

    def link_drag(self, current_I: np.ndarray) -> np.ndarray:
        """(n, 6) drag wrenches [f; m] on each link (joint frame, about the joint origin) [N, N m],
        from the link velocities of the last forward kinematics (:mod:`robots.dynamics.links`)."""
        data = self.data
        R = np.array([data.oMi[j].rotation for j in self._joints])  # (n, 3, 3) link to inertial
        twists = np.array([data.v[j].vector for j in self._joints])
        v, w = twists[:, :3], twists[:, 3:]
        v_rel = v + _cross(w, self._link_cob) - current_I @ R
        drag = -(self._d_lin + self._d_quad * np.abs(v_rel)) * v_rel
        moment = _cross(self._link_cob, drag) - (self._a_lin + self._a_quad * np.abs(w)) * w
        return np.hstack((drag, moment))

    def vehicle_terms(self, R_IB: np.ndarray, nu: np.ndarray, current_I: np.ndarray) -> np.ndarray:
        """C_A(nu_r) nu_r + D(nu_r) nu_r + g(R) - M_A nu_c_dot of the hull (Eq. 2.20, 3.13) [N, N m]."""
        v = self.vehicle
        current_B = R_IB.T @ current_I
        nu_r = nu.copy()
        nu_r[:3] -= current_B
        terms = restoring_force(self._weight, self._buoyancy, v.r_g, v.r_b, R_IB)
        if self.switches.added_mass:
            current_rate = np.concatenate((cross(current_B, nu[3:]), np.zeros(3)))
            terms = terms + coriolis_force(self._M_A, nu_r) - self._M_A @ current_rate
        if self.switches.damping:
            terms = terms + damping_force(v.linear_damping, v.quadratic_damping, nu_r)
        return terms

    def bias(
        self,
        configuration: np.ndarray,
        zeta: np.ndarray,
        current_I: np.ndarray,
        R_IB: np.ndarray | None = None,
    ) -> np.ndarray:
        """n(q, zeta) = C zeta + D zeta + g of Eq. (2.22), (6 + n,) [N, N m, N m].

        ``R_IB`` overrides the vehicle attitude used by the hull's terms (the plant passes the
        one of its own, possibly not yet normalised, quaternion, as the vehicle plant does)."""
        fext = self._fext
        if self.switches.link_drag:
            pin.forwardKinematics(self.model, self.data, configuration, zeta)
            wrenches = self.link_drag(current_I)
            for k, j in enumerate(self._joints):
                fext[j] = pin.Force(wrenches[k, :3], wrenches[k, 3:])
        b = pin.rnea(self.model, self.data, configuration, zeta, self._zero_acceleration, fext)
        b += self.link_restoring(configuration)
        if R_IB is None:
            R_IB = rotation(configuration[[6, 3, 4, 5]])  # Pinocchio stores the quaternion x, y, z, w
        b[:6] += self.vehicle_terms(R_IB, zeta[:6], current_I)
        return b

    # ------------------------------------------------------------------ whole model
    def inverse_dynamics(
        self, configuration: np.ndarray, zeta: np.ndarray, zeta_dot: np.ndarray, current_I=NO_CURRENT
    ) -> np.ndarray:
        """tau = M zeta_dot + n(q, zeta) (Eq. 2.22) [N, N m, N m]."""
        return self.mass_matrix(configuration) @ zeta_dot + self.bias(configuration, zeta, current_I)

    def acceleration(
        self,
        configuration: np.ndarray,
        zeta: np.ndarray,
        tau: np.ndarray,
        current_I=NO_CURRENT,
        R_IB: np.ndarray | None = None,
    ) -> np.ndarray:
        """zeta_dot = M^-1 (tau - n) (forward dynamics, Eq. 2.22) [m/s^2, rad/s^2]."""
        rhs = tau - self.bias(configuration, zeta, current_I, R_IB)
        return np.linalg.solve(self.mass_matrix(configuration), rhs)

    def kinetic_energy(self, configuration: np.ndarray, zeta: np.ndarray) -> float:
        """T = 1/2 zeta^T M zeta [J] (rigid bodies plus the vehicle's added mass, water at rest)."""
        return 0.5 * float(zeta @ self.mass_matrix(configuration) @ zeta)

    def rigid_model(self, gravity: bool = True) -> pin.Model:
        """A copy of the rigid multibody model with NED gravity (+z) set, for independent checks."""
        model = self.model.copy()
        model.gravity = pin.Motion(
            np.array([0.0, 0.0, self.vehicle.gravity if gravity else 0.0]), np.zeros(3)
        )
        return model
