"""The admittance filter, Eq. (4.40)-(4.41)."""

import numpy as np
import pytest
from scipy.linalg import expm

from robots.rotations import rotation_to_quaternion, rpy_to_rotation
from taskqp.errors import TaskqpError
from taskqp.interaction import AdmittanceFilter
from taskqp.trajectories import Segment

MASS = [4.0, 4.0, 4.0, 0.2, 0.2, 0.2]
DAMPING = [40.0, 40.0, 40.0, 1.0, 1.0, 1.0]
STIFFNESS = [200.0, 200.0, 200.0, 5.0, 5.0, 5.0]
DT = 0.001
POSE = np.concatenate(([0.5, 0.1, 0.8], rotation_to_quaternion(rpy_to_rotation([0.2, -0.1, 0.4]))))


def _filter(**kwargs) -> AdmittanceFilter:
    return AdmittanceFilter(MASS, DAMPING, STIFFNESS, DT, **kwargs)


def test_step_response_settles_to_wrench_over_stiffness():
    """Under a constant wrench the deviation settles at K^-1 f and the quaternion error vector at K^-1 tau."""
    filt = _filter()
    wrench = np.array([6.0, -4.0, 2.0, 0.15, -0.1, 0.05])
    for _ in range(int(6.0 / DT)):  # the slowest mode (rotation) decays as exp(-2.5 t)
        out = filt.step(POSE, np.zeros(6), wrench)
    np.testing.assert_allclose(out.position - POSE[:3], wrench[:3] / STIFFNESS[:3], atol=1e-6)
    delta = filt.deviation[3:]
    angle = np.linalg.norm(delta)
    np.testing.assert_allclose(np.sin(angle / 2) * delta / angle, wrench[3:] / STIFFNESS[3:], atol=1e-6)
    np.testing.assert_allclose(out.twist, 0.0, atol=1e-6)


def test_translation_transient_matches_the_second_order_solution():
    """The position deviation follows M e'' + D e' + K e = f (matrix exponential) to the Euler step's accuracy."""
    filt = _filter()
    f = 5.0
    m, d, k = MASS[0], DAMPING[0], STIFFNESS[0]
    A = np.array([[0.0, 1.0], [-k / m, -d / m]])
    times = np.arange(1, int(1.5 / DT) + 1) * DT
    deviations = np.array(
        [filt.step(POSE, np.zeros(6), [f, 0, 0, 0, 0, 0]).position[0] - POSE[0] for _ in times]
    )
    exact = np.array([(np.eye(2) - expm(A * t))[0] @ np.array([f / k, 0.0]) for t in times])
    assert np.max(np.abs(deviations - exact)) < 0.01 * f / k
    assert deviations.max() < f / k * 1.2  # zeta = 0.71: overshoot ~4 %
    assert abs(deviations[-1] - f / k) < 1e-3 * f / k


def test_zero_selection_passes_the_requested_trajectory_unchanged():
    """With K_f = 0 the desired pose is the requested one at every sample, whatever the wrench."""
    filt = _filter(selection=[0, 0, 0, 0, 0, 0])
    line = Segment(POSE[:3], POSE[:3] + [0.2, -0.1, 0.05], 1.0)
    rng = np.random.default_rng(0)
    for k in range(1000):
        p, v = line(k * DT)
        pose = np.concatenate((p, POSE[3:]))
        out = filt.step(pose, np.concatenate((v, np.zeros(3))), rng.normal(scale=20.0, size=6))
        np.testing.assert_array_equal(out.position, p)
        np.testing.assert_allclose(out.quaternion, POSE[3:], atol=1e-15)
        np.testing.assert_array_equal(out.twist[:3], v)


def test_rotating_phase_stiff_about_the_filter_z_axis_only():
    """Rotating: a torque about the filter's z axis moves nothing, the other five axes still yield."""
    R_IF = rpy_to_rotation([0.3, 1.0, -0.5])
    filt = _filter(R_IF=R_IF, selection="rotating")
    wrench_F = np.array([3.0, -2.0, 4.0, 0.1, -0.08, 0.3])
    wrench_I = np.concatenate((R_IF @ wrench_F[:3], R_IF @ wrench_F[3:]))
    for _ in range(int(2.0 / DT)):
        filt.step(POSE, np.zeros(6), wrench_I)
    deviation_F = np.concatenate((R_IF.T @ filt.deviation[:3], R_IF.T @ filt.deviation[3:]))
    assert abs(deviation_F[5]) < 1e-12
    assert np.all(np.abs(deviation_F[:5]) > 1e-3)


@pytest.mark.parametrize(
    ("kwargs", "named"),
    [
        ({"mass": [1.0, 1.0, 1.0, 0.1, 0.1, -0.1]}, "mass"),
        ({"damping": np.zeros(6)}, "damping"),
        ({"stiffness": [[1.0, 2.0], [2.0, 1.0]]}, "stiffness"),
        ({"stiffness": np.ones(5)}, "stiffness"),
        ({"mass": np.triu(np.ones((6, 6)))}, "mass"),
        ({"dt": 0.5}, "dt"),
        ({"selection": [1, 1, 1, 1, 1, 0.5]}, "selection"),
        ({"selection": "turning"}, "selection"),
    ],
)
def test_bad_parameters_raise_naming_the_argument(kwargs, named):
    """Non-positive-definite, wrongly shaped or unstable parameters raise TaskqpError naming the argument."""
    args = {"mass": MASS, "damping": DAMPING, "stiffness": STIFFNESS, "dt": DT}
    selection = kwargs.pop("selection", "approach")
    args.update(kwargs)
    with pytest.raises(TaskqpError, match=named):
        AdmittanceFilter(args["mass"], args["damping"], args["stiffness"], args["dt"], selection=selection)
