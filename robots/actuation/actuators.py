"""How a commanded wrench tau_c becomes the wrench tau_v on the hull (Eq. 2.26, 3.26-3.30).

Three models share one small interface: ``command(tau_c) -> (u, n_saturated)`` (allocation, the
controller side), and, on the plant side, ``wrench(state, u, nu_r)`` and
``state_derivative(state, u)`` for the actuator states integrated with the vehicle.
"""

from __future__ import annotations

import numpy as np

from robots.actuation.thrusters import Allocator, ThrusterLayout, YoergerThruster
from robots.errors import TaskqpError
from robots.validation import as_flag, as_scalar

_EMPTY = np.zeros(0)


def _check_layout(layout) -> None:
    if not isinstance(layout, ThrusterLayout):
        raise TaskqpError(
            f"layout must be a ThrusterLayout (e.g. robots.bluerov2_heavy_layout()), got {type(layout).__name__}"
        )


class DirectWrench:
    """tau_v = tau_c: no thrusters (the controller's wrench acts on the hull as is)."""

    n_states = 0
    n_inputs = 6

    def command(self, tau_c: np.ndarray) -> tuple[np.ndarray, float]:
        """Allocate a controller's wrench to this actuation's input.

        Args:
            tau_c: the commanded wrench (6,) [N, N m].

        Returns:
            (u, saturated count): the input (the wrench itself) and how many of its entries were
            saturated.
        """
        return tau_c, 0.0

    def wrench(self, state: np.ndarray, u: np.ndarray, nu_r: np.ndarray) -> np.ndarray:
        """The wrench this actuation puts on the hull.

        Args:
            state: the actuators' states (none).
            u: the input (the wrench [N, N m]).
            nu_r: the relative twist (6,) [m/s, rad/s].

        Returns:
            tau_v (6,) [N, N m].
        """
        return u

    def state_derivative(self, state: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The actuators' state derivative.

        Args:
            state: the actuators' states (none).
            u: the input (the wrench).

        Returns:
            An empty array: no actuator states.
        """
        return _EMPTY

    def __repr__(self) -> str:
        return "DirectWrench()"


class IdealThrusters:
    """Static thrusters: thrust = allocated thrust, saturated at +-max_thrust (Eq. 2.26)."""

    n_states = 0

    def __init__(self, layout: ThrusterLayout, max_thrust: float, weights=None) -> None:
        _check_layout(layout)
        self.layout = layout
        self.max_thrust = as_scalar(max_thrust, "max_thrust", positive=True)
        self.allocator = Allocator(layout.tcm, self.max_thrust, weights)
        self.n_inputs = layout.count

    def command(self, tau_c: np.ndarray) -> tuple[np.ndarray, float]:
        """Allocate a controller's wrench to this actuation's input.

        Args:
            tau_c: the commanded wrench (6,) [N, N m].

        Returns:
            (u, saturated count): the input (thrusts [N], saturated at +-max_thrust) and how
            many of its entries were saturated.
        """
        u = self.allocator.pseudo_inverse @ tau_c
        return np.clip(u, -self.max_thrust, self.max_thrust), float(
            np.count_nonzero(np.abs(u) > self.max_thrust)
        )

    def wrench(self, state: np.ndarray, u: np.ndarray, nu_r: np.ndarray) -> np.ndarray:
        """The wrench this actuation puts on the hull.

        Args:
            state: the actuators' states (none).
            u: the input (thrusts [N]).
            nu_r: the relative twist (6,) [m/s, rad/s].

        Returns:
            tau_v (6,) [N, N m].
        """
        return self.layout.tcm @ u

    def state_derivative(self, state: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The actuators' state derivative.

        Args:
            state: the actuators' states (none).
            u: the input (thrusts [N]).

        Returns:
            An empty array: no actuator states.
        """
        return _EMPTY

    def __repr__(self) -> str:
        return f"IdealThrusters({self.layout.count} thrusters, max {self.max_thrust:g} N)"


class ThrusterDynamics:
    """Voltage-driven Yoerger thrusters (Eq. 3.23-3.25) behind the designer's allocation
    v_m = K_inf_hat^-1 B^dagger tau_c (Eq. 3.29), saturated at +-v_max.

    The states are the propeller speeds n [rad/s]; ``current_degradation=False`` drops the
    exp(k2 u_a) factor of Eq. (3.25) (keeping k1). ``k_inf_hat`` defaults to the true K_inf.
    """

    def __init__(
        self,
        layout: ThrusterLayout,
        thruster: YoergerThruster,
        k_inf_hat: float | None = None,
        *,
        current_degradation: bool = True,
        weights=None,
    ) -> None:
        _check_layout(layout)
        if not isinstance(thruster, YoergerThruster):
            raise TaskqpError(f"thruster must be a YoergerThruster (e.g. robots.t200()), got {thruster!r}")
        self.layout = layout
        self.thruster = thruster
        self.k_inf_hat = (
            thruster.steady_state_gain
            if k_inf_hat is None
            else as_scalar(k_inf_hat, "k_inf_hat", positive=True)
        )
        self.current_degradation = as_flag(current_degradation, "current_degradation")
        self.allocator = Allocator(layout.tcm, thruster.max_thrust, weights)
        self.n_states = layout.count
        self.n_inputs = layout.count

    def command(self, tau_c: np.ndarray) -> tuple[np.ndarray, float]:
        """Allocate a controller's wrench to this actuation's input.

        Args:
            tau_c: the commanded wrench (6,) [N, N m].

        Returns:
            (u, saturated count): the input (voltages [V], Eq. 3.29, saturated at +-v_max) and
            how many of its entries were saturated.
        """
        v = (self.allocator.pseudo_inverse @ tau_c) / self.k_inf_hat
        v_max = self.thruster.v_max
        return np.clip(v, -v_max, v_max), float(np.count_nonzero(np.abs(v) > v_max))

    def axial_speeds(self, nu_r: np.ndarray) -> np.ndarray:
        """Water speed along each thruster's axis, u_a (Eq. 3.25; zeros without current degradation).

        Args:
            nu_r: the relative twist (6,) [m/s, rad/s].

        Returns:
            u_a (count,) [m/s].
        """
        if not self.current_degradation:
            return np.zeros(self.layout.count)
        return self.layout.directions @ nu_r[:3]

    def thrust(self, state: np.ndarray, nu_r: np.ndarray) -> np.ndarray:
        """Each thruster's thrust (Eq. 3.24-3.25).

        Args:
            state: the propeller speeds n (count,) [rad/s].
            nu_r: the relative twist (6,) [m/s, rad/s].

        Returns:
            The thrusts (count,) [N].
        """
        return self.thruster.thrust(state, self.axial_speeds(nu_r))

    def wrench(self, state: np.ndarray, u: np.ndarray, nu_r: np.ndarray) -> np.ndarray:
        """The wrench this actuation puts on the hull.

        Args:
            state: the actuators' states: the propeller speeds [rad/s].
            u: the input (voltages [V], not used: thrust follows the speeds).
            nu_r: the relative twist (6,) [m/s, rad/s].

        Returns:
            tau_v (6,) [N, N m].
        """
        return self.layout.tcm @ self.thrust(state, nu_r)

    def state_derivative(self, state: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The actuators' state derivative.

        Args:
            state: the actuators' states: the propeller speeds [rad/s].
            u: the input (voltages [V]).

        Returns:
            The shaft accelerations (Eq. 3.23) [rad/s^2].
        """
        return self.thruster.shaft_acceleration(state, u)

    def __repr__(self) -> str:
        return (
            f"ThrusterDynamics({self.layout.count} Yoerger thrusters, K_inf_hat/K_inf = "
            f"{self.k_inf_hat / self.thruster.steady_state_gain:.3g}, degradation={self.current_degradation})"
        )
