"""pink's weighted QP (one level, no priorities) as a solver with STPIK's interface, run on the
project's own Pinocchio model (``robot.model``: the free-flyer vehicle and the arm), so the
solver comparison can run it through :func:`taskqp.simulate` unchanged.

pink's velocity is Pinocchio's, i.e. taskqp's zeta = [nu1, nu2, qdot] (body-frame vehicle
twist, Eq. 2.15): no conversion. The hierarchy is mapped onto pink's tasks and limits as
:class:`taskqp.solvers.mink.adapter.MinkIK` maps it onto mink's:

- EndEffectorPose / EndEffectorPosition -> ``pink.tasks.FrameTask`` on ``ee`` (costs 1 on
  position and orientation, 0 on orientation for a position task); pink's gain (the fraction
  of the error removed in one step) is the CLIK gain times dt;
- VehicleAttitude -> a FrameTask on ``vehicle``, orientation costs on its body-frame x and y
  rotation errors only, target level at the current yaw;
- JointLimit -> the joint's limits at the safety thresholds, ``pink.limits.ConfigurationLimit``
  (gain 1, as mink and HQP); joints without a JointLimit task are unbounded;
- ObstacleDistance and MinimumAltitude (scalar set-based tasks) -> :class:`SetBasedLimit`, a
  pink limit written here: from the activation threshold on, the linearised next-step value
  ``sigma + J dq`` stays on the safe side of the safety threshold (gain 1, as mink's
  CollisionAvoidanceLimit with its detection distance at the activation threshold);
- the arm's velocity limits -> ``pink.limits.VelocityLimit``.

Other tasks raise TaskqpError.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import pinocchio as pin

from robots.rotations import rpy_to_rotation
from taskqp.errors import SolverError, TaskqpError
from taskqp.hierarchy.levels import Hierarchy
from taskqp.simulation import DEFAULT_DT
from taskqp.solvers.hqp.problem import evaluate
from taskqp.solvers.report import SolverReport
from tasks import (
    EndEffectorPose,
    EndEffectorPosition,
    JointLimit,
    MinimumAltitude,
    ObstacleDistance,
    Side,
    VehicleAttitude,
)

#: pink's Tikhonov term, as MinkIK's (its default 1e-12 lets DAQP fail near singularities).
PINK_DAMPING = 1e-8
_UNBOUNDED = 1e30  # above pink's 1e20 "has a limit" cut


def _set_based_limit_class(pink):
    """:class:`SetBasedLimit` on pink's Limit base (pink is imported lazily)."""

    class SetBasedLimit(pink.limits.Limit):
        """``G dq <= h`` keeping each crossed scalar set-based task at or beyond its safety
        threshold after the step: lower side -J dq <= sigma - sigma_s, upper side J dq <= sigma_s - sigma."""

        def __init__(self, robot, tasks) -> None:
            self.robot = robot
            self.tasks = list(tasks)

        def compute_qp_inequalities(self, configuration, dt):
            state = self.robot.state_from_configuration(configuration.q)
            rows, bounds = [], []
            for task in self.tasks:
                value = float(task.value(state)[0])
                side = task.thresholds.crossed(value)
                if side is None:
                    continue
                jacobian = np.asarray(task.jacobian(state), dtype=float)[0]
                safety = task.thresholds.safety(side)
                sign = -1.0 if side == Side.LOWER else 1.0
                rows.append(sign * jacobian)
                bounds.append(sign * (safety - value))
            if not rows:
                return None
            return np.array(rows), np.array(bounds)

    return SetBasedLimit


class PinkIK:
    """``PinkIK(hierarchy, dt=..., solver="daqp").solve(state, t) -> SolverReport``."""

    name = "pink"

    def __init__(
        self,
        hierarchy: Hierarchy,
        *,
        dt: float = DEFAULT_DT,
        solver: str = "daqp",
        damping: float = PINK_DAMPING,
    ) -> None:
        try:
            import pink
        except ImportError as err:
            raise TaskqpError("PinkIK needs pink: pip install pin-pink") from err
        self._pink = pink
        self.hierarchy = hierarchy
        self.robot = hierarchy.robot
        self.dt = float(dt)
        self.qp_solver = solver
        self.damping = float(damping)
        self.model = pin.Model(self.robot.model)  # a copy: its limits are the hierarchy's
        self.data = self.model.createData()
        offset = self.robot.arm_slice.start  # joint coordinates follow the vehicle's 7 (or none)
        lower = np.array(self.model.lowerPositionLimit)
        upper = np.array(self.model.upperPositionLimit)
        nq_vehicle = self.model.nq - self.robot.n_joints
        lower[nq_vehicle:], upper[nq_vehicle:] = -_UNBOUNDED, _UNBOUNDED
        self._tasks: list[tuple[Any, Any]] = []
        self._set_based: list[object] = []
        for task in (t for level in hierarchy.enabled_levels() for t in level):
            self._map(task, lower, upper, nq_vehicle)
        self.model.lowerPositionLimit, self.model.upperPositionLimit = lower, upper
        velocity = np.full(self.model.nv, _UNBOUNDED)
        vmax = self.robot.arm.velocity_limits
        velocity[offset:] = np.where(np.isfinite(vmax), vmax, _UNBOUNDED)
        self.limits = [
            pink.limits.ConfigurationLimit(self.model, config_limit_gain=1.0),
            pink.limits.VelocityLimit(self.model, velocity),
        ]
        if self._set_based:
            self.limits.append(_set_based_limit_class(pink)(self.robot, self._set_based))

    def _map(self, task, lower: np.ndarray, upper: np.ndarray, nq_vehicle: int) -> None:
        FrameTask = self._pink.tasks.FrameTask
        if isinstance(task, (EndEffectorPose, EndEffectorPosition)):
            alpha = min(float(np.max(task.gain)) * self.dt, 1.0)
            orientation = 1.0 if isinstance(task, EndEffectorPose) else 0.0
            self._tasks.append(
                (task, FrameTask("ee", position_cost=1.0, orientation_cost=orientation, gain=alpha))
            )
        elif isinstance(task, VehicleAttitude):
            alpha = min(float(np.max(task.gain)) * self.dt, 1.0)
            frame_task = FrameTask("vehicle", position_cost=0.0, orientation_cost=[1.0, 1.0, 0.0], gain=alpha)
            self._tasks.append((task, frame_task))
        elif isinstance(task, JointLimit):
            th = task.thresholds
            index = nq_vehicle + task.joint
            lower[index] = -_UNBOUNDED if th.lower_safety is None else th.lower_safety
            upper[index] = _UNBOUNDED if th.upper_safety is None else th.upper_safety
        elif isinstance(task, (ObstacleDistance, MinimumAltitude)) and task.dim == 1:
            self._set_based.append(task)
        else:
            raise TaskqpError(
                f"PinkIK cannot map task {task.name!r} ({type(task).__name__}); it maps EndEffectorPose, "
                "EndEffectorPosition, VehicleAttitude, JointLimit, ObstacleDistance and MinimumAltitude"
            )

    def _set_targets(self, state, t: float) -> None:
        for task, frame_task in self._tasks:
            desired, _ = task.reference(t)
            desired = np.asarray(desired, dtype=float)
            if isinstance(task, VehicleAttitude):
                target = pin.SE3(rpy_to_rotation([desired[0], desired[1], state.rpy[2]]), state.position)
            elif isinstance(task, EndEffectorPose):
                w, x, y, z = desired[3:]
                target = pin.SE3(pin.Quaternion(w, x, y, z).toRotationMatrix(), desired[:3])
            else:
                target = pin.SE3(self.robot.frame_pose(state)[1], desired[:3])
            frame_task.set_target(target)

    def solve(self, state, t: float = 0.0) -> SolverReport:
        """zeta_d for ``state`` from one pink.solve_ik call."""
        evaluation = evaluate(self.hierarchy, state, t, self.dt)  # errors and activations, for the report
        start = time.perf_counter()
        configuration = self._pink.Configuration(
            self.model, self.data, self.robot.configuration(state), copy_data=False
        )
        self._set_targets(state, t)
        try:
            zeta = self._pink.solve_ik(
                configuration,
                [m for _, m in self._tasks],
                self.dt,
                self.qp_solver,
                damping=self.damping,
                limits=self.limits,
            )
        except (self._pink.exceptions.PinkError, ValueError) as err:
            raise SolverError(
                f"pink found no solution ({self.qp_solver}): {err}", status=type(err).__name__
            ) from err
        elapsed = time.perf_counter() - start
        zeta = np.asarray(zeta, dtype=float)
        if zeta.shape != (self.robot.nv,) or not np.all(np.isfinite(zeta)):
            raise SolverError("pink produced no finite solution", status="NoSolutionFound")
        return SolverReport(
            zeta=zeta,
            solver=f"pink-{self.qp_solver}",
            active=evaluation.active,
            task_errors=evaluation.task_errors,
            time_s=elapsed,
        )


__all__ = ["PinkIK"]
