"""Test helpers: named tolerances, seeded states, finite differences on the manifold."""

import signal

import numpy as np

import robots

#: Tolerances named once.
FD_STEP = 1e-6
FD_TOL = 1e-6
N_RANDOM_CONFIGURATIONS = 20


def seeded_states(robot: robots.UVMS, count: int = N_RANDOM_CONFIGURATIONS, seed: int = 0) -> list:
    rng = np.random.default_rng(seed)
    return [robot.random_state(rng) for _ in range(count)]


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Rotation vector of R (independent of Pinocchio)."""
    angle = np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-12:
        return 0.5 * axis
    return angle / (2.0 * np.sin(angle)) * axis


def numerical_frame_jacobian(
    robot: robots.UVMS, state, frame: str = "ee", point=None, h: float = FD_STEP
) -> np.ndarray:
    """Central differences stepping on the manifold with robot.integrate (pin.integrate)."""
    columns = []
    for k in range(robot.nv):
        e = np.zeros(robot.nv)
        e[k] = 1.0
        plus, minus = robot.integrate(state, e, h), robot.integrate(state, e, -h)
        p_plus, R_plus = robot.frame_pose(plus, frame, point)
        p_minus, R_minus = robot.frame_pose(minus, frame, point)
        columns.append(
            np.concatenate(((p_plus - p_minus) / (2 * h), rotation_log(R_plus @ R_minus.T) / (2 * h)))
        )
    return np.array(columns).T


def default_sigint() -> None:
    """``preexec_fn`` of a child the test stops with SIGINT: Ctrl-C's default in the child even
    when the test runs as a background job of a non-interactive shell, whose children inherit
    SIGINT ignored (and Python then installs no KeyboardInterrupt handler)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
