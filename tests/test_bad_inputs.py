"""Bad input, table-driven, over the public API and the CLI (issue 18's classes).

Every case must raise ``TaskqpError`` (never a raw TypeError/ValueError/IndexError from numpy or
the standard library, never a silent pass) with a message naming the argument and what is valid;
every CLI case must exit 2 with one line on stderr before any computing. ``BAD_INPUT_CASES``
counts them.
"""

from __future__ import annotations

import numpy as np
import pytest

import robots
import tasks
from robots.validation import as_count, as_flag, as_matrix, as_scalar, as_unit_quaternion, as_vector
from taskqp import Hierarchy, TaskqpError, load_hierarchy, trajectories
from taskqp.control import PID, AdaptiveLaw, ClosedLoop, VelocityPI, compile_function
from taskqp.control.references import PoseSegment, pose_references
from taskqp.control.tuning import adaptive_law
from taskqp.tools import cli
from taskqp.tools.campaign import run_campaign
from taskqp.tools.registry import Option

ROBOT = robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical())
VEHICLE = robots.bluerov2_heavy()
LAYOUT = robots.bluerov2_heavy_layout()


def ee(name: str = "ee") -> tasks.EndEffectorPosition:
    return tasks.EndEffectorPosition(ROBOT, [0.3, 0.0, 0.5], name=name)


def vehicle(**changes) -> robots.VehicleParameters:
    """A small valid vehicle with some fields changed."""
    fields = {
        "name": "v",
        "source": "test",
        "mass": 10.0,
        "inertia": np.ones(3),
        "r_g": np.zeros(3),
        "r_b": np.zeros(3),
        "volume": 0.01,
        "added_mass": np.zeros((6, 6)),
        "linear_damping": np.ones(6),
        "quadratic_damping": np.zeros(6),
    }
    return robots.VehicleParameters(**{**fields, **changes})


def two_levels() -> Hierarchy:
    return Hierarchy([ee("a"), ee("b")])


def plant_step(**changes):
    plant = robots.Plant(VEHICLE, robots.DirectWrench())
    args = {"x": plant.initial_state(), "u": np.zeros(6), "current_I": np.zeros(3), "dt": 0.01, **changes}
    return plant.step(args["x"], args["u"], args["current_I"], args["dt"])


def simulate_loop(**changes):
    loop = ClosedLoop(robots.girona500(), VelocityPI(K_P=100.0, K_I=0.0))
    args = {
        "x0": loop.initial_state(),
        "references": pose_references([PoseSegment(0.05)], 0.01),
        "currents": np.zeros(3),
        "backend": "numpy",
        **changes,
    }
    return loop.simulate(args.pop("x0"), args.pop("references"), args.pop("currents"), **args)


def toml(tmp_path, text: str | bytes):
    path = tmp_path / "h.toml"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return load_hierarchy(path, ROBOT)


def square(x):
    return x * x


# (id, call, message regex); ``call`` may take tmp_path
API_CASES = [
    # robots.validation helpers
    ("as_vector-string", lambda: as_vector("1,2,3", 3, "gains"), r"gains must be a vector of numbers"),
    ("as_vector-strings", lambda: as_vector(["1", "2"], 2, "gains"), r"gains must be a vector of numbers"),
    ("as_vector-length", lambda: as_vector([1, 2], 3, "gains"), r"gains must have length 3, got length 2"),
    ("as_vector-2d", lambda: as_vector(np.eye(2), None, "gains"), r"gains must be a 1-D vector"),
    ("as_vector-nan", lambda: as_vector([1, np.nan], 2, "gains"), r"gains must be finite"),
    (
        "as_vector-ragged",
        lambda: as_vector([[1], [2, 3]], None, "gains"),
        r"gains must be a vector of numbers",
    ),
    ("as_vector-bools", lambda: as_vector([True, False], 2, "mask"), r"mask must be a vector of numbers"),
    ("as_matrix-shape", lambda: as_matrix(np.eye(2), (3, 3), "M"), r"M must have shape \(3, 3\)"),
    ("as_matrix-strings", lambda: as_matrix([["a"]], (1, 1), "M"), r"M must be a matrix of numbers"),
    ("as_scalar-string", lambda: as_scalar("1.0", "gain"), r"gain must be a number, got str"),
    ("as_scalar-bool", lambda: as_scalar(True, "gain"), r"gain must be a number, got bool"),
    ("as_scalar-list", lambda: as_scalar([1.0], "gain"), r"gain must be a number"),
    ("as_scalar-negative", lambda: as_scalar(-1.0, "gain", positive=True), r"gain must be > 0"),
    ("as_scalar-inf", lambda: as_scalar(np.inf, "gain"), r"gain must be finite"),
    ("as_count-fraction", lambda: as_count(2.5, "steps"), r"steps must be an integer >= 0"),
    ("as_count-negative", lambda: as_count(-1, "steps"), r"steps must be an integer >= 0"),
    ("as_flag-string", lambda: as_flag("no", "enabled"), r"enabled must be true or false, got str 'no'"),
    ("as_flag-int", lambda: as_flag(0, "enabled"), r"enabled must be true or false"),
    ("quaternion-norm", lambda: as_unit_quaternion([1, 1, 0, 0]), r"must be a unit quaternion"),
    ("quaternion-length", lambda: as_unit_quaternion([1, 0, 0]), r"must have length 4"),
    # robots.vehicle
    (
        "vehicle-preset-unknown",
        lambda: robots.vehicle_preset("nautilus"),
        r"unknown vehicle 'nautilus'; available",
    ),
    ("vehicle-preset-type", lambda: robots.vehicle_preset(["rexrov"]), r"unknown vehicle"),
    (
        "plant-vehicle-type",
        lambda: robots.Plant("rexrov", robots.DirectWrench()),
        r"Plant needs a VehicleParameters",
    ),
    ("plant-actuators-type", lambda: robots.Plant(VEHICLE, "thrusters"), r"actuators must be DirectWrench"),
    ("plant-negative-dt", lambda: plant_step(dt=-0.01), r"dt must be > 0"),
    ("plant-zero-dt", lambda: plant_step(dt=0.0), r"dt must be > 0"),
    ("plant-u-length", lambda: plant_step(u=np.zeros(5)), r"u \(actuator input\) must have length 6"),
    ("plant-current-length", lambda: plant_step(current_I=np.zeros(2)), r"current_I must have length 3"),
    ("plant-x-length", lambda: plant_step(x=np.zeros(12)), r"x must have length 13"),
    (
        "plant-initial-nu",
        lambda: robots.Plant(VEHICLE, robots.DirectWrench()).initial_state(nu=[0, 0]),
        r"nu must have length 6",
    ),
    (
        "plant-initial-quaternion",
        lambda: robots.Plant(VEHICLE, robots.DirectWrench()).initial_state(quaternion=[2, 0, 0, 0]),
        r"unit quaternion",
    ),
    ("current-mean-length", lambda: robots.OceanCurrent(mean=[0.1, 0.2]), r"current mean must have length 3"),
    ("current-negative-sigma", lambda: robots.OceanCurrent(sigma=-1.0), r"current sigma must be >= 0"),
    ("current-zero-mu", lambda: robots.OceanCurrent(mu=0.0), r"current mu must be > 0"),
    ("current-seed", lambda: robots.OceanCurrent(seed=1.5), r"current seed must be an integer"),
    ("current-steps", lambda: robots.OceanCurrent().sample(-3, 0.1), r"steps must be an integer >= 0"),
    ("current-dt", lambda: robots.OceanCurrent().sample(3, -0.1), r"dt must be > 0"),
    (
        "vehicle-negative-damping",
        lambda: vehicle(linear_damping=-np.ones(6)),
        r"v.linear_damping must be >= 0",
    ),
    ("vehicle-mass-string", lambda: vehicle(mass="10"), r"v.mass must be a number"),
    (
        "vehicle-added-mass-shape",
        lambda: vehicle(added_mass=np.zeros((5, 5))),
        r"added_mass must have shape \(6, 6\)",
    ),
    ("vehicle-inertia-nan", lambda: vehicle(inertia=[1.0, np.nan, 1.0]), r"v.inertia must be finite"),
    # robots.actuation
    (
        "layout-directions-count",
        lambda: robots.ThrusterLayout(np.zeros((8, 3)), np.zeros((7, 3))),
        r"thruster directions must have shape \(8, 3\)",
    ),
    (
        "layout-zero-direction",
        lambda: robots.ThrusterLayout(np.zeros((8, 3)), np.zeros((8, 3))),
        r"thruster directions must be non-zero",
    ),
    (
        "layout-underactuated",
        lambda: robots.ThrusterLayout(np.zeros((6, 3)), np.tile([1.0, 0, 0], (6, 1))),
        r"does not actuate all 6 DOF",
    ),
    (
        "ideal-thrusters-layout-type",
        lambda: robots.IdealThrusters("bluerov", 10.0),
        r"layout must be a ThrusterLayout",
    ),
    ("ideal-thrusters-negative", lambda: robots.IdealThrusters(LAYOUT, -5.0), r"max_thrust must be > 0"),
    (
        "thruster-dynamics-type",
        lambda: robots.ThrusterDynamics(LAYOUT, "t200"),
        r"thruster must be a YoergerThruster",
    ),
    (
        "thruster-dynamics-flag",
        lambda: robots.ThrusterDynamics(LAYOUT, robots.t200(), current_degradation="no"),
        r"current_degradation must be true or false",
    ),
    (
        "thruster-k-inf-hat",
        lambda: robots.ThrusterDynamics(LAYOUT, robots.t200(), k_inf_hat=0.0),
        r"k_inf_hat must be > 0",
    ),
    (
        "yoerger-negative-alpha",
        lambda: robots.YoergerThruster(alpha=-1.0, beta=1.0, c_t=1.0, v_max=1.0),
        r"thruster alpha must be > 0",
    ),
    ("t200-k1-string", lambda: robots.t200(k1="0.9"), r"thruster k1 must be a number"),
    (
        "allocator-weights-length",
        lambda: robots.Allocator(LAYOUT.tcm, 10.0, weights=np.ones(3)),
        r"allocation weights must have length 8",
    ),
    ("allocator-negative-limit", lambda: robots.Allocator(LAYOUT.tcm, -1.0), r"thrust limits must be > 0"),
    (
        "allocate-length",
        lambda: robots.Allocator(LAYOUT.tcm, 10.0).allocate(np.zeros(5)),
        r"tau must have length 6",
    ),
    # taskqp.hierarchy
    ("hierarchy-int", lambda: Hierarchy(5), r"Hierarchy needs a list of levels"),
    ("hierarchy-task-not-list", lambda: Hierarchy(ee()), r"Hierarchy needs a list of levels"),
    ("hierarchy-level-int", lambda: Hierarchy([5]), r"a level is a task or a list of tasks"),
    ("hierarchy-level-string", lambda: Hierarchy(["ee"]), r"a level is a task or a list of tasks"),
    ("hierarchy-empty", lambda: Hierarchy([]), r"needs at least one level"),
    ("hierarchy-empty-level", lambda: Hierarchy([[]]), r"a level needs at least one task"),
    ("hierarchy-non-task", lambda: Hierarchy([[ee(), 3.0]]), r"a level holds equality or set-based tasks"),
    (
        "hierarchy-duplicate",
        lambda: Hierarchy([ee(), ee()]),
        r"task names must be unique; repeated: ee|repeated: ee",
    ),
    (
        "insert-level-beyond",
        lambda: two_levels().insert_level(5, ee("c")),
        r"insert_level index 5 out of range 0..2",
    ),
    (
        "insert-level-negative",
        lambda: two_levels().insert_level(-1, ee("c")),
        r"insert_level index -1 out of range",
    ),
    (
        "insert-level-float",
        lambda: two_levels().insert_level(1.0, ee("c")),
        r"insert_level index is an integer",
    ),
    ("add-task-level-out", lambda: two_levels().add_task(ee("c"), 7), r"level index 7 out of range 0..1"),
    (
        "add-task-not-task",
        lambda: two_levels().add_task("c", 0),
        r"add_task needs an equality or set-based task",
    ),
    ("move-level-to-out", lambda: two_levels().move_level(0, 9), r"level index 9 out of range 0..1"),
    ("move-level-bool", lambda: two_levels().move_level(True, 0), r"a level index is an integer"),
    ("reorder-not-permutation", lambda: two_levels().reorder([0, 0]), r"reorder needs a permutation of 0..1"),
    ("reorder-int", lambda: two_levels().reorder(1), r"reorder needs a permutation"),
    ("disable-unknown", lambda: two_levels().disable("z"), r"no task named 'z'; tasks: a, b"),
    ("disable-non-string", lambda: two_levels().disable(0), r"a task is named by a string"),
    (
        "toml-tasks-int",
        lambda p: toml(p, "[[level]]\ntasks = 5\n"),
        r"'tasks' must be an array of task tables",
    ),
    (
        "toml-task-string",
        lambda p: toml(p, '[[level]]\ntask = "EndEffectorPosition"\n'),
        r"'task' must be an array of task tables",
    ),
    (
        "toml-enabled-string",
        lambda p: toml(
            p,
            '[[level]]\ntasks = [{ type = "EndEffectorPosition", target = [0.3, 0, 0.5], enabled = "no" }]\n',
        ),
        r"'enabled' must be true or false, got 'no'",
    ),
    ("toml-type-int", lambda p: toml(p, "[[level]]\ntasks = [{ type = 3 }]\n"), r"'type' must be a string"),
    (
        "toml-gain-string",
        lambda p: toml(
            p, '[[level]]\ntasks = [{ type = "EndEffectorPosition", target = [0.3, 0, 0.5], gain = "1.0" }]\n'
        ),
        r"level 1, line 1, task 1 \(EndEffectorPosition\): .*gain.*must be",
    ),
    (
        "toml-target-strings",
        lambda p: toml(
            p, '[[level]]\ntasks = [{ type = "EndEffectorPosition", target = ["0.3", "0", "0.5"] }]\n'
        ),
        r"task 1 \(EndEffectorPosition\): .*must be a vector of numbers",
    ),
    (
        "toml-joint-string",
        lambda p: toml(
            p, '[[level]]\ntasks = [{ type = "JointLimit", joint = "3", lower = -1.0, upper = 1.0 }]\n'
        ),
        r"task 1 \(JointLimit\): ",
    ),
    (
        "toml-joint-out-of-range",
        lambda p: toml(
            p, '[[level]]\ntasks = [{ type = "JointLimit", joint = 30, lower = -1.0, upper = 1.0 }]\n'
        ),
        r"task 1 \(JointLimit\): .*joint",
    ),
    ("toml-not-utf8", lambda p: toml(p, b"# \xff\xfe caf\xe9\n[[level]]\n"), r"not UTF-8 text"),
    ("toml-level-not-table", lambda p: toml(p, "level = [1, 2]\n"), r"level 1: a level must be a table"),
    (
        "toml-missing-with-directory",
        lambda p: load_hierarchy(p / "nowhere" / "jaco2_safety_pose.toml", ROBOT),
        r"hierarchy file not found: .*nowhere",
    ),
    ("toml-directory", lambda p: load_hierarchy(p, ROBOT), r"is not a file"),
    ("toml-path-type", lambda: load_hierarchy(3, ROBOT), r"a hierarchy path is a str or pathlib.Path"),
    (
        "toml-robot-type",
        lambda: load_hierarchy("jaco2_safety_pose.toml", "jaco2"),
        r"needs a robots.UVMS as robot",
    ),
    # taskqp.control
    (
        "loop-vehicle-type",
        lambda: ClosedLoop("rexrov", PID(1.0, 0.0, 1.0)),
        r"vehicle must be a robots.VehicleParameters",
    ),
    ("loop-law-type", lambda: ClosedLoop(VEHICLE, "pid"), r"law must be a control law"),
    (
        "loop-actuators-type",
        lambda: ClosedLoop(VEHICLE, PID(1.0, 0.0, 1.0), "thrusters"),
        r"actuators must be",
    ),
    ("loop-negative-dt", lambda: ClosedLoop(VEHICLE, PID(1.0, 0.0, 1.0), dt=-0.01), r"dt must be > 0"),
    (
        "loop-divergent-pid",
        lambda: ClosedLoop(VEHICLE, PID(K_P=0.0, K_I=0.0, K_D=1e5)),
        r"make the sampled loop diverge on BlueROV2 Heavy.*scale the gains below",
    ),
    (
        "loop-divergent-pi",
        lambda: ClosedLoop(robots.rexrov(), VelocityPI(K_P=1e7, K_I=0.0), dt=0.1),
        r"make the sampled loop diverge",
    ),
    (
        "loop-divergent-adaptive",
        lambda: ClosedLoop(VEHICLE, adaptive_law(VEHICLE, bandwidth=400.0)),
        r"make the sampled loop diverge",
    ),
    ("simulate-backend", lambda: simulate_loop(backend="gpu"), r"backend must be one of compiled, vm, numpy"),
    ("simulate-chunk", lambda: simulate_loop(chunk=0), r"chunk must be an integer >= 1"),
    ("simulate-x0-length", lambda: simulate_loop(x0=np.zeros(3)), r"x0 must have length 19"),
    (
        "simulate-references-shape",
        lambda: simulate_loop(references=np.zeros((4, 12))),
        r"references must be a finite \(N, 13\) array",
    ),
    ("simulate-references-strings", lambda: simulate_loop(references=[["a"] * 13]), r"references must be"),
    ("simulate-currents-shape", lambda: simulate_loop(currents=np.zeros(2)), r"currents must be a \(3,\) or"),
    ("pid-negative-gain", lambda: PID(K_P=-1.0, K_I=0.0, K_D=1.0), r"K_P must be >= 0 element-wise"),
    (
        "pid-gain-length",
        lambda: PID(K_P=np.ones(4), K_I=0.0, K_D=1.0),
        r"K_P must be a scalar or have 6 entries",
    ),
    ("pid-gain-string", lambda: PID(K_P="10", K_I=0.0, K_D=1.0), r"K_P must be a vector of numbers"),
    ("pid-integral-limit", lambda: PID(1.0, 1.0, 1.0, integral_limit=-1.0), r"integral_limit must be > 0"),
    (
        "adaptive-regressor",
        lambda: AdaptiveLaw("linear", K_s=1.0, K_theta=1.0),
        r"unknown regressor 'linear'",
    ),
    ("adaptive-regressor-type", lambda: AdaptiveLaw(["full"], K_s=1.0, K_theta=1.0), r"unknown regressor"),
    (
        "adaptive-velocity-only",
        lambda: AdaptiveLaw(K_s=1.0, K_theta=1.0, velocity_only="no"),
        r"velocity_only must be true or false",
    ),
    (
        "adaptive-theta0-length",
        lambda: AdaptiveLaw(K_s=1.0, K_theta=1.0, theta0=np.zeros(3)),
        r"theta0 must have length 9",
    ),
    ("adaptive-lambda", lambda: AdaptiveLaw(K_s=1.0, K_theta=1.0, lambda_p=0.0), r"lambda_p must be > 0"),
    (
        "tuning-vehicle-type",
        lambda: adaptive_law("bluerov2"),
        r"adaptive_law needs a robots.VehicleParameters",
    ),
    ("tuning-bandwidth", lambda: adaptive_law(VEHICLE, bandwidth=-1.0), r"bandwidth must be > 0"),
    ("references-dt", lambda: pose_references([PoseSegment(1.0)], -0.01), r"dt must be > 0"),
    (
        "references-duration",
        lambda: pose_references([PoseSegment(-1.0)], 0.01),
        r"segment 0 duration must be > 0",
    ),
    ("references-empty", lambda: pose_references([], 0.01), r"needs at least one segment"),
    ("compile-not-function", lambda: compile_function("f"), r"compile_function needs a casadi.Function"),
    # taskqp.trajectories
    ("trapezoidal-duration", lambda: trajectories.trapezoidal(0.1, -1.0), r"duration must be > 0"),
    (
        "trapezoidal-accel-range",
        lambda: trajectories.trapezoidal(0.1, 1.0, 0.7),
        r"accel_fraction must be in \(0, 0.5\]",
    ),
    (
        "trapezoidal-accel-string",
        lambda: trajectories.trapezoidal(0.1, 1.0, "0.2"),
        r"accel_fraction must be a number",
    ),
    ("trapezoidal-t-string", lambda: trajectories.trapezoidal("0.1", 1.0), r"t must be a number"),
    (
        "trapezoidal-samples-t",
        lambda: trajectories.trapezoidal_samples(["a"], 1.0),
        r"t must be a vector of numbers",
    ),
    ("segment-goal-length", lambda: trajectories.Segment([0, 0, 0], [1, 1], 1.0), r"goal must have length 3"),
    (
        "segment-accel",
        lambda: trajectories.Segment([0], [1], 1.0, accel_fraction=0.0),
        r"accel_fraction must be in",
    ),
    ("segment-duration-string", lambda: trajectories.Segment([0], [1], "1"), r"duration must be a number"),
    ("circle-radius", lambda: trajectories.Circle([0, 0, 0], -0.1, 1.0), r"radius must be > 0"),
    (
        "circle-plane",
        lambda: trajectories.Circle([0, 0, 0], 0.1, 1.0, u=(1, 0, 0), v=(1, 0, 0)),
        r"u and v must be orthonormal",
    ),
    ("circle-ramp", lambda: trajectories.Circle([0, 0, 0], 0.1, 1.0, ramp=-1.0), r"ramp must be >= 0"),
    ("waypoints-one", lambda: trajectories.Waypoints([[0, 0, 0]], 0.1), r"needs at least two points"),
    (
        "waypoints-lengths",
        lambda: trajectories.Waypoints([[0, 0, 0], [1, 1]], 0.1),
        r"waypoint 1 must have length 3",
    ),
    ("waypoints-speed", lambda: trajectories.Waypoints([[0, 0, 0], [1, 1, 1]], 0.0), r"speed must be > 0"),
    (
        "waypoints-accel-string",
        lambda: trajectories.Waypoints([[0, 0, 0], [1, 1, 1]], 0.1, accel_fraction="x"),
        r"accel_fraction must be a number",
    ),
    (
        "waypoints-not-sequence",
        lambda: trajectories.Waypoints(5, 0.1),
        r"Waypoints needs a sequence of points",
    ),
    (
        "waypoints-dwell",
        lambda: trajectories.Waypoints([[0, 0, 0], [1, 1, 1]], 0.1, dwell=-1.0),
        r"dwell must be >= 0",
    ),
    (
        "pose-trajectory-position",
        lambda: trajectories.PoseTrajectory([0, 0, 0], [1, 0, 0, 0]),
        r"position must be a callable",
    ),
    (
        "pose-trajectory-quaternion",
        lambda: trajectories.PoseTrajectory(lambda t: (0, 0), [1, 1, 0, 0]),
        r"orientation must be a unit quaternion",
    ),
    # taskqp.tools
    ("campaign-workers", lambda: run_campaign(square, [1], workers=0), r"workers must be >= 1"),
    (
        "option-minimum",
        lambda: Option("scenes", int, 1, "", minimum=1).check(0),
        r"--scenes must be >= 1, got 0",
    ),
    (
        "option-choices",
        lambda: Option("mode", str, "a", "", choices=("a", "b")).check("c"),
        r"--mode must be one of a, b",
    ),
    (
        "option-nan",
        lambda: Option("gain", float, 1.0, "").check(float("nan")),
        r"--gain must be a finite number",
    ),
]

CLI_CASES = [
    (["run", "kinematics-demo", "--duration", "abc"], r"argument --duration: invalid float value: 'abc'"),
    (["run", "kinematics-demo", "--no-such"], r"unrecognized arguments: --no-such"),
    (["run", "safety-campaign", "--scenes", "0"], r"--scenes must be >= 1, got 0"),
    (["run", "safety-campaign", "--dt", "-0.01"], r"--dt must be >= 0.0001"),
    (["run", "safety-campaign", "--duration", "inf"], r"--duration must be a finite number"),
    (["run", "safety-campaign", "--workers", "-2"], r"--workers must be >= 0"),
    (["run", "no-such-experiment"], r"unknown experiment 'no-such-experiment'; available: "),
    (["bench", "no-such-bench"], r"unknown benchmark 'no-such-bench'; available: "),
    (["bench", "--repeat", "0"], r"--repeat must be >= 1, got 0"),
    (["bench", "--repeat", "ten"], r"argument --repeat: invalid int value: 'ten'"),
    (["frobnicate"], r"argument command: invalid choice: 'frobnicate'"),
]

#: How many bad-input cases this suite holds (API + CLI, the unwritable --out included).
BAD_INPUT_CASES = len(API_CASES) + len(CLI_CASES) + 1


@pytest.mark.parametrize("call, message", [c[1:] for c in API_CASES], ids=[c[0] for c in API_CASES])
def test_bad_input_raises_taskqp_error_naming_it(call, message, tmp_path):
    """The call raises TaskqpError (not a raw numpy/stdlib error, not a silent pass) naming what is wrong."""
    with pytest.raises(TaskqpError, match=message):
        call(tmp_path) if call.__code__.co_argcount else call()


@pytest.mark.parametrize("argv, message", CLI_CASES, ids=[" ".join(c[0]) for c in CLI_CASES])
def test_bad_cli_input_exits_2_with_one_line(argv, message, capsys, tmp_path):
    """The CLI exits 2 with one line on stderr, before computing anything."""
    try:
        code = cli.main([*argv, "--out", str(tmp_path)] if argv[0] == "run" and len(argv) > 2 else argv)
    except SystemExit as exit_info:
        code = exit_info.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert pytest.importorskip("re").search(message, err), err
    assert not list(tmp_path.glob("*/summary.json"))


def test_unwritable_out_exits_2_before_computing(tmp_path, capsys):
    """--out below a regular file exits 2 with one line and runs nothing."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert cli.main(["run", "safety-campaign", "--out", str(blocker / "x"), "--scenes", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert "is not a writable directory" in err and len(err.splitlines()) == 1


def test_the_suite_counts_its_cases():
    """The count reported for issue 18 is the table's size (at least a hundred cases)."""
    assert BAD_INPUT_CASES == len(API_CASES) + len(CLI_CASES) + 1 >= 100
