"""The hierarchy API and its TOML files."""

import numpy as np
import pytest

import taskqp
import tasks
from taskqp import Hierarchy, TaskqpError, load_hierarchy
from taskqp.hierarchy.toml_io import bundled_hierarchies


def _ee(robot, name="ee"):
    return tasks.EndEffectorPosition(robot, [0.3, 0.0, 0.6], name=name)


def test_levels_accept_a_task_or_a_list(jaco2):
    """A level is a task or a list of equal-priority tasks; level 0 is the highest."""
    limits = tasks.joint_limits(jaco2)
    h = Hierarchy([limits, _ee(jaco2)])
    assert len(h) == 2 and [t.name for t in h.levels[0]] == [t.name for t in limits]
    assert h.level_of("ee") == 1 and h.robot is jaco2


def test_enable_disable_keeps_place_and_bumps_version(jaco2):
    """Disabling hides a task from the solvers without losing its level; enabling restores it."""
    h = Hierarchy([tasks.JointLimit(jaco2, 1, -1.0, 1.0), _ee(jaco2)])
    before = h.version
    h.disable("joint_limit_1")
    assert h.enabled_levels()[0] == [] and not h.is_enabled("joint_limit_1") and h.version > before
    h.enable("joint_limit_1")
    assert [t.name for t in h.enabled_levels()[0]] == ["joint_limit_1"]


def test_disabled_task_does_not_reach_the_solver(jaco2):
    """A disabled equality task changes nothing in the STPIK solution."""
    state = jaco2.state(q=np.full(7, 0.3))
    h = Hierarchy([_ee(jaco2), tasks.EndEffectorOrientation(jaco2, np.eye(3))])
    h.disable("ee_orientation")
    alone = taskqp.STPIK(Hierarchy([_ee(jaco2)])).solve(state).zeta
    np.testing.assert_allclose(taskqp.STPIK(h).solve(state).zeta, alone, atol=1e-14)


def test_reorder_move_insert_remove(jaco2):
    """Levels can be reordered, moved, inserted; removing the last task of a level drops it."""
    a, b, c = _ee(jaco2, "a"), _ee(jaco2, "b"), _ee(jaco2, "c")
    h = Hierarchy([a, b])
    h.insert_level(0, c)
    assert [lvl[0].name for lvl in h.levels] == ["c", "a", "b"]
    h.reorder([2, 0, 1])
    assert [lvl[0].name for lvl in h.levels] == ["b", "c", "a"]
    h.move_level(0, 2)
    assert [lvl[0].name for lvl in h.levels] == ["c", "a", "b"]
    h.remove("a")
    assert [lvl[0].name for lvl in h.levels] == ["c", "b"]


def test_duplicate_names_and_unknown_names_raise(jaco2):
    """Task names are unique; an unknown name lists the tasks there are."""
    with pytest.raises(TaskqpError, match="repeated: ee"):
        Hierarchy([_ee(jaco2), _ee(jaco2)])
    h = Hierarchy([_ee(jaco2)])
    with pytest.raises(TaskqpError, match="no task named 'x'; tasks: ee"):
        h.disable("x")


def test_tasks_of_two_robots_raise(jaco2, uvms):
    """All tasks of a hierarchy must be built on the same robot."""
    with pytest.raises(TaskqpError, match="same robot"):
        Hierarchy([_ee(jaco2), _ee(uvms, "other")])


@pytest.mark.parametrize("name", bundled_hierarchies())
def test_bundled_hierarchies_load(name, jaco2):
    """Every shipped TOML hierarchy loads on the robot it is written for and solves."""
    import robots

    robot = jaco2 if name.startswith("jaco2") else robots.UVMS.fixed_base(robots.arms.intervention_6dof())
    h = load_hierarchy(name, robot)
    report = taskqp.STPIK(h).solve(robot.state(q=np.full(robot.n_joints, 0.2)))
    assert report.zeta.shape == (robot.nv,)


def test_toml_builds_the_same_hierarchy_as_python(tmp_path, jaco2):
    """A TOML file gives the same tasks, levels, parameters and disabled flags as the Python API."""
    path = tmp_path / "h.toml"
    path.write_text(
        """
[[level]]
tasks = [{ type = "JointLimit", joint = 3, lower = -1.0, upper = 1.2, name = "q4" }]

[[level]]
[[level.task]]
type = "EndEffectorPosition"
target = [0.3, 0.0, 0.6]
gain = 2.0

[[level.task]]
type = "EndEffectorOrientation"
target = [1.0, 0.0, 0.0, 0.0]
enabled = false
"""
    )
    h = load_hierarchy(path, jaco2)
    assert [[t.name for t in lvl] for lvl in h.levels] == [["q4"], ["ee_position", "ee_orientation"]]
    assert h.task("q4").thresholds.upper_safety == 1.2
    np.testing.assert_allclose(h.task("ee_position").gain, [2.0, 2.0, 2.0])
    assert not h.is_enabled("ee_orientation")


@pytest.mark.parametrize(
    "text, message",
    [
        (
            '[[level]]\ntasks = [{ type = "JointLimt", joint = 1, lower = 0, upper = 1 }]',
            r"level 1, line 1, task 1: unknown type 'JointLimt'; valid types: .*JointLimit",
        ),
        (
            '[[level]]\ntasks = [{ type = "JointLimit", joint = 1, lower = 0, uper = 1 }]',
            r"level 1, line 1, task 1 \(JointLimit\): .*uper.*its parameters: joint, lower, upper",
        ),
        (
            '[[level]]\ntasks = [{ type = "JointLimit", joint = 1, lower = 1, upper = 0 }]',
            r"task 1 \(JointLimit\): .*physical <= safety <= activation|below the upper",
        ),
        ("[[level]]\n", "a level needs at least one task"),
        ("[[level]]\ntasks = [{ joint = 1 }]", "expected a table with a 'type' key"),
        ("levels = 3", r"unknown top-level key\(s\) \['levels'\]"),
        ("[[level]\n", "not valid TOML"),
    ],
)
def test_malformed_toml_names_the_place_and_what_is_valid(tmp_path, jaco2, text, message):
    """A malformed file raises TaskqpError naming the level, line or key, and what is valid."""
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(TaskqpError, match=message):
        load_hierarchy(path, jaco2)


def test_missing_file_lists_bundled_ones(jaco2):
    """A missing file names the bundled hierarchies."""
    with pytest.raises(TaskqpError, match="bundled ones: .*jaco2_safety_pose.toml"):
        load_hierarchy("nope.toml", jaco2)
