"""A replay exported to a file, rendered by MuJoCo's offscreen renderer on the MjSpec model of
the robot (:mod:`taskqp.solvers.mink.mujoco_model`): a self-contained HTML page (the frames
embedded as JPEG, a time slider and a play button, no network needed) or an MP4 (PyAV).

Rendering needs an OpenGL context: EGL on a headless Linux machine (created here when
``MUJOCO_GL`` is unset), else whatever ``MUJOCO_GL`` names (glfw, osmesa, egl).
"""

from __future__ import annotations

import base64
import io
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from taskqp.errors import TaskqpError
from taskqp.solvers.mink.mujoco_model import qpos_of, robot_spec
from taskqp.viz.scene import Scene, scene_of

#: Frames per second of exported replays.
FPS = 25


class OffscreenRenderer:
    """RGB images of an MjModel from a free camera (EGL when MUJOCO_GL is unset on Linux)."""

    def __init__(self, model, width: int = 640, height: int = 480) -> None:
        import mujoco

        self._mujoco = mujoco
        self.model = model
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        self.width, self.height = int(width), int(height)
        self._renderer = None
        if os.environ.get("MUJOCO_GL") or not sys.platform.startswith("linux"):
            self._renderer = mujoco.Renderer(model, self.height, self.width)
            return
        try:
            from mujoco.egl import GLContext
        except ImportError as err:
            raise TaskqpError(f"offscreen rendering needs EGL (libEGL) or MUJOCO_GL set: {err}") from err
        self._context = GLContext(self.width, self.height)
        self._context.make_current()
        self._scene = mujoco.MjvScene(model, maxgeom=2000)
        self._option = mujoco.MjvOption()
        self._mjr = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._mjr)
        self._rect = mujoco.MjrRect(0, 0, self.width, self.height)

    def render(self, data, camera) -> np.ndarray:
        """An (height, width, 3) uint8 image of ``data`` seen from ``camera`` (MjvCamera)."""
        mujoco = self._mujoco
        if self._renderer is not None:
            self._renderer.update_scene(data, camera)
            return self._renderer.render()
        self._context.make_current()
        mujoco.mjv_updateScene(
            self.model, data, self._option, None, camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        mujoco.mjr_render(self._rect, self._scene, self._mjr)
        image = np.empty((self.height, self.width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(image, None, self._rect, self._mjr)
        return np.flipud(image)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
        else:
            self._mjr.free()
            self._context.free()


def _environment(scene: Scene) -> str:
    geoms = [
        f'<geom name="obstacle_{i}" type="sphere" size="{max(o.radius, 0.01):.9g}" '
        f'pos="{o.centre[0]:.9g} {o.centre[1]:.9g} {o.centre[2]:.9g}" rgba="0.35 0.55 0.95 0.6" '
        'contype="0" conaffinity="0"/>'
        for i, o in enumerate(scene.obstacles)
    ]
    if scene.path is not None:
        for i, (a, b) in enumerate(zip(scene.path[:-1:5], scene.path[5::5])):
            if np.linalg.norm(b - a) > 1e-6:
                ends = " ".join(f"{v:.9g}" for v in (*a, *b))
                geoms.append(
                    f'<geom name="path_{i}" type="capsule" size="0.004" fromto="{ends}" '
                    'rgba="0.1 0.6 0.9 1" contype="0" conaffinity="0"/>'
                )
    return f'<body name="scene" mocap="true">{"".join(geoms)}</body>' if geoms else ""


def render_frames(log, hierarchy, *, width: int = 640, height: int = 480, fps: int = FPS):
    """(frames, times): the replay of ``log`` rendered at ``fps`` frames per simulated second.

    The camera follows the end-effector from above and to the side; the inertial frame is NED,
    so images are rendered with MuJoCo's z-up camera below the scene and turned 180°.
    """
    import mujoco

    robot = hierarchy.robot
    scene = scene_of(hierarchy, log.t)
    spec = robot_spec(robot, environment_mjcf=_environment(scene))
    spec.add_texture(  # sea-blue gradient background
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.05, 0.12, 0.2],
        rgb2=[0.25, 0.45, 0.6],
        width=64,
        height=64,
    )
    model = spec.compile()
    data = mujoco.MjData(model)
    renderer = OffscreenRenderer(model, width, height)
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance, camera.azimuth, camera.elevation = 2.2, 135.0, 25.0  # +elevation: above, in NED
    dt = float(log.t[1] - log.t[0]) if len(log.t) > 1 else 1.0
    stride = max(int(round(1.0 / (fps * dt))), 1)
    frames, times = [], []
    try:
        for k in range(0, len(log.t), stride):
            if robot.floating:
                state = robot.state(log.position[k], q=log.q[k], quaternion=log.quaternion[k])
            else:
                state = robot.state(q=log.q[k])
            data.qpos[:] = qpos_of(robot, state)
            mujoco.mj_kinematics(model, data)
            camera.lookat[:] = 0.5 * (robot.frame_pose(state)[0] + robot.frame_pose(state, "base")[0])
            frames.append(np.rot90(renderer.render(data, camera), 2).copy())
            times.append(float(log.t[k]))
    finally:
        renderer.close()
    return frames, times


def _jpeg(image: np.ndarray) -> str:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="JPEG", quality=85)
    return base64.b64encode(buffer.getvalue()).decode("ascii")


_PAGE = """<!doctype html>
<html><head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;background:#222;color:#eee}} img{{display:block}}</style></head>
<body><h3>{title}</h3><img id="frame" width="{width}" height="{height}">
<div><button id="play">play</button> <input id="step" type="range" min="0" max="{last}" value="0"
style="width:{width}px"> <span id="time"></span></div>
<script>
const frames = {frames};
const times = {times};
const img = document.getElementById("frame"), step = document.getElementById("step");
const label = document.getElementById("time");
function show(k) {{
  img.src = "data:image/jpeg;base64," + frames[k];
  label.textContent = "t = " + times[k].toFixed(2) + " s";
}}
step.oninput = () => show(+step.value);
let timer = null;
document.getElementById("play").onclick = () => {{
  if (timer) {{ clearInterval(timer); timer = null; return; }}
  timer = setInterval(() => {{ step.value = (+step.value + 1) % frames.length; show(+step.value); }}, {interval});
}};
show(0);
</script></body></html>
"""


def export_replay(log, hierarchy, path, *, width: int = 640, height: int = 480, fps: int = FPS) -> Path:
    """Write the replay of ``log`` to ``path``: ``.html`` (self-contained page) or ``.mp4``.

    Args:
        log: the :class:`taskqp.SimulationLog`.
        hierarchy: the hierarchy that produced it (robot, obstacles, planned path).
        path: the output file; its suffix chooses the format.
        width, height: image size [pixels]; fps: frames per simulated second.

    Returns:
        The path written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".html", ".mp4"):
        raise TaskqpError(f"export path must end in .html or .mp4, got {path.name!r}")
    frames, times = render_frames(log, hierarchy, width=width, height=height, fps=fps)
    if not frames:
        raise TaskqpError("the log has no steps to export")
    path.parent.mkdir(parents=True, exist_ok=True)
    if suffix == ".html":
        import json

        page = _PAGE.format(
            title=f"taskqp replay: {hierarchy.robot.arm.name}",
            width=width,
            height=height,
            last=len(frames) - 1,
            frames=json.dumps([_jpeg(f) for f in frames]),
            times=json.dumps(times),
            interval=int(1000 / fps),
        )
        path.write_text(page, encoding="utf-8")
        return path
    _write_mp4(frames, path, fps)
    return path


def _write_mp4(frames: list[np.ndarray], path: Path, fps: int) -> None:
    try:
        import av
    except ImportError as err:
        raise TaskqpError("MP4 export needs PyAV: pip install 'taskqp[video]' (or av)") from err
    with av.open(str(path), mode="w") as container:
        codec = "libx264" if "libx264" in av.codecs_available else "mpeg4"
        stream: Any = container.add_stream(codec, rate=fps)
        stream.width, stream.height = frames[0].shape[1], frames[0].shape[0]
        stream.pix_fmt = "yuv420p"
        for image in frames:
            for packet in stream.encode(av.VideoFrame.from_ndarray(image, format="rgb24")):
                container.mux(packet)
        for packet in stream.encode():
            container.mux(packet)
