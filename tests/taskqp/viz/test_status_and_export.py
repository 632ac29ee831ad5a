"""Threshold status colours, the scene taken from a hierarchy, and the exported replay files."""

import numpy as np
import pytest

import taskqp
import tasks
from taskqp.viz import scene_of, threshold_status
from taskqp.viz.export import export_replay
from taskqp.viz.status import ACTIVE, INSIDE, PAST_PHYSICAL, PAST_SAFETY


def test_threshold_status_orders_the_bands():
    thresholds = {
        "lower_physical": 0.0,
        "lower_safety": 0.1,
        "lower_activation": 0.2,
        "upper_activation": 0.8,
    }
    thresholds |= {"upper_safety": 0.9, "upper_physical": 1.0}
    values = np.array([[0.5], [0.15], [0.05], [-0.1], [0.85], [0.95], [1.2]])
    expected = [INSIDE, ACTIVE, PAST_SAFETY, PAST_PHYSICAL, ACTIVE, PAST_SAFETY, PAST_PHYSICAL]
    assert threshold_status(values, thresholds).tolist() == expected


@pytest.fixture(scope="module")
def short_run(uvms):
    state = uvms.state(position=[0.0, 0.0, 5.0], q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])
    start = uvms.frame_pose(state)[0]
    obstacle = tasks.Obstacle(start + [0.1, 0.0, 0.0], radius=0.02, name="rock")
    hierarchy = taskqp.Hierarchy(
        [
            [tasks.ObstacleDistance(uvms, obstacle, "ee", minimum=0.05)],
            tasks.EndEffectorPosition(uvms, start + [0.05, 0.05, 0.0], gain=1.0),
        ]
    )
    return hierarchy, taskqp.simulate(taskqp.STPIK(hierarchy), state, 0.2)


def test_scene_of_a_hierarchy_has_the_obstacle_path_and_watched_point(short_run):
    hierarchy, log = short_run
    scene = scene_of(hierarchy, log.t)
    assert [o.name for o in scene.obstacles] == ["rock"] and scene.obstacles[0].radius == 0.02
    assert scene.path.shape == (len(log.t), 3)
    assert [w.task for w in scene.watched] == ["ee_rock_distance"]


@pytest.mark.parametrize("suffix", [".html", ".mp4"])
def test_export_writes_a_replay_file(short_run, tmp_path, suffix):
    if suffix == ".mp4":
        pytest.importorskip("av")
    hierarchy, log = short_run
    path = export_replay(log, hierarchy, tmp_path / f"replay{suffix}", width=160, height=120, fps=10)
    data = path.read_bytes()
    if suffix == ".html":
        text = data.decode()
        assert text.count("/9j/") == 2  # two embedded JPEG frames (0.2 s at 10 fps), no external URL
        assert "http" not in text.replace("http-equiv", "")
    else:
        assert data[4:8] == b"ftyp" and len(data) > 500
    with pytest.raises(taskqp.TaskqpError, match=r"\.html or \.mp4"):
        export_replay(log, hierarchy, tmp_path / "replay.gif")
