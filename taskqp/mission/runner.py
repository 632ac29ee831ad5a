"""The vehicle-only ROBUST loop (thesis Fig. 3.23): mission control -> kinematic layer (STPIK on
the measured state, every ``kcl_period``) -> velocity references -> the switchable dynamic layer
(velocity-only adaptive law 3.47 or PI, on measured velocities) -> thrusters -> plant, with the
seeded Gauss-Markov current and the sensors' noise. The dynamic layer, plant and sensors run
compiled, ``kcl_period / dt`` samples per call.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robots.uvms import UVMS
from robots.vehicle.current import OceanCurrent
from robots.vehicle.model import rotation
from robots.vehicle.sensors import NavigationSensors
from taskqp.control.switched import LayerGains, SwitchedLayer, bumpless
from taskqp.errors import TaskqpError
from taskqp.mission.machine import Event, MissionControl
from taskqp.mission.mission_file import Mission


@dataclass
class MissionLog:
    """A run: per KCL tick ``t``, true rigid state ``x`` (13), measured ``m`` (13), the state
    machine's state and the law; per control sample ``s`` and ``s_true`` (6 each, Eq. 3.47) and
    tau_c; the events and the actions' (name, start, end, outcome)."""

    t: np.ndarray
    x: np.ndarray
    m: np.ndarray
    states: list
    laws: list
    dt: float
    s: np.ndarray
    s_true: np.ndarray
    tau_c: np.ndarray
    theta: np.ndarray
    events: list[Event]
    actions: list
    completion_time: float | None
    extra: dict = field(default_factory=dict)

    def timeline(self) -> list[str]:
        return [event.line() for event in self.events]


def run_mission(
    mission: Mission,
    robot: UVMS,
    layer: SwitchedLayer,
    gains: LayerGains,
    *,
    position,
    yaw: float = 0.0,
    current: OceanCurrent | None = None,
    sensors: NavigationSensors | None = None,
    seed: int = 0,
    max_duration: float = 600.0,
    tail: float = 0.0,
    kcl_period: float = 0.1,
    backend: str = "compiled",
    law_switches: dict[float, str] | None = None,
) -> MissionLog:
    """Run ``mission`` from rest at ``position`` [m] and ``yaw`` [rad] until it is done (plus
    ``tail`` seconds in HOLD) or ``max_duration`` [s]. ``law_switches``: {time [s]: law} switches
    the dynamic layer at run time (bumpless), besides the mission's own ``law`` keys.

    Args:
        mission: the actions (see :mod:`taskqp.mission.mission_file`).
        robot: the UVMS the hierarchies are built on (its vehicle frame is the hull's).
        layer: the dynamic layer, plant and actuators.
        gains: both laws' gains.
        position, yaw: the start pose.
        current: the ocean current (default none); its ``seed`` is offset by ``seed``.
        sensors: the sensor model (default :class:`NavigationSensors`), noise seeded by ``seed``.
        seed: the run's seed.
        max_duration, tail, kcl_period: [s].
        backend: ``compiled`` or ``vm``.
        law_switches: run-time switches of the dynamic layer.
    Returns:
        The :class:`MissionLog`.
    """
    dt = layer.dt
    per_tick = int(round(kcl_period / dt))
    if per_tick < 1 or abs(per_tick * dt - kcl_period) > 1e-9:
        raise TaskqpError(f"kcl_period must be a multiple of the sample time {dt}, got {kcl_period}")
    ticks = int(np.ceil(max_duration / kcl_period))
    steps = ticks * per_tick
    sensors = NavigationSensors() if sensors is None else sensors
    noise, flags = sensors.sample(steps, dt, seed=seed)
    if current is None:
        currents = np.zeros((steps, 3))
    else:
        currents = OceanCurrent(current.mean, current.mu, current.sigma, current.seed + seed).sample(
            steps, dt
        )
    control = MissionControl(robot, mission)
    step = layer.compiled(per_tick, backend)
    x = layer.initial_state(position, [0.0, 0.0, yaw])
    n = layer.n_plant
    switches = sorted((law_switches or {}).items())
    law = control.law
    times, X, M, states, laws, Ys, thetas = [], [], [], [], [], [], []
    done_at = None
    arm = np.zeros(robot.n_joints)
    for k in range(ticks):
        t = k * kcl_period
        m = layer.measurement(x)
        q_m = m[3:7] / np.linalg.norm(m[3:7])
        state = robot.state(position=m[0:3], q=arm, quaternion=q_m)
        zeta = control.step(state, t)
        while switches and switches[0][0] <= t:
            control.law = switches.pop(0)[1]
            control._emit(t, "law", f"dynamic layer -> {control.law} (run-time switch)")
        if control.law != law:
            law = control.law
            x = bumpless(law, x, n)
        R = rotation(q_m)
        ref = np.concatenate((m[0:3], q_m, R @ zeta[:3], R @ zeta[3:6]))
        block = slice(k * per_tick, (k + 1) * per_tick)
        Xb, Yb = step(
            x,
            np.repeat(ref[:, None], per_tick, axis=1),
            currents[block].T,
            noise[block].T,
            flags[block].T,
            np.repeat(gains.vector(law)[:, None], per_tick, axis=1),
        )
        Xb, Yb = np.asarray(Xb), np.asarray(Yb)
        times.append(t)
        X.append(x[:13])
        M.append(m)
        thetas.append(x[n : n + 9])
        states.append(control.state)
        laws.append(law)
        Ys.append(Yb.T)
        x = Xb[:, -1]
        if not np.all(np.isfinite(x)):
            raise TaskqpError(f"the mission loop diverged at t = {t:.2f} s (law {law})")
        if control.done and done_at is None:
            done_at = t
        if done_at is not None and t - done_at >= tail:
            break
    Y = np.vstack(Ys)
    return MissionLog(
        t=np.array(times),
        x=np.array(X),
        m=np.array(M),
        states=states,
        laws=laws,
        dt=dt,
        s=Y[:, 12:18],
        s_true=Y[:, 18:24],
        tau_c=Y[:, 0:6],
        theta=np.array(thetas),
        events=control.events,
        actions=control.completed,
        completion_time=done_at,
    )
