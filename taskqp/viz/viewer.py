"""A web 3-D viewer on viser: the robot at a state (:func:`show`) or a logged run with a time
slider (:func:`replay`). It serves on 127.0.0.1 by default, so it runs headless and in CI;
open the printed URL in a browser. The inertial frame is NED: the view's up is -z.
"""

from __future__ import annotations

import socket
import threading
import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from robots.geometry import Shape, robot_shapes
from robots.rotations import rotation_to_quaternion
from taskqp.errors import TaskqpError
from taskqp.viz.scene import Scene, scene_of
from taskqp.viz.status import COLOURS, LABELS, log_statuses

OBSTACLE_RGB = (0.35, 0.55, 0.95)
PATH_RGB = (0.1, 0.6, 0.9)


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
        self._nodes: dict[str, Any] = {}
        self._shapes: dict[int | None, list[Shape]] = {}
        for shape in robot_shapes(robot):
            node = self._node_name(shape.arm_joint)
            if node not in self._nodes:
                self._nodes[node] = self.server.scene.add_frame(node, show_axes=False)
            self._shapes.setdefault(shape.arm_joint, []).append(shape)
            self._draw_shape(shape, None)
        self._tint: dict[tuple[str, Any], int] = {}  # arm joint or obstacle name -> status drawn
        self._watched_joint = {w.task: self._arm_joint_of(w.frame) for w in self.scene.watched}
        for obstacle in self.scene.obstacles:
            self._draw_obstacle(obstacle, 0)
        if self.scene.path is not None and len(self.scene.path) > 1:
            points = np.asarray(self.scene.path, dtype=np.float32)
            self.server.scene.add_line_segments(
                "/path",
                np.stack((points[:-1], points[1:]), axis=1),
                colors=_rgb255(PATH_RGB),
                thickness=0.006,
            )
        self.server.scene.add_frame("/world", axes_length=0.3, axes_radius=0.01)

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def look_at(self, point, distance: float = 2.5, direction=(-0.35, 0.9, -0.35)) -> None:
        """Aim the browser's starting camera at ``point`` [m] (inertial frame) from ``distance`` [m]
        along ``direction`` (default: from starboard, a little above; NED, so -z is up)."""
        point = np.asarray(point, dtype=float)
        direction = np.asarray(direction, dtype=float)
        self.server.initial_camera.look_at = tuple(point)
        self.server.initial_camera.position = tuple(point + distance * direction / np.linalg.norm(direction))
        self.server.initial_camera.up = (0.0, 0.0, -1.0)

    def _node_name(self, arm_joint: int | None) -> str:
        return "/robot/vehicle" if arm_joint is None else f"/robot/joint{arm_joint}"

    def _arm_joint_of(self, frame: str) -> int | None:
        """The arm joint carrying ``frame`` (None: the vehicle)."""
        joint = self.robot.model.frames[self.robot.frame_id(frame)].parentJoint - self._offset
        return None if joint < 0 else int(joint)

    def _draw_shape(self, shape: Shape, rgb) -> None:
        vertices, faces = _mesh(shape)
        self.server.scene.add_mesh_simple(
            f"{self._node_name(shape.arm_joint)}/{shape.name}",
            vertices,
            faces,
            color=_rgb255(shape.rgba if rgb is None else rgb),
            wxyz=rotation_to_quaternion(shape.placement.rotation),
            position=shape.placement.translation,
        )

    def _draw_obstacle(self, obstacle, status: int) -> None:
        self.server.scene.add_icosphere(
            f"/obstacles/{obstacle.name}",
            radius=max(obstacle.radius, 0.01),
            color=_rgb255(OBSTACLE_RGB if status == 0 else COLOURS[status]),
            position=obstacle.centre,
            opacity=0.6,
        )

    def set_statuses(self, statuses: dict[str, int]) -> None:
        """Colour what each set-based task watches by its threshold status (Fig. 4.1): the links on
        the joint carrying its robot point, and its obstacle; inside (0) shows the plain colours.
        viser colours are fixed, so a shape is re-drawn when its colour changes."""
        wanted: dict[tuple[str, Any], int] = {}
        for task, status in statuses.items():
            if task in self._watched_joint:
                joint = self._watched_joint[task]
                wanted[("joint", joint)] = max(wanted.get(("joint", joint), 0), int(status))
        for obstacle in self.scene.obstacles:
            if obstacle.task in statuses:
                wanted[("obstacle", obstacle.name)] = int(statuses[obstacle.task])
        for key, status in wanted.items():
            if self._tint.get(key, 0) == status:
                continue
            self._tint[key] = status
            kind, which = key
            if kind == "joint":
                for shape in self._shapes.get(which, []):
                    self._draw_shape(shape, None if status == 0 else COLOURS[status])
            else:
                self._draw_obstacle(next(o for o in self.scene.obstacles if o.name == which), status)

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
        a play button, and each set-based task's threshold status (colours on the links and obstacles
    it watches, and a legend)."""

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
        self.set_statuses({name: int(status[k]) for name, status in self.statuses.items()})
        self.set_state(self.state_at(k))
        self.clock.content = f"t = {self.log.t[k]:.2f} s"
        self.legend.content = self._legend(k)

    def _run(self) -> None:
        dt = float(self.log.t[1] - self.log.t[0]) if len(self.log.t) > 1 else 0.01
        stride = max(int(round(0.04 / dt)), 1)  # ~25 frames per second of simulated time
        while not self._stop.is_set():
            if self.play.value:
                nxt = int(self.slider.value) + stride
                self.slider.value = 0 if nxt >= len(self.log.t) else nxt  # type: ignore[misc]  # viser handles are writable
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
