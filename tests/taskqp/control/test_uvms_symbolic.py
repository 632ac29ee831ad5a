"""The CasADi coupled plant (taskqp.control.uvms_symbolic) against the Pinocchio one (robots.dynamics)."""

import casadi as ca
import numpy as np
import pytest

import robots
from robots.actuation.actuators import DirectWrench, ThrusterDynamics
from robots.actuation.joint_motors import JointMotors
from robots.dynamics import HydrodynamicSwitches, UVMSDynamics, UVMSPlant
from taskqp.control.uvms_symbolic import SymbolicUVMSPlant

#: d/dt of the state, symbolic vs numpy [SI units of each component].
DERIVATIVE_TOL = 1e-10


def _plant(switches, thrusters):
    vehicle = robots.girona500()
    robot = robots.UVMS(
        robots.arms.trident_arm_7dof(),
        vehicle=vehicle,
        mount=robots.mount_from([0.5, 0.0, 0.35], [0, np.pi / 2, 0]),
    )
    dynamics = UVMSDynamics(robot, vehicle, switches=switches, armature=[0.3] * 7)
    return robot, UVMSPlant(dynamics, thrusters, JointMotors([20.0] * 7))


@pytest.mark.parametrize(
    "switches, thrusters",
    [
        (HydrodynamicSwitches(), DirectWrench()),
        (HydrodynamicSwitches.rigid(gravity=True), DirectWrench()),
        (HydrodynamicSwitches(), ThrusterDynamics(robots.bluerov2_heavy_layout(), robots.t200())),
    ],
)
def test_symbolic_plant_derivative_matches_pinocchio(switches, thrusters):
    """Same state derivative (kinematics, Eq. 2.22 with every term, thrusters, saturated motors)."""
    robot, plant = _plant(switches, thrusters)
    symbolic = SymbolicUVMSPlant(plant).derivative_function()
    rng = np.random.default_rng(11)
    current = np.array([0.2, -0.1, 0.05])
    for _ in range(5):
        state = robot.random_state(rng)
        x = plant.initial_state(
            state.position,
            quaternion=state.quaternion,
            q=state.q,
            nu=rng.normal(scale=0.3, size=6),
            qdot=rng.normal(scale=0.5, size=7),
        )
        x[plant.rigid_size :] = rng.normal(scale=50.0, size=plant.thrusters.n_states)
        u = np.r_[rng.normal(scale=5.0, size=plant.thrusters.n_inputs), rng.normal(scale=30.0, size=7)]
        np.testing.assert_allclose(
            np.asarray(symbolic(x, u, current)).ravel(),
            plant.derivative(x, u, current),
            rtol=0,
            atol=DERIVATIVE_TOL,
        )


def test_symbolic_rk4_step_matches_the_numpy_plant_step():
    """Two RK4 substeps through the derivative function give the numpy plant's state."""
    _, plant = _plant(HydrodynamicSwitches(), DirectWrench())
    symbolic = SymbolicUVMSPlant(plant)
    f = symbolic.derivative_function()
    x_sym, u_sym, c_sym = ca.MX.sym("x", plant.n_states), ca.MX.sym("u", plant.n_inputs), ca.MX.sym("c", 3)
    step = ca.Function("step", [x_sym, u_sym, c_sym], [symbolic.step_mx(f, x_sym, u_sym, c_sym, 0.01, 2)])
    x = plant.initial_state(q=np.full(7, 0.4), nu=[0.1, 0, 0, 0, 0.05, 0], qdot=np.full(7, 0.2))
    u = np.r_[np.full(6, 3.0), np.full(7, 1.0)]
    current = np.array([0.1, 0.0, 0.0])
    expected = plant.step(plant.step(x, u, current, 0.005), u, current, 0.005)
    np.testing.assert_allclose(np.asarray(step(x, u, current)).ravel(), expected, rtol=0, atol=DERIVATIVE_TOL)
