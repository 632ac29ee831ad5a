"""The vehicle model's rotation and state layout against independent definitions."""

import numpy as np
from scipy.spatial.transform import Rotation

from robots.vehicle.model import POSITION, QUATERNION, RIGID_STATE_SIZE, TWIST, rotation


def test_rotation_matches_scipy_at_random_attitudes():
    """R_IB of Eq. (2.8) from a scalar-first unit quaternion equals scipy's (scalar-last) matrix."""
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.normal(size=4)
        q /= np.linalg.norm(q)
        expected = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()
        np.testing.assert_allclose(rotation(q), expected, atol=1e-12)


def test_rigid_state_layout():
    """x = [eta1 (3), Q (4), nu (6)], actuator states after the 13 rigid ones."""
    x = np.arange(RIGID_STATE_SIZE + 4)
    assert x[POSITION].tolist() == [0, 1, 2]
    assert x[QUATERNION].tolist() == [3, 4, 5, 6]
    assert x[TWIST].tolist() == list(range(7, 13)) and RIGID_STATE_SIZE == 13
