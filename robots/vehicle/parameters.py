"""Vehicle parameter sets for the hydrodynamic model of §2.3 (Eq. 2.18-2.20, 3.12-3.14).

The thesis' own vehicles (ROBUST, the open frame of its ref. [17]) have no published tables;
three public sets stand in, each citing its source. Body frame: x forward, y starboard, z down
(NED convention, thesis §2.2). Damping coefficients are stored positive: the damping force is
``D(nu_r) nu_r = (d_lin + d_quad |nu_r|) * nu_r`` (diagonal), opposing the motion through water.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.errors import TaskqpError
from robots.rotations import skew
from robots.validation import as_matrix, as_scalar, as_vector
from robots.vehicle.hull import BLUEROV2_HEAVY_HULL, GIRONA500_HULL, REXROV_HULL, Hull

#: Reference-velocity limits |nu| [u, v, w m/s, p, q, r rad/s] of a vehicle with none of its own
#: (e.g. the kinematic default robots.body.RigidBody), which the solvers apply when given no
#: limits (taskqp.solvers.base.velocity_bounds). 0.3 m/s and 0.3 rad/s: a third or less of the
#: top speeds of the small presets below, the range of ROV station-keeping and intervention
#: speeds (the thesis' ROBUST field trials move the vehicle at a few tenths of a m/s), so no
#: solver is rewarded for driving the vehicle at 1.5 m/s in a test tank.
GENERIC_VELOCITY_LIMITS = np.array([0.3, 0.3, 0.3, 0.3, 0.3, 0.3])
GENERIC_VELOCITY_LIMITS.setflags(write=False)


@dataclass(frozen=True, eq=False)
class VehicleParameters:
    """Inertial, hydrostatic and hydrodynamic parameters of one vehicle (SI units).

    ``inertia`` is about the centre of gravity [kg m^2]; ``r_g``, ``r_b`` are the centres of
    gravity and buoyancy in the body frame [m]; ``added_mass`` is M_A (6x6) [kg, kg m, kg m^2];
    ``linear_damping`` and ``quadratic_damping`` are the diagonals of D and D_n (>= 0).
    It has ``mass``, ``inertia`` and ``r_g``, so ``robots.UVMS(arm, vehicle=...)`` accepts it.
    """

    name: str
    source: str
    mass: float
    inertia: np.ndarray
    r_g: np.ndarray
    r_b: np.ndarray
    volume: float
    added_mass: np.ndarray
    linear_damping: np.ndarray
    quadratic_damping: np.ndarray
    rho: float = 1000.0
    gravity: float = 9.81
    #: The body's shape for drawing (robots.vehicle.hull), geometry only.
    hull: Hull | None = None
    #: Reference-velocity limits |nu| (6,) [m/s, rad/s] the solvers apply by default (each
    #: preset documents its own; None: GENERIC_VELOCITY_LIMITS).
    velocity_limits: np.ndarray | None = None
    #: M_RB + M_A and its inverse, computed at construction.
    mass_matrix: np.ndarray = field(init=False, repr=False)
    mass_matrix_inverse: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "mass", as_scalar(self.mass, f"{self.name}.mass", positive=True))
        inertia = np.asarray(self.inertia, dtype=float)
        set_(
            self,
            "inertia",
            as_matrix(np.diag(inertia) if inertia.shape == (3,) else inertia, (3, 3), f"{self.name}.inertia"),
        )
        set_(self, "r_g", as_vector(self.r_g, 3, f"{self.name}.r_g"))
        set_(self, "r_b", as_vector(self.r_b, 3, f"{self.name}.r_b"))
        set_(self, "volume", as_scalar(self.volume, f"{self.name}.volume", nonnegative=True))
        set_(self, "rho", as_scalar(self.rho, f"{self.name}.rho", positive=True))
        set_(self, "gravity", as_scalar(self.gravity, f"{self.name}.gravity", positive=True))
        added = as_matrix(self.added_mass, (6, 6), f"{self.name}.added_mass")
        set_(self, "added_mass", 0.5 * (added + added.T))
        for label in ("linear_damping", "quadratic_damping"):
            values = as_vector(getattr(self, label), 6, f"{self.name}.{label}")
            if np.any(values < 0.0):
                raise TaskqpError(f"{self.name}.{label} must be >= 0 (damping opposes motion), got {values}")
            set_(self, label, values)
        if self.velocity_limits is not None:
            limits = as_vector(self.velocity_limits, 6, f"{self.name}.velocity_limits")
            if np.any(~(limits > 0.0)):
                raise TaskqpError(f"{self.name}.velocity_limits must be > 0 (inf allowed), got {limits}")
            limits.setflags(write=False)
            set_(self, "velocity_limits", limits)
        mass_matrix = self.rigid_body_mass_matrix + self.added_mass
        if np.linalg.eigvalsh(mass_matrix).min() <= 0.0:
            raise TaskqpError(f"{self.name}: M_RB + M_A must be positive definite")
        set_(self, "mass_matrix", mass_matrix)
        set_(self, "mass_matrix_inverse", np.linalg.inv(mass_matrix))

    @property
    def weight(self) -> float:
        """W = m g [N] (Eq. 3.12)."""
        return self.mass * self.gravity

    @property
    def buoyancy(self) -> float:
        """B = rho g V [N] (Eq. 3.12)."""
        return self.rho * self.gravity * self.volume

    @property
    def rigid_body_mass_matrix(self) -> np.ndarray:
        """M_RB about the body origin (Fossen 2011, eq. 3.44), from the inertia about r_g."""
        S = skew(self.r_g)
        M = np.zeros((6, 6))
        M[:3, :3] = self.mass * np.eye(3)
        M[:3, 3:] = -self.mass * S
        M[3:, :3] = self.mass * S
        M[3:, 3:] = self.inertia - self.mass * S @ S
        return M

    @property
    def restoring_parameters(self) -> np.ndarray:
        """theta_GB of Eq. (3.15) reordered as in (3.21): [GB_x, GB_y, GB_z, F_z] with
        GB = W r_G - B r_B [N m] and F_z = -(W - B) [N]."""
        gb = self.weight * self.r_g - self.buoyancy * self.r_b
        return np.array([gb[0], gb[1], gb[2], -(self.weight - self.buoyancy)])

    def __repr__(self) -> str:
        return (
            f"VehicleParameters({self.name!r}, m={self.mass:g} kg, W-B={self.weight - self.buoyancy:.3g} N)"
        )


def bluerov2_heavy() -> VehicleParameters:
    """BlueROV2 Heavy, the default (8 thrusters, Fig. 2.5-like layout).

    von Benzon, Sørensen, Uth, Ouerghi, Pedersen, "An Open-Source Benchmark Simulator:
    Control of a BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10 (2022) 1898, Table A1.
    Velocity limits: 0.5 m/s surge/sway/heave (a third of Blue Robotics' 1.5 m/s top forward
    speed), 0.5 rad/s roll/pitch/yaw (a slow, controlled rotation for a 0.46 m frame).
    """
    return VehicleParameters(
        name="BlueROV2 Heavy",
        source="von Benzon et al., J. Mar. Sci. Eng. 2022, Table A1",
        mass=13.5,
        inertia=np.diag([0.26, 0.23, 0.37]),
        r_g=np.zeros(3),
        r_b=np.array([0.0, 0.0, -0.01]),
        volume=0.0134,
        added_mass=np.diag([6.36, 7.12, 18.68, 0.189, 0.135, 0.222]),
        linear_damping=np.array([13.7, 0.0, 33.0, 0.0, 0.8, 0.0]),
        quadratic_damping=np.array([141.0, 217.0, 190.0, 1.19, 0.47, 1.5]),
        rho=1000.0,
        gravity=9.82,
        hull=BLUEROV2_HEAVY_HULL,
        velocity_limits=np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.5]),
    )


def _flu_to_frd(matrix: np.ndarray) -> np.ndarray:
    """Re-express a 6x6 matrix given in a ROS body frame (x fwd, y left, z up) in x fwd, y right, z down."""
    P = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
    return P @ matrix @ P


def rexrov() -> VehicleParameters:
    """RexROV, a work-class ROV (uuv_simulator, ``rexrov_base.xacro`` and ``rexrov.gazebo.xacro``,
    after Berg 2012, SF 30k). The source frame is ROS x-forward/z-up; here re-expressed in NED
    body axes. The source flags the hull neutrally buoyant, so the volume is m / rho; its centre
    of buoyancy (0, 0, 0.05) m up becomes z_B = -0.05 m. Velocity limits: 0.5 m/s surge/sway,
    0.3 m/s heave, 0.2 rad/s roll/pitch/yaw (a work-class ROV of ~1.9 t tops out near 1.5 m/s,
    3 kn; rotation kept slow for its 2.6 m hull)."""
    rho = 1028.0
    mass = 1862.87
    inertia = np.array([[525.39, 1.44, 33.41], [1.44, 794.20, 2.6], [33.41, 2.6, 691.23]])
    P3 = np.diag([1.0, -1.0, -1.0])
    added_flu = np.array(
        [
            [779.79, -6.8773, -103.32, 8.5426, -165.54, -7.8033],
            [-6.8773, 1222.0, 51.29, 409.44, -5.8488, 62.726],
            [-103.32, 51.29, 3659.9, 6.1112, -386.42, 10.774],
            [8.5426, 409.44, 6.1112, 534.9, -10.027, 21.019],
            [-165.54, -5.8488, -386.42, -10.027, 842.69, -1.1162],
            [-7.8033, 62.726, 10.775, 21.019, -1.1162, 224.32],
        ]
    )
    return VehicleParameters(
        name="RexROV",
        source="uuv_simulator rexrov_base.xacro / rexrov.gazebo.xacro (Berg 2012)",
        mass=mass,
        inertia=P3 @ inertia @ P3,
        r_g=np.zeros(3),
        r_b=np.array([0.0, 0.0, -0.05]),
        volume=mass / rho,
        added_mass=_flu_to_frd(added_flu),
        linear_damping=np.array([74.82, 69.48, 728.4, 268.8, 309.77, 105.0]),
        quadratic_damping=np.array([748.22, 992.53, 1821.01, 672.0, 774.44, 523.27]),
        rho=rho,
        gravity=9.81,
        hull=REXROV_HULL,
        velocity_limits=np.array([0.5, 0.5, 0.3, 0.2, 0.2, 0.2]),
    )


def girona500() -> VehicleParameters:
    """Girona 500 (UWSim/uji-ros-pkg ``dynamics_g500.yaml``): m 98 kg, I 8 kg m^2, z_G 0.05 m,
    buoyancy of a 0.286 m-radius sphere centred at the origin, translational added mass 49 kg.
    Crude, but of the size class of the thesis' ROBUST vehicle. Velocity limits: 0.5 m/s
    surge/sway/heave (half its published ~1 m/s, 2 kn, top speed; Ribas et al. 2012), 0.3 rad/s
    rotation (it is passively stable in roll and pitch)."""
    radius = 0.286
    return VehicleParameters(
        name="Girona 500",
        source="UWSim dynamics_g500.yaml (uji-ros-pkg)",
        mass=98.0,
        inertia=np.diag([8.0, 8.0, 8.0]),
        r_g=np.array([0.0, 0.0, 0.05]),
        r_b=np.zeros(3),
        volume=4.0 / 3.0 * np.pi * radius**3,
        added_mass=np.diag([49.0, 49.0, 49.0, 0.0, 0.0, 0.0]),
        linear_damping=np.array([0.0, 0.0, 0.0, 130.0, 130.0, 130.0]),
        quadratic_damping=np.array([148.0, 148.0, 148.0, 180.0, 180.0, 180.0]),
        rho=1000.0,
        gravity=9.81,
        hull=GIRONA500_HULL,
        velocity_limits=np.array([0.5, 0.5, 0.5, 0.3, 0.3, 0.3]),
    )


PRESETS = {"bluerov2_heavy": bluerov2_heavy, "rexrov": rexrov, "girona500": girona500}


def default_velocity_limits(vehicle) -> np.ndarray:
    """A vehicle's reference-velocity limits: its own (VehicleParameters.velocity_limits) or
    GENERIC_VELOCITY_LIMITS.

    Args:
        vehicle: a VehicleParameters, a robots.body.RigidBody or anything else (None allowed).

    Returns:
        (6,) [u, v, w m/s, p, q, r rad/s].
    """
    limits = getattr(vehicle, "velocity_limits", None)
    return np.array(GENERIC_VELOCITY_LIMITS if limits is None else limits, dtype=float)


def vehicle_preset(name: str) -> VehicleParameters:
    """A preset by name: ``bluerov2_heavy`` (default), ``rexrov``, ``girona500``."""
    try:
        return PRESETS[name]()
    except (KeyError, TypeError):
        raise TaskqpError(f"unknown vehicle {name!r}; available: {', '.join(PRESETS)}") from None
