"""The simulator state: vehicle pose (NED position, unit quaternion) and joint positions."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from robots.rotations import quaternion_to_rotation, rotation_to_rpy_unchecked
from robots.validation import as_unit_quaternion, as_vector

IDENTITY_QUATERNION = np.array([1.0, 0.0, 0.0, 0.0])


def _configuration(position: np.ndarray, quaternion: np.ndarray, q: np.ndarray, floating: bool) -> np.ndarray:
    if not floating:
        return q
    return np.concatenate((position, quaternion[1:], quaternion[:1], q))


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=np.float64)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class State:
    """An immutable UVMS configuration.

    ``position`` is eta1 = [x, y, z] of the body frame in the inertial NED frame [m];
    ``quaternion`` is the body attitude, scalar first [eta, eps_x, eps_y, eps_z] with
    eta >= 0 (§2.2.2); ``q`` are the joint positions [rad or m]. ``floating`` is False for a
    fixed-base arm, whose vehicle pose is then the identity and ignored.
    """

    position: np.ndarray
    quaternion: np.ndarray
    q: np.ndarray
    floating: bool = True
    #: Pinocchio's configuration vector [x, y, z, eps_x, eps_y, eps_z, eta, q] (or q), set at construction.
    configuration: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _frozen(as_vector(self.position, 3, "position")))
        object.__setattr__(self, "quaternion", _frozen(as_unit_quaternion(self.quaternion)))
        object.__setattr__(self, "q", _frozen(as_vector(self.q, None, "q")))
        object.__setattr__(
            self,
            "configuration",
            _frozen(_configuration(self.position, self.quaternion, self.q, self.floating)),
        )

    @classmethod
    def _trusted(
        cls,
        position: np.ndarray,
        quaternion: np.ndarray,
        q: np.ndarray,
        floating: bool,
        configuration: np.ndarray | None = None,
    ) -> State:
        """Build without validation, for arrays the library has just computed itself."""
        state = object.__new__(cls)
        object.__setattr__(state, "position", _frozen(position))
        object.__setattr__(state, "quaternion", _frozen(quaternion))
        object.__setattr__(state, "q", _frozen(q))
        object.__setattr__(state, "floating", floating)
        if configuration is None:
            configuration = _configuration(state.position, state.quaternion, state.q, floating)
        object.__setattr__(state, "configuration", _frozen(configuration))
        return state

    @cached_property
    def R_IB(self) -> np.ndarray:
        """Rotation from the body frame to the inertial frame, Eq. (2.8)."""
        return quaternion_to_rotation(self.quaternion)

    @cached_property
    def rpy(self) -> np.ndarray:
        """Roll, pitch, yaw of the vehicle [rad] (edges only; the library works on quaternions)."""
        rpy = rotation_to_rpy_unchecked(self.R_IB)
        rpy.setflags(write=False)
        return rpy

    def __repr__(self) -> str:
        with np.printoptions(precision=4, suppress=True):
            if not self.floating:
                return f"State(q={self.q})"
            return f"State(position={self.position}, rpy={self.rpy}, q={self.q})"
