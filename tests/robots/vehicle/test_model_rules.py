"""The vehicle model's rotation, state layout and restoring terms against independent definitions."""

from dataclasses import replace

import numpy as np
from scipy.spatial.transform import Rotation

import robots
from robots.rotations import rpy_to_rotation
from robots.vehicle.hydrodynamics import restoring_force, restoring_force_rpy
from robots.vehicle.model import POSITION, QUATERNION, RIGID_STATE_SIZE, TWIST, rotation


def test_rotation_matches_scipy_at_random_attitudes():
    """R_IB of Eq. (2.8) from a scalar-first unit quaternion equals scipy's (scalar-last) matrix."""
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        expected = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()
        np.testing.assert_allclose(rotation(q), expected, atol=1e-12)


def test_rigid_state_layout():
    """x = [eta1 (3), Q (4), nu (6)], actuator states after the 13 rigid ones."""
    x = np.arange(RIGID_STATE_SIZE + 4)
    assert x[POSITION].tolist() == [0, 1, 2]
    assert x[QUATERNION].tolist() == [3, 4, 5, 6]
    assert x[TWIST].tolist() == list(range(7, 13)) and RIGID_STATE_SIZE == 13


def test_restoring_force_forms_agree_with_off_axis_centres():
    """Eq. (3.13) (quaternion form) equals Eq. (3.14) (roll-pitch-yaw) with every coordinate of r_G
    and r_B nonzero and W != B (the presets have centres on the z axis only)."""
    rng = np.random.default_rng(8)
    for _ in range(20):
        r_g, r_b = rng.normal(size=3) * 0.1, rng.normal(size=3) * 0.1
        weight, buoyancy = rng.uniform(500.0, 1000.0, 2)
        rpy = rng.uniform(-1.2, 1.2, 3)
        np.testing.assert_allclose(
            restoring_force(weight, buoyancy, r_g, r_b, rpy_to_rotation(rpy)),
            restoring_force_rpy(weight, buoyancy, r_g, r_b, rpy),
            atol=1e-9,
        )


def test_restoring_parameters_give_the_restoring_force_linearly():
    """theta_GB = [W r_G - B r_B, -(W - B)] (Eq. 3.21): g(R) = [F_z z_B; z_B x GB] with z_B = R^T e_z."""
    vehicle = replace(
        robots.girona500(), r_b=np.array([0.01, -0.02, -0.03]), r_g=np.array([0.02, 0.01, 0.05])
    )
    gb, f_z = vehicle.restoring_parameters[:3], vehicle.restoring_parameters[3]
    rng = np.random.default_rng(9)
    for _ in range(10):
        R = rpy_to_rotation(rng.uniform(-1.2, 1.2, 3))
        z_b = R.T @ np.array([0.0, 0.0, 1.0])
        expected = np.concatenate((f_z * z_b, np.cross(z_b, gb)))
        got = restoring_force(vehicle.weight, vehicle.buoyancy, vehicle.r_g, vehicle.r_b, R)
        np.testing.assert_allclose(got, expected, atol=1e-9)
