"""robust-why: the isotropic hull's current force and the variants' names (the end-to-end run is in
test_dynamics_experiments.py)."""

import numpy as np
import pytest

import robots
from experiments.dynamic.robust_why import isotropic_hull, variant_specs
from robots.vehicle.hydrodynamics import coriolis_force, damping_force
from taskqp.errors import TaskqpError

CURRENT = np.array([0.2, 0.2, 0.0])


def _current_wrench_inertial(vehicle, psi: float) -> np.ndarray:
    """The wrench the thrusters must give a hull at rest at heading psi in the current (Eq. 2.20,
    C_A(nu_r) nu_r + D(nu_r) nu_r with nu = 0), its force rotated to the inertial frame."""
    c, s = np.cos(psi), np.sin(psi)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    nu_r = np.concatenate((-(R.T @ CURRENT), np.zeros(3)))
    wrench = coriolis_force(vehicle.added_mass, nu_r) + damping_force(
        vehicle.linear_damping, vehicle.quadratic_damping, nu_r
    )
    return np.concatenate((R @ wrench[:3], wrench[3:]))


def test_isotropic_hull_current_force_is_inertial_constant():
    """On the isotropic hull the current's force is one inertial vector at every heading with no
    moment (what the regressor 3.18 holds exactly); on the ROBUST-like hull it turns and a Munk yaw
    moment appears."""
    headings = np.linspace(0.0, 2.0 * np.pi, 13)
    iso = np.array([_current_wrench_inertial(isotropic_hull(), psi) for psi in headings])
    assert iso[:, :3] == pytest.approx(np.tile(-150.0 * CURRENT, (13, 1)), abs=1e-9)
    assert np.abs(iso[:, 3:]).max() < 1e-9
    robust = np.array([_current_wrench_inertial(robots.robust_auv(), psi) for psi in headings])
    assert np.ptp(robust[:, 0]) > 20.0 and np.abs(robust[:, 5]).max() > 5.0


def test_unknown_variant_is_rejected():
    with pytest.raises(TaskqpError, match="variant must be one of"):
        variant_specs("sideways", [0], 1, 1, 10.0, "compiled")
