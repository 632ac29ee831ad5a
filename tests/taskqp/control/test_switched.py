"""The switchable ROBUST dynamic layer: its laws against taskqp.control.laws (independent code),
the K_theta -> integral-rate mapping (equal to K_I for matched gains, analytic step response),
CasADi vs numpy, bumpless switching, and the sensors' rates and seeding."""

import casadi as ca
import numpy as np
import pytest

import robots
from robots.rotations import rpy_to_quaternion
from robots.vehicle.model import rotation
from robots.vehicle.sensors import NavigationSensors
from taskqp.control import AdaptiveLaw, VelocityPI
from taskqp.control.switched import LayerGains, SwitchedLayer, bumpless, law_outputs, law_outputs_np
from taskqp.control.tuning import axis_integral_rates, matched_adaptation_rates

K_P = np.array([333.33, 416, 555, 350, 175, 176])
K_I = np.array([83, 208, 554, 0, 0, 152.0])
DT = 0.01


def matched():
    return LayerGains(K_s=K_P, rates=matched_adaptation_rates(K_I), K_P=K_P, K_I=K_I)


def random_case(rng):
    q = rpy_to_quaternion(rng.uniform(-0.4, 0.4, 3))
    nu = rng.normal(size=6) * 0.2
    ref = np.concatenate((rng.normal(size=3), q, rng.normal(size=6) * 0.3))
    return q, nu, ref


def test_matched_rates_give_K_I_on_every_axis():
    assert np.allclose(axis_integral_rates(matched_adaptation_rates(K_I)), K_I)
    assert np.allclose(
        axis_integral_rates(matched_adaptation_rates([1, 2, 3, 4, 5, 6.0], 0.3)), [1, 2, 3, 4, 5, 6]
    )
    # the printed K_theta used as rates (the shipped comparison): 2-28x slower than K_I
    printed = axis_integral_rates([20, 20, 20, 40, 40, 20, 20, 20, 50.0])
    assert np.allclose(printed, [40, 40, 20, 40, 40, 50])


@pytest.mark.parametrize("axis", [0, 1, 2, 5])
def test_single_axis_step_response_equals_the_PI(axis):
    """A constant error s on one axis at R = I: both laws give tau = K_P s + K_I s t exactly
    (the integral action's analytic step response), sample by sample."""
    g = matched()
    R = np.eye(3)
    s = np.zeros(6)
    s[axis] = 0.2
    ref = np.concatenate((np.zeros(3), [1.0, 0, 0, 0], s))  # nu_d = s, nu = 0
    theta, w = np.zeros(9), np.zeros(6)
    for k in range(200):
        tau_a, theta, _, _ = law_outputs_np(R, np.zeros(6), ref, theta, w, g.vector("adaptive"), DT)
        tau_p, _, w, _ = law_outputs_np(R, np.zeros(6), ref, np.zeros(9), w, g.vector("pi"), DT)
        analytic = K_P[axis] * 0.2 + K_I[axis] * 0.2 * k * DT
        assert tau_a[axis] == pytest.approx(analytic, rel=1e-12, abs=1e-9)
        assert tau_p[axis] == pytest.approx(analytic, rel=1e-12, abs=1e-9)
        assert np.allclose(np.delete(tau_a, axis), 0.0) and np.allclose(np.delete(tau_p, axis), 0.0)


def test_closed_loop_on_one_axis_matches_the_analytic_second_order_response():
    """m v_dot = tau on surge with v_d = 1: e = 1 - v obeys m e'' + K_P e' + K_I e = 0, e(0) = 1,
    e'(0) = -K_P / m (both laws, R = I); the discrete runs equal each other and the continuous
    solution to 1e-2."""
    g, m = matched(), 300.0
    kp, ki = K_P[0], K_I[0]
    ref = np.concatenate((np.zeros(3), [1.0, 0, 0, 0], [1.0, 0, 0], np.zeros(3)))
    runs, dt, steps = {}, 0.005, 4000
    for law in ("adaptive", "pi"):
        v, theta, w, vs = 0.0, np.zeros(9), np.zeros(6), []
        for _ in range(steps):
            nu = np.array([v, 0, 0, 0, 0, 0])
            tau, theta, w, _ = law_outputs_np(np.eye(3), nu, ref, theta, w, g.vector(law), dt)
            v += dt * tau[0] / m
            vs.append(v)
        runs[law] = np.array(vs)
    assert np.allclose(runs["adaptive"], runs["pi"], atol=1e-12)
    t = dt * np.arange(1, steps + 1)
    a, b = kp / (2 * m), np.sqrt((kp / (2 * m)) ** 2 - ki / m + 0j)
    r1, r2 = -a + b, -a - b
    A, B = np.linalg.solve(np.array([[1, 1], [r1, r2]]), np.array([1.0, -kp / m]))
    analytic = np.real(1 - A * np.exp(r1 * t) - B * np.exp(r2 * t))
    assert np.abs(runs["pi"] - analytic).max() < 1e-2


def test_laws_equal_the_reference_implementations():
    """law_outputs_np vs AdaptiveLaw(velocity_only=True) and VelocityPI of taskqp.control.laws."""
    rng = np.random.default_rng(3)
    g = LayerGains(K_s=K_P, rates=rng.uniform(1, 50, 9), K_P=K_P, K_I=K_I)
    adaptive = AdaptiveLaw("persistent", K_s=K_P, K_theta=1.0 / g.rates, velocity_only=True)
    pi = VelocityPI(K_P=K_P, K_I=K_I)
    for _ in range(5):
        q, nu, ref = random_case(rng)
        theta, w = rng.normal(size=9), rng.normal(size=6)
        R = rotation(q)
        tau, theta_next, _, s = law_outputs_np(R, nu, ref, theta, w, g.vector("adaptive"), DT)
        expected = adaptive.step(np.zeros(3), q, nu, ref, theta, DT)
        assert np.allclose(tau, expected.tau) and np.allclose(theta_next, expected.state)
        assert np.allclose(s, expected.s)
        tau, _, w_next, _ = law_outputs_np(R, nu, ref, theta, w, g.vector("pi"), DT)
        expected = pi.step(np.zeros(3), q, nu, ref, w, DT)
        assert np.allclose(tau, expected.tau) and np.allclose(w_next, expected.state)


def test_symbolic_law_equals_numpy():
    rng = np.random.default_rng(4)
    R, nu, ref, th, w, p = (
        ca.SX.sym(n, *shape)
        for n, shape in (
            ("R", (3, 3)),
            ("nu", (6, 1)),
            ("ref", (13, 1)),
            ("th", (9, 1)),
            ("w", (6, 1)),
            ("p", (34, 1)),
        )
    )
    f = ca.Function("f", [R, nu, ref, th, w, p], list(law_outputs(R, nu, ref, th, w, p, DT)))
    for law in ("adaptive", "pi"):
        q, nu_v, ref_v = random_case(rng)
        args = (rotation(q), nu_v, ref_v, rng.normal(size=9), rng.normal(size=6), matched().vector(law))
        for got, expected in zip(f(*args), law_outputs_np(*args, DT)):
            assert np.allclose(np.asarray(got).ravel(), expected)


def test_bumpless_switch_keeps_tau_continuous():
    layer = SwitchedLayer(robots.robust_auv(), robots.robust_actuators(), DT)
    x = layer.initial_state([0, 0, 10], [0.1, -0.05, 0.7])
    n = layer.n_plant
    x[n + 9 : n + 15] = [5.0, -3.0, 20.0, 1.0, -2.0, 4.0]  # the PI's integral wrench
    m = layer.measurement(x)

    def tau(z, law):
        theta, w = z[n : n + 9], z[n + 9 : n + 15]
        ref = np.r_[m[:7], np.zeros(6)]
        return law_outputs_np(rotation(m[3:7]), m[7:13], ref, theta, w, matched().vector(law), DT)[0]

    assert np.allclose(tau(bumpless("adaptive", x, n), "adaptive"), tau(x, "pi"), atol=1e-9)
    y = bumpless("adaptive", x, n)
    assert np.allclose(tau(bumpless("pi", y, n), "pi"), tau(y, "adaptive"), atol=1e-9)


def test_sensors_rates_and_seed():
    sensors = NavigationSensors()
    noise, flags = sensors.sample(1000, DT, seed=7)
    assert flags[:, 0].sum() == 10  # USBL 1 Hz over 10 s
    assert flags[:, 7].sum() == 50  # DVL 5 Hz
    assert flags[:, 10].sum() == 1000  # gyro every sample
    assert np.std(noise[:, 7]) == pytest.approx(0.01, rel=0.1)
    again, _ = sensors.sample(1000, DT, seed=7)
    assert np.array_equal(noise, again)
    assert not np.array_equal(noise, sensors.sample(1000, DT, seed=8)[0])
