"""taskqp.simulate: a run continued from its final state with ``start_time``."""

import numpy as np
import pytest

from experiments.kinematic.solver_scenes import (
    build_hierarchy,
    make_robot,
    make_scene,
    start_state,
    tracking_reference,
)
from taskqp import TaskqpError, make_solver, simulate


def _tracking(scene, robot):
    hierarchy = build_hierarchy(scene, robot)
    hierarchy.task("ee_pose").set_target(tracking_reference(scene, robot, 1.0))
    return hierarchy


def test_a_run_continued_with_start_time_is_the_run_in_one_piece():
    """1 s, then 1 s more from its final state at start_time = 1 s, on a time-varying (tracking)
    reference: the same times, velocities and final state as 2 s in one run."""
    scene = make_scene(1, 0)  # the UVMS
    robot = make_robot(scene.robot, scene.arm)
    whole = simulate(make_solver("stpik-fast", _tracking(scene, robot)), start_state(scene, robot), 2.0)
    first = simulate(make_solver("stpik-fast", _tracking(scene, robot)), start_state(scene, robot), 1.0)
    second = simulate(
        make_solver("stpik-fast", _tracking(scene, robot)), first.final_state, 1.0, start_time=1.0
    )
    np.testing.assert_allclose(second.t, whole.t[100:], atol=1e-12)
    np.testing.assert_allclose(np.vstack((first.zeta, second.zeta)), whole.zeta, atol=1e-9)
    np.testing.assert_allclose(second.final_state.q, whole.final_state.q, atol=1e-9)
    np.testing.assert_allclose(second.final_state.position, whole.final_state.position, atol=1e-9)
    at_zero = simulate(make_solver("stpik-fast", _tracking(scene, robot)), first.final_state, 1.0)
    assert np.abs(at_zero.zeta - second.zeta).max() > 1e-3  # without start_time: the reference's start


def test_start_time_must_be_a_number():
    scene = make_scene(0, 0)
    robot = make_robot(scene.robot, scene.arm)
    with pytest.raises(TaskqpError, match="start_time"):
        simulate(
            make_solver("stpik-fast", build_hierarchy(scene, robot)),
            start_state(scene, robot),
            0.1,
            start_time=np.nan,
        )
