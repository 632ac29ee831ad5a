"""Regressors Y of the adaptive law (Eq. 2.21, 3.17-3.22), in numpy and as CasADi SX.

Each regressor is a :class:`Regressor` with the parameter names, a numpy ``matrix`` and a
``symbolic`` twin taking the same arguments: ``Rt`` = R_I^B (inertial to body), the twist nu,
the reference twist nu_ref and its rate (the last two used by the full regressor only).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import casadi as ca
import numpy as np

from robots.errors import TaskqpError
from robots.rotations import skew
from robots.vehicle.parameters import VehicleParameters
from taskqp.control import symbolic as sx

PERSISTENT_NAMES = ("GB_x", "GB_y", "GB_z", "F_x", "F_y", "F_z", "M_x", "M_y", "M_z")
_AXES = ("x", "y", "z", "K", "M", "N")


def persistent(Rt: np.ndarray, nu=None, nu_ref=None, nu_ref_dot=None) -> np.ndarray:
    """Y of Eq. (3.18), 6x9: [[0, R_I^B, 0], [S(R_I^B z), 0, R_I^B]] for theta of Eq. (3.21)."""
    Y = np.zeros((6, 9))
    Y[:3, 3:6] = Rt
    Y[3:, 0:3] = skew(Rt[:, 2])
    Y[3:, 6:9] = Rt
    return Y


def persistent_sx(Rt, nu=None, nu_ref=None, nu_ref_dot=None):
    Z = ca.SX.zeros(3, 3)
    return ca.vertcat(ca.horzcat(Z, Rt, Z), ca.horzcat(sx.skew(Rt[:, 2]), Z, Rt))


def further_reduced(Rt: np.ndarray, nu=None, nu_ref=None, nu_ref_dot=None) -> np.ndarray:
    """Y of Eq. (3.22), 6x6: [[0, R_I^B], [S(R_I^B z), 0]] for [GB, F] (no external moments)."""
    return persistent(Rt)[:, :6]


def further_reduced_sx(Rt, nu=None, nu_ref=None, nu_ref_dot=None):
    return persistent_sx(Rt)[:, 0:6]


def _inertial_block(nu: np.ndarray, nu_ref: np.ndarray, nu_ref_dot: np.ndarray) -> np.ndarray:
    """Columns of the six diagonal inertias in M nu_ref_dot + C(nu) nu_ref (Kirchhoff form)."""
    Y = np.diag(nu_ref_dot)
    Y[:3, :3] += skew(nu_ref[3:]) * nu[:3]
    Y[3:, :3] += skew(nu_ref[:3]) * nu[:3]
    Y[3:, 3:] += skew(nu_ref[3:]) * nu[3:]
    return Y


def full(Rt: np.ndarray, nu: np.ndarray, nu_ref: np.ndarray, nu_ref_dot: np.ndarray) -> np.ndarray:
    """Y of Eq. (2.21) for a hull with diagonal M and D, 6x27: Y theta = M nu_ref_dot + C(nu) nu_ref
    + (D + D_n(nu)) nu_ref + g(R) + [R_I^B F; R_I^B M], theta = [M_ii, d_lin, d_quad, Eq. 3.21]."""
    return np.hstack(
        (
            _inertial_block(nu, nu_ref, nu_ref_dot),
            np.diag(nu_ref),
            np.diag(np.abs(nu) * nu_ref),
            persistent(Rt),
        )
    )


def full_sx(Rt, nu, nu_ref, nu_ref_dot):
    Z = ca.SX.zeros(3, 3)
    S1, S2 = sx.skew(nu_ref[0:3]), sx.skew(nu_ref[3:6])
    D1, D2 = ca.diag(nu[0:3]), ca.diag(nu[3:6])
    inertial = ca.diag(nu_ref_dot) + ca.vertcat(
        ca.horzcat(ca.mtimes(S2, D1), Z), ca.horzcat(ca.mtimes(S1, D1), ca.mtimes(S2, D2))
    )
    return ca.horzcat(inertial, ca.diag(nu_ref), ca.diag(ca.fabs(nu) * nu_ref), persistent_sx(Rt))


@dataclass(frozen=True)
class Regressor:
    """A regressor by name, with its parameter names and both implementations."""

    name: str
    equation: str
    parameter_names: tuple[str, ...]
    matrix: Callable[..., np.ndarray]
    symbolic: Callable
    uses_reference_rate: bool = False

    @property
    def size(self) -> int:
        return len(self.parameter_names)


REGRESSORS = {
    "persistent": Regressor("persistent", "3.18", PERSISTENT_NAMES, persistent, persistent_sx),
    "further_reduced": Regressor(
        "further_reduced", "3.22", PERSISTENT_NAMES[:6], further_reduced, further_reduced_sx
    ),
    "full": Regressor(
        "full",
        "2.21",
        tuple(f"M_{a}" for a in _AXES)
        + tuple(f"Dl_{a}" for a in _AXES)
        + tuple(f"Dq_{a}" for a in _AXES)
        + PERSISTENT_NAMES,
        full,
        full_sx,
        uses_reference_rate=True,
    ),
}


def regressor(name: str) -> Regressor:
    """``persistent`` (3.18, 9 parameters), ``further_reduced`` (3.22, 6), ``full`` (2.21, 27)."""
    try:
        return REGRESSORS[name]
    except (KeyError, TypeError):
        raise TaskqpError(f"unknown regressor {name!r}; available: {', '.join(REGRESSORS)}") from None


def true_parameters(
    name: str, vehicle: VehicleParameters, force_I=(0.0, 0.0, 0.0), moment_I=(0.0, 0.0, 0.0)
) -> np.ndarray:
    """The exact theta of a regressor for a hull (and constant inertial disturbances), e.g. for tests.

    The full regressor's inertial part needs diagonal M = M_RB + M_A (r_G = 0, diagonal M_A).
    """
    gb_x, gb_y, gb_z, f_z = vehicle.restoring_parameters
    theta = np.array([gb_x, gb_y, gb_z, force_I[0], force_I[1], f_z + force_I[2], *moment_I])
    reg = regressor(name)
    if name == "full":
        M = vehicle.mass_matrix
        if np.abs(M - np.diag(np.diag(M))).max() > 1e-12:
            raise TaskqpError(
                f"the full regressor needs a diagonal M = M_RB + M_A; {vehicle.name} has off-diagonal terms"
            )
        return np.concatenate((np.diag(M), vehicle.linear_damping, vehicle.quadratic_damping, theta))
    return theta[: reg.size]
