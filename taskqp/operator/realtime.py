"""The console's simulation: its own thread at 100 Hz in real time, never waiting for a client.

Page requests (toggles, parameters, commands) are applied under a lock the loop holds only
while it computes a step (~1 ms), so a request is answered at once, refused with the
framework's message when invalid. Every ``publish_every`` steps the loop freezes a telemetry
snapshot (a JSON string); the server's senders read the latest one when they are ready, so a
slow or vanished browser only misses snapshots. Step compute times are kept for the
real-time margin (median and p99 against the 10 ms period).
"""

from __future__ import annotations

import json
import logging
import math
import threading
import time
from collections import deque

import numpy as np

from taskqp.errors import TaskqpError
from taskqp.operator.assistance import PARAMETERS, TOGGLES, AssistiveFramework
from taskqp.operator.telemetry import PLOTS, task_series
from taskqp.operator.vehicle_sim import MODES, VehicleSimulator
from tasks import SetBasedTask

LOG = logging.getLogger(__name__)
PERIOD = 0.01
#: Behind by more than this many periods, the loop drops the lost time instead of catching up.
MAX_LAG_STEPS = 5


def _finite(values) -> list:
    """A list for JSON with NaN/inf as None."""
    return [None if not math.isfinite(v) else round(float(v), 5) for v in np.ravel(values)]


class ConsoleSession:
    """The framework, the vehicle, and the real-time loop that steps them."""

    def __init__(
        self, framework: AssistiveFramework | None = None, *, mode: str = "kinematic", publish_every: int = 5
    ) -> None:
        self.framework = AssistiveFramework() if framework is None else framework
        sc = self.framework.scenario
        state = self.framework.robot.state(position=sc.start_position, rpy=sc.start_rpy)
        self.vehicle = VehicleSimulator(self.framework.robot, sc.vehicle, state, mode=mode, dt=PERIOD)
        self.lock = threading.Lock()
        self.publish_every = int(publish_every)
        self.t = 0.0
        self.steps = 0
        self.overruns = 0
        self.late_steps = 0
        self.step_times: deque[float] = deque(maxlen=60_000)
        self.step_cpu_times: deque[float] = deque(maxlen=60_000)
        self.snapshot = "{}"
        self.failure: str | None = None
        self._zeta = np.zeros(6)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        with self.lock:
            self._step()

    # ------------------------------------------------------------------ the loop
    def start(self) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="taskqp-console-sim", daemon=True)
            self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def _run(self) -> None:
        deadline = time.perf_counter()
        while not self._stop.is_set():
            deadline += PERIOD
            start = time.perf_counter()
            cpu = time.thread_time()
            with self.lock:
                try:
                    self._step()
                except TaskqpError as err:  # a task failed (e.g. a degenerate pose): hold still, report
                    self.failure = str(err)
                    LOG.warning("console step failed: %s", err)
                    self._zeta = np.zeros(6)
            done = time.perf_counter()
            self.step_times.append(done - start)
            self.step_cpu_times.append(time.thread_time() - cpu)
            if done < deadline:
                time.sleep(deadline - done)
                continue
            self.late_steps += 1
            if done - deadline > MAX_LAG_STEPS * PERIOD:
                self.overruns += 1
                deadline = done

    def _step(self) -> None:
        fw = self.framework
        state = self.vehicle.state
        report = fw.step(state, self.t, PERIOD)
        self._zeta = report.zeta
        if self.steps % self.publish_every == 0:
            self.snapshot = json.dumps(self._telemetry(state, report))
        self.vehicle.step(report.zeta)
        self.t += PERIOD
        self.steps += 1

    def step_for(self, seconds: float) -> None:
        """Run the loop's step ``seconds`` of simulated time as fast as possible (no thread)."""
        for _ in range(int(round(seconds / PERIOD))):
            with self.lock:
                self._step()

    # ------------------------------------------------------------------ requests from the page
    def request(self, message: dict) -> str:
        """Apply one page request; returns a confirmation, raises TaskqpError naming what is wrong."""
        if not isinstance(message, dict):
            raise TaskqpError(f"a request must be a JSON object, got {type(message).__name__}")
        kind = message.get("type")
        fw = self.framework
        with self.lock:
            if kind == "toggle":
                on = message.get("on")
                if not isinstance(on, bool):
                    raise TaskqpError(f"toggle: 'on' must be true or false, got {on!r}")
                return "; ".join(fw.toggle(str(message.get("task")), on))
            if kind == "param":
                return fw.set_parameter(str(message.get("name")), message.get("value"))
            if kind == "command":
                velocity = message.get("velocity")
                if not isinstance(velocity, list) or len(velocity) != 6:
                    raise TaskqpError("command velocity must be a list of 6 numbers [m/s, rad/s]")
                fw.set_command([_bounded(v, "command velocity", 2.0) for v in velocity])
                return "command set"
            if kind == "frame":
                fw.set_frame(str(message.get("frame")))
                return f"command frame: {fw.frame}"
            if kind == "mode":
                self.vehicle.set_mode(str(message.get("mode")))
                return f"driving mode: {self.vehicle.mode}"
        raise TaskqpError(
            f"unknown request type {kind!r}; valid: toggle, param, command, frame, mode (and drive)"
        )

    # ------------------------------------------------------------------ telemetry
    def scene(self) -> dict:
        """The static scene for the page: seabed grid, panel, obstacles, camera, controls, thresholds."""
        fw = self.framework
        sc = fw.scenario
        seabed = sc.seabed
        stride = 2
        xs, ys = seabed.x[::stride], seabed.y[::stride]
        return {
            "type": "scene",
            "seabed": {
                "x": xs.tolist(),
                "y": ys.tolist(),
                "depth": np.round(seabed.depths[::stride, ::stride], 3).tolist(),
            },
            "panel": {"centre": sc.panel.centre.tolist(), "half": sc.panel.half_extents.tolist()},
            "obstacles": [
                {"name": o.name, "centre": o.centre.tolist(), "radius": o.radius} for o in sc.obstacles
            ],
            "camera": {"offset": fw.camera.offset.tolist(), "fov": fw.camera.fov},
            "laser": {"angles": fw.scanner.angles.tolist()},
            "toggles": {key: kind for key, (_, kind) in TOGGLES.items()},
            "parameters": {
                name: {"value": fw.parameters[name], "lo": p.lo, "hi": p.hi, "unit": p.unit, "help": p.help}
                for name, p in PARAMETERS.items()
            },
            "targets": list(sc.targets()),
            "frames": list(fw.command_tasks),
            "modes": list(MODES),
            "plots": {key: {"kind": kind} for key, (_, kind) in PLOTS.items()},
        }

    def _thresholds(self) -> dict:
        fw = self.framework
        out = {}
        for key, (name, kind) in PLOTS.items():
            if kind != "value":
                continue
            task = fw.hierarchy.task(name)
            if isinstance(task, SetBasedTask):
                th = task.thresholds
                out[key] = _finite(
                    [
                        th.lower_activation if th.lower_activation is not None else math.nan,
                        th.upper_activation if th.upper_activation is not None else math.nan,
                    ]
                )
        return out

    def _plot_values(self, state) -> dict:
        series = task_series(self.framework, state, self._zeta, self.t)
        return {key: _finite(values) for key, values in series.items()}

    def _telemetry(self, state, report) -> dict:
        fw = self.framework
        scan, alt = fw.scan, fw.altitude_reading
        if scan is None or alt is None:
            raise TaskqpError("telemetry needs a sensing step first (AssistiveFramework.step)")
        eye, R = fw.camera.pose(state)
        times = np.asarray(self.step_times)[-1000:] if self.step_times else np.zeros(1)
        enabled = {key: fw.enabled(key) for key in TOGGLES}
        enabled["command"] = True
        for name in ("roll_limit", "pitch_limit", "yaw_limit"):
            enabled[name] = True
        return {
            "type": "telemetry",
            "t": round(self.t, 3),
            "mode": self.vehicle.mode,
            "frame": fw.frame,
            "position": _finite(state.position),
            "rpy": _finite(state.rpy),
            "depth": round(fw.depth, 4),
            "altitude": _finite([alt.altitude])[0],
            "heading_deg": round(math.degrees(state.rpy[2]) % 360.0, 3),
            "spins": {
                "turns": round(fw.spins.turns, 4),
                "right": fw.spins.right_spins,
                "left": fw.spins.left_spins,
            },
            "enabled": enabled,
            "switched": fw.switched_to_altitude,
            "active": [name for name, _ in report.active],
            "command": _finite(fw.command_tasks[fw.frame].command()),
            "twist": _finite(self.vehicle.twist),
            "laser": {
                "origin": _finite(scan.origin),
                "hits": [_finite(h) for h in scan.hits],
                "range": fw.scanner.max_range,
            },
            "altimeter": {"origin": _finite(state.position), "hit": _finite(alt.hit)},
            "camera": {"eye": _finite(eye), "R": _finite(R), "fov": fw.camera.fov},
            "fov_target": fw.fov_target,
            "plots": self._plot_values(state),
            "thresholds": self._thresholds(),
            "events": [f"{t:7.2f} s  {m}" for t, m in fw.events[-8:]],
            "stats": {
                "steps": self.steps,
                "median_ms": round(float(np.median(times)) * 1e3, 4),
                "p99_ms": round(float(np.percentile(times, 99)) * 1e3, 4),
                "overruns": self.overruns,
                "late_steps": self.late_steps,
            },
            "failure": self.failure,
        }


def _bounded(value, name: str, bound: float) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise TaskqpError(f"{name} entries must be finite numbers, got {value!r}")
    if abs(value) > bound:
        raise TaskqpError(f"{name} entries must be within +-{bound:g}, got {value!r}")
    return float(value)
