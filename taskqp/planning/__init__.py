"""Set-based task-constrained motion planning (thesis chapter 5): a global planner (OMPL
RRT-Connect in the end-effector's Cartesian space + the IK-check) and the STPIK local planner,
with re-planning in the background (Algorithm 2).

Modules: :mod:`~taskqp.planning.scene` (obstacles, walls, workspace), :mod:`~.perception`
(scripted obstacle poses), :mod:`~.suite` (the §5.2 task list as a hierarchy),
:mod:`~.cartesian` (motion planner), :mod:`~.trajectory` (time law), :mod:`~.ik_check`,
:mod:`~.global_planner`, :mod:`~.replanning` (Algorithm 2), :mod:`~.background` (its
process), :mod:`~.local_loop` (the 100 Hz loop), :mod:`~.margins` (independent checks). The
distance tasks and shapes live in :mod:`tasks.distance` and :mod:`tasks.shapes`.
"""

from taskqp.planning.background import BackgroundPlanner
from taskqp.planning.cartesian import (
    CartesianConfig,
    CartesianPath,
    CartesianPlanner,
    KeepOut,
    path_clearance,
)
from taskqp.planning.global_planner import Attempt, GlobalPlanner, PlannerConfig, PlanResult
from taskqp.planning.ik_check import IKCheck, IKCheckConfig, IKCheckResult
from taskqp.planning.local_loop import (
    HandOver,
    LoopConfig,
    RunResult,
    TrajectorySwitch,
    run_combined,
    run_stpik_alone,
)
from taskqp.planning.perception import ObstacleTrack, ScriptedPerception
from taskqp.planning.replanning import (
    DeltaTEstimator,
    Observation,
    ReplanConfig,
    Replanner,
    Reply,
    Violation,
    find_violation,
)
from taskqp.planning.scene import Box, Plane, Scene, SceneView, Solid, Sphere, Workspace, densify
from taskqp.planning.suite import JACO2_POINTS, SUITES, Limits, SuiteTasks, TaskSuite, build_suite
from taskqp.planning.trajectory import Trajectory, TrapezoidalProfile, time_parametrise

__all__ = [
    "JACO2_POINTS",
    "SUITES",
    "Attempt",
    "BackgroundPlanner",
    "Box",
    "CartesianConfig",
    "CartesianPath",
    "CartesianPlanner",
    "DeltaTEstimator",
    "GlobalPlanner",
    "HandOver",
    "IKCheck",
    "IKCheckConfig",
    "IKCheckResult",
    "KeepOut",
    "Limits",
    "LoopConfig",
    "Observation",
    "ObstacleTrack",
    "PlanResult",
    "Plane",
    "PlannerConfig",
    "ReplanConfig",
    "Replanner",
    "Reply",
    "RunResult",
    "Scene",
    "SceneView",
    "ScriptedPerception",
    "Solid",
    "Sphere",
    "SuiteTasks",
    "TaskSuite",
    "Trajectory",
    "TrajectorySwitch",
    "TrapezoidalProfile",
    "Violation",
    "Workspace",
    "build_suite",
    "densify",
    "find_violation",
    "path_clearance",
    "run_combined",
    "run_stpik_alone",
    "time_parametrise",
]
