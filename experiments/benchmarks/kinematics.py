"""``taskqp bench kinematics``: one end-effector pose + Jacobian through the public API, next to
Pinocchio's own calls, on fresh states (no cache hits), interleaved in one run."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import robots
from experiments.kinematic.kinematics_demo import default_uvms
from taskqp.tools.registry import Benchmark
from taskqp.tools.timing import summarize, time_calls


def run(repeat: int) -> list[dict]:
    rows = []
    for label, robot in (
        ("UVMS 13-DOF", default_uvms()),
        ("Jaco2 fixed 7-DOF", robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical())),
    ):
        rng = np.random.default_rng(0)
        states = [robot.random_state(rng) for _ in range(64)]
        configurations = [s.configuration for s in states]
        model, data = robot.model, robot.model.createData()
        ee = robot.frame_id("ee")
        counter = {"api": 0, "pin": 0}

        def api():
            # cycling through 64 states defeats the per-state cache, as a control loop does
            s = states[counter["api"] % 64]
            counter["api"] += 1
            robot.frame_pose(s)
            robot.frame_jacobian(s)

        def pinocchio_own():
            q = configurations[counter["pin"] % 64]
            counter["pin"] += 1
            pin.framesForwardKinematics(model, data, q)
            pin.computeFrameJacobian(model, data, q, ee, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)

        samples = time_calls({"api": api, "pin": pinocchio_own}, repeat=repeat)
        a, p = summarize(samples["api"]), summarize(samples["pin"])
        rows.append(
            {
                "robot": label,
                "taskqp_median_us": a["median_us"],
                "pinocchio_median_us": p["median_us"],
                "ratio": a["median_us"] / p["median_us"],
                "target_ratio": "<= 3",
            }
        )
    return rows


BENCHMARK = Benchmark(
    name="kinematics",
    description="end-effector pose + Jacobian: public API vs Pinocchio's own calls",
    run=run,
)
