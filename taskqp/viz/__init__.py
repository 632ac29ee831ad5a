"""The web 3-D viewer (viser) and replays: :func:`show`, :func:`replay`; exports of a replay as
a self-contained HTML file or an MP4 through MuJoCo's offscreen renderer (:mod:`taskqp.viz.export`)."""

from taskqp.viz.scene import Scene, SceneObstacle, scene_of
from taskqp.viz.status import threshold_status
from taskqp.viz.viewer import Replay, Viewer, replay, show

__all__ = ["Replay", "Scene", "SceneObstacle", "Viewer", "replay", "scene_of", "show", "threshold_status"]
