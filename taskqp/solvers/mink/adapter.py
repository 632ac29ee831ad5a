"""mink's weighted QP (one level, no priorities) as a solver with STPIK's interface, so the
solver comparison can run it through :func:`taskqp.simulate` unchanged.

A taskqp hierarchy is mapped onto mink's own tasks and limits, on the MuJoCo model of the
robot (:mod:`taskqp.solvers.mink.mujoco_model`):

- EndEffectorPose / EndEffectorPosition -> ``mink.FrameTask`` on the ``ee`` site (costs 1 on
  position and orientation, 0 on orientation for a position task); mink's gain alpha (the
  fraction of the error removed in one step) is the CLIK gain times dt;
- VehicleAttitude -> a FrameTask on the vehicle body, orientation costs on its body-frame x
  and y rotation errors only (roll and pitch to first order), target level at the current yaw;
- JointLimit -> the MJCF joint ranges at the safety thresholds, ``mink.ConfigurationLimit``;
- ObstacleDistance (a sphere obstacle, fixed) and MinimumAltitude (a flat seabed, vehicle
  frame) -> ``mink.CollisionAvoidanceLimit`` between a 1 mm sphere at the robot point and the
  obstacle sphere / seabed plane, keeping the safety threshold, detected from the activation
  threshold on;
- the arm's velocity limits -> ``mink.VelocityLimit``.

Every limit uses gain 1 (the next-step value may reach its bound, as in HQP). Other tasks
raise TaskqpError. The mapping is rebuilt when the hierarchy changes (``hierarchy.version``: a
task enabled or disabled, added or removed); obstacles are read then, so they must not move.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from robots.rotations import rpy_to_rotation
from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.solvers.base import DEFAULT_DT
from taskqp.solvers.evaluation import Evaluator
from taskqp.solvers.mink.mujoco_model import CollisionSphere, qpos_of, robot_model, zeta_from_qvel
from taskqp.solvers.report import SolverReport
from tasks import (
    EndEffectorPose,
    EndEffectorPosition,
    JointLimit,
    MinimumAltitude,
    ObstacleDistance,
    VehicleAttitude,
)
from tasks.seabed import FlatSeabed

#: Radius [m] of the sphere standing for a robot point in MuJoCo's distance queries.
POINT_RADIUS = 1e-3
#: mink's Tikhonov term. Its default, 1e-12, makes DAQP fail on stretched (near-singular)
#: arms; 1e-8 does not, and changes the step by ~1e-8 elsewhere.
MINK_DAMPING = 1e-8


class MinkIK:
    """``MinkIK(hierarchy, dt=..., solver="daqp").solve(state, t) -> SolverReport``."""

    name = "mink"

    def __init__(
        self,
        hierarchy: Hierarchy,
        *,
        dt: float = DEFAULT_DT,
        solver: str = "daqp",
        damping: float = MINK_DAMPING,
    ) -> None:
        try:
            import mink
        except ImportError as err:
            raise TaskqpError("MinkIK needs mink and mujoco: pip install mink") from err
        self._mink = mink
        if not isinstance(hierarchy, Hierarchy):
            raise TaskqpError(f"MinkIK needs a taskqp.Hierarchy, got {type(hierarchy).__name__}")
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        self.dt = float(dt)
        self.qp_solver = solver
        self.damping = float(damping)
        self._evaluator = Evaluator(hierarchy, set_based="bounds", dt=self.dt)
        self._build()

    def _build(self) -> None:
        """Map the enabled tasks onto a MuJoCo model, mink tasks and limits (module docstring)."""
        mink = self._mink
        self._version = self.hierarchy.version
        self._tasks: list[tuple[Any, Any]] = []  # (taskqp task, mink task)
        ranges: list[tuple[float, float] | None] = [None] * self.robot.n_joints
        spheres: list[CollisionSphere] = []
        pairs: list[tuple[str, str, Any]] = []
        environment: list[str] = []
        for task in (t for level in self.hierarchy.enabled_levels() for t in level):
            self._map(task, ranges, spheres, pairs, environment)
        self.model = robot_model(
            self.robot,
            joint_ranges=ranges,
            spheres=spheres,
            environment_mjcf=self._environment_body(environment),
        )
        self.configuration = mink.Configuration(self.model)
        names = [f"joint{j + 1}" for j in range(self.robot.n_joints)]
        finite = {n: v for n, v in zip(names, self.robot.arm.velocity_limits) if np.isfinite(v)}
        self.limits = [mink.ConfigurationLimit(self.model, gain=1.0), mink.VelocityLimit(self.model, finite)]
        for point, obstacle, task in pairs:
            th = task.thresholds
            self.limits.append(
                mink.CollisionAvoidanceLimit(
                    self.model,
                    [([point], [obstacle])],
                    gain=1.0,
                    minimum_distance_from_collisions=th.lower_safety - POINT_RADIUS,
                    collision_detection_distance=th.lower_activation - POINT_RADIUS,
                )
            )

    # ------------------------------------------------------------------ mapping
    def _map(self, task, ranges, spheres, pairs, environment) -> None:
        mink = self._mink
        if isinstance(task, (EndEffectorPose, EndEffectorPosition)):
            alpha = min(float(np.max(task.gain)) * self.dt, 1.0)
            orientation = 1.0 if isinstance(task, EndEffectorPose) else 0.0
            self._tasks.append(
                (
                    task,
                    mink.FrameTask("ee", "site", position_cost=1.0, orientation_cost=orientation, gain=alpha),
                )
            )
        elif isinstance(task, VehicleAttitude):
            alpha = min(float(np.max(task.gain)) * self.dt, 1.0)
            self._tasks.append(
                (
                    task,
                    mink.FrameTask(
                        "vehicle", "body", position_cost=0.0, orientation_cost=[1.0, 1.0, 0.0], gain=alpha
                    ),
                )
            )
        elif isinstance(task, JointLimit):
            th = task.thresholds
            ranges[task.joint] = (
                -1e10 if th.lower_safety is None else th.lower_safety,
                1e10 if th.upper_safety is None else th.upper_safety,
            )
        elif isinstance(task, ObstacleDistance) and task.thresholds.upper_safety is None:
            point = f"{task.name}_point"
            spheres.append(
                CollisionSphere(
                    point,
                    POINT_RADIUS,
                    (0.0, 0.0, 0.0) if task.point is None else tuple(task.point),
                    task.frame,
                )
            )
            c = task.obstacle.centre
            radius = max(task.obstacle.radius, POINT_RADIUS)
            environment.append(
                f'<geom name="{task.name}_obstacle" type="sphere" size="{radius:.17g}" '
                f'pos="{c[0]:.17g} {c[1]:.17g} {c[2]:.17g}"/>'
            )
            pairs.append((point, f"{task.name}_obstacle", task))
        elif (
            isinstance(task, MinimumAltitude)
            and isinstance(task.seabed, FlatSeabed)
            and task.frame == "vehicle"
            and task.point is None
        ):
            point = f"{task.name}_point"
            spheres.append(CollisionSphere(point, POINT_RADIUS, (0.0, 0.0, 0.0), "vehicle"))
            depth = task.seabed.depth(0.0, 0.0)
            # NED: the seabed plane z = depth, its free side (local +z) pointing up (-z)
            environment.append(
                f'<geom name="{task.name}_seabed" type="plane" size="0 0 1" pos="0 0 {depth:.17g}" quat="0 1 0 0"/>'
            )
            pairs.append((point, f"{task.name}_seabed", task))
        else:
            raise TaskqpError(
                f"MinkIK cannot map task {task.name!r} ({type(task).__name__}); it maps EndEffectorPose, "
                f"EndEffectorPosition, "
                "VehicleAttitude, JointLimit, ObstacleDistance (lower bound) and MinimumAltitude (flat "
                "seabed, vehicle frame)"
            )

    @staticmethod
    def _environment_body(geoms: list[str]) -> str:
        # a mocap body, so that mink's collision filter does not drop its pairs with bodies
        # attached to the world (it skips parent-child pairs)
        return '<body name="environment" mocap="true">\n' + "\n".join(geoms) + "\n</body>" if geoms else ""

    def _set_targets(self, state, t: float) -> None:
        mink = self._mink
        for task, frame_task in self._tasks:
            if isinstance(task, VehicleAttitude):
                desired, _ = task.reference(t)
                R = rpy_to_rotation([desired[0], desired[1], state.rpy[2]])
                frame_task.set_target(
                    mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(R), state.position)
                )
                continue
            desired, _ = task.reference(t)
            desired = np.asarray(desired, dtype=float)
            if isinstance(task, EndEffectorPose):
                w, x, y, z = desired[3:]
                rotation = mink.SO3(wxyz=np.array([w, x, y, z]))
            else:
                rotation = mink.SO3.from_matrix(self.robot.frame_pose(state)[1])
            frame_task.set_target(mink.SE3.from_rotation_and_translation(rotation, desired[:3]))

    # ------------------------------------------------------------------ public
    def solve(self, state, t: float = 0.0) -> SolverReport:
        """zeta_d for ``state`` from one mink.solve_ik call.

        Args:
            state: the robot state.
            t: time [s] on the references' clock.

        Returns:
            The :class:`~taskqp.solvers.report.SolverReport` (``zeta`` (nv,) [m/s, rad/s]).

        Raises:
            SolverError: mink found no solution or returned a non-finite one.
        """
        if self.hierarchy.version != self._version:
            self._build()
        evaluation = self._evaluator.evaluate(state, t)  # errors and activations, for the report
        start = time.perf_counter()
        self.configuration.update(qpos_of(self.robot, state))
        self._set_targets(state, t)
        try:
            qvel = self._mink.solve_ik(
                self.configuration,
                [m for _, m in self._tasks],
                self.dt,
                self.qp_solver,
                damping=self.damping,
                limits=self.limits,
            )
        except self._mink.exceptions.NoSolutionFound as err:
            raise SolverError(
                f"mink found no solution ({self.qp_solver}): {err}", status="NoSolutionFound"
            ) from err
        zeta = zeta_from_qvel(self.robot, state, qvel)
        elapsed = time.perf_counter() - start
        if not np.all(np.isfinite(zeta)):
            raise SolverError("mink produced a non-finite solution")
        return SolverReport(
            zeta=zeta,
            solver=f"mink-{self.qp_solver}",
            active=evaluation.active,
            task_errors=evaluation.task_errors,
            time_s=elapsed,
        )


__all__ = ["MinkIK"]
