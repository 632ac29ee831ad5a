"""The terms of the vehicle dynamic model, Eq. (2.18)-(2.20) and (3.12)-(3.14), in numpy.

All vectors are in the body frame B unless named ``_I``; ``nu = [nu1, nu2]`` is the body twist
[m/s, rad/s], ``nu_r = nu - nu_c`` the velocity relative to the water (2.19).
"""

from __future__ import annotations

import numpy as np

from robots.rotations import cross3, skew

#: a x b for 3-vectors, the fast form (:func:`robots.rotations.cross3`), under the name the models use.
cross = cross3


def coriolis_matrix(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(nu) of a 6x6 symmetric inertia M in the skew-symmetric form of Fossen 2011, Thm 3.2:
    C = [[0, -S(M11 nu1 + M12 nu2)], [-S(M11 nu1 + M12 nu2), -S(M21 nu1 + M22 nu2)]].

    Used for both C_RB(nu) (M = M_RB) and C_A(nu_r) (M = M_A) of Eq. (2.20); nu^T C nu = 0.

    Args:
        M: the inertia (6, 6) [kg, kg m, kg m^2].
        nu: the body twist (6,) [m/s, rad/s].

    Returns:
        C (6, 6).
    """
    a, b = np.split(M @ nu, 2)
    C = np.zeros((6, 6))
    C[:3, 3:] = -skew(a)
    C[3:, :3] = -skew(a)
    C[3:, 3:] = -skew(b)
    return C


def coriolis_force(M: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """C(nu) nu without building the matrix: [nu2 x a; nu1 x a + nu2 x b] (:func:`coriolis_matrix`).

    Args:
        M: the inertia (6, 6).
        nu: the body twist (6,) [m/s, rad/s].

    Returns:
        C(nu) nu (6,) [N, N m].
    """
    Mnu = M @ nu
    a, b = Mnu[:3], Mnu[3:]
    return np.concatenate((cross(nu[3:], a), cross(nu[:3], a) + cross(nu[3:], b)))


def damping_force(linear: np.ndarray, quadratic: np.ndarray, nu_r: np.ndarray) -> np.ndarray:
    """D(nu_r) nu_r = (D + D_n(nu_r)) nu_r with diagonal linear and quadratic terms (Eq. 2.18, 2.20).

    Args:
        linear: the linear damping diagonal (6,) [N s/m, N m s/rad].
        quadratic: the quadratic damping diagonal (6,) [N s^2/m^2, N m s^2/rad^2].
        nu_r: the relative twist (6,) [m/s, rad/s].

    Returns:
        The damping wrench (6,) [N, N m].
    """
    return (linear + quadratic * np.abs(nu_r)) * nu_r


def restoring_force(
    weight: float, buoyancy: float, r_g: np.ndarray, r_b: np.ndarray, R_IB: np.ndarray
) -> np.ndarray:
    """g(R) of Eq. (3.13) with f_G = R^T [0, 0, W] and f_B = -R^T [0, 0, B] (Eq. 3.12).

    Args:
        weight: W [N].
        buoyancy: B [N].
        r_g: centre of gravity (3,) [m], body frame.
        r_b: centre of buoyancy (3,) [m], body frame.
        R_IB: the attitude (3, 3).

    Returns:
        g (6,) [N, N m].
    """
    z_B = R_IB[2]  # R^T e_z: the inertial vertical in body axes
    f_g = weight * z_B
    f_b = -buoyancy * z_B
    return -np.concatenate((f_g + f_b, cross(r_g, f_g) + cross(r_b, f_b)))


def restoring_force_rpy(
    weight: float, buoyancy: float, r_g: np.ndarray, r_b: np.ndarray, rpy: np.ndarray
) -> np.ndarray:
    """g(eta2) in roll-pitch-yaw, Eq. (3.14); equal to :func:`restoring_force` (a check).

    Args:
        weight: W [N].
        buoyancy: B [N].
        r_g: centre of gravity (3,) [m].
        r_b: centre of buoyancy (3,) [m].
        rpy: [roll, pitch, yaw] [rad].

    Returns:
        g (6,) [N, N m].
    """
    phi, theta = rpy[0], rpy[1]
    W, B = weight, buoyancy
    xg, yg, zg = r_g
    xb, yb, zb = r_b
    sf, cf, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    return np.array(
        [
            (W - B) * st,
            -(W - B) * ct * sf,
            -(W - B) * ct * cf,
            -(yg * W - yb * B) * ct * cf + (zg * W - zb * B) * ct * sf,
            (zg * W - zb * B) * st + (xg * W - xb * B) * ct * cf,
            -(xg * W - xb * B) * ct * sf - (yg * W - yb * B) * st,
        ]
    )


def kinetic_energy(M: np.ndarray, nu: np.ndarray) -> float:
    """T = 1/2 nu^T M nu (rigid body plus added mass).

    Args:
        M: the inertia (6, 6).
        nu: the body twist (6,) [m/s, rad/s].

    Returns:
        T [J].
    """
    return 0.5 * float(nu @ M @ nu)
