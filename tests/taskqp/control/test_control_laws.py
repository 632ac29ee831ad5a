"""Control laws of ch. 3: regressors (2.21, 3.18, 3.22), adaptive convergence, station keeping."""

from dataclasses import replace

import numpy as np
import pytest

import robots
from robots.rotations import rpy_to_rotation
from robots.vehicle.hydrodynamics import restoring_force
from robots.vehicle.model import VehicleModel
from taskqp.control import PID, AdaptiveLaw, ClosedLoop, VelocityPI, regressor, true_parameters
from taskqp.control.references import PoseSegment, attitude_excitation, pose_references
from taskqp.control.tuning import adaptive_law, equivalent_pd, equivalent_pid

TOL = 1e-9
CURRENT = np.array([0.2, 0.2, 0.0])


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("codegen-cache")


def hold(seconds: float, dt: float = 0.01, position=(0.0, 0.0, 0.0)) -> np.ndarray:
    return pose_references([PoseSegment(seconds)], dt, position=position)


def test_persistent_regressor_reproduces_restoring_force_and_inertial_disturbance():
    """Y(R) theta of Eq. (3.18) = g(R) + [R^T F; R^T M] at random attitudes, theta from the hull."""
    v = robots.girona500()
    F, Mo = np.array([3.0, -2.0, 1.0]), np.array([0.5, 0.2, -0.4])
    theta = true_parameters("persistent", v, force_I=F, moment_I=Mo)
    rng = np.random.default_rng(0)
    for _ in range(10):
        R = rpy_to_rotation(rng.uniform(-1, 1, 3))
        expected = restoring_force(v.weight, v.buoyancy, v.r_g, v.r_b, R) + np.r_[R.T @ F, R.T @ Mo]
        assert np.allclose(regressor("persistent").matrix(R.T) @ theta, expected, atol=TOL)
        assert np.allclose(
            regressor("further_reduced").matrix(R.T), regressor("persistent").matrix(R.T)[:, :6]
        )


def test_full_regressor_is_the_inverse_dynamics():
    """Y(R, nu, nu, nu_dot) theta = tau for the nu_dot the model gives under tau (Eq. 2.21; no current)."""
    v = robots.bluerov2_heavy()
    model = VehicleModel(v)
    theta = true_parameters("full", v)
    rng = np.random.default_rng(1)
    for _ in range(10):
        R = rpy_to_rotation(rng.uniform(-1, 1, 3))
        nu, tau = rng.normal(size=6) * 0.5, rng.normal(size=6) * 5
        nu_dot = model.acceleration(R, nu, tau, np.zeros(3))
        assert np.allclose(regressor("full").matrix(R.T, nu, nu, nu_dot) @ theta, tau, atol=TOL)


def test_full_regressor_needs_a_diagonal_mass_matrix():
    """RexROV's full added-mass matrix cannot be written with six diagonal inertias."""
    with pytest.raises(robots.TaskqpError, match="diagonal"):
        true_parameters("full", robots.rexrov())


def isotropic_hull() -> robots.VehicleParameters:
    """BlueROV2-sized hull for which (3.22) is exact at rest: isotropic translational added mass
    and linear damping, no quadratic damping (the current force is then a constant inertial force
    -d nu_c), and no rotational damping (which a fast excitation would alias into GB)."""
    return replace(
        robots.bluerov2_heavy(),
        added_mass=np.diag([10.0, 10.0, 10.0, 0.2, 0.2, 0.2]),
        linear_damping=np.array([20.0, 20.0, 20.0, 0.0, 0.0, 0.0]),
        quadratic_damping=np.zeros(6),
        r_b=np.array([0.002, -0.001, -0.02]),
    )


def test_adaptive_estimates_converge_under_persistent_excitation(cache):
    """Roll/pitch excitation (+-0.8 rad) in a current: the (3.22) estimates reach GB and F = -d nu_c + [0, 0, F_z]."""
    hull = isotropic_hull()
    tuned = adaptive_law(hull, bandwidth=2.0, regressor="further_reduced")
    K_theta = (
        tuned.K_theta * np.r_[np.full(3, 1.0 / 0.3), np.ones(3)]
    )  # slower on GB: averages the excitation
    law = AdaptiveLaw("further_reduced", K_s=tuned.K_s, K_theta=K_theta, lambda_p=2.0, lambda_o=2.0)
    loop = ClosedLoop(hull, law)
    refs = attitude_excitation(200.0, 0.01, 0.8, periods=(30.0, 41.0))
    theta = loop.simulate(loop.initial_state(), refs, CURRENT, cache=cache, chunk=2000).law_state[-1]
    expected = true_parameters("further_reduced", hull, force_I=-hull.linear_damping[:3] * CURRENT)
    assert np.allclose(theta, expected, atol=0.02 * np.abs(expected).max())
    assert theta[2] == pytest.approx(expected[2], rel=0.02)  # GB_z: identifiable only through roll/pitch


def test_station_keeping_in_current_adaptive_vs_pd(cache):
    """In a 0.28 m/s current the adaptive law ends on the set point; the PD keeps its offset F / K_P."""
    v = robots.bluerov2_heavy()
    thrusters = robots.IdealThrusters(robots.bluerov2_heavy_layout(), 30.4)
    law = adaptive_law(v)
    refs = hold(60.0)
    final = {}
    for name, ctrl in (("adaptive", law), ("pd", equivalent_pd(law))):
        loop = ClosedLoop(v, ctrl, thrusters)
        final[name] = loop.simulate(loop.initial_state(), refs, CURRENT, cache=cache, chunk=2000).error[-1]
    assert np.linalg.norm(final["adaptive"]) < 1e-4
    drag = v.linear_damping[:2] * 0.2 + v.quadratic_damping[:2] * 0.04  # D(nu_r) nu_r at rest, heading 0
    expected_offset = drag / (law.K_s[:2] * law.lam[:2])  # ~0.105 m; the Munk moment turns it ~1 deg
    assert np.allclose(np.abs(final["pd"][:2]), expected_offset, rtol=0.1)


def test_equivalent_pid_also_removes_the_offset_at_constant_heading(cache):
    """The matched PID has integral action: at constant attitude it too ends on the set point."""
    v = robots.bluerov2_heavy()
    loop = ClosedLoop(v, equivalent_pid(adaptive_law(v)))
    e = loop.simulate(loop.initial_state(), hold(60.0), CURRENT, cache=cache, chunk=2000).error[-1]
    assert np.linalg.norm(e) < 1e-4


def test_velocity_only_variant_tracks_velocity(cache):
    """Eq. (3.47): s = nu_d - nu; a constant surge reference is tracked with s -> 0 (Girona 500, §3.4.1 gains)."""
    v = robots.girona500()
    rates = np.array([20, 20, 20, 40, 40, 20, 20, 20, 50.0])  # §3.4.1's K_theta read as adaptation rates
    law = AdaptiveLaw(
        "persistent", K_s=[333.33, 416, 555, 350, 175, 176], K_theta=1.0 / rates, velocity_only=True
    )
    loop = ClosedLoop(v, law)
    refs = hold(60.0)
    refs[:, 7] = 0.3
    traj = loop.simulate(loop.initial_state(), refs, np.zeros(3), cache=cache, chunk=2000)
    assert np.abs(traj.s[-1]).max() < 1e-3
    assert traj.twist[-1][0] == pytest.approx(0.3, abs=1e-3)


def test_pi_integral_is_clamped():
    """Anti-windup: the integral wrench never leaves +-integral_limit."""
    v = robots.bluerov2_heavy()
    pi = VelocityPI(K_P=np.full(6, 10.0), K_I=np.full(6, 100.0), integral_limit=2.0)
    loop = ClosedLoop(v, pi)
    refs = hold(5.0)
    refs[:, 7] = 1.0
    traj = loop.simulate(loop.initial_state(), refs, np.zeros(3), backend="numpy")
    assert np.abs(traj.law_state).max() <= 2.0 + 1e-12
    assert np.abs(traj.law_state[:, 0]).max() == pytest.approx(2.0)


def test_gains_are_validated():
    """Negative or wrongly sized gains raise TaskqpError naming the gain."""
    with pytest.raises(robots.TaskqpError, match="K_s"):
        AdaptiveLaw(K_s=-np.ones(6), K_theta=np.ones(9))
    with pytest.raises(robots.TaskqpError, match="K_theta"):
        AdaptiveLaw(K_s=np.ones(6), K_theta=np.ones(4))
    with pytest.raises(robots.TaskqpError, match="unknown regressor"):
        AdaptiveLaw("huge", K_s=np.ones(6), K_theta=np.ones(9))
    with pytest.raises(robots.TaskqpError, match="K_P"):
        PID(K_P=[-1] * 6, K_I=np.zeros(6), K_D=np.ones(6))


def test_simulate_rejects_bad_references():
    """A NaN in the references is refused before anything runs."""
    loop = ClosedLoop(robots.bluerov2_heavy(), equivalent_pd(adaptive_law(robots.bluerov2_heavy())))
    refs = hold(1.0)
    refs[3, 0] = np.nan
    with pytest.raises(robots.TaskqpError, match="references"):
        loop.simulate(loop.initial_state(), refs, CURRENT, backend="numpy")
