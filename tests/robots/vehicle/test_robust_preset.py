"""The ROBUST-like preset: a valid hull whose current makes moments (Munk, CG/CB), an 8-thruster
layout actuating all 6 DOF, and the k1 that makes K_eq's vertical diagonal the thesis' 0.5015."""

import numpy as np
import pytest

import robots
from robots.actuation.thrusters import effective_gains, equivalent_gain_matrix
from robots.vehicle.hydrodynamics import coriolis_force, restoring_force
from robots.vehicle.model import VehicleModel
from robots.vehicle.robust import THESIS_K1


def test_added_mass_is_anisotropic_and_makes_a_munk_moment():
    v = robots.robust_auv()
    Xu, Yv = v.added_mass[0, 0], v.added_mass[1, 1]
    assert Yv > 5 * Xu
    u, w = 0.5, 0.28  # surge through water, cross-flow
    moment = -coriolis_force(v.added_mass, np.array([u, w, 0, 0, 0, 0]))
    assert moment[5] == pytest.approx(-(Yv - Xu) * u * w)  # N = -(Y_vdot - X_udot) u v (Fossen 2011)
    # the plant sees it: a hull moving through a cross-current at rest in yaw accelerates in yaw
    nu = np.array([u, 0, 0, 0, 0, 0])
    acc = VehicleModel(v).acceleration(
        np.eye(3), nu, -restoring_force(v.weight, v.buoyancy, v.r_g, v.r_b, np.eye(3)), np.array([0, -w, 0])
    )
    assert abs(acc[5]) > 0.01


def test_cg_below_cb_rights_the_hull():
    v = robots.robust_auv()
    assert v.r_g[2] - v.r_b[2] > 0.05 and v.buoyancy > v.weight
    roll = 0.1
    c, s = np.cos(roll), np.sin(roll)
    R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    g = restoring_force(v.weight, v.buoyancy, v.r_g, v.r_b, R)
    assert g[3] > 0  # g enters with a minus sign: a restoring roll moment


def test_layout_and_saturation():
    layout = robots.robust_layout()
    assert layout.count == 8 and np.linalg.matrix_rank(layout.tcm) == 6
    act = robots.robust_actuators()
    v, n_sat = act.command(np.array([5000.0, 0, 0, 0, 0, 0]))
    assert n_sat > 0 and np.abs(v).max() == pytest.approx(act.thruster.v_max)


def test_k1_gives_the_thesis_vertical_K_eq():
    """Steady state, no axial inflow on the vertical thrusters: K_eq's heave/roll/pitch diagonal = k1."""
    act = robots.robust_actuators()
    t = act.thruster
    tau_c = np.array([10.0, 5.0, 30.0, 3.0, 2.0, 1.0])
    volts, _ = act.command(tau_c)
    n = np.sign(volts) * np.sqrt(t.beta * np.abs(volts) / t.alpha)  # steady propeller speed
    gains = effective_gains(t, n, volts, np.zeros(act.layout.count))
    K = equivalent_gain_matrix(act.layout.tcm, gains, act.k_inf_hat, act.allocator.pseudo_inverse)
    assert np.allclose(np.diag(K), THESIS_K1) and np.allclose(K @ tau_c, THESIS_K1 * tau_c)
