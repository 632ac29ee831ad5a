"""A web 3-D viewer on viser: the robot at a state (:func:`show`) or a logged run with a time
slider (:func:`replay`). It serves on 127.0.0.1 by default, so it runs headless and in CI;
open the printed URL in a browser. The inertial frame is NED: the view's up is -z.
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from robots.geometry import Shape, robot_shapes
from robots.rotations import rotation_to_quaternion
from taskqp.errors import TaskqpError
from taskqp.viz.scene import Scene, scene_of
from taskqp.viz.status import COLOURS, LABELS, log_statuses

OBSTACLE_RGB = (0.35, 0.55, 0.95)
PATH_RGB = (0.1, 0.6, 0.9)
#: Radius [m] of the sphere marking a watched robot point, coloured by its task's status.
MARKER_RADIUS = 0.03


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port free on ``host`` now."""
    with socket.socket() as probe:
        probe.bind((host, 0))
        return int(probe.getsockname()[1])


def _rgb255(rgb: Sequence[float]) -> tuple[int, int, int]:
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return r, g, b


def _mesh(shape: Shape):
    """(vertices, faces) of a shape, in its own frame (trimesh, which viser depends on)."""
    import trimesh

    if shape.kind == "box":
        mesh = trimesh.creation.box(extents=shape.size)
    elif shape.kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=shape.size[0], height=shape.size[1], sections=24)
    elif shape.kind == "capsule":
        mesh = trimesh.creation.capsule(height=shape.size[1], radius=shape.size[0], count=[12, 12])
    else:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=shape.size[0])
    return np.asarray(mesh.vertices, dtype=np.float32), np.asarray(mesh.faces, dtype=np.uint32)


class Viewer:
    """The robot in a viser scene. ``set_state(state)`` moves it; ``url`` is where to look.

    Args:
        robot: the :class:`robots.UVMS`.
        host, port: where to serve (default 127.0.0.1 and a free port).
        scene: obstacles, path and watched points to draw (optional).
    """

    def __init__(
        self, robot, *, host: str = "127.0.0.1", port: int | None = None, scene: Scene | None = None
    ):
        try:
            import viser
        except ImportError as err:
            raise TaskqpError("the viewer needs viser: pip install viser") from err
        self.robot = robot
        self.host = host
        self.port = int(port) if port is not None else free_port(host)
        self.server = viser.ViserServer(host=host, port=self.port, verbose=False)
        self.server.scene.set_up_direction("-z")
        self.scene = scene if scene is not None else Scene()
        self._data = robot.model.createData()
        self._offset = robot.model.njoints - robot.arm.model.njoints  # arm joint j is robot joint j + offset
        self._base = robot.model.getFrameId("base")
        self._nodes: dict[str, object] = {}
        self._marker_status: dict[str, int] = {}
        self._markers: dict[str, tuple[int, object]] = {}
        for shape in robot_shapes(robot):
            node = self._node_name(shape.arm_joint)
            if node not in self._nodes:
                self._nodes[node] = self.server.scene.add_frame(node, show_axes=False)
            vertices, faces = _mesh(shape)
            self.server.scene.add_mesh_simple(
                f"{node}/{shape.name}",
                vertices,
                faces,
                color=_rgb255(shape.rgba),
                wxyz=rotation_to_quaternion(shape.placement.rotation),
                position=shape.placement.translation,
            )
        for obstacle in self.scene.obstacles:
            self.server.scene.add_icosphere(
                f"/obstacles/{obstacle.name}",
                radius=max(obstacle.radius, 0.01),
                color=_rgb255(OBSTACLE_RGB),
                position=obstacle.centre,
                opacity=0.6,
            )
        if self.scene.path is not None and len(self.scene.path) > 1:
            points = np.asarray(self.scene.path, dtype=np.float32)
            self.server.scene.add_line_segments(
                "/path", np.stack((points[:-1], points[1:]), axis=1), colors=_rgb255(PATH_RGB), thickness=0.006
            )
        for watched in self.scene.watched:
            self.set_marker(watched.task, 0)
        self.server.scene.add_frame("/world", axes_length=0.3, axes_radius=0.01)

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def look_at(self, point, distance: float = 2.5) -> None:
        """Aim the browser's starting camera at ``point`` [m] (inertial frame), from above and aside."""
        point = np.asarray(point, dtype=float)
        self.server.initial_camera.look_at = tuple(point)
        self.server.initial_camera.position = tuple(point + distance * np.array([-0.6, 0.6, -0.5]))  # NED: -z is up
        self.server.initial_camera.up = (0.0, 0.0, -1.0)

    def _node_name(self, arm_joint: int | None) -> str:
        return "/robot/vehicle" if arm_joint is None else f"/robot/joint{arm_joint}"

    def set_marker(self, task: str, status: int) -> None:
        """Colour the watched point of ``task`` by its threshold status (from the next set_state)."""
        self._marker_status[task] = status

    def set_state(self, state) -> None:
        """Place the robot at ``state`` (a :class:`robots.State` of this robot)."""
        q = self.robot.configuration(state)
        pin.forwardKinematics(self.robot.model, self._data, q)
        pin.updateFramePlacements(self.robot.model, self._data)
        with self.server.atomic():
            for node, handle in self._nodes.items():
                if node == "/robot/vehicle":
                    placement = self._data.oMi[1]
                elif node == "/robot/joint0":
                    placement = self._data.oMf[self._base]
                else:
                    placement = self._data.oMi[int(node.removeprefix("/robot/joint")) + self._offset]
                handle.wxyz = rotation_to_quaternion(placement.rotation)
                handle.position = placement.translation
            for watched in self.scene.watched:
                position = self.robot.point_position(state, watched.frame, watched.point)
                self._move_marker(watched.task, position)

    def _move_marker(self, task: str, position: np.ndarray) -> None:
        status = self._marker_status.get(task, 0)
        drawn = self._markers.get(task)
        if drawn is None or drawn[0] != status:  # viser colours are fixed: re-add on a change
            handle = self.server.scene.add_icosphere(
                f"/markers/{task}", radius=MARKER_RADIUS, color=_rgb255(COLOURS[status]), position=position
            )
            self._markers[task] = (status, handle)
        else:
            drawn[1].position = position

    def wait(self) -> None:
        """Serve until interrupted (Ctrl-C)."""
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass

    def close(self) -> None:
        self.server.stop()


def show(
    robot, state=None, *, host: str = "127.0.0.1", port: int | None = None, scene: Scene | None = None
) -> Viewer:
    """Serve a view of ``robot`` at ``state`` (default: its neutral state) and return the viewer
    (the server runs in the background; ``viewer.wait()`` blocks)."""
    viewer = Viewer(robot, host=host, port=port, scene=scene)
    state = state if state is not None else robot.neutral_state()
    viewer.set_state(state)
    viewer.look_at(robot.frame_pose(state, "base")[0])
    return viewer


class Replay(Viewer):
    """A :class:`Viewer` stepping through a :class:`taskqp.SimulationLog` with a time slider,
    a play button, and each set-based task's status (marker colours and a legend)."""

    def __init__(
        self, log, robot, *, scene: Scene | None = None, host: str = "127.0.0.1", port: int | None = None
    ):
        super().__init__(robot, host=host, port=port, scene=scene)
        self.log = log
        self.statuses = log_statuses(log)
        steps = len(log.t)
        gui = self.server.gui
        self.slider = gui.add_slider("step", min=0, max=max(steps - 1, 1), step=1, initial_value=0)
        self.clock = gui.add_markdown("t = 0.00 s")
        self.play = gui.add_checkbox("play", initial_value=False)
        self.legend = gui.add_html(self._legend(0))
        self.slider.on_update(lambda _: self.show_step(int(self.slider.value)))
        self._stop = threading.Event()
        self._player = threading.Thread(target=self._run, daemon=True)
        self._player.start()
        self.show_step(0)
        start = self.state_at(0)
        self.look_at(0.5 * (robot.frame_pose(start, "base")[0] + robot.frame_pose(start)[0]))

    def _legend(self, k: int) -> str:
        rows = []
        for name, status in self.statuses.items():
            r, g, b = _rgb255(COLOURS[int(status[k])])
            label = LABELS[int(status[k])]
            rows.append(f'<div><span style="color:rgb({r},{g},{b})">&#9679;</span> {name}: {label}</div>')
        return "".join(rows) or "<div>no set-based tasks</div>"

    def state_at(self, k: int):
        """The robot's state at logged step ``k``."""
        log = self.log
        if self.robot.floating:
            return self.robot.state(log.position[k], q=log.q[k], quaternion=log.quaternion[k])
        return self.robot.state(q=log.q[k])

    def show_step(self, k: int) -> None:
        k = int(np.clip(k, 0, len(self.log.t) - 1))
        for watched in self.scene.watched:
            if watched.task in self.statuses:
                self._marker_status[watched.task] = int(self.statuses[watched.task][k])
        self.set_state(self.state_at(k))
        self.clock.content = f"t = {self.log.t[k]:.2f} s"
        self.legend.content = self._legend(k)

    def _run(self) -> None:
        dt = float(self.log.t[1] - self.log.t[0]) if len(self.log.t) > 1 else 0.01
        stride = max(int(round(0.04 / dt)), 1)  # ~25 frames per second of simulated time
        while not self._stop.is_set():
            if self.play.value:
                nxt = int(self.slider.value) + stride
                self.slider.value = 0 if nxt >= len(self.log.t) else nxt
            time.sleep(0.04)

    def close(self) -> None:
        self._stop.set()
        super().close()


def replay(
    log, hierarchy_or_robot, *, host: str = "127.0.0.1", port: int | None = None, scene: Scene | None = None
) -> Replay:
    """Serve a replay of ``log`` (a :class:`taskqp.SimulationLog`) for the hierarchy that made
    it (obstacles, planned path and watched points are taken from it) or a bare robot."""
    hierarchy = hierarchy_or_robot if hasattr(hierarchy_or_robot, "robot") else None
    robot = hierarchy.robot if hierarchy is not None else hierarchy_or_robot
    if scene is None and hierarchy is not None:
        scene = scene_of(hierarchy, log.t)
    return Replay(log, robot, scene=scene, host=host, port=port)
