"""``taskqp bench stpik``: median STPIK step times.

(a) fixed-base Jaco2, 7 joint limits + end-effector pose; (b) 13-DOF UVMS, 7 joint limits +
end-effector pose + vehicle attitude (both on states along a motion, limits inactive as in
normal operation); (c) the UVMS with j = 0..10 *active* set-based tasks (joint limits and
obstacle distances, each on its own level above the end-effector pose; alternately past
their safety threshold and inside their activation zone), exhaustive tree vs fast search.
Targets: (b) <= 15 us median, (c) fast <= 150 us at j = 10. Absolute times are measured with
the solver alone; the ratios (speedup, STPIK over HQP, compiled over Python) from interleaved
runs. Every STPIK row is timed compiled (the level kernel taskqp.solvers.stpik.kernels, the
compiled task evaluation taskqp.solvers.stpik.compiled_evaluation where it covers the
hierarchy: ``compiled_evaluation``, and the search + saturation
taskqp.solvers.stpik.tree_kernel, the default) and beside it with the pure Python reference
path (``python_*`` columns; ``compiled_over_python`` and ``exhaustive_compiled_over_python``
from interleaved runs). (a) and (b)
also time HQP on proxsuite in the same run and print STPIK's median as a ratio to it
(``taskqp bench hqp`` compares every backend).
"""

from __future__ import annotations

import numpy as np

import robots
import tasks
from experiments.kinematic.kinematics_demo import default_uvms
from taskqp import HQP, STPIK, Hierarchy
from taskqp.solvers.stpik import kernels
from taskqp.tools.registry import Benchmark
from taskqp.tools.timing import summarize, time_calls

#: The issue's targets [us]: (b) median, (c) fast search at j = 10.
TARGET_B_US, TARGET_C10_US = 15.0, 150.0
#: The exhaustive tree at j active tasks costs ~2^j leaves: fewer repeats there.
EXHAUSTIVE_REPEAT_CAP = {7: 40, 8: 20, 9: 10, 10: 5}
START_Q = np.array([0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])


def _states(robot: robots.UVMS, count: int, seed: int = 0) -> list:
    """States along a smooth random motion from START_Q (fresh objects: no kinematics cache hits)."""
    rng = np.random.default_rng(seed)
    state = robot.state(q=START_Q)
    states = []
    for _ in range(count):
        state = robot.integrate(state, rng.normal(size=robot.nv) * 0.05, 0.1)
        states.append(state)
    return states


def _wide_limits(robot: robots.UVMS) -> list[tasks.JointLimit]:
    return [tasks.JointLimit(robot, j, START_Q[j] - 2.0, START_Q[j] + 2.0) for j in range(robot.n_joints)]


def problem_a() -> tuple[Hierarchy, list]:
    robot = robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical())
    p, R = robot.frame_pose(robot.state(q=START_Q))
    return Hierarchy([_wide_limits(robot), tasks.EndEffectorPose(robot, (p + [0.05, 0.0, 0.0], R))]), _states(
        robot, 64
    )


def problem_b() -> tuple[Hierarchy, list]:
    robot = default_uvms()
    p, R = robot.frame_pose(robot.state(q=START_Q))
    hierarchy = Hierarchy(
        [
            _wide_limits(robot),
            tasks.EndEffectorPose(robot, (p + [0.05, 0.0, 0.0], R)),
            tasks.VehicleAttitude(robot),
        ]
    )
    return hierarchy, _states(robot, 64)


def problem_c(j: int):
    """j active set-based tasks on the UVMS at one state (see the module docstring)."""
    robot = default_uvms()
    state = robot.state(q=START_Q + 0.1)
    p, R = robot.frame_pose(state)
    levels: list = []
    for k in range(min(j, robot.n_joints)):
        q = float(state.q[k])
        beyond = 0.01 if k % 2 == 0 else -0.02  # past safety / inside the activation zone
        levels.append(tasks.JointLimit(robot, k, q - 3.0, q - beyond, activation_margin=0.05))
    frames = ["ee", "joint6", "joint4"]
    for k in range(j - len(levels)):
        frame = frames[k]
        point = robot.frame_pose(state, frame)[0]
        clearance = 0.09 if k % 2 == 0 else 0.12
        obstacle = tasks.Obstacle(
            point + np.array([0.0, 0.0, clearance + 0.05]), 0.05, name=f"obstacle_{frame}"
        )
        levels.append(tasks.ObstacleDistance(robot, obstacle, frame, minimum=0.1, activation_margin=0.05))
    levels.append(tasks.EndEffectorPose(robot, (p + [0.05, 0.05, 0.0], R)))
    return Hierarchy(levels), state


def run(repeat: int) -> list[dict]:
    rows = []
    for label, (hierarchy, states) in (
        ("(a) Jaco2 7 limits + EE pose", problem_a()),
        ("(b) UVMS 7 limits + EE pose + attitude", problem_b()),
    ):
        stpik, hqp = STPIK(hierarchy), HQP(hierarchy, backend="proxqp")
        with kernels.use_compiled(False):
            python = STPIK(hierarchy)

        def cycling(solver, sequence=states):
            counter = iter(range(10**9))
            return lambda: solver.solve(sequence[next(counter) % len(sequence)])

        # each solver its own (equal) state objects: the robot caches the kinematics of the
        # last state, and a solver called right after another on the same object would skip it
        python_states, hqp_states = (
            _states(hierarchy.robot, len(states)),
            _states(hierarchy.robot, len(states)),
        )
        alone = time_calls({"stpik": cycling(stpik)}, repeat=repeat)["stpik"]
        # the ratios from interleaved runs: both see the same machine noise (and each other's cache traffic)
        paired = time_calls(
            {
                "stpik": cycling(stpik),
                "python": cycling(python, python_states),
                "hqp": cycling(hqp, hqp_states),
            },
            repeat=repeat,
        )
        row = {"case": label, "j_active": 0, **{f"stpik_{k}": v for k, v in summarize(alone).items()}}
        python_alone = time_calls({"python": cycling(python, python_states)}, repeat=repeat)["python"]
        row["python_median_us"] = summarize(python_alone)["median_us"]
        row["compiled_over_python"] = (
            summarize(paired["stpik"])["median_us"] / summarize(paired["python"])["median_us"]
        )
        row["hqp_proxqp_median_us"] = summarize(paired["hqp"])["median_us"]
        row["stpik_over_hqp"] = summarize(paired["stpik"])["median_us"] / row["hqp_proxqp_median_us"]
        row["compiled_evaluation"] = stpik._compiled is not None and stpik._compiled.covers
        row["target"] = f"<= {TARGET_B_US:g} us" if label.startswith("(b)") else ""
        rows.append(row)
    for j in range(0, 11):
        hierarchy, state = problem_c(j)
        fast, exhaustive = STPIK(hierarchy, search="fast"), STPIK(hierarchy, search="exhaustive")
        with kernels.use_compiled(False):
            python = STPIK(hierarchy, search="fast")
            python_exhaustive = STPIK(hierarchy, search="exhaustive")
        reps = max(min(repeat, EXHAUSTIVE_REPEAT_CAP.get(j, repeat)), 3)
        alone = time_calls({"fast": lambda: fast.solve(state)}, repeat=repeat)["fast"]
        versus = time_calls(
            {"fast": lambda: fast.solve(state), "python": lambda: python.solve(state)}, repeat=repeat
        )
        paired = time_calls(
            {"fast": lambda: fast.solve(state), "exhaustive": lambda: exhaustive.solve(state)}, repeat=reps
        )
        exhaustive_versus = time_calls(
            {"exhaustive": lambda: exhaustive.solve(state), "python": lambda: python_exhaustive.solve(state)},
            repeat=reps,
        )
        f, e = fast.solve(state), exhaustive.solve(state)
        rows.append(
            {
                "case": "(c) UVMS active set-based",
                "j_active": len(f.active),
                "fast_median_us": summarize(alone)["median_us"],
                "python_fast_median_us": summarize(versus["python"])["median_us"],
                "compiled_over_python": summarize(versus["fast"])["median_us"]
                / summarize(versus["python"])["median_us"],
                "exhaustive_median_us": summarize(paired["exhaustive"])["median_us"],
                "python_exhaustive_median_us": summarize(exhaustive_versus["python"])["median_us"],
                "exhaustive_compiled_over_python": summarize(exhaustive_versus["exhaustive"])["median_us"]
                / summarize(exhaustive_versus["python"])["median_us"],
                "speedup": summarize(paired["exhaustive"])["median_us"]
                / summarize(paired["fast"])["median_us"],
                "leaves_fast": f.branches_evaluated,
                "leaves_exhaustive": e.branches_evaluated,
                "same_branch": f.branch == e.branch,
                "target": f"fast <= {TARGET_C10_US:g} us" if j == 10 else "",
            }
        )
    return rows


BENCHMARK = Benchmark(
    name="stpik",
    description="STPIK step time: (a) Jaco2, (b) 13-DOF UVMS, (c) j active set-based tasks, fast vs exhaustive",
    run=run,
)
