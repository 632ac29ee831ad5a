"""Physics of the vehicle model (Eq. 2.10, 2.18-2.20, 3.12-3.14) checked through invariants."""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import robots
from robots.rotations import euler_rate_matrix, quaternion_to_rpy, rpy_to_quaternion, rpy_to_rotation
from robots.vehicle.hydrodynamics import (
    coriolis_force,
    coriolis_matrix,
    kinetic_energy,
    restoring_force,
    restoring_force_rpy,
)
from robots.vehicle.model import QUATERNION, TWIST, quaternion_rate, rk4_step

#: Tolerances named once.
SKEW_TOL = 1e-9
#: Relative kinetic-energy drift allowed over 60 s of RK4 at dt = 10 ms (measured ~1e-9).
ENERGY_REL_TOL = 1e-7
REST_TOL = 1e-12
STEADY_SPEED_TOL = 1e-6
DT = 0.01

PRESETS = [robots.bluerov2_heavy, robots.rexrov, robots.girona500]


def conservative(vehicle: robots.VehicleParameters) -> robots.VehicleParameters:
    """The same hull with damping off and restoring forces cancelled (W = B, r_B = r_G)."""
    return replace(
        vehicle,
        linear_damping=np.zeros(6),
        quadratic_damping=np.zeros(6),
        volume=vehicle.mass / vehicle.rho,
        r_b=vehicle.r_g.copy(),
    )


def neutral(vehicle: robots.VehicleParameters) -> robots.VehicleParameters:
    """The same hull made exactly neutrally buoyant (W = B), centres of gravity and buoyancy kept."""
    return replace(vehicle, volume=vehicle.mass / vehicle.rho)


def simulate(
    plant: robots.Plant, x: np.ndarray, u: np.ndarray, current: np.ndarray, seconds: float
) -> np.ndarray:
    for _ in range(int(round(seconds / DT))):
        x = plant.step(x, u, current, DT)
    return x


@pytest.mark.parametrize("preset", PRESETS)
def test_coriolis_matrices_are_skew_symmetric(preset):
    """nu^T C(nu) nu = 0 for random nu, for C_RB (M_RB) and C_A (M_A) of every preset."""
    vehicle = preset()
    rng = np.random.default_rng(1)
    for M in (vehicle.rigid_body_mass_matrix, vehicle.added_mass):
        for _ in range(20):
            nu = rng.normal(size=6)
            C = coriolis_matrix(M, nu)
            scale = np.abs(M).max() * (nu @ nu)
            assert abs(nu @ C @ nu) < SKEW_TOL * scale
            assert np.allclose(C, -C.T)
            assert np.allclose(C @ nu, coriolis_force(M, nu), atol=SKEW_TOL * scale)


@pytest.mark.parametrize("preset", [robots.bluerov2_heavy, robots.rexrov])
def test_kinetic_energy_is_conserved_without_damping_restoring_and_current(preset):
    """With damping, restoring forces and current off, RK4 keeps 1/2 nu^T M nu over 60 s."""
    vehicle = conservative(preset())
    plant = robots.Plant(vehicle, robots.DirectWrench())
    x0 = plant.initial_state(rpy=[0.1, -0.2, 0.3], nu=[0.3, -0.2, 0.1, 0.4, -0.3, 0.5])
    e0 = kinetic_energy(vehicle.mass_matrix, x0[TWIST])
    x = simulate(plant, x0, np.zeros(6), np.zeros(3), 60.0)
    drift = abs(kinetic_energy(vehicle.mass_matrix, x[TWIST]) - e0) / e0
    assert drift < ENERGY_REL_TOL
    assert abs(np.linalg.norm(x[QUATERNION]) - 1.0) < 1e-12
    assert np.linalg.norm(x[TWIST] - x0[TWIST]) > 1e-2  # the motion is not trivial: the twist tumbles


@pytest.mark.parametrize("preset", PRESETS)
def test_neutrally_buoyant_vehicle_at_rest_stays_at_rest(preset):
    """W = B with r_B above r_G: upright and at rest, nothing moves for 10 s."""
    plant = robots.Plant(neutral(preset()), robots.DirectWrench())
    x0 = plant.initial_state(position=[1.0, 2.0, 3.0])
    x = simulate(plant, x0, np.zeros(6), np.zeros(3), 10.0)
    assert np.abs(x - x0).max() < REST_TOL


def test_steady_surge_speed_is_the_root_of_the_damping_law():
    """A constant surge force X settles at u with X = X_u u + X_|u|u u|u| (BlueROV2 Heavy)."""
    vehicle = neutral(robots.bluerov2_heavy())
    plant = robots.Plant(vehicle, robots.DirectWrench())
    force = 20.0
    lin, quad = vehicle.linear_damping[0], vehicle.quadratic_damping[0]
    expected = (-lin + np.sqrt(lin**2 + 4.0 * quad * force)) / (2.0 * quad)
    x = simulate(plant, plant.initial_state(), np.array([force, 0, 0, 0, 0, 0]), np.zeros(3), 20.0)
    assert abs(x[TWIST][0] - expected) < STEADY_SPEED_TOL
    assert np.abs(x[TWIST][1:]).max() < STEADY_SPEED_TOL


def test_vehicle_drifts_with_the_current():
    """Unactuated and neutrally buoyant, the hull ends up moving with the inertial current (nu_r -> 0)."""
    # linear damping on every axis, so that nu_r decays exponentially (the preset has none in sway)
    hull = replace(
        neutral(robots.bluerov2_heavy()), linear_damping=np.array([13.7, 13.7, 33.0, 0.8, 0.8, 0.8])
    )
    plant = robots.Plant(hull, robots.DirectWrench())
    current = np.array([0.2, 0.2, 0.0])
    x = simulate(plant, plant.initial_state(rpy=[0.0, 0.0, 0.7]), np.zeros(6), current, 40.0)
    R = robots.vehicle.model.rotation(x[QUATERNION])
    assert np.allclose(R @ x[TWIST][:3], current, atol=1e-4)
    assert np.abs(plant.relative_twist(x, current)).max() < 1e-4


def test_restoring_force_quaternion_form_matches_euler_form():
    """g(R) of Eq. (3.13) equals g(eta2) of Eq. (3.14) at random attitudes (Girona 500, r_G != r_B)."""
    v = robots.girona500()
    rng = np.random.default_rng(2)
    for _ in range(20):
        rpy = rng.uniform(-1.2, 1.2, 3)
        R = rpy_to_rotation(rpy)
        assert np.allclose(
            restoring_force(v.weight, v.buoyancy, v.r_g, v.r_b, R),
            restoring_force_rpy(v.weight, v.buoyancy, v.r_g, v.r_b, rpy),
            atol=1e-9,
        )


def test_quaternion_kinematics_agree_with_euler_rates():
    """Integrating Q_dot = 1/2 Q*[0, w] by RK4 gives the attitude of eta2_dot = T(eta2) nu2 (Eq. 2.14)."""

    def omega(t):
        return np.array([0.3 * np.sin(t), 0.2 * np.cos(0.5 * t), 0.4])

    rpy0 = np.array([0.1, 0.2, -0.3])
    euler = solve_ivp(lambda t, y: euler_rate_matrix(y) @ omega(t), (0.0, 5.0), rpy0, rtol=1e-11, atol=1e-12)
    q = rpy_to_quaternion(rpy0)
    t = 0.0
    for _ in range(500):
        # time-varying omega: RK4 on the augmented state [t, q]
        y = rk4_step(
            lambda y: np.concatenate(([1.0], np.zeros(2), quaternion_rate(y[3:7], omega(y[0])), np.zeros(6))),
            np.concatenate(([t], np.zeros(2), q, np.zeros(6))),
            DT,
        )
        t, q = y[0], y[3:7]
    assert np.allclose(quaternion_to_rpy(q), euler.y[:, -1], atol=1e-8)


def test_position_kinematics_follow_eq_2_10():
    """With a constant body twist the position obeys eta1_dot = R nu1: a pure yaw rate draws a circle."""
    plant = robots.Plant(conservative(robots.bluerov2_heavy()), robots.DirectWrench())
    speed, rate = 0.5, 0.2
    # a steady turn needs the centripetal force: apply the Coriolis wrench that holds nu constant
    nu = np.array([speed, 0, 0, 0, 0, rate])
    tau = coriolis_force(plant.vehicle.rigid_body_mass_matrix, nu) + coriolis_force(
        plant.vehicle.added_mass, nu
    )
    x = plant.initial_state(nu=nu)
    steps = 1500
    for _ in range(steps):
        x = plant.step(x, tau, np.zeros(3), DT)
    t = steps * DT
    assert np.allclose(x[TWIST], nu, atol=1e-9)
    assert np.allclose(
        x[:3], [speed / rate * np.sin(rate * t), speed / rate * (1.0 - np.cos(rate * t)), 0.0], atol=1e-9
    )


def test_vehicle_parameters_reject_bad_input():
    """Negative damping or a NaN mass raises TaskqpError naming the field."""
    with pytest.raises(robots.TaskqpError, match="linear_damping"):
        replace(robots.bluerov2_heavy(), linear_damping=-np.ones(6))
    with pytest.raises(robots.TaskqpError, match="mass"):
        replace(robots.bluerov2_heavy(), mass=float("nan"))
    with pytest.raises(robots.TaskqpError, match="available"):
        robots.vehicle_preset("nautilus")


def test_uvms_accepts_a_parameter_set_as_its_vehicle():
    """robots.UVMS takes a VehicleParameters (mass, inertia, r_g) as its hull."""
    robot = robots.UVMS(robots.arms.jaco2_7dof_spherical(), vehicle=robots.girona500())
    assert robot.nv == 13


def test_gauss_markov_current_is_seeded_and_centred():
    """The same seed gives the same series; the deviation stays small and centred on the mean."""
    current = robots.OceanCurrent(mean=[0.2, 0.2, 0.0], mu=0.05, sigma=0.005, seed=3)
    a, b = current.sample(20000, 0.1), current.sample(20000, 0.1)
    assert np.array_equal(a, b)
    assert not np.array_equal(
        a, robots.OceanCurrent(mean=[0.2, 0.2, 0.0], mu=0.05, sigma=0.005, seed=4).sample(20000, 0.1)
    )
    stationary_std = 0.005 / np.sqrt(2 * 0.05)
    assert np.all(np.abs(a.mean(axis=0) - [0.2, 0.2, 0.0]) < 3 * stationary_std)
    assert np.all(a.std(axis=0) < 2 * stationary_std)
    assert np.array_equal(robots.OceanCurrent(mean=[0.1, 0, 0]).sample(5, 0.1), np.tile([0.1, 0, 0], (5, 1)))
