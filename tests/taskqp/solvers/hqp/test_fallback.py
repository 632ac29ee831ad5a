"""HQP in long runs: a level failing on its backend falls back (cold, then another backend),
the loop's dt reaches the next-step constraints, and simulate keeps the steps before a failure."""

import numpy as np
import pytest

import taskqp
import tasks
from taskqp import HQP, Hierarchy, SolverError
from taskqp.simulation import SimulationError

NOMINAL_Q = [0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0]


def _hierarchy(robot):
    q = np.array(NOMINAL_Q)
    limit = tasks.JointLimit(robot, 3, q[3] - 1.0, q[3] + 0.02, activation_margin=0.05)
    p, _ = robot.frame_pose(robot.state(q=q))
    return Hierarchy([limit, tasks.EndEffectorPosition(robot, p + [0.0, 0.0, 0.1])])


def test_a_level_at_its_iteration_limit_falls_back_and_says_so(jaco2):
    """proxqp limited to 1 iteration fails the KKT check warm and cold; the level is re-solved
    on the fallback backend (clarabel), the report lists it, and zeta is the unlimited one (to
    what the KKT check accepts: a 1-iteration answer within RESIDUAL_TOLERANCE may stand at a
    level, ~1e-5 off here)."""
    state = jaco2.state(q=NOMINAL_Q)
    expected = HQP(_hierarchy(jaco2)).solve(state)
    assert expected.fallbacks == ()
    limited = HQP(_hierarchy(jaco2), backend_options={"max_iter": 1})
    report = limited.solve(state)
    assert report.fallbacks and all("fallback clarabel" in entry for entry in report.fallbacks)
    np.testing.assert_allclose(report.zeta, expected.zeta, atol=1e-4)


def test_without_fallback_the_iteration_limit_raises(jaco2):
    limited = HQP(_hierarchy(jaco2), backend_options={"max_iter": 1}, fallback=None)
    with pytest.raises(SolverError, match=r"level \d .*backend proxqp failed"):
        limited.solve(jaco2.state(q=NOMINAL_Q))


def test_fallback_and_backend_options_are_checked(jaco2):
    with pytest.raises(taskqp.TaskqpError, match="fallback must be"):
        HQP(_hierarchy(jaco2), fallback="daqp-hierarchical")
    with pytest.raises(taskqp.TaskqpError, match="proxqp backend options"):
        HQP(_hierarchy(jaco2), backend_options={"iterations": 3})


def test_simulate_gives_hqp_the_loop_dt(jaco2):
    """An HQP built for 10 ms run in a 50 ms loop constrains the next-step value over 50 ms."""
    solver = HQP(_hierarchy(jaco2), dt=0.01)
    taskqp.simulate(solver, jaco2.state(q=NOMINAL_Q), 0.1, dt=0.05)
    assert solver.dt == 0.05 and solver._evaluator.dt == 0.05


class _FailsAt:
    """A solver wrapper raising SolverError from the given call on."""

    def __init__(self, solver, calls: int):
        self.inner, self.calls, self.robot, self.hierarchy = solver, calls, solver.robot, solver.hierarchy

    def solve(self, state, t=0.0):
        self.calls -= 1
        if self.calls < 0:
            raise SolverError("level 1: backend gave up", level=1)
        return self.inner.solve(state, t)


def test_simulate_keeps_the_partial_log_when_the_solver_fails(jaco2):
    state = jaco2.state(q=NOMINAL_Q)
    with pytest.raises(SimulationError, match="t = 0.05 s .*backend gave up") as caught:
        taskqp.simulate(_FailsAt(taskqp.STPIK(_hierarchy(jaco2)), 5), state, 0.2, dt=0.01)
    log = caught.value.log
    assert log.t.size == 5 and log.q.shape == (5, 7) and not log.completed
    assert np.all(np.isfinite(log.values["ee_position"])) and caught.value.time == pytest.approx(0.05)
    assert isinstance(caught.value.__cause__, SolverError)
    returned = taskqp.simulate(
        _FailsAt(taskqp.STPIK(_hierarchy(jaco2)), 5), state, 0.2, dt=0.01, on_error="return"
    )
    np.testing.assert_array_equal(returned.q, log.q)
    assert "backend gave up" in returned.error
    np.testing.assert_array_equal(returned.final_state.q, log.final_state.q)
