"""Any arm on a BlueROV2 Heavy, solved by STPIK at 100 Hz: the shared body of the per-arm
examples (jaco2_on_bluerov2.py, gen3_on_bluerov2.py, oberon7_on_bluerov2.py).

Safety first (the arm's joint limits, 5 cm inside them; a guard sphere kept 10 cm from the
end-effector), then the end-effector position along a straight line to a target, then a level
vehicle. ``--view`` serves a 3-D replay (viser, 127.0.0.1) until Ctrl-C; ``--export FILE``
writes it as a self-contained .html or an .mp4 (MuJoCo's offscreen renderer).
"""

from __future__ import annotations

import argparse

import numpy as np

import robots
import taskqp
import tasks
from taskqp.trajectories import Segment

#: The arm hangs under the front of the hull, its base z axis pointing down [m, rad].
MOUNT = robots.mount_from([0.25, 0.0, 0.15], [np.pi, 0.0, 0.0])


def build(arm: robots.Arm, q0, offset) -> tuple[taskqp.Hierarchy, robots.State]:
    """The hierarchy and the start state: the vehicle 5 m deep, the target ``offset`` [m] from
    the end-effector's start (NED: +z is down), reached in 4 s."""
    uvms = robots.UVMS(arm, vehicle=robots.bluerov2_heavy(), mount=MOUNT)
    state = uvms.state(position=[0.0, 0.0, 5.0], q=q0)
    start = uvms.frame_pose(state)[0]
    goal = start + np.asarray(offset, dtype=float)
    # a guard 13 cm beside the middle of the straight path: the path passes 9 cm from its surface
    side = np.cross(goal - start, [0.0, 0.0, 1.0])
    side /= np.linalg.norm(side)
    guard = tasks.Obstacle(0.5 * (start + goal) + 0.13 * side, radius=0.04, name="guard")
    safety = tasks.joint_limits(uvms, margin=0.05) + [tasks.ObstacleDistance(uvms, guard, "ee", minimum=0.10)]
    hierarchy = taskqp.Hierarchy(
        [
            safety,
            tasks.EndEffectorPosition(uvms, Segment(start, goal, duration=4.0), gain=2.0),
            tasks.VehicleAttitude(uvms),
        ]
    )
    return hierarchy, state


def run(arm: robots.Arm, q0, offset, argv: list[str] | None = None, *, description: str = "") -> dict:
    parser = argparse.ArgumentParser(description=description or __doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0, help="simulated time [s]")
    parser.add_argument("--view", action="store_true", help="serve a 3-D replay on 127.0.0.1 until Ctrl-C")
    parser.add_argument("--port", type=int, default=8080, help="port of the --view server")
    parser.add_argument("--export", default=None, help="write the replay to FILE (.html or .mp4)")
    args = parser.parse_args(argv)
    hierarchy, state = build(arm, q0, offset)
    robot = hierarchy.robot
    solver = taskqp.STPIK(hierarchy, weights=np.r_[np.full(6, 10.0), np.ones(robot.n_joints)])
    log = taskqp.simulate(solver, state, args.duration)
    limits = [name for name in log.thresholds if name.startswith("joint_limit")]
    depth = 0.0
    for name in limits:
        v, th = log.values[name][:, 0], log.thresholds[name]
        depth = max(
            depth,
            float(np.max(th.get("lower_safety", -np.inf) - v)),
            float(np.max(v - th.get("upper_safety", np.inf))),
        )
    result = {
        "arm": robot.arm.name,
        "final_position_error_m": float(log.errors["ee_position"][-1]),
        "min_clearance_m": float(np.nanmin(log.values["ee_guard_distance"])),
        "joint_limit_depth_past_safety": depth,
        "median_step_us": float(np.median(log.solve_time) * 1e6),
    }
    for key, value in result.items():
        print(f"{key}: {value:.4g}" if isinstance(value, float) else f"{key}: {value}")
    if args.export:
        from taskqp.viz.export import export_replay

        print(f"replay written to {export_replay(log, hierarchy, args.export)}")
    if args.view:
        from taskqp import viz

        viewer = viz.replay(log, hierarchy, port=args.port)
        print(f"replay at {viewer.url} (Ctrl-C to stop)")
        viewer.wait()
        viewer.close()
    return result
