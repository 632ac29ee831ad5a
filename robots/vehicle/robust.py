"""A ROBUST-like UVMS stand-in (thesis §3.4, Fig. 3.22): three torpedo AUVs on a rigid frame.

Nothing of the ROBUST vehicle is published in the thesis; every figure here is an ESTIMATE,
sized from the geometry of Fig. 3.22 and textbook slender-body hydrodynamics (Fossen 2011,
ch. 6-7), so that the thesis' printed gains (K_s = K_P = 333..555 N s/m) are of the right
order. Body frame NED: x forward, y starboard, z down; the origin at the frame's centre.

Geometry (estimates): two lower torpedoes at y = +-0.5 m, z = +0.15 m and one upper at
y = 0, z = -0.30 m, each 2.0 m long and 0.20 m in diameter (about 64 kg displaced), plus the
frame, batteries and a folded 7-DOF arm forward. Totals: m = 250 kg, slightly positive
(B - W = +5 N), centre of gravity 0.005 m forward and 0.08 m below the centre of buoyancy
(the arm's weight forward: a constant pitch moment of 12 N m, a few degrees of trim; the
CG/CB offset gives the current something to tilt), added mass anisotropic (surge ~8% of the
displaced mass, sway and heave about 1-1.2 times it: a slender body), so a current across the
hull makes a Munk yaw moment (Y_vdot - X_udot) u_r v_r through C_A(nu_r) nu_r of Eq. (2.20).

Thrusters (8, estimates): a stern propeller on each torpedo (surge, yaw, pitch), two tunnel
thrusters through the upper torpedo (sway, yaw, roll) and three vertical ones (heave, roll,
pitch), each a Yoerger model (Eq. 3.23-3.25) of 80 N nominal at 24 V. The designer's
steady-state gain K_inf_hat = C_t beta / alpha (Eq. 3.28) ignores the degradation factor k1 of
Eq. (3.25); k1 = 0.5015 is the value the thesis' printed K_eq implies (see
:data:`THESIS_K1`), so the delivered wrench is about half the commanded one.
"""

from __future__ import annotations

import numpy as np

from robots.actuation.actuators import ThrusterDynamics
from robots.actuation.thrusters import ThrusterLayout, YoergerThruster
from robots.vehicle.parameters import VehicleParameters

RHO_SEA = 1025.0
#: k1 of Eq. (3.25) implied by the thesis' K_eq (§3.3.1): K_eq = B K K_inf_hat^-1 B^+ (3.32)
#: has 0.5015 on the heave/roll/pitch diagonal, where the vertical thrusters see no axial inflow
#: (exp(k2 u_a) = 1) and K_i = K_inf k1 at steady state, so K_eq,zz = k1 exactly.
THESIS_K1 = 0.5015
#: k2 of Eq. (3.25) [s/m]: with the thesis' current of 0.28 m/s, exp(k2 u_a) spans 0.87..1.15.
DEFAULT_K2 = -0.5


def robust_auv() -> VehicleParameters:
    """The ROBUST-like hull (module docstring; all values estimates)."""
    mass = 250.0
    volume = (mass + 5.0 / 9.81) / RHO_SEA  # B - W = +5 N
    displaced = RHO_SEA * volume
    added = np.diag(
        [
            0.08 * displaced,  # X_udot: slender bodies end-on
            1.00 * displaced,  # Y_vdot: rho pi r^2 L per torpedo, plus the frame
            1.20 * displaced,  # Z_wdot: the frame's plates add to the torpedoes'
            45.0,  # K_pdot: side torpedoes' heave added mass at 0.5 m
            60.0,  # M_qdot: rho pi r^2 L^3 / 12 per torpedo
            55.0,  # N_rdot
        ]
    )
    return VehicleParameters(
        name="ROBUST-like (three torpedoes, estimates)",
        source="estimates from the thesis' Fig. 3.22 geometry; see robots.vehicle.robust",
        mass=mass,
        inertia=np.diag([48.0, 90.0, 110.0]),
        r_g=np.array([0.005, 0.0, 0.08]),
        r_b=np.array([0.0, 0.0, 0.0]),
        volume=volume,
        added_mass=added,
        linear_damping=np.array([20.0, 60.0, 70.0, 30.0, 40.0, 40.0]),
        # 1/2 rho C_d A: axial 3 x 0.031 m^2 (C_d 0.3) + frame; lateral 1.2 m^2 (C_d 1.0); ...
        quadratic_damping=np.array([45.0, 620.0, 740.0, 60.0, 150.0, 150.0]),
        rho=RHO_SEA,
        gravity=9.81,
        # 0.5 m/s surge (half the ~1 m/s of a 250 kg three-torpedo AUV), 0.3 m/s sway/heave
        # (broadside through the frame), 0.3 rad/s rotation: the range of the thesis' trials.
        velocity_limits=np.array([0.5, 0.3, 0.3, 0.3, 0.3, 0.3]),
    )


def robust_layout() -> ThrusterLayout:
    """8 thrusters: 3 stern (surge), 2 tunnel (sway), 3 vertical (heave); positions [m], body frame."""
    positions = [
        [-1.05, -0.50, 0.15],  # stern, port torpedo
        [-1.05, 0.50, 0.15],  # stern, starboard torpedo
        [-1.05, 0.00, -0.30],  # stern, upper torpedo
        [0.70, 0.00, -0.30],  # bow tunnel, upper torpedo
        [-0.70, 0.00, -0.30],  # stern tunnel, upper torpedo
        [0.70, -0.50, 0.15],  # vertical, port bow
        [0.70, 0.50, 0.15],  # vertical, starboard bow
        [-0.70, 0.00, -0.30],  # vertical, upper stern
    ]
    directions = [[1, 0, 0]] * 3 + [[0, 1, 0]] * 2 + [[0, 0, 1]] * 3
    return ThrusterLayout(np.array(positions, dtype=float), np.array(directions, dtype=float))


def robust_thruster(k1: float = THESIS_K1, k2: float = DEFAULT_K2) -> YoergerThruster:
    """Yoerger thruster (Eq. 3.23-3.25) sized as an estimate: 80 N at 24 V and 2500 rpm, a
    linearised time constant 1 / (2 alpha n_max) = 0.1 s; k1 of Eq. (3.25) as the thesis implies."""
    n_max = 2500.0 * 2.0 * np.pi / 60.0
    v_max, t_max = 24.0, 80.0
    alpha = 1.0 / (2.0 * 0.1 * n_max)
    return YoergerThruster(
        alpha=alpha, beta=alpha * n_max**2 / v_max, c_t=t_max / n_max**2, v_max=v_max, k1=k1, k2=k2
    )


def robust_actuators(k1: float = THESIS_K1, k2: float = DEFAULT_K2) -> ThrusterDynamics:
    """The 8 Yoerger thrusters behind the designer's allocation (3.29), saturated at +-24 V."""
    return ThrusterDynamics(robust_layout(), robust_thruster(k1, k2))
