"""Thrusters: TCM (Eq. 2.26-2.30), allocation with saturation, Yoerger model (3.23-3.25), K_eq (3.32)."""

import numpy as np
import pytest

import robots
from robots.actuation.thrusters import axial_speeds, effective_gains, equivalent_gain_matrix

TOL = 1e-9
#: the zero pattern of Eq. (3.46): True where K_eq must vanish for a planar 8-thruster layout
ZERO_PATTERN_3_46 = np.array(
    [
        [0, 0, 1, 1, 1, 0],
        [0, 0, 1, 1, 1, 0],
        [1, 1, 0, 0, 0, 1],
        [1, 1, 0, 0, 0, 1],
        [1, 1, 0, 0, 0, 1],
        [0, 0, 1, 1, 1, 0],
    ],
    dtype=bool,
)


def test_tcm_columns_match_hand_derivation():
    """Columns of T1 (horizontal) and T5 (vertical) of the BlueROV2 Heavy, worked out by hand as [d; r x d]."""
    B = robots.bluerov2_heavy_layout().tcm
    s = 1.0 / np.sqrt(2.0)
    # T1 at r = (0.156, 0.111, 0.085) pushing along d = (1, -1, 0)/sqrt2:
    # r x d = (0 - 0.085 (-s), 0.085 s - 0, 0.156 (-s) - 0.111 s)
    t1 = [s, -s, 0.0, 0.085 * s, 0.085 * s, -(0.156 + 0.111) * s]
    # T5 at r = (0.120, 0.218, 0) pushing along d = (0, 0, -1): r x d = (-0.218, 0.120, 0)
    t5 = [0.0, 0.0, -1.0, -0.218, 0.120, 0.0]
    assert np.allclose(B[:, 0], t1, atol=TOL)
    assert np.allclose(B[:, 4], t5, atol=TOL)


def test_planar_tcm_has_the_structure_of_eq_2_28():
    """With the horizontal thrusters in the xy plane, their columns are [c, s, 0, 0, 0, r_x s - r_y c] (2.28-2.30)."""
    layout = robots.bluerov2_heavy_layout(horizontal_height=0.0)
    for i in range(4):
        rx, ry, _ = layout.positions[i]
        c, s, _ = layout.directions[i]
        assert np.allclose(layout.tcm[:, i], [c, s, 0, 0, 0, rx * s - ry * c], atol=TOL)
    assert np.allclose(layout.tcm[[0, 1, 5], 4:], 0.0)


@pytest.mark.parametrize("weights", [None, [1, 2, 1, 2, 3, 1, 1, 4]])
def test_allocation_then_tcm_returns_the_wrench_when_unsaturated(weights):
    """B (B_W^+ tau) = tau for random moderate wrenches, weighted or not, with nothing saturated."""
    layout = robots.bluerov2_heavy_layout()
    allocator = robots.Allocator(layout.tcm, limits=30.0, weights=weights)
    rng = np.random.default_rng(0)
    for _ in range(20):
        tau = rng.uniform(-1, 1, 6) * [10, 10, 10, 1, 1, 1]
        result = allocator.allocate(tau)
        assert not result.any_saturated
        assert np.allclose(result.wrench, tau, atol=TOL)
        assert np.allclose(layout.tcm @ result.thrust, tau, atol=TOL)


def test_allocation_reports_saturation():
    """A surge demand beyond four horizontal thrusters' capacity clips them and says which."""
    layout = robots.bluerov2_heavy_layout()
    result = robots.Allocator(layout.tcm, limits=30.0).allocate([150.0, 0, 0, 0, 0, 0])
    assert result.saturated[:4].all() and not result.saturated[4:].any()
    assert np.abs(result.thrust).max() == pytest.approx(30.0)
    assert result.wrench[0] == pytest.approx(4 * 30.0 / np.sqrt(2.0))


def test_yoerger_settles_at_k_inf_times_voltage():
    """Eq. (3.23)-(3.24): under a constant voltage the thrust settles at K_inf v (no degradation at rest)."""
    thruster = robots.t200()
    n, v, dt = 0.0, 8.0, 1e-3
    for _ in range(3000):
        n = n + dt * thruster.shaft_acceleration(n, v)
    assert thruster.thrust(n, 0.0) == pytest.approx(thruster.steady_state_gain * v, rel=1e-6)
    assert thruster.max_thrust == pytest.approx(30.4)


def test_current_degradation_follows_eq_3_25():
    """Inflow along the thrust axis scales the thrust by k1 exp(k2 u_a): less when moving with it, more against."""
    thruster = robots.t200(k1=0.9, k2=-0.5)
    n = np.array([300.0, 300.0])
    base = thruster.c_t * 300.0**2
    assert np.allclose(thruster.thrust(n, np.array([0.2, -0.2])), base * 0.9 * np.exp([-0.1, 0.1]))
    layout = robots.bluerov2_heavy_layout()
    nu_r = np.array([-0.2, -0.2, 0, 0, 0, 0])
    speeds = axial_speeds(layout, nu_r)
    assert np.allclose(speeds[:4], [0.0, -0.4 / np.sqrt(2), 0.4 / np.sqrt(2), 0.0]) and np.allclose(
        speeds[4:], 0.0
    )


def test_k_eq_is_identity_when_gains_are_known():
    """K_eq = B K K_inf_hat^-1 B^+ = I when every K_i equals K_inf_hat (Eq. 3.32, the designer's assumption)."""
    layout = robots.bluerov2_heavy_layout()
    pinv = robots.Allocator(layout.tcm, 30.0).pseudo_inverse
    assert np.allclose(equivalent_gain_matrix(layout.tcm, np.full(8, 1.9), 1.9, pinv), np.eye(6), atol=TOL)


def test_k_eq_zero_pattern_of_eq_3_46_holds_for_the_planar_layout_only():
    """Random thruster gains: the planar layout keeps the zeros of (3.46); the real BlueROV2 geometry does not."""
    rng = np.random.default_rng(5)
    gains = rng.uniform(0.5, 1.5, 8)
    for height, pattern_holds in ((0.0, True), (0.085, False)):
        layout = robots.bluerov2_heavy_layout(horizontal_height=height)
        pinv = robots.Allocator(layout.tcm, 30.0).pseudo_inverse
        K_eq = equivalent_gain_matrix(layout.tcm, gains, 1.0, pinv)
        assert (np.abs(K_eq[ZERO_PATTERN_3_46]).max() < TOL) == pattern_holds


def test_effective_gain_is_thrust_over_voltage():
    """K_i = T_i / v_i, and the quasi-static gain where v_i = 0 (Eq. 3.27)."""
    thruster = robots.t200()
    n = np.array([200.0, 0.0])
    v = np.array([5.0, 0.0])
    gains = effective_gains(thruster, n, v, np.zeros(2))
    assert gains[0] == pytest.approx(thruster.c_t * 200.0**2 / 5.0)
    assert gains[1] == pytest.approx(thruster.steady_state_gain)


def test_layout_validation():
    """A layout that cannot actuate 6 DOF is rejected, naming the rank."""
    with pytest.raises(robots.TaskqpError, match="rank"):
        robots.ThrusterLayout(np.zeros((4, 3)), np.tile([1.0, 0, 0], (4, 1)))
