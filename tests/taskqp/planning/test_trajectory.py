"""The time law: trapezoidal profile at the cruise speed, sampled at Ts."""

import numpy as np
import pytest

from taskqp.planning import TrapezoidalProfile, time_parametrise


@pytest.mark.parametrize("length, v0", [(1.0, 0.0), (0.04, 0.0), (0.5, 0.1), (0.003, 0.1)])
def test_profile_reaches_the_length_at_rest_without_exceeding_the_cruise_speed(length, v0):
    """s goes from 0 to the length, s_dot starts at v0, never exceeds the cruise speed, ends at 0."""
    profile = TrapezoidalProfile(length, initial_speed=v0)
    t = np.linspace(0.0, profile.duration, 2001)
    s, sdot = profile.sample(t)
    assert s[0] == 0.0 and s[-1] == pytest.approx(length) and sdot[0] == pytest.approx(v0)
    assert sdot.max() <= 0.1 + 1e-12 and sdot[-1] == pytest.approx(0.0)
    assert np.all(np.diff(s) >= -1e-12)


def test_a_long_path_cruises_at_the_cruise_speed():
    """A 1 m path at 0.1 m/s and 0.1 m/s^2 lasts 11 s (1 s up, 9 s cruise, 1 s down)."""
    assert TrapezoidalProfile(1.0).duration == pytest.approx(11.0)


def test_trajectory_is_sampled_at_ts_and_follows_the_path():
    """r(t) is sampled every 10 ms, starts and ends on the path's ends, and its velocity
    integrates to its positions."""
    path = np.array([[0.0, 0, 0], [0.3, 0, 0], [0.3, 0.4, 0]])
    r = time_parametrise(path, t0=2.0)
    assert r.dt == 0.01 and r.t0 == 2.0
    assert np.allclose(r(2.0)[0], path[0]) and np.allclose(r(r.end_time + 1)[0], path[-1])
    steps = np.linalg.norm(np.diff(r.positions, axis=0), axis=1)
    assert steps.max() <= 0.1 * 0.01 + 1e-9
    integrated = np.cumsum(0.5 * (r.velocities[1:] + r.velocities[:-1]) * r.dt, axis=0)
    assert np.allclose(r.positions[1:] - r.positions[0], integrated, atol=2e-3)
    assert np.allclose(r(1.0)[1], 0.0) and np.allclose(r(r.end_time + 1)[1], 0.0)
