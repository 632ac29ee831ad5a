"""The up-front divergence check of the sampled loop agrees with the simulated loop itself."""

import re

import numpy as np
import pytest

import robots
from taskqp import TaskqpError
from taskqp.control import PID, ClosedLoop, VelocityPI
from taskqp.control.references import PoseSegment, pose_references

DT = 0.05
START_SPEED = 0.01  # |nu| at the start [m/s, rad/s]


def critical_scale(vehicle, law) -> float:
    """The stable scale the check reports for a law it refuses."""
    with pytest.raises(TaskqpError, match="make the sampled loop diverge") as info:
        ClosedLoop(vehicle, law, dt=DT)
    return float(re.search(r"below ([0-9.e+-]+) times", str(info.value)).group(1))


def final_speed(vehicle, law) -> float:
    """|nu| after 4 s of holding the start pose from a small initial twist (numpy path, no check)."""
    loop = ClosedLoop(vehicle, VelocityPI(K_P=1.0, K_I=0.0), dt=DT)
    loop.law = law  # bypass the check to see what the loop itself does
    x0 = loop.initial_state(nu=np.full(6, START_SPEED / np.sqrt(6.0)))
    refs = pose_references([PoseSegment(4.0)], DT)
    try:
        run = loop.simulate(x0, refs, np.zeros(3), backend="numpy")
    except TaskqpError:
        return np.inf
    return float(np.linalg.norm(run.twist[-1]))


@pytest.mark.parametrize(
    "make", [lambda k: VelocityPI(K_P=k, K_I=0.0), lambda k: PID(K_P=0.0, K_I=0.0, K_D=k)]
)
def test_refused_gains_diverge_and_gains_just_below_do_not(make):
    """Gains the check refuses (1.1 of its stable bound) make the simulated loop grow; 0.9 settles."""
    vehicle = robots.girona500()
    k = 20.0 * np.diag(vehicle.mass_matrix).max() / DT  # far too stiff for 20 Hz
    scale = critical_scale(vehicle, make(k))
    assert 0.0 < scale < 1.0
    assert final_speed(vehicle, make(1.1 * scale * k)) > 5.0 * START_SPEED
    assert final_speed(vehicle, make(0.9 * scale * k)) < 0.5 * START_SPEED


def test_usual_gains_pass():
    """The shipped tunings are not refused at 100 Hz, and their loops do hold a pose from a small twist."""
    from taskqp.control.tuning import adaptive_law

    for vehicle in (robots.bluerov2_heavy(), robots.girona500(), robots.rexrov()):
        loop = ClosedLoop(vehicle, adaptive_law(vehicle), dt=0.01)
        x0 = loop.initial_state(nu=np.full(6, START_SPEED / np.sqrt(6.0)))
        log = loop.simulate(x0, pose_references([PoseSegment(2.0)], 0.01), np.zeros(3), backend="numpy")
        speed = np.linalg.norm(log.twist[-1])
        assert np.isfinite(speed) and speed < START_SPEED, vehicle.name
