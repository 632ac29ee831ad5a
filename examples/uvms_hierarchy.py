"""A task hierarchy for a UVMS approaching a valve, solved by STPIK at 100 Hz.

Safety first (joint limits, an obstacle kept 10 cm from the wrist and the end-effector,
a minimum altitude above a sloped seabed), then the end-effector position along a straight
line, then a level vehicle. Run: ``python examples/uvms_hierarchy.py [--duration 10] [--plot out.png]``.
"""

from __future__ import annotations

import argparse

import numpy as np

import robots
import taskqp
import tasks
from taskqp.trajectories import Segment


def build() -> tuple[taskqp.Hierarchy, robots.State]:
    arm = robots.arms.jaco2_7dof_spherical()  # thesis Table 5.1
    uvms = robots.UVMS(
        arm, mount=robots.mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0])
    )  # arm under the hull
    state = uvms.state(position=[0.0, 0.0, 8.0], q=[0.0, 0.8, 0.0, 1.6, 0.0, 0.8, 0.0])  # 8 m deep [m, rad]
    start = uvms.frame_pose(state)[0]
    goal = start + np.array([0.6, 0.2, 0.3])  # [m], NED: +z is down
    valve_guard = tasks.Obstacle(
        start + np.array([0.3, 0.1, 0.15]) + [0.0, 0.0, -0.12], radius=0.05, name="guard"
    )
    seabed = tasks.HeightMap(
        np.linspace(-5, 5, 11),
        np.linspace(-5, 5, 11),
        9.8 + 0.05 * np.add.outer(np.arange(11), np.arange(11)) * 0.1,
    )
    safety = tasks.joint_limits(uvms, margin=0.05) + [
        tasks.ObstacleDistance(uvms, valve_guard, "ee", minimum=0.10),
        tasks.ObstacleDistance(uvms, valve_guard, "joint6", minimum=0.10),  # the wrist
        tasks.MinimumAltitude(uvms, seabed, minimum=1.0),
    ]
    hierarchy = taskqp.Hierarchy(
        [
            safety,
            tasks.EndEffectorPosition(uvms, Segment(start, goal, duration=8.0), gain=2.0),
            tasks.VehicleAttitude(uvms),  # roll, pitch -> 0
        ]
    )
    return hierarchy, state


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--plot", default=None, help="write the safety tasks' figure to this PNG")
    args = parser.parse_args(argv)
    hierarchy, state = build()
    # vehicle 10x heavier than the arm in the weighted pseudo-inverse (Eq. 2.41)
    solver = taskqp.STPIK(hierarchy, weights=np.r_[np.full(6, 10.0), np.ones(7)])
    log = taskqp.simulate(solver, state, args.duration)
    if args.plot:
        from taskqp.tools.plots import plot_set_based

        plot_set_based(
            log,
            ["ee_guard_distance", "joint6_guard_distance", "vehicle_minimum_altitude"],
            args.plot,
            units="m",
        )
    result = {
        "final_position_error_m": float(log.errors["ee_position"][-1]),
        "min_clearance_ee_m": float(np.nanmin(log.values["ee_guard_distance"])),
        "min_altitude_m": float(np.nanmin(log.values["vehicle_minimum_altitude"])),
        "median_step_us": float(np.median(log.solve_time) * 1e6),
    }
    for key, value in result.items():
        print(f"{key}: {value:.4g}")
    return result


if __name__ == "__main__":
    main()
