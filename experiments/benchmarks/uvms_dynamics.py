"""``taskqp bench uvms-dynamics``: the coupled UVMS plant and the closed stack, numpy vs compiled, one run.

Rows, all measured interleaved in one run on the uvms-adaptive scene (Girona 500 + 7-DOF TRIDENT
stand-in, 8 thrusters, joint motors; taskqp.control.stack):

- the plant alone: one RK4 step of the Pinocchio model (numpy) and of its CasADi twin (compiled C);
- one 10 ms sample of the dynamic layer + plant (UVMS adaptive law 3.44 + joint PID + allocation +
  one RK4 step of 10 ms): numpy, compiled C, CasADi VM, with the ratio to numpy;
- one STPIK solve of the experiment's hierarchy, and the closed stack's real-time factor with STPIK
  at 100 Hz (simulated s per CPU s of the process, i.e. one core, and per wall s; target >= 20x),
  with and without the manipulability task (its rows: CPU us per 10 ms sample);
- the kinetic-energy drift over 100 s of the conservative plant (no damping, restoring or input).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

import taskqp
from experiments.dynamic.uvms_adaptive import DT, PLANT_SUBSTEPS, Scene
from robots.dynamics import HydrodynamicSwitches, UVMSDynamics, UVMSPlant
from taskqp.control.codegen import compile_function
from taskqp.control.uvms_symbolic import SymbolicUVMSPlant
from taskqp.tools.registry import Benchmark
from taskqp.tools.timing import summarize, time_calls
from tasks import EndEffectorPose, VehicleAttitude

STACK_SECONDS = 3.0
ENERGY_SECONDS = 100.0
ENERGY_DT = 0.005


def _energy_drift(scene: Scene) -> dict:
    dynamics = UVMSDynamics(scene.robot, scene.vehicle, switches=HydrodynamicSwitches.conservative())
    plant = UVMSPlant(dynamics)
    symbolic = SymbolicUVMSPlant(plant)
    f = symbolic.derivative_function()
    x, u, c = ca.MX.sym("x", plant.n_states), ca.MX.sym("u", plant.n_inputs), ca.MX.sym("c", 3)
    steps_per_call = 100
    X = x
    for _ in range(steps_per_call):
        X = symbolic.step_mx(f, X, u, c, ENERGY_DT)
    batch = compile_function(ca.Function("taskqp_uvms_energy_batch", [x, u, c], [X]))
    rng = np.random.default_rng(0)
    state = plant.initial_state(
        q=scene.state0.q, nu=rng.normal(scale=0.2, size=6), qdot=rng.normal(scale=0.3, size=7)
    )
    energy0 = plant.kinetic_energy(state)
    zero_u, zero_c = np.zeros(plant.n_inputs), np.zeros(3)
    for _ in range(int(ENERGY_SECONDS / (ENERGY_DT * steps_per_call))):
        state = np.asarray(batch(state, zero_u, zero_c)).ravel()
    drift = abs(plant.kinetic_energy(state) - energy0) / energy0
    return {
        "loop": f"energy drift, conservative plant, RK4 {ENERGY_DT * 1e3:g} ms, {ENERGY_SECONDS:g} s ({batch.backend})",
        "path": f"T0 = {energy0:.4g} J",
        "us_per_step": float("nan"),
        "steps_per_s": float("nan"),
        "x_numpy": float("nan"),
        "target": f"relative drift {drift:.2e} ({drift / ENERGY_SECONDS:.2e} per s)",
    }


def run(repeat: int) -> list[dict]:
    samples = max(3, min(int(repeat), 100))
    scene = Scene()
    law = scene.law(True)
    stacks = {
        backend: scene.stack(scene.hierarchy(2.0), law, backend) for backend in ("numpy", "compiled", "vm")
    }
    plant = scene.plant
    x = plant.state_from(scene.state0, np.r_[0.05, 0.0, 0.02, 0.0, 0.01, 0.0, np.full(7, 0.1)])
    u = np.r_[np.full(plant.thrusters.n_inputs, 5.0), np.full(7, 2.0)]
    current = np.zeros(3)
    symbolic = SymbolicUVMSPlant(plant)
    xs, u_sym, cs = ca.MX.sym("x", plant.n_states), ca.MX.sym("u", plant.n_inputs), ca.MX.sym("c", 3)
    f = symbolic.derivative_function()
    plant_c = compile_function(
        ca.Function(
            "taskqp_uvms_plant_step",
            [xs, u_sym, cs],
            [symbolic.step_mx(f, xs, u_sym, cs, DT / PLANT_SUBSTEPS)],
        )
    )
    reference = np.r_[x[0:3], x[3:7], np.zeros(6)]
    args = (x, reference, scene.state0.q.copy(), np.zeros(7), law.initial_state(), np.zeros(7))
    solver = stacks["numpy"].solver
    timings = time_calls(
        {
            "plant numpy": lambda: plant.step(x, u, current, DT / PLANT_SUBSTEPS),
            "plant compiled": lambda: plant_c(x, u, current),
            "sample numpy": lambda: stacks["numpy"]._sample(*args),
            "sample compiled": lambda: stacks["compiled"]._sample(*args),
            "sample vm": lambda: stacks["vm"]._sample(*args),
            "stpik": lambda: solver.solve(scene.state0, 0.0),
        },
        repeat=samples,
    )
    us = {name: summarize(values)["median_us"] for name, values in timings.items()}
    rows = [
        _row(
            "plant alone, 1 RK4 step (10 ms)",
            "numpy (Pinocchio CRBA + RNEA)",
            us["plant numpy"],
            us["plant numpy"],
        ),
        _row(
            "plant alone, 1 RK4 step (10 ms)",
            f"compiled C ({plant_c.backend})",
            us["plant compiled"],
            us["plant numpy"],
        ),
    ]
    for name, label in (
        ("numpy", "numpy"),
        ("compiled", f"compiled C ({stacks['compiled'].compiled_backend})"),
        ("vm", "CasADi VM"),
    ):
        rows.append(
            _row(
                "sample: law 3.44 + joint PID + allocation + RK4 (10 ms)",
                label,
                us[f"sample {name}"],
                us["sample numpy"],
            )
        )
    rows.append(_row("STPIK solve, EE pose > attitude > manipulability", "numpy", us["stpik"], us["stpik"]))
    hierarchies = {
        "EE pose > attitude > manipulability": scene.hierarchy(STACK_SECONDS),
        "EE pose > attitude": taskqp.Hierarchy(
            [
                [EndEffectorPose(scene.robot, scene.ee_trajectory(STACK_SECONDS))],
                [VehicleAttitude(scene.robot)],
            ]
        ),
    }
    for label, hierarchy in hierarchies.items():
        log = scene.stack(hierarchy, law, "compiled").run(scene.state0, STACK_SECONDS)
        rows.append(
            {
                "loop": f"closed stack, STPIK 100 Hz, {label}",
                "path": f"compiled sample ({log.backend}), {STACK_SECONDS:g} s simulated",
                "us_per_step": 1e6 * log.cpu_time_s / log.t.size,
                "steps_per_s": log.t.size / log.cpu_time_s,
                "x_numpy": float("nan"),
                "target": (
                    f"real-time factor {log.cpu_real_time_factor:.1f}x per CPU s, {log.real_time_factor:.1f}x "
                    "per wall s (target >= 20x)"
                ),
            }
        )
    rows.append(_energy_drift(scene))
    return rows


def _row(loop: str, path: str, us: float, numpy_us: float) -> dict:
    return {
        "loop": loop,
        "path": path,
        "us_per_step": us,
        "steps_per_s": 1e6 / us,
        "x_numpy": numpy_us / us,
        "target": "",
    }


BENCHMARK = Benchmark(
    name="uvms-dynamics",
    description="coupled UVMS plant + dynamic layer, numpy vs compiled; closed-stack real-time factor; energy drift",
    run=run,
)
