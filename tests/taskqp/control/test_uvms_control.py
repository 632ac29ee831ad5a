"""The recursive regressor (Eq. 3.34-3.43) against RNEA, the UVMS adaptive law in numpy / VM / C,
and the closed stack (STPIK -> references -> dynamic control -> allocation -> coupled plant)."""

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

import robots
import taskqp
from robots.actuation.actuators import IdealThrusters
from robots.actuation.joint_motors import JointMotors
from robots.actuation.thrusters import ThrusterLayout, bluerov2_heavy_layout
from robots.dynamics import UVMSDynamics, UVMSPlant
from robots.rotations import rotation_to_quaternion_unchecked
from taskqp.control import PID, VelocityPI, compile_function, find_compiler
from taskqp.control.joint_control import ComputedTorque, JointPID
from taskqp.control.recursive import (
    Chain,
    full_parameters,
    full_regressor,
    reduced_parameters,
    reduced_regressor,
)
from taskqp.control.stack import ClosedStack
from taskqp.control.tuning import adaptive_law
from taskqp.control.uvms_law import RecursiveAdaptiveLaw
from taskqp.trajectories import PoseTrajectory, Segment
from tasks import EndEffectorPose, EndEffectorPosition, JointLimit, VehicleAttitude

#: Y_bar theta against the vehicle rows of RNEA [N, N m].
REGRESSOR_TOL = 1e-9
#: numpy vs CasADi VM vs compiled C, one law step.
PARITY_TOL = 1e-10
#: EE pose error norm allowed while the closed stack tracks a 0.15 m, 6 s trapezoidal move [m + quaternion].
TRACKING_TOL = 0.03

needs_compiler = pytest.mark.skipif(find_compiler() is None, reason="no C compiler on this machine")
Q0 = np.array([0.0, 0.6, 0.0, 1.2, 0.0, 0.8, 0.0])


@pytest.fixture(scope="module")
def scene():
    vehicle = robots.girona500()
    robot = robots.UVMS(
        robots.arms.trident_arm_7dof(),
        vehicle=vehicle,
        mount=robots.mount_from([0.5, 0.0, 0.35], [0, np.pi / 2, 0]),
    )
    return vehicle, robot, Chain.from_uvms(robot)


def _buoyancy_forces(robot, vehicle, dynamics, configuration):
    """External buoyancy forces per Pinocchio joint (local frames), built independently of robots.dynamics."""
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, configuration)
    forces = [pin.Force.Zero() for _ in range(model.njoints)]
    up = lambda j, lift: -lift * data.oMi[j].rotation.T @ np.array([0.0, 0.0, 1.0])  # noqa: E731
    f = up(1, vehicle.buoyancy)
    forces[1] = pin.Force(f, np.cross(vehicle.r_b, f))
    for j, link in zip(range(2, model.njoints), dynamics.links):
        f = up(j, vehicle.rho * vehicle.gravity * link.volume)
        forces[j] = pin.Force(f, np.cross(link.cob, f))
    return forces


def _rnea_vehicle_wrenches(scene, seed: int, moving: bool):
    """(state, zeta, zeta_dot, tau_v of RNEA with gravity + buoyancy) for 10 random states; at rest
    unless ``moving``. Also returns the model's link volumes and centres of buoyancy."""
    vehicle, robot, _ = scene
    dynamics = UVMSDynamics(robot, vehicle)
    model = dynamics.rigid_model(gravity=True)
    data = model.createData()
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(10):
        state = robot.random_state(rng)
        zeta, zeta_dot = (
            (rng.normal(size=robot.nv), rng.normal(size=robot.nv)) if moving else (np.zeros(13),) * 2
        )
        fext = _buoyancy_forces(robot, vehicle, dynamics, state.configuration)
        cases.append(
            (state, zeta, zeta_dot, pin.rnea(model, data, state.configuration, zeta, zeta_dot, fext)[:6])
        )
    return cases, [link.volume for link in dynamics.links], [link.cob for link in dynamics.links]


def test_full_recursive_regressor_times_true_parameters_is_the_rnea_vehicle_wrench(scene):
    """Y_bar(q, R, zeta, zeta_dot) theta = tau_v of RNEA (gravity + buoyancy), random states."""
    vehicle, robot, chain = scene
    cases, volumes, cobs = _rnea_vehicle_wrenches(scene, 7, moving=True)
    theta = full_parameters(robot, vehicle, volumes, cobs)
    for state, zeta, zeta_dot, tau_v in cases:
        Y = full_regressor(chain, state.R_IB, state.q, zeta, zeta_dot, vehicle.gravity)
        np.testing.assert_allclose(Y @ theta, tau_v, rtol=0, atol=REGRESSOR_TOL)


def test_reduced_recursive_regressor_gives_the_static_vehicle_wrench(scene):
    """At rest, the reduced Y_bar (3.18 + 3.22 per link) with the restoring parameters is RNEA's tau_v."""
    vehicle, robot, chain = scene
    cases, volumes, cobs = _rnea_vehicle_wrenches(scene, 8, moving=False)
    theta = reduced_parameters(robot, vehicle, volumes, cobs)
    for state, _, _, tau_v in cases:
        np.testing.assert_allclose(
            reduced_regressor(chain, state.R_IB, state.q) @ theta, tau_v, rtol=0, atol=REGRESSOR_TOL
        )


def test_law_without_arm_knowledge_is_the_vehicle_adaptive_law(scene):
    """Dropping the arm's columns leaves exactly AdaptiveLaw with regressor (3.18)."""
    vehicle, _, chain = scene
    base = adaptive_law(vehicle)
    law = RecursiveAdaptiveLaw(chain, K_s=base.K_s, K_theta=base.K_theta, arm_knowledge=False)
    rng = np.random.default_rng(9)
    unit = lambda v: v / np.linalg.norm(v)  # noqa: E731
    ref = np.r_[rng.normal(size=3), unit(rng.normal(size=4)), rng.normal(size=6)]
    args = (rng.normal(size=3), unit(rng.normal(size=4)), rng.normal(size=6), ref)
    z = rng.normal(size=9)
    ours, theirs = law.step(*args, z, 0.01, q=Q0), base.step(*args, z, 0.01)
    np.testing.assert_allclose(ours.tau, theirs.tau, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ours.state, theirs.state, rtol=0, atol=1e-12)


@needs_compiler
def test_uvms_law_numpy_vm_and_compiled_agree(scene, tmp_path):
    """One law step: numpy, the CasADi VM and the compiled C give the same tau and theta_next."""
    vehicle, _, chain = scene
    base = adaptive_law(vehicle)
    law = RecursiveAdaptiveLaw(chain, K_s=base.K_s, K_theta=base.K_theta, lambda_p=0.7, lambda_o=1.3)
    p, quat, nu, ref = ca.SX.sym("p", 3), ca.SX.sym("Q", 4), ca.SX.sym("nu", 6), ca.SX.sym("ref", 13)
    q, z = ca.SX.sym("q", 7), ca.SX.sym("z", law.n_states)
    out = law.symbolic(p, quat, nu, ref, z, 0.01, q=q)
    function = ca.Function("uvms_law_test", [p, quat, nu, q, ref, z], [out.tau, out.state, out.error, out.s])
    vm = compile_function(function, compiler=None)
    compiled = compile_function(function, cache=tmp_path)
    assert (vm.backend, compiled.backend) == ("vm", "compiled")
    rng = np.random.default_rng(10)
    for _ in range(5):
        quat_v = rng.normal(size=4)
        quat_v /= np.linalg.norm(quat_v)
        quat_d = rng.normal(size=4)
        quat_d /= np.linalg.norm(quat_d)
        args = (rng.normal(size=3), quat_v, rng.normal(size=6), rng.uniform(-2, 2, 7))
        ref_v = np.r_[rng.normal(size=3), quat_d, rng.normal(size=6)]
        z_v = rng.normal(size=law.n_states)
        expected = law.step(args[0], args[1], args[2], ref_v, z_v, 0.01, q=args[3])
        for backend in (vm, compiled):
            got = [np.asarray(o).ravel() for o in backend(*args, ref_v, z_v)]
            for a, b in zip(got, expected):
                np.testing.assert_allclose(a, b, rtol=0, atol=PARITY_TOL)


def _stack(scene, hierarchy, backend="numpy", joints=None, law=None):
    vehicle, robot, chain = scene
    dynamics = UVMSDynamics(robot, vehicle, armature=[0.5] * 4 + [0.1] * 3)
    layout = bluerov2_heavy_layout()
    plant = UVMSPlant(
        dynamics,
        IdealThrusters(ThrusterLayout(3.0 * layout.positions, layout.directions), 150.0),
        JointMotors([80.0] * 7),
    )
    theta = reduced_parameters(
        robot, vehicle, [l.volume for l in dynamics.links], [l.cob for l in dynamics.links]
    )
    base = adaptive_law(vehicle)
    if law is None:
        law = RecursiveAdaptiveLaw(chain, K_s=base.K_s, K_theta=base.K_theta, theta0=theta)
    inertia = np.diag(dynamics.mass_matrix(robot.state(q=Q0).configuration))[6:]
    joints = (
        JointPID.tuned(inertia, bandwidth=10.0, integral_time=1.0)
        if joints is None
        else joints(dynamics, inertia)
    )
    return ClosedStack(taskqp.STPIK(hierarchy), plant, law, joints, plant_substeps=1, backend=backend)


def test_closed_stack_tracks_a_slow_end_effector_trajectory(scene):
    """STPIK at 100 Hz over the coupled plant: the EE pose error stays below TRACKING_TOL."""
    _, robot, _ = scene
    state = robot.state(q=Q0)
    p0, R0 = robot.frame_pose(state)
    target = PoseTrajectory(
        Segment(p0, p0 + np.array([0.1, 0.1, 0.05]), 5.0), rotation_to_quaternion_unchecked(R0)
    )
    hierarchy = taskqp.Hierarchy([[EndEffectorPose(robot, target)], [VehicleAttitude(robot)]])
    log = _stack(scene, hierarchy).run(state, 6.0)
    assert np.nanmax(log.task_errors["ee_pose"]) < TRACKING_TOL
    p_end, _ = target(6.0)[0][:3], None
    assert np.linalg.norm(log.ee_position[-1] - p_end) < TRACKING_TOL
    assert log.thrusters_saturated.max() == 0


def test_joint_limit_holds_in_the_dynamic_loop(scene):
    """A joint limit above an EE target that pulls past it: the measured joint never reaches its
    physical threshold, although the kinematic references alone would drive it there."""
    _, robot, _ = scene
    state = robot.state(q=Q0)
    limit = JointLimit(robot, 3, upper=1.4, activation_margin=0.05, physical_margin=0.05)
    q_far = Q0.copy()
    q_far[3] = 1.9
    goal = robot.frame_pose(robot.state(q=q_far))[0]  # vehicle at the origin: inertial = vehicle frame
    reach = lambda: EndEffectorPosition(robot, goal, gain=1.0, relative_to="vehicle")  # noqa: E731
    free = taskqp.simulate(taskqp.STPIK(taskqp.Hierarchy([[reach()]])), state, 5.0)
    assert free.q[:, 3].max() > limit.thresholds.upper_physical  # unconstrained, the joint goes past
    log = _stack(scene, taskqp.Hierarchy([[limit], [reach()]])).run(state, 5.0)
    assert log.q[:, 3].max() > limit.thresholds.upper_safety - 0.05  # the limit was reached
    assert log.q[:, 3].max() < limit.thresholds.upper_physical


VEHICLE_LAWS = {
    "recursive adaptive 3.44": None,
    "adaptive 3.18": lambda vehicle: adaptive_law(vehicle),
    "PID": lambda vehicle: PID(K_P=200.0, K_I=20.0, K_D=300.0, integral_limit=50.0),
    "velocity PI 3.47": lambda vehicle: VelocityPI(K_P=300.0, K_I=30.0, integral_limit=50.0),
}


@pytest.mark.parametrize("law", VEHICLE_LAWS)
def test_closed_stack_generated_sample_matches_numpy(scene, law):
    """With each vehicle law, the generated sample (law + PID + allocation + CasADi plant, on the VM)
    gives the numpy run's trajectory (Pinocchio plant)."""
    vehicle, robot, _ = scene
    state = robot.state(q=Q0)
    hierarchy = taskqp.Hierarchy([[VehicleAttitude(robot)]])
    make = VEHICLE_LAWS[law]
    runs = [
        _stack(scene, hierarchy, backend, law=None if make is None else make(vehicle)).run(state, 0.3)
        for backend in ("numpy", "vm")
    ]
    np.testing.assert_allclose(runs[0].final_x, runs[1].final_x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(runs[0].tau_c, runs[1].tau_c, rtol=0, atol=1e-7)


def test_computed_torque_runs_in_the_stack(scene):
    """The computed-torque joint controller holds the arm still where the hierarchy asks nothing."""
    _, robot, _ = scene
    state = robot.state(q=Q0)
    hierarchy = taskqp.Hierarchy([[VehicleAttitude(robot)]])
    log = _stack(scene, hierarchy, joints=lambda dyn, inertia: ComputedTorque(dyn, K_P=36.0, K_D=12.0)).run(
        state, 1.0
    )
    assert np.abs(log.q[-1] - Q0).max() < 1e-2


def test_closed_stack_takes_any_solver_object(scene):
    """HQP in place of STPIK (anything with solve(state, t) -> .zeta): the vehicle stays level."""
    _, robot, _ = scene
    state = robot.state(rpy=(0.05, -0.05, 0.0), q=Q0)
    hierarchy = taskqp.Hierarchy([[VehicleAttitude(robot)]])
    stack = _stack(scene, hierarchy)
    stack = ClosedStack(taskqp.HQP(hierarchy), stack.plant, stack.law, stack.joints)
    log = stack.run(state, 1.0)
    assert np.abs(robots.State(log.position[-1], log.quaternion[-1], log.q[-1]).rpy[:2]).max() < 0.05
    assert log.task_errors["vehicle_attitude"][-1] < log.task_errors["vehicle_attitude"][0]
