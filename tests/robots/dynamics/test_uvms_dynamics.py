"""The coupled UVMS model (robots.dynamics) against Pinocchio, the vehicle plant and a conservation law."""

import numpy as np
import pinocchio as pin
import pytest

import robots
from robots.actuation.actuators import DirectWrench
from robots.actuation.joint_motors import JointMotors
from robots.arm import LinkInertia
from robots.dynamics import HydrodynamicSwitches, LinkHydrodynamics, UVMSDynamics, UVMSPlant
from robots.errors import TaskqpError

#: Agreement with Pinocchio's RNEA / ABA of the same rigid system [N, N m] and [m/s^2, rad/s^2].
RIGID_TOL = 1e-10
#: Agreement with the vehicle plant when the arm is massless (state after 2 s).
REDUCTION_TOL = 1e-12
#: Relative kinetic-energy drift allowed per simulated second with RK4 at 5 ms (no damping,
#: restoring or input); the experiment/benchmark state the drift over 100 s.
ENERGY_DRIFT_PER_S = 1e-8


def _uvms(vehicle, arm=None):
    arm = robots.arms.trident_arm_7dof() if arm is None else arm
    return robots.UVMS(arm, vehicle=vehicle, mount=robots.mount_from([0.4, 0.0, 0.3], [np.pi, 0.0, 0.0]))


@pytest.mark.parametrize("gravity", [False, True])
def test_rigid_model_matches_pinocchio_rnea_and_aba(gravity):
    """With the hydrodynamics off, inverse and forward dynamics are Pinocchio's RNEA and ABA."""
    vehicle = robots.girona500()
    robot = _uvms(vehicle)
    dynamics = UVMSDynamics(robot, vehicle, switches=HydrodynamicSwitches.rigid(gravity=gravity))
    model = dynamics.rigid_model(gravity)
    data = model.createData()
    rng = np.random.default_rng(1)
    for _ in range(10):
        configuration = robot.random_state(rng).configuration
        zeta, zeta_dot = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
        tau = pin.rnea(model, data, configuration, zeta, zeta_dot)
        np.testing.assert_allclose(
            dynamics.inverse_dynamics(configuration, zeta, zeta_dot), tau, rtol=0, atol=RIGID_TOL
        )
        np.testing.assert_allclose(
            dynamics.acceleration(configuration, zeta, tau),
            pin.aba(model, data, configuration, zeta, tau),
            rtol=0,
            atol=RIGID_TOL,
        )


def test_massless_arm_reduces_to_the_vehicle_plant():
    """A massless arm without hydrodynamics leaves the vehicle exactly as the vehicle plant moves it."""
    vehicle = robots.bluerov2_heavy()
    base = robots.arms.trident_arm_7dof()
    rows = base.dh_rows
    massless = robots.Arm.from_dh(rows, links=[LinkInertia(0.0, np.zeros(3), np.zeros((3, 3)))] * 7)
    robot = _uvms(vehicle, massless)
    dry = [LinkHydrodynamics(0.0, np.zeros(3))] * 7
    plant = UVMSPlant(UVMSDynamics(robot, vehicle, dry, armature=0.05))
    reference = robots.Plant(vehicle, DirectWrench())
    current = np.array([0.2, -0.1, 0.05])
    x = plant.initial_state((0.1, 0.0, 0.5), (0.1, -0.2, 0.3), nu=[0.1, 0.0, 0.05, 0.02, -0.01, 0.03])
    y = reference.initial_state((0.1, 0.0, 0.5), (0.1, -0.2, 0.3), nu=[0.1, 0.0, 0.05, 0.02, -0.01, 0.03])
    rng = np.random.default_rng(2)
    for _ in range(200):
        wrench = rng.normal(scale=5.0, size=6)
        x = plant.step(x, np.concatenate((wrench, np.zeros(7))), current, 0.01)
        y = reference.step(y, wrench, current, 0.01)
    np.testing.assert_allclose(x[:13], y, rtol=0, atol=REDUCTION_TOL)
    np.testing.assert_array_equal(x[plant.q_slice], 0.0)


def test_kinetic_energy_is_conserved_without_damping_restoring_or_input():
    """Rigid bodies plus added mass, no damping, restoring or input: T stays constant (RK4 drift bound)."""
    vehicle = robots.girona500()
    robot = _uvms(vehicle)
    plant = UVMSPlant(UVMSDynamics(robot, vehicle, switches=HydrodynamicSwitches.conservative()))
    rng = np.random.default_rng(3)
    x = plant.initial_state(
        q=rng.uniform(-1.0, 1.0, 7), nu=rng.normal(scale=0.2, size=6), qdot=rng.normal(scale=0.3, size=7)
    )
    energy0 = plant.kinetic_energy(x)
    dt, seconds = 0.005, 4.0
    u = np.zeros(13)
    for _ in range(int(seconds / dt)):
        x = plant.step(x, u, np.zeros(3), dt)
    drift = abs(plant.kinetic_energy(x) - energy0) / energy0
    assert drift < ENERGY_DRIFT_PER_S * seconds
    assert energy0 > 0.1  # the bodies really move


def test_link_buoyancy_and_weight_are_the_generalized_gravity_of_the_net_mass():
    """Links with centre of buoyancy at the centre of mass feel the weight of (m - rho V) only."""
    vehicle = robots.girona500()
    robot = _uvms(vehicle)
    full = UVMSDynamics(robot, vehicle, switches=HydrodynamicSwitches(True, False, False, False, True, False))
    dynamics = UVMSDynamics(robot, vehicle, switches=HydrodynamicSwitches.rigid(gravity=True))
    model = dynamics.rigid_model(True)
    model.inertias[1] = pin.Inertia.Zero()
    for j, link in zip(range(2, model.njoints), full.links):
        inertia = model.inertias[j]
        model.inertias[j] = pin.Inertia(
            inertia.mass - vehicle.rho * link.volume, inertia.lever, inertia.inertia
        )
    configuration = robot.random_state(np.random.default_rng(4)).configuration
    np.testing.assert_allclose(
        full.link_restoring(configuration),
        pin.computeGeneralizedGravity(model, model.createData(), configuration),
        rtol=0,
        atol=RIGID_TOL,
    )


def test_link_drag_opposes_the_motion_through_the_water():
    """The links' drag dissipates: its power on a moving arm is negative, zero at rest."""
    vehicle = robots.girona500()
    robot = _uvms(vehicle)
    drag_only = UVMSDynamics(
        robot, vehicle, switches=HydrodynamicSwitches(False, False, False, False, False, True)
    )
    rigid = UVMSDynamics(robot, vehicle, switches=HydrodynamicSwitches.rigid())
    configuration = robot.random_state(np.random.default_rng(5)).configuration
    zeta = np.r_[np.zeros(6), np.full(7, 0.5)]
    generalized = drag_only.bias(configuration, zeta, np.zeros(3)) - rigid.bias(
        configuration, zeta, np.zeros(3)
    )
    assert generalized @ zeta > 0.0  # on the left-hand side: the drag removes energy
    np.testing.assert_allclose(
        drag_only.bias(configuration, np.zeros(13), np.zeros(3)), np.zeros(13), atol=1e-12
    )


def test_joint_motors_saturate_and_report():
    """Torques beyond the limits are clipped and counted."""
    motors = JointMotors([1.0, 2.0, 3.0])
    tau, saturated = motors.command(np.array([0.5, -2.5, 4.0]))
    np.testing.assert_array_equal(tau, [0.5, -2.0, 3.0])
    assert saturated == 2
    with pytest.raises(TaskqpError, match="torque_limits"):
        JointMotors([1.0, 0.0])


def test_dynamics_rejects_a_robot_built_without_the_vehicle():
    """The free flyer must carry the vehicle's inertia."""
    with pytest.raises(TaskqpError, match="free-flyer inertia"):
        UVMSDynamics(robots.UVMS(robots.arms.trident_arm_7dof()), robots.girona500())
