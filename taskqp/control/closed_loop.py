"""A whole simulated step — control law, allocation, actuators, RK4 plant — in numpy or as one
code-generated CasADi function, and N such steps per compiled call.

State ``x = [eta1 (3), Q (4), nu (6), actuator states, law state]``; per step a reference row
(see :mod:`taskqp.control.laws`) and the inertial current [m/s]; logged per step
``y = [tau_c (6), tau_v (6), e (6), s (6), number of saturated actuators]``.
The control law runs once per sample (zero-order hold, sample time ``dt``) and the plant is
integrated over the sample by one RK4 step.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from robots.actuation.actuators import DirectWrench, IdealThrusters
from robots.errors import TaskqpError
from robots.validation import as_count, as_scalar, as_vector
from robots.vehicle.parameters import VehicleParameters
from robots.vehicle.plant import Plant
from taskqp.control import symbolic as sx
from taskqp.control.codegen import AUTO, CompiledFunction, compile_function
from taskqp.control.laws import REFERENCE_SIZE
from taskqp.control.stability import check_sampled_loop

LOG_SIZE = 25
BACKENDS = ("compiled", "vm", "numpy")


def _columns(field: str, start: int, stop: int | None, doc: str) -> property:
    return property(lambda self: getattr(self, field)[:, start:stop], doc=doc)


@dataclass(frozen=True)
class ClosedLoopLog:
    """States at t = 0, dt, ..., N dt and the per-step log of a :meth:`ClosedLoop.simulate` run."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    n_plant: int
    backend: str

    position = _columns("x", 0, 3, "eta1 [m], (N+1, 3)")
    quaternion = _columns("x", 3, 7, "Q of R_IB, (N+1, 4)")
    twist = _columns("x", 7, 13, "nu [m/s, rad/s], (N+1, 6)")
    tau_c = _columns("y", 0, 6, "commanded wrench [N, N m], (N, 6)")
    tau_v = _columns("y", 6, 12, "wrench on the hull [N, N m], (N, 6)")
    error = _columns("y", 12, 18, "e of Eq. (3.2): [R^T (p_d - p), eps~], (N, 6)")
    s = _columns("y", 18, 24, "s of Eq. (3.3) / (3.47), (N, 6)")

    @property
    def saturated(self) -> np.ndarray:
        """Number of saturated actuators per step, (N,)."""
        return self.y[:, 24]

    @property
    def actuator_state(self) -> np.ndarray:
        return self.x[:, 13 : self.n_plant]

    @property
    def law_state(self) -> np.ndarray:
        return self.x[:, self.n_plant :]


class ClosedLoop:
    """One vehicle, one control law, one actuator model, one sample time [s]."""

    def __init__(self, vehicle: VehicleParameters, law, actuators=None, dt: float = 0.01) -> None:
        if not isinstance(vehicle, VehicleParameters):
            raise TaskqpError(
                f"vehicle must be a robots.VehicleParameters (e.g. robots.bluerov2_heavy()), got {vehicle!r}"
            )
        for method in ("step", "symbolic", "initial_state"):
            if not callable(getattr(law, method, None)) or not isinstance(
                getattr(law, "n_states", None), int
            ):
                raise TaskqpError(f"law must be a control law (AdaptiveLaw, PID, VelocityPI), got {law!r}")
        self.vehicle = vehicle
        self.law = law
        self.actuators = DirectWrench() if actuators is None else actuators
        for method in ("command", "wrench", "state_derivative"):
            if not callable(getattr(self.actuators, method, None)):
                raise TaskqpError(
                    f"actuators must be DirectWrench, IdealThrusters or ThrusterDynamics, got {actuators!r}"
                )
        self.plant = Plant(vehicle, self.actuators)
        self.dt = as_scalar(dt, "dt", positive=True)
        if isinstance(self.actuators, (DirectWrench, IdealThrusters)):  # static actuators: the check holds
            check_sampled_loop(vehicle, law, self.dt)
        self.n_plant = self.plant.n_states
        self.n_states = self.n_plant + law.n_states
        self._functions: dict = {}

    def __repr__(self) -> str:
        return f"ClosedLoop({self.vehicle.name}, {self.law!r}, {self.actuators!r}, dt={self.dt:g})"

    def initial_state(
        self, position=(0.0, 0.0, 0.0), rpy=None, *, quaternion=None, nu=None, law_state=None
    ) -> np.ndarray:
        plant_state = self.plant.initial_state(position, rpy, quaternion=quaternion, nu=nu)
        z = self.law.initial_state() if law_state is None else np.asarray(law_state, dtype=float)
        if z.shape != (self.law.n_states,):
            raise TaskqpError(f"law_state must have length {self.law.n_states}, got shape {z.shape}")
        return np.concatenate((plant_state, z))

    # -- numpy ---------------------------------------------------------------------------
    def step(
        self, x: np.ndarray, reference: np.ndarray, current_I: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """(x_next, y) of one sample, in numpy."""
        n = self.n_plant
        out = self.law.step(x[0:3], x[3:7], x[7:13], reference, x[n:], self.dt)
        u, saturated = self.actuators.command(out.tau)
        plant_x = x[:n]
        tau_v = self.plant.wrench(plant_x, u, current_I)
        x_next = np.concatenate((self.plant.step(plant_x, u, current_I, self.dt), out.state))
        return x_next, np.concatenate((out.tau, tau_v, out.error, out.s, [saturated]))

    # -- CasADi --------------------------------------------------------------------------
    def symbolic_step(self) -> ca.Function:
        """The same sample as one SX function ``(x, reference, current) -> (x_next, y)``."""
        if "step" not in self._functions:
            x = ca.SX.sym("x", self.n_states)
            ref = ca.SX.sym("reference", REFERENCE_SIZE)
            current = ca.SX.sym("current", 3)
            n = self.n_plant
            out = self.law.symbolic(x[0:3], x[3:7], x[7:13], ref, x[n:], self.dt)
            u, saturated = sx.actuator_command(self.actuators, out.tau)
            plant_x = x[0:n]
            tau_v = sx.plant_wrench(self.actuators, plant_x, u, current)
            plant_next = sx.rk4_step(
                lambda y: sx.plant_derivative(self.vehicle, self.actuators, y, u, current), plant_x, self.dt
            )
            y = ca.vertcat(out.tau, tau_v, out.error, out.s, saturated)
            self._functions["step"] = ca.Function(
                "taskqp_step",
                [x, ref, current],
                [ca.vertcat(plant_next, out.state), y],
                ["x", "reference", "current"],
                ["x_next", "y"],
            )
        return self._functions["step"]

    def batch_function(self, steps: int) -> ca.Function:
        """``steps`` samples in one call.

        ``(x0, references (13 x N), currents (3 x N)) -> (X (nx x N), Y (25 x N))``.
        """
        steps = int(steps)
        if steps < 1:
            raise TaskqpError(f"steps must be >= 1, got {steps}")
        accumulated = self.symbolic_step().mapaccum(steps)
        x0 = ca.MX.sym("x0", self.n_states)
        refs = ca.MX.sym("references", REFERENCE_SIZE, steps)
        currents = ca.MX.sym("currents", 3, steps)
        return ca.Function(
            f"taskqp_steps{steps}",
            [x0, refs, currents],
            accumulated.call([x0, refs, currents]),
            ["x0", "references", "currents"],
            ["X", "Y"],
        )

    def compiled(self, steps: int, backend: str = "compiled", *, cache=None) -> CompiledFunction:
        """The batch function compiled to C (cached on disk), or on the VM for ``backend="vm"``."""
        key = (int(steps), backend, str(cache))
        if key not in self._functions:
            if backend not in ("compiled", "vm"):
                raise TaskqpError(f"backend must be one of {BACKENDS}, got {backend!r}")
            self._functions[key] = compile_function(
                self.batch_function(steps), cache=cache, compiler=AUTO if backend == "compiled" else None
            )
        return self._functions[key]

    def step_function(self, backend: str = "compiled", *, cache=None):
        """A callable ``(x, reference, current) -> (x_next, y)`` for loops whose reference is
        computed from the state at every sample (one compiled call per sample)."""
        if backend == "numpy":
            return self.step
        function = self.compiled(1, backend, cache=cache)

        def step(x, reference, current_I):
            X, Y = function(x, reference, current_I)
            return np.asarray(X).ravel(), np.asarray(Y).ravel()

        return step

    # -- simulation ----------------------------------------------------------------------
    def simulate(
        self, x0, references, currents, *, backend: str = "compiled", chunk: int = 500, cache=None
    ) -> ClosedLoopLog:
        """Run len(references) samples from x0. ``currents`` is (3,) or (N, 3) [m/s]."""
        if backend not in BACKENDS:
            raise TaskqpError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
        chunk = as_count(chunk, "chunk", minimum=1)
        x0 = as_vector(x0, self.n_states, "x0")
        try:
            refs = np.asarray(references, dtype=float)
        except (TypeError, ValueError) as err:
            raise TaskqpError(f"references must be a finite (N, {REFERENCE_SIZE}) array of numbers") from err
        if refs.ndim != 2 or refs.shape[1] != REFERENCE_SIZE or not np.all(np.isfinite(refs)):
            raise TaskqpError(
                f"references must be a finite (N, {REFERENCE_SIZE}) array, got shape {refs.shape}"
            )
        steps = refs.shape[0]
        if steps < 1:
            raise TaskqpError("references must hold at least one row")
        try:
            cur = np.broadcast_to(np.asarray(currents, dtype=float), (steps, 3))
        except (TypeError, ValueError) as err:
            raise TaskqpError(
                f"currents must be a (3,) or ({steps}, 3) array of inertial current [m/s], "
                f"got {np.shape(currents)}"
            ) from err
        if not np.all(np.isfinite(cur)):
            raise TaskqpError("currents must be finite")
        X = np.empty((steps + 1, self.n_states))
        Y = np.empty((steps, LOG_SIZE))
        X[0] = x0
        used = backend
        if backend == "numpy":
            for k in range(steps):
                X[k + 1], Y[k] = self.step(X[k], refs[k], cur[k])
        else:
            chunk = max(1, min(int(chunk), steps))
            function = self.compiled(chunk, backend, cache=cache)
            used = function.backend
            for start in range(0, steps, chunk):
                stop = min(start + chunk, steps)
                block_refs = np.vstack(
                    (refs[start:stop], np.repeat(refs[stop - 1 : stop], chunk - (stop - start), axis=0))
                )
                block_cur = np.vstack(
                    (cur[start:stop], np.repeat(cur[stop - 1 : stop], chunk - (stop - start), axis=0))
                )
                Xb, Yb = function(X[start], block_refs.T, block_cur.T)
                X[start + 1 : stop + 1] = np.asarray(Xb).T[: stop - start]
                Y[start:stop] = np.asarray(Yb).T[: stop - start]
        if not (np.all(np.isfinite(X)) and np.all(np.isfinite(Y))):
            bad = int(np.argmax(~np.all(np.isfinite(X), axis=1)))
            raise TaskqpError(
                f"the closed loop diverged (non-finite state at step {bad}); check gains, dt and limits of {self!r}"
            )
        return ClosedLoopLog(np.arange(steps + 1) * self.dt, X, Y, self.n_plant, used)
