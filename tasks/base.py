"""The task interface shared by every solver (thesis §2.4.2, §2.4.6, §4.1).

A task knows its dimension m, its value sigma(state) and its Jacobian J(state)
(m x robot.nv, Eq. 2.37). It is either

- an :class:`EqualityTask`: a desired value/rate and a gain, giving the CLIK reference
  sigma_dot_d + K (sigma_d - sigma) of Eq. (2.43); or
- a :class:`SetBasedTask` (m = 1): bounds with physical, safety and activation thresholds
  (Fig. 4.1); when its value crosses an activation threshold it behaves as an equality task
  whose desired value is the safety threshold (Eq. 4.1).

A task never knows which solver uses it.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from enum import Enum

import numpy as np

from robots import UVMS
from robots.errors import TaskqpError
from robots.validation import as_vector
from tasks.references import Reference, as_reference


def _gain(gain, dim: int, name: str) -> np.ndarray:
    values = (
        np.broadcast_to(np.asarray(gain, dtype=float), (dim,)).copy()
        if np.ndim(gain) == 0
        else as_vector(gain, dim, f"{name} gain")
    )
    if not np.all(np.isfinite(values)) or np.any(values < 0):
        raise TaskqpError(f"{name} gain must be >= 0 and finite (scalar or length {dim}), got {gain!r}")
    values.setflags(write=False)
    return values


class Task(ABC):
    """Value and Jacobian of a task function sigma(eta, q) (Eq. 2.36-2.37).

    ``revision`` counts the replacements of the task's ``gain``, ``reference`` (equality
    tasks) and ``thresholds`` (set-based tasks): a compiled evaluation that copied them
    (``taskqp.solvers.stpik.compiled_evaluation``) re-reads the task when it changes.
    """

    dim: int
    revision: int = 0

    @property
    def gain(self) -> np.ndarray:
        """The task's gain K (dim,) [1/s] (read-only array; assign a new one to change it)."""
        return self._gain

    @gain.setter
    def gain(self, value: np.ndarray) -> None:
        self._gain = value
        self.revision += 1

    def __init__(self, robot: UVMS, dim: int, name: str) -> None:
        if not isinstance(robot, UVMS):
            raise TaskqpError(
                f"a task's first argument must be the robot (robots.UVMS), got {type(robot).__name__}"
            )
        self.robot = robot
        self.dim = int(dim)
        self.name = str(name)

    @abstractmethod
    def value(self, state) -> np.ndarray:
        """sigma(state), shape (dim,)."""

    @abstractmethod
    def jacobian(self, state) -> np.ndarray:
        """J(state), shape (dim, robot.nv): sigma_dot = J zeta."""

    def value_difference(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """a - b for two values of this task (orientation tasks override it on SO(3)).

        Finite-difference checks use it: (value(x+) ⊖ value(x-)) / 2h ≈ J zeta.
        """
        return a - b

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, dim={self.dim})"


class EqualityTask(Task):
    """A task with a desired value: reference rate sigma_dot_d + K sigma_tilde (Eq. 2.43)."""

    def __init__(
        self, robot: UVMS, dim: int, name: str, target, gain=1.0, *, value_dim: int | None = None
    ) -> None:
        super().__init__(robot, dim, name)
        self.gain = _gain(gain, dim, name)
        self._value_dim = dim if value_dim is None else value_dim
        self.set_target(target)

    def set_target(self, target) -> None:
        """Change sigma_d.

        Args:
            target: a constant (vector) or a callable t -> (sigma_d, sigma_dot_d), in the task's units.
        """
        self.reference = as_reference(target, self._value_dim, self.dim, self.name, self._normalise_target)

    @property
    def reference(self) -> Reference:
        """sigma_d(t), sigma_dot_d(t): a callable t -> (value, rate) (:mod:`tasks.references`)."""
        return self._reference

    @reference.setter
    def reference(self, value: Reference) -> None:
        self._reference = value
        self.revision += 1

    def _normalise_target(self, target) -> np.ndarray:
        return as_vector(target, self._value_dim, f"{self.name} target")

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        if "error" in cls.__dict__ and "error_from" not in cls.__dict__:
            # a subclass written against error() alone: error_from defers to it (it reads
            # the reference itself, so the evaluated ``desired`` is not reused)
            own_error = cls.__dict__["error"]
            cls.error_from = lambda self, desired, state, t=0.0: own_error(self, state, t)  # type: ignore[method-assign]

    def error(self, state, t: float = 0.0) -> np.ndarray:
        """sigma_tilde = sigma_d - sigma (Eq. 2.42)."""
        return self.error_from(self.reference(t)[0], state, t)

    def error_from(self, desired: np.ndarray, state, t: float = 0.0) -> np.ndarray:
        """sigma_tilde (Eq. 2.42) from the desired value sigma_d(t) the caller already evaluated.

        Subclasses with their own error measure (angles wrapped, quaternion errors) override
        this, not :meth:`error`, so that a solver evaluating ``reference(t)`` once per step can
        pass it on.

        Args:
            desired: sigma_d(t) as ``reference(t)[0]`` gives it.
            state: the robot state.
            t: time [s] (read only by tasks that ignore ``desired``).

        Returns:
            sigma_tilde (dim,) [task units].
        """
        return desired - self.value(state)

    def reference_rate(self, state, t: float = 0.0) -> np.ndarray:
        """sigma_dot_d + K sigma_tilde (Eq. 2.43, 4.6)."""
        desired, rate = self.reference(t)
        return rate + self.gain * self.error_from(desired, state, t)


class Side(Enum):
    """Which bound of a set-based task is crossed."""

    LOWER = "lower"
    UPPER = "upper"


def _violated(side: str, physical: float, safety: float, activation: float) -> str:
    """Name the pair of thresholds out of order on one side, e.g. "lower_safety > lower_activation"."""
    if side == "lower":
        pairs = [("physical", physical, "safety", safety), ("safety", safety, "activation", activation)]
    else:
        pairs = [("activation", activation, "safety", safety), ("safety", safety, "physical", physical)]
    wrong = [f"{side}_{a} > {side}_{b}" for a, x, b, y in pairs if x > y]
    return ", ".join(wrong)


@dataclass(frozen=True)
class Thresholds:
    """Fig. 4.1 thresholds of one side or both: physical <= safety <= activation, inwards.

    Lower side: ``lower_physical <= lower_safety <= lower_activation``; upper side:
    ``upper_activation <= upper_safety <= upper_physical``; and the lower activation
    threshold below the upper one. None marks an absent side.
    """

    lower_physical: float | None = None
    lower_safety: float | None = None
    lower_activation: float | None = None
    upper_activation: float | None = None
    upper_safety: float | None = None
    upper_physical: float | None = None

    def __post_init__(self) -> None:
        for side in ("lower", "upper"):
            names = [f"{side}_physical", f"{side}_safety", f"{side}_activation"]
            values = [getattr(self, n) for n in names]
            present = [v is not None for v in values]
            if any(present) and not all(present):
                raise TaskqpError(
                    f"thresholds of the {side} side must all be given or all be None: {dict(zip(names, values))}"
                )
            if not all(present):
                continue
            if any(not np.isfinite(v) for v in values):
                raise TaskqpError(f"{side} thresholds must be finite, got {dict(zip(names, values))}")
            physical, safety, activation = values
            if side == "lower" and not physical <= safety <= activation:
                raise TaskqpError(
                    f"lower thresholds must satisfy physical <= safety <= activation, got "
                    f"physical={physical}, safety={safety}, activation={activation}"
                    f" ({_violated(side, physical, safety, activation)})"
                )
            if side == "upper" and not activation <= safety <= physical:
                raise TaskqpError(
                    f"upper thresholds must satisfy activation <= safety <= physical, got "
                    f"activation={activation}, safety={safety}, physical={physical}"
                    f" ({_violated(side, physical, safety, activation)})"
                )
        if self.lower_activation is None and self.upper_activation is None:
            raise TaskqpError("a set-based task needs at least one bound (lower or upper)")
        if (
            self.lower_activation is not None
            and self.upper_activation is not None
            and not self.lower_activation < self.upper_activation
        ):
            raise TaskqpError(
                f"the lower side must lie below the upper side: lower activation {self.lower_activation} "
                f"is not below upper activation {self.upper_activation}"
            )

    @classmethod
    def from_safety(
        cls,
        lower: float | None = None,
        upper: float | None = None,
        *,
        activation_margin: float = 0.0,
        physical_margin: float = 0.0,
        lower_physical: float | None = None,
        upper_physical: float | None = None,
        lower_activation: float | None = None,
        upper_activation: float | None = None,
    ) -> Thresholds:
        """Thresholds from the safety values (Fig. 4.1).

        Args:
            lower, upper: the safety thresholds (None: no bound on that side), in the task's units.
            activation_margin: how far inside each safety threshold the activation one is.
            physical_margin: how far outside it the physical one is.
            lower_physical, upper_physical, lower_activation, upper_activation: explicit values
                that replace the margins.

        Returns:
            The :class:`Thresholds` (checked: physical <= safety <= activation on each side).
        """
        lo: tuple[float | None, float | None, float | None] = (None, None, None)
        hi = lo
        if lower is not None:
            lo = (
                lower - physical_margin if lower_physical is None else lower_physical,
                lower,
                lower + activation_margin if lower_activation is None else lower_activation,
            )
        if upper is not None:
            hi = (
                upper - activation_margin if upper_activation is None else upper_activation,
                upper,
                upper + physical_margin if upper_physical is None else upper_physical,
            )
        return cls(*lo, *hi)

    def crossed(self, value: float) -> Side | None:
        """Which activation threshold a value has reached (Eq. 4.1).

        Args:
            value: the task's value.

        Returns:
            The crossed :class:`Side`, or None inside the activation thresholds.
        """
        if self.upper_activation is not None and value >= self.upper_activation:
            return Side.UPPER
        if self.lower_activation is not None and value <= self.lower_activation:
            return Side.LOWER
        return None

    def classify(self, value: float) -> tuple[Side | None, float]:
        """:meth:`crossed` and :meth:`depth_past_safety` in one pass (the solvers' hot path).

        Args:
            value: the task's value.

        Returns:
            (crossed side or None, depth past the safety threshold, >= 0).
        """
        upper_a, lower_a = self.upper_activation, self.lower_activation
        side = (
            Side.UPPER
            if upper_a is not None and value >= upper_a
            else Side.LOWER
            if lower_a is not None and value <= lower_a
            else None
        )
        if side is None:
            return None, 0.0  # inside the activation thresholds, hence inside the safety ones
        return side, self.depth_past_safety(value)

    def safety(self, side: Side) -> float:
        """The desired value of an activated task: its safety threshold (Eq. 4.1).

        Args:
            side: the crossed side (:meth:`crossed`).

        Returns:
            The safety threshold of that side; a side without one raises a TaskqpError.
        """
        return _on_side(self.upper_safety if side is Side.UPPER else self.lower_safety, side, "safety")

    def physical(self, side: Side) -> float:
        """The physical threshold of a side.

        Args:
            side: the side.

        Returns:
            Its physical threshold; a side without one raises a TaskqpError.
        """
        return _on_side(self.upper_physical if side is Side.UPPER else self.lower_physical, side, "physical")

    def depth_past_safety(self, value: float) -> float:
        """How far a value lies beyond a safety threshold.

        Args:
            value: the task's value.

        Returns:
            The distance past the nearer safety threshold (0 inside the safe set), in the task's units.
        """
        return _depth_outside(value, self.lower_safety, self.upper_safety)

    def depth_past_physical(self, value: float) -> float:
        """How far a value lies beyond a physical threshold.

        Args:
            value: the task's value.

        Returns:
            The distance past the nearer physical threshold (0 inside), in the task's units.
        """
        return _depth_outside(value, self.lower_physical, self.upper_physical)


def _depth_outside(value: float, lower: float | None, upper: float | None) -> float:
    """How far ``value`` lies below ``lower`` or above ``upper`` (either may be absent); 0 between."""
    depth = 0.0
    if upper is not None:
        depth = max(depth, value - upper)
    if lower is not None:
        depth = max(depth, lower - value)
    return depth


def _on_side(value: float | None, side: Side, kind: str) -> float:
    if value is None:
        raise TaskqpError(f"these thresholds have no {side.value} {kind} threshold")
    return value


class SetBasedTask(Task):
    """A scalar task with a valid set (Fig. 4.1); activated it tracks its safety threshold.

    ``gain`` is K of the activated task's CLIK law K (sigma_s - sigma).
    """

    def __init__(self, robot: UVMS, name: str, thresholds: Thresholds, gain: float = 1.0) -> None:
        super().__init__(robot, 1, name)
        if not isinstance(thresholds, Thresholds):
            raise TaskqpError(
                f"{name}: thresholds must be a tasks.Thresholds, got {type(thresholds).__name__}"
            )
        self.thresholds = thresholds
        self.gain = _gain(gain, 1, name)

    @property
    def thresholds(self) -> Thresholds:
        """The Fig. 4.1 thresholds (assign new :class:`Thresholds` to change them)."""
        return self._thresholds

    @thresholds.setter
    def thresholds(self, value: Thresholds) -> None:
        self._thresholds = value
        self.revision += 1

    def crossed(self, state) -> Side | None:
        """The side whose activation threshold the current value has reached (Eq. 4.1).

        Args:
            state: the robot state.

        Returns:
            The crossed :class:`Side`, or None.
        """
        return self.thresholds.crossed(float(self.value(state)[0]))

    def activated_rate(self, value: float, side: Side) -> float:
        """Reference rate of the activated task: K (sigma_s - sigma), sigma_dot_d = 0 (Eq. 4.1, 2.43).

        Args:
            value: the task's current value.
            side: the crossed side (its safety threshold is the desired value).

        Returns:
            The reference rate, in the task's units per second.
        """
        return float(self.gain[0] * (self.thresholds.safety(side) - value))

    @staticmethod
    def pushes_inside(side: Side, rate: float, tolerance: float = 0.0) -> bool:
        """Eq. (4.2)/(4.3): may a solution leave the task out?

        Yes if it moves the value away from the crossed bound (J zeta <= 0 on the upper side, >= 0 on
        the lower side); a zero rate keeps the value where it is and is accepted.

        Args:
            side: the crossed side.
            rate: J zeta, the value's rate under the solution.
            tolerance: slack allowed on the wrong side.

        Returns:
            True when the solution keeps the value inside.
        """
        return rate <= tolerance if side is Side.UPPER else rate >= -tolerance
