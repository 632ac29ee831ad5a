"""The admittance filter of DexROV (thesis §4.4.4, Eq. 4.40-4.41).

A virtual mass-spring-damper between the requested end-effector trajectory x_r (from the
cognitive engine) and the desired one x_d handed to STPIK:

    xdd_d = K_m^-1 [K_k x_tilde + K_d xd_tilde + K_m xdd_r + K_f h_ext]      (4.40, 4.41)

with x_tilde = x_r - x_d stacking the position error [m] and the quaternion error (vector
part of Q_r Q_d^-1, Eq. 3.91 of Siciliano et al.), xd_tilde the linear/angular velocity error,
h_ext = [f; tau] [N, N m] the measured external wrench at the end-effector point (the wrench
the environment exerts on the gripper) and K_f a diagonal 0/1 selection: 1 = compliant along
that axis. At rest under a constant wrench x_d settles at x_r + K_k^-1 K_f h_ext (for the
orientation: the quaternion error vector equals K_k^-1 tau, about 2 K_k^-1 tau rad for small
angles). With K_f = 0 and x_d starting on x_r, x_d = x_r exactly.

All matrices and K_f are expressed in the *filter frame* F (rotation ``R_IF``, constant):
the thesis writes them in the arm base frame 0, whose z axis is the valve axis on the
DexROV panel; here F is given explicitly (identity: the inertial frame) so that "the last
diagonal element" of K_f is the rotation about the valve axis whatever the geometry.
Integration: semi-implicit Euler at the loop's sampling time; the constructor checks that the
discretised linear system is stable at that sampling time (spectral radius < 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robots.rotations import quaternion_multiply
from robots.validation import as_matrix, as_scalar, as_unit_quaternion, as_vector
from taskqp.errors import TaskqpError

#: K_f diagonals of the "turn the valve" phases (§4.4.6): compliant everywhere while
#: approaching; stiff about the valve axis (the last element, z of the filter frame) while rotating.
PHASE_SELECTIONS: dict[str, tuple[float, ...]] = {
    "approach": (1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
    "rotating": (1.0, 1.0, 1.0, 1.0, 1.0, 0.0),
    "stiff": (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
}


def _spd(value, name: str) -> np.ndarray:
    """A 6x6 symmetric positive-definite matrix from a scalar, a 6-vector (diagonal) or a 6x6 matrix."""
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(6, float(array))
    if array.ndim == 1:
        array = np.diag(as_vector(array, 6, name))
    matrix = as_matrix(array, (6, 6), name)
    if not np.allclose(matrix, matrix.T, atol=1e-12 * max(1.0, np.abs(matrix).max())):
        raise TaskqpError(f"{name} must be symmetric (a 6x6 positive-definite matrix), got {matrix.tolist()}")
    smallest = float(np.linalg.eigvalsh(matrix).min())
    if smallest <= 0.0:
        raise TaskqpError(
            f"{name} must be positive definite (a scalar > 0, six diagonal values > 0 or a 6x6 SPD matrix); "
            f"its smallest eigenvalue is {smallest:g}"
        )
    return matrix


def _exp_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion [eta, eps] of the rotation vector ``rotation`` [rad]."""
    angle = float(np.linalg.norm(rotation))
    if angle < 1e-12:
        return np.array([1.0, *(0.5 * rotation)]) / np.sqrt(1.0 + 0.25 * angle * angle)
    return np.concatenate(([np.cos(0.5 * angle)], np.sin(0.5 * angle) / angle * rotation))


@dataclass(frozen=True)
class AdmittanceOutput:
    """The desired trajectory at one sample: pose [p, Q], twist [v, omega], and the acceleration
    of its deviation from the requested one."""

    position: np.ndarray
    quaternion: np.ndarray
    twist: np.ndarray
    acceleration: np.ndarray

    @property
    def pose(self) -> np.ndarray:
        """[p (3), Q (4)], the value layout of :class:`tasks.EndEffectorPose` targets."""
        return np.concatenate((self.position, self.quaternion))


class AdmittanceFilter:
    """``AdmittanceFilter(mass, damping, stiffness, dt)``; each sample
    ``step(requested_pose, requested_twist, wrench)`` gives the desired pose and twist.

    Args:
        mass: K_m [kg, kg m^2]: scalar, six diagonal values or a 6x6 SPD matrix (filter frame).
        damping: K_d [N s/m, N m s/rad], same forms.
        stiffness: K_k [N/m, N m per unit quaternion error], same forms.
        dt: sampling time [s].
        R_IF: rotation of the filter frame F in the inertial frame (3x3, default identity).
        selection: initial diagonal of K_f (six 0/1 values) or a phase name of
            :data:`PHASE_SELECTIONS` (default "approach").
    """

    def __init__(self, mass, damping, stiffness, dt: float, *, R_IF=None, selection="approach") -> None:
        self.mass = _spd(mass, "mass")
        self.damping = _spd(damping, "damping")
        self.stiffness = _spd(stiffness, "stiffness")
        self.dt = as_scalar(dt, "dt", positive=True)
        R = np.eye(3) if R_IF is None else as_matrix(R_IF, (3, 3), "R_IF")
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0:
            raise TaskqpError("R_IF must be a rotation matrix (orthonormal, det +1)")
        self.R_IF = R
        self._mass_inv = np.linalg.inv(self.mass)
        self._check_discrete_stability()
        self.selection = np.ones(6)
        self.set_selection(selection)
        self._deviation = np.zeros(6)
        self._deviation_rate = np.zeros(6)

    def _check_discrete_stability(self) -> None:
        """Spectral radius of the semi-implicit Euler map of M e'' + D e' + K e = 0 below 1."""
        dt = self.dt
        A_vel = np.eye(6) - dt * self._mass_inv @ self.damping
        A_pos = -dt * self._mass_inv @ self.stiffness
        # v+ = A_pos e + A_vel v ; e+ = e + dt v+
        transition = np.block([[np.eye(6) + dt * A_pos, dt * A_vel], [A_pos, A_vel]])
        radius = float(np.abs(np.linalg.eigvals(transition)).max())
        if radius >= 1.0:
            raise TaskqpError(
                f"dt = {dt} s is too long for this mass/damping/stiffness (discrete spectral radius {radius:.3f}"
                " >= 1): shorten dt, or raise the mass / lower the stiffness"
            )

    def set_selection(self, selection) -> None:
        """Set K_f: six 0/1 values (1 = compliant along that axis of F) or a phase name."""
        if isinstance(selection, str):
            if selection not in PHASE_SELECTIONS:
                raise TaskqpError(
                    f"selection phase must be one of {', '.join(PHASE_SELECTIONS)}, got {selection!r}"
                )
            selection = PHASE_SELECTIONS[selection]
        values = as_vector(selection, 6, "selection")
        if not np.all((values == 0.0) | (values == 1.0)):
            raise TaskqpError(f"selection must hold 0 or 1 on each of its six entries, got {values.tolist()}")
        self.selection = values

    def _to_filter(self, vector6: np.ndarray) -> np.ndarray:
        return np.concatenate((self.R_IF.T @ vector6[:3], self.R_IF.T @ vector6[3:]))

    def _to_inertial(self, vector6: np.ndarray) -> np.ndarray:
        return np.concatenate((self.R_IF @ vector6[:3], self.R_IF @ vector6[3:]))

    @property
    def deviation(self) -> np.ndarray:
        """x_d - x_r: [position offset m, rotation vector delta rad] with R_d = exp(delta) R_r."""
        return self._deviation.copy()

    def reset(self) -> None:
        """x_d = x_r again, at rest relative to it."""
        self._deviation = np.zeros(6)
        self._deviation_rate = np.zeros(6)

    def deviation_acceleration(self, wrench) -> np.ndarray:
        """Eq. (4.40)-(4.41) minus xdd_r: the acceleration of x_d - x_r [m/s^2, rad/s^2], inertial frame.

        x_tilde = x_r - x_d is [-e_p; -eps(delta)] with eps(delta) = sin(|delta|/2) delta/|delta| the
        vector part of the deviation quaternion (the thesis' quaternion error, Q_r Q_d^-1).
        """
        delta = self._deviation[3:]
        angle = float(np.linalg.norm(delta))
        eps = 0.5 * delta if angle < 1e-12 else np.sin(0.5 * angle) / angle * delta
        x_tilde = -np.concatenate((self._deviation[:3], eps))
        selected = self.selection * self._to_filter(as_vector(wrench, 6, "wrench"))
        force = (
            self.stiffness @ self._to_filter(x_tilde)
            - self.damping @ self._to_filter(self._deviation_rate)
            + selected
        )
        return self._to_inertial(self._mass_inv @ force)

    def step(self, requested_pose, requested_twist, wrench) -> AdmittanceOutput:
        """Advance the desired trajectory by one sample (semi-implicit Euler on the deviation).

        Written on the deviation e = x_d - x_r, Eq. (4.40) reads K_m e'' + K_d e' + K_k e = K_f h_ext
        (the K_m xdd_r term cancels): the same filter in continuous time (for the orientation, to
        first order in the deviation's angular rate), and with K_f h_ext = 0 the deviation stays
        exactly zero, so x_d = x_r sample by sample.

        Args:
            requested_pose: x_r = [p (3) m, Q (4)], inertial frame.
            requested_twist: [v m/s, omega rad/s] of x_r, inertial frame.
            wrench: h_ext = [f N, tau N m] at the end-effector point, inertial frame.

        Returns:
            The desired pose and twist (inertial frame) and the deviation's acceleration.
        """
        pose_r = as_vector(requested_pose, 7, "requested_pose")
        twist_r = as_vector(requested_twist, 6, "requested_twist")
        accel = self.deviation_acceleration(wrench)
        self._deviation_rate = self._deviation_rate + self.dt * accel
        self._deviation = self._deviation + self.dt * self._deviation_rate
        quaternion = quaternion_multiply(
            _exp_quaternion(self._deviation[3:]), as_unit_quaternion(pose_r[3:], "requested_pose quaternion")
        )
        quaternion = -quaternion if quaternion[0] < 0.0 else quaternion
        return AdmittanceOutput(
            pose_r[:3] + self._deviation[:3], quaternion, twist_r + self._deviation_rate, accel
        )
