"""Every task's Jacobian against central differences stepping on the manifold (robot.integrate).

One registry of task factories covers the whole library; each case runs on 20 seeded random
states of the fixed-base Jaco2 and of the floating UVMS (vehicle tasks on the UVMS only).
Obstacles and camera targets move between states and stay frozen during each difference.
"""

from collections.abc import Callable
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest
from helpers import FD_STEP, FD_TOL, N_RANDOM_CONFIGURATIONS, seeded_states

import tasks

#: Relative part of the finite-difference tolerance (Euler-rate rows grow like 1/cos(pitch)).
FD_RTOL = 1e-6


class Scene:
    """The environment shared by the cases: moving obstacles and target, a sloped height map."""

    def __init__(self) -> None:
        self.obstacle = tasks.Obstacle([0.5, 0.5, 0.5], radius=0.2, name="moving_sphere")
        self._tracked = np.array([-0.5, 0.3, 0.8])
        self.tracked = tasks.Obstacle(lambda: self._tracked, radius=0.1, name="tracked_sphere")
        self.target = np.array([2.0, -1.0, 0.5])
        x = np.linspace(-4.0, 4.0, 17)
        y = np.linspace(-4.0, 4.0, 13)
        X, Y = np.meshgrid(x, y, indexing="ij")
        self.height_map = tasks.HeightMap(x, y, 3.0 + 0.3 * X - 0.2 * Y + 0.2 * np.sin(2.0 * X) * np.cos(Y))
        self.flat = tasks.FlatSeabed(4.0)
        self.perceived = {"ball": tasks.Sphere("ball", [0.4, -0.3, 0.6], 0.1)}
        # the perceived scene a task looks obstacles up in (a new snapshot at each move)
        self.view = SimpleNamespace(obstacle=self.perceived.get)

    def move(self, rng: np.random.Generator) -> None:
        """Move the obstacles and the camera target (then frozen while differencing)."""
        self.obstacle.move_to(rng.uniform(-2.0, 2.0, 3))
        self._tracked = rng.uniform(-2.0, 2.0, 3)
        self.target[:] = rng.uniform(-3.0, 3.0, 3)
        self.perceived["ball"] = self.perceived["ball"].moved_to(rng.uniform(-2.0, 2.0, 3))


def _watched(robot, name: str) -> tasks.WatchedPoint:
    """A watched point of one shared PointKinematics (the planner's wrist and upper-arm points)."""
    points = (tasks.RobotPoint("wrist", "joint6"), tasks.RobotPoint("joint3", "joint3", (0.0, 0.0, -0.205)))
    return tasks.PointKinematics(robot, points).watch(name)


def _moving_frame(robot) -> str:
    """A frame that moves: the vehicle body, or a link of the fixed-base arm."""
    return "vehicle" if robot.floating else "link2"


@dataclass(frozen=True)
class Case:
    name: str
    make: Callable
    floating_only: bool = False


IDENTITY = (1.0, 0.0, 0.0, 0.0)
CASES = [
    Case("ee_position", lambda r, s: tasks.EndEffectorPosition(r, np.zeros(3))),
    Case("ee_orientation", lambda r, s: tasks.EndEffectorOrientation(r, IDENTITY)),
    Case("ee_pose", lambda r, s: tasks.EndEffectorPose(r, (np.zeros(3), IDENTITY))),
    Case(
        "ee_position_in_body",
        lambda r, s: tasks.EndEffectorPosition(r, np.zeros(3), relative_to=_moving_frame(r)),
    ),
    Case(
        "ee_orientation_in_body",
        lambda r, s: tasks.EndEffectorOrientation(r, IDENTITY, relative_to=_moving_frame(r)),
    ),
    Case(
        "ee_pose_in_body",
        lambda r, s: tasks.EndEffectorPose(r, (np.zeros(3), IDENTITY), relative_to=_moving_frame(r)),
    ),
    Case(
        "link_point_position",
        lambda r, s: tasks.FramePosition(r, np.zeros(3), "link4", point=[0.05, -0.02, 0.1]),
    ),
    Case("vehicle_position", lambda r, s: tasks.VehiclePosition(r, np.zeros(3)), floating_only=True),
    Case("vehicle_orientation", lambda r, s: tasks.VehicleOrientation(r, IDENTITY), floating_only=True),
    Case("vehicle_pose", lambda r, s: tasks.VehiclePose(r, (np.zeros(3), IDENTITY)), floating_only=True),
    Case("vehicle_attitude", lambda r, s: tasks.VehicleAttitude(r), floating_only=True),
    Case("vehicle_heading", lambda r, s: tasks.VehicleHeading(r, (0.0, 0.0)), floating_only=True),
    Case("vehicle_depth", lambda r, s: tasks.VehicleDepth(r, 2.0), floating_only=True),
    Case(
        "vehicle_velocity_inertial",
        lambda r, s: tasks.VehicleVelocity(r, np.ones(6), frame="inertial"),
        floating_only=True,
    ),
    Case("roll_limit", lambda r, s: tasks.RollLimit(r, -0.3, 0.3), floating_only=True),
    Case("pitch_limit", lambda r, s: tasks.PitchLimit(r, -0.3, 0.3), floating_only=True),
    Case("yaw_limit", lambda r, s: tasks.YawLimit(r, -2.5, 2.5), floating_only=True),
    Case("altitude_flat", lambda r, s: tasks.Altitude(r, s.flat, 1.0)),
    Case("altitude_height_map", lambda r, s: tasks.Altitude(r, s.height_map, 1.0)),
    Case(
        "minimum_altitude_ee_height_map",
        lambda r, s: tasks.MinimumAltitude(r, s.height_map, 0.5, frame="ee", point=[0, 0, 0.1]),
    ),
    Case("field_of_view", lambda r, s: tasks.FieldOfView(r, lambda: s.target)),
    Case(
        "field_of_view_cone_offset",
        lambda r, s: tasks.FieldOfViewCone(
            r, lambda: s.target, 0.4, frame="link5", axis=[1, 1, 0], camera_point=[0, 0.05, 0]
        ),
    ),
    Case("joint_limit", lambda r, s: tasks.JointLimit(r, 1, -2.0, 2.0)),
    Case("obstacle_ee_moving", lambda r, s: tasks.ObstacleDistance(r, s.obstacle)),
    Case(
        "obstacle_link_point_tracked",
        lambda r, s: tasks.ObstacleDistance(r, s.tracked, "link3", point=[0.0, 0.1, 0.2]),
    ),
    Case(
        "obstacle_vehicle_centre",
        lambda r, s: tasks.ObstacleDistance(r, s.obstacle, "vehicle", minimum=0.5),
        floating_only=True,
    ),
    Case(
        "obstacle_box",
        lambda r, s: tasks.ObstacleDistance(
            r, tasks.Box("crate", [0.3, 0.2, 0.5], [0.1, 0.15, 0.2]), "joint6"
        ),
    ),
    Case(
        "obstacle_sphere_shape_point",
        lambda r, s: tasks.ObstacleDistance(
            r, tasks.Sphere("ball", [0.2, -0.4, 0.3], 0.1), "link4", point=[0.05, 0.0, 0.1]
        ),
    ),
    Case(
        "obstacle_plane",
        lambda r, s: tasks.ObstacleDistance(r, tasks.Plane("slope", [0, 0, 0.2], [0.1, 0.2, 1.0]), "ee"),
    ),
    Case(
        "obstacle_in_scene_watched_point",
        lambda r, s: tasks.ObstacleDistance(r, "ball", _watched(r, "joint3"), scene=s.view),
    ),
    Case("virtual_wall", lambda r, s: tasks.VirtualWall(r, [0, 0, 1.0], [1, 0, 1.2], [0, 1, 0.9])),
    Case(
        "virtual_wall_attached",
        lambda r, s: tasks.VirtualWall(
            r, [0, 0, 0.1], [1, 0, 0.1], [0, 1, 0.2], "joint6", attached_to=_moving_frame(r)
        ),
    ),
    Case(
        "self_hit_watched_points",
        lambda r, s: tasks.SelfHit(r, _watched(r, "wrist"), _watched(r, "joint3")),
    ),
    Case("manipulability_limit", lambda r, s: tasks.ManipulabilityLimit(r, 0.01)),
    Case("manipulability_gradient", lambda r, s: tasks.ManipulabilityGradient(r)),
    Case("self_hit", lambda r, s: tasks.SelfHit(r, "ee", "joint3")),
    Case(
        "self_hit_points",
        lambda r, s: tasks.SelfHit(r, "link6", "link2", point_a=[0, 0, 0.05], point_b=[0.03, 0, 0]),
    ),
]

PARAMS = [
    pytest.param(kind, case, id=f"{kind}-{case.name}")
    for kind in ("fixed", "floating")
    for case in CASES
    if kind == "floating" or not case.floating_only
]


def numerical_task_jacobian(task, state, h: float = FD_STEP) -> np.ndarray:
    """Central differences of task.value along each velocity direction, on the manifold."""
    robot = task.robot
    columns = []
    for k in range(robot.nv):
        e = np.zeros(robot.nv)
        e[k] = 1.0
        plus, minus = task.value(robot.integrate(state, e, h)), task.value(robot.integrate(state, e, -h))
        columns.append(task.value_difference(plus, minus) / (2.0 * h))
    return np.array(columns).T


@pytest.mark.parametrize(("kind", "case"), PARAMS)
def test_task_jacobian_matches_finite_differences(request, kind, case):
    """The task's analytic Jacobian equals central differences on SE(3) x R^n at 20 seeded states."""
    robot = request.getfixturevalue("jaco2" if kind == "fixed" else "uvms")
    scene = Scene()
    task = case.make(robot, scene)
    rng = np.random.default_rng(len(case.name))
    for state in seeded_states(robot, N_RANDOM_CONFIGURATIONS, seed=len(case.name)):
        scene.move(rng)
        J = task.jacobian(state)
        assert J.shape == (task.dim, robot.nv)
        np.testing.assert_allclose(
            J, numerical_task_jacobian(task, state), rtol=FD_RTOL, atol=FD_TOL, err_msg=task.name
        )


def test_registry_covers_every_exported_task_class(uvms):
    """Each task class exported by `tasks` has at least one finite-difference case."""
    covered = {type(case.make(uvms, Scene())) for case in CASES}
    exported = [getattr(tasks, n) for n in tasks.__all__]
    task_classes = {c for c in exported if isinstance(c, type) and issubclass(c, tasks.Task)}
    missing = {c.__name__ for c in task_classes if not any(issubclass(done, c) for done in covered)}
    assert not missing
