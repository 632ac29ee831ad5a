"""Mission control (thesis §3.4, Fig. 3.24): the state machine's transitions on a kinematic
vehicle (zeta integrated exactly), and mission files whose errors name the action and the key."""

import numpy as np
import pytest

import robots
from robots import arms
from taskqp.errors import TaskqpError
from taskqp.mission import MissionControl, load_mission, mission_from_dict

NODULE = [-6.0, 4.0, 30.0]


@pytest.fixture(scope="module")
def robot():
    return robots.UVMS(arms.kinova_gen3_7dof(), vehicle=robots.robust_auv())


def fly(robot, control, state, seconds, dt=0.1):
    """Integrate the KCL's reference twist as the vehicle's velocity (perfect tracking)."""
    arm = np.zeros(robot.n_joints)
    for k in range(int(round(seconds / dt))):
        zeta = control.step(state, k * dt)
        state = robot.integrate(state, np.concatenate((zeta, arm)), dt)
        if control.done:
            break
    return state


def transitions(control):
    return [e.detail for e in control.events if e.kind == "state"]


def test_each_action_reached_and_hold_after_completion(robot):
    mission = mission_from_dict(
        {
            "seabed_depth": 30.0,
            "action": [
                {"type": "A_a", "target": NODULE},
                {"type": "goal", "goal": [-5.1, 4.0, 27.0], "tolerance": {"position": 0.3}},
                {"type": "positioning", "nodule": NODULE, "tolerance": {"position": 0.05, "angle": 0.03}},
                {"type": "landing", "nodule": NODULE, "altitude": 0.1},
            ],
        }
    )
    control = MissionControl(robot, mission)
    state = fly(robot, control, robot.state(position=[0.0, 0.0, 25.0]), 200.0)
    assert control.done and control.state == "hold"
    assert transitions(control) == [
        "start -> HOLD",
        "HOLD -> A_a",
        "A_a -> HOLD",
        "HOLD -> A_g",
        "A_g -> HOLD",
        "HOLD -> A_p",
        "A_p -> HOLD",
        "HOLD -> A_d",
        "A_d -> HOLD",
    ]
    assert [outcome for *_, outcome in control.completed] == ["met"] * 4
    assert sum(e.kind == "objective" for e in control.events) == 4
    # landed: the hull's bottom (z + 0.45 m) 0.1 m above the 30 m seabed, laser point over the nodule
    assert 30.0 - (state.position[2] + 0.45) == pytest.approx(0.1, abs=0.05)
    laser = state.position + state.R_IB @ np.array([0.9, 0.0, 0.4])
    assert np.hypot(*(laser[:2] - np.array(NODULE[:2]))) < 0.3


def test_hold_keeps_the_pose_after_completion(robot):
    mission = mission_from_dict({"action": [{"type": "A_a", "target": [0.0, 10.0, 25.0]}]})
    control = MissionControl(robot, mission)
    state = fly(robot, control, robot.state(position=[0.0, 0.0, 25.0]), 60.0)
    assert control.done
    held = state.position.copy()
    for k in range(50):  # HOLD: zero reference at the pose it was entered with
        zeta = control.step(state, 100.0 + 0.1 * k)
        assert np.abs(zeta).max() < 1e-6
    assert np.allclose(state.position, held)
    assert abs(state.rpy[2] - np.pi / 2) < 0.05


def test_timeout_returns_to_hold_with_an_event(robot):
    mission = mission_from_dict({"action": [{"type": "goal", "goal": [50.0, 0.0, 25.0], "timeout": 3.0}]})
    control = MissionControl(robot, mission)
    fly(robot, control, robot.state(position=[0.0, 0.0, 25.0]), 10.0)
    kinds = [e.kind for e in control.events]
    assert "timeout" in kinds and "objective" not in kinds
    assert control.state == "hold" and control.done
    timeout = next(e for e in control.events if e.kind == "timeout")
    assert timeout.state == "A_g" and 3.0 < timeout.t <= 3.2
    assert transitions(control)[-1] == "A_g -> HOLD"
    assert control.completed[0][3] == "timeout"


def test_law_key_switches_the_dynamic_layer_with_an_event(robot):
    mission = mission_from_dict(
        {"law": "adaptive", "action": [{"type": "A_a", "target": [0.0, 10.0, 25.0], "law": "pi"}]}
    )
    control = MissionControl(robot, mission)
    assert control.law == "adaptive"
    control.step(robot.state(position=[0.0, 0.0, 25.0]), 0.0)
    assert control.law == "pi"
    assert any(e.kind == "law" and "pi" in e.detail for e in control.events)


def test_bundled_mission_loads():
    mission = load_mission("robust_nodule.toml")
    assert [a.action for a in mission.actions] == ["heading_alignment", "goal", "positioning", "landing"]
    assert mission.actions[0].tolerances == {"heading": 0.05}


@pytest.mark.parametrize(
    ("entry", "words"),
    [
        ({"type": "goal"}, ["action 1 (goal)", "missing key 'goal'"]),
        ({"type": "goal", "goal": [1, 2]}, ["action 1 (goal)", "'goal'", "3 numbers"]),
        ({"type": "goal", "goal": [1, 2, 3], "speed": 1}, ["action 1 (goal)", "unknown key 'speed'"]),
        ({"type": "goal", "goal": [1, 2, 3], "tolerance": {"heading": 1}}, ["(goal)", "'tolerance.heading'"]),
        ({"type": "goal", "goal": [1, 2, 3], "timeout": -1}, ["(goal)", "'timeout'", "> 0"]),
        ({"type": "landing", "nodule": [1, 2, 3], "law": "lqr"}, ["(landing)", "'law'", "adaptive, pi"]),
        ({"type": "fly"}, ["action 1", "key 'type'", "unknown action 'fly'"]),
        ({"goal": [1, 2, 3]}, ["action 1", "missing key 'type'"]),
    ],
)
def test_mission_errors_name_the_action_and_the_key(entry, words):
    with pytest.raises(TaskqpError) as err:
        mission_from_dict({"action": [entry]}, "m.toml")
    assert all(w in str(err.value) for w in words), str(err.value)
    assert str(err.value).startswith("m.toml")


def test_mission_file_errors_name_the_file_and_second_action(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(
        '[[action]]\ntype = "A_a"\ntarget = [0, 1, 2]\n\n[[action]]\ntype = "A_p"\nstandoff = 1.0\n'
    )
    with pytest.raises(TaskqpError, match=r"bad.toml: action 2 \(positioning\): missing key 'nodule'"):
        load_mission(path)
    with pytest.raises(TaskqpError, match="unknown top-level key 'actions'"):
        mission_from_dict({"actions": []})
