"""A solver registered by another package through the ``taskqp.solvers`` entry point runs in
taskqp.simulate and in ``taskqp run compare-solvers --solvers``.

The test writes a tiny package (a least-squares solver) and its ``*.dist-info/entry_points.txt``
into a temporary directory put on sys.path and on PYTHONPATH (for the CLI subprocess and its
worker processes), so importlib.metadata finds it as it would an installed distribution.
"""

import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import taskqp
import tasks
from taskqp import Hierarchy

TINY_MODULE = '''
"""All enabled equality tasks in one undamped least-squares level (no priorities, no limits)."""
import numpy as np

from taskqp.solvers.evaluation import Evaluator
from taskqp.solvers.report import SolverReport


class TinyLeastSquares:
    def __init__(self, hierarchy, dt):
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        self.dt = dt
        self._evaluator = Evaluator(hierarchy, set_based="activated")

    def solve(self, state, t=0.0):
        ev = self._evaluator.evaluate(state, t)
        A = np.vstack([lv.A for lv in ev.levels])
        r = np.concatenate([lv.r for lv in ev.levels])
        zeta = np.linalg.lstsq(A, r, rcond=None)[0]
        return SolverReport(zeta=zeta, solver="tiny", active=ev.active, task_errors=ev.task_errors)


def make(hierarchy, *, dt, **options):
    return TinyLeastSquares(hierarchy, dt)
'''


@pytest.fixture(scope="module")
def tiny_path(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("tiny_site")
    (root / "tiny_solver_pkg.py").write_text(TINY_MODULE)
    info = root / "tiny_solver_pkg-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: tiny-solver-pkg\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[taskqp.solvers]\ntiny = tiny_solver_pkg:make\n")
    return root


@pytest.fixture
def on_path(tiny_path, monkeypatch) -> Path:
    monkeypatch.syspath_prepend(str(tiny_path))
    importlib.invalidate_caches()
    return tiny_path


def test_tiny_solver_is_registered_and_runs_in_simulate(on_path, jaco2):
    """make_solver finds it; in closed loop its step is the least-squares solution and the
    end-effector error decays as (1 - K dt)^k (undamped CLIK on a reachable target, K = 1)."""
    assert "tiny" in taskqp.solver_names()
    q = np.array([0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    target = jaco2.frame_pose(jaco2.state(q=q + 0.05))[0]
    pose = tasks.EndEffectorPosition(jaco2, target)
    solver = taskqp.make_solver("tiny", Hierarchy([pose]), dt=0.01)
    state = jaco2.state(q=q)
    log = taskqp.simulate(solver, state, 1.0)
    expected, *_ = np.linalg.lstsq(pose.jacobian(state), pose.reference_rate(state, 0.0), rcond=None)
    np.testing.assert_allclose(log.zeta[0], expected, atol=1e-12)
    ratio = log.errors[pose.name][-1] / log.errors[pose.name][0]
    assert ratio == pytest.approx(0.99**99, rel=0.05)  # explicit Euler: (1 - K dt) per step


def test_tiny_solver_runs_in_compare_solvers(on_path, tmp_path):
    """``taskqp run compare-solvers --solvers tiny,stpik-fast`` in a subprocess with two worker
    processes: both solvers run on every scene (a worker not seeing the entry point would record
    the run as failed with "unknown solver"), and tiny's results are those of the same scene run
    in this process."""
    from experiments.kinematic.compare_solvers import SceneJob, run_scene

    tiny_path = on_path
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(tiny_path), env.get("PYTHONPATH")]))
    command = [sys.executable, "-c", "import sys; from taskqp.tools.cli import main; sys.exit(main())"]
    args = ["run", "compare-solvers", "--out", str(tmp_path), "--scenes", "2", "--duration", "0.5"]
    args += ["--workers", "2", "--solvers", "tiny,stpik-fast"]
    done = subprocess.run(command + args, env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads((tmp_path / "compare-solvers" / "summary.json").read_text())
    assert list(summary["solvers"]) == ["tiny", "stpik-fast"]
    for name in ("tiny", "stpik-fast"):
        assert summary["solvers"][name]["runs"] == 2 and summary["solvers"][name]["failed_runs"] == 0
    for index, scene in enumerate(summary["per_scene"]):
        here = run_scene(SceneJob(index, 0, 0.5, 0.01, ("tiny",)))["runs"]["tiny"]
        there = scene["runs"]["tiny"]
        assert there["final_position_error_m"] == pytest.approx(here["final_position_error_m"], rel=1e-9)
        assert there["depth_past_safety"] == pytest.approx(here["depth_past_safety"], rel=1e-9, abs=1e-12)


def test_unknown_name_in_solvers_option_lists_the_registered(tmp_path):
    from experiments.kinematic.compare_solvers import SOLVERS, parse_solvers

    assert parse_solvers("") == SOLVERS
    assert parse_solvers(" hqp-osqp, stpik-fast ") == ("hqp-osqp", "stpik-fast")
    with pytest.raises(taskqp.TaskqpError, match="registered: .*stpik-fast"):
        parse_solvers("stpik-fast,nope")
