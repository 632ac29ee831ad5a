"""The damped-least-squares strategies of thesis §4.2 (Eq. 4.9-4.22), and one beyond it.

Each strategy is a small :class:`~taskqp.solvers.damping.base.DampingStrategy`: it reads the one thin SVD
A = U diag(s) V^T of a :class:`~taskqp.solvers.damping.base.DampingInput` and returns the step of the damped
pseudo-inverse, Eq. (4.8), with the damping factor lambda it chose. Iterative strategies never
touch A again: a candidate step is V (f * gamma) with f the filter of Eq. (4.8) and
gamma = U^T x_r, and its norm is ||f * gamma|| because V has orthonormal columns.

==========================  =========================================  ================
name (:data:`STRATEGIES`)   class                                      thesis
==========================  =========================================  ================
``none``                    :class:`~taskqp.solvers.damping.base.NoDamping`         Eq. (4.4)
``constant``                :class:`~taskqp.solvers.damping.base.ConstantDamping`   Eq. (2.44)
``caccavale``               :class:`~taskqp.solvers.damping.base.SingularRegionDamping`  Eq. (4.17)
``maciejewski``             :class:`MaciejewskiDamping`                Eq. (4.9)-(4.11)
``deo-walker``              :class:`DeoWalkerDamping`                  Eq. (4.12)-(4.16)
``baerlocher``              :class:`BaerlocherDamping`                 Eq. (4.18)-(4.19)
``iterative-baerlocher``    :class:`IterativeBaerlocherDamping`        Eq. (4.20)
``sugihara``                :class:`SugiharaDamping`                   Eq. (4.21)-(4.22)
``per-joint``               :class:`PerJointLimitDamping`              beyond §4.2
``singular-floor``          :class:`SingularFloorDamping`              beyond §4.2
==========================  =========================================  ================

Norm-bounded strategies take the bound ||qdot||_max from their ``max_norm`` parameter or, when
it is None, from the level (:attr:`DampingInput.norm_budget`).
"""

from __future__ import annotations

import inspect
from abc import abstractmethod

import numpy as np

from robots.validation import as_scalar
from taskqp.errors import TaskqpError
from taskqp.solvers.damping.base import (
    ConstantDamping,
    DampedStep,
    DampingInput,
    DampingStrategy,
    NoDamping,
    SingularRegionDamping,
    damped_step,
    damping_factors,
    remaining_norm,
)

#: Damping reported when the bound leaves no room at all for the level's step (lambda -> inf:
#: the step is exactly zero).
SATURATED_DAMPING = 1e9


def _parameter(owner: str, name: str, value, *, positive: bool = False, nonnegative: bool = False) -> float:
    return as_scalar(value, f"{owner}: {name}", positive=positive, nonnegative=nonnegative)


def _count(owner: str, name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise TaskqpError(f"{owner}: {name} must be an integer >= 1, got {value!r}")
    return int(value)


def step_norm(inp: DampingInput, damping: float) -> float:
    """||J^{dagger lambda} x_r|| from the SVD alone (the left side of Eq. 4.11 and 4.23)."""
    return float(np.linalg.norm(damping_factors(inp.s, damping) * inp.gamma))


def baerlocher_damping(s_min: float, threshold: float) -> float:
    """Eq. (4.18): 0 for s_min >= s_d, sqrt(s_min (s_d - s_min)) on [s_d/2, s_d), s_d/2 below."""
    if s_min >= threshold:
        return 0.0
    return float(np.sqrt(s_min * (threshold - s_min))) if s_min >= threshold / 2 else threshold / 2


def _zero_step(inp: DampingInput) -> DampedStep:
    return DampedStep(np.zeros(inp.Vt.shape[1]), SATURATED_DAMPING)


class NormBoundedDamping(DampingStrategy):
    """A strategy that keeps ||step|| within a bound ||qdot||_max (its own, or the level's)."""

    def __init__(self, max_norm: float | None = None) -> None:
        owner = type(self).__name__
        self.max_norm = None if max_norm is None else _parameter(owner, "max_norm", max_norm, positive=True)

    def budget(self, inp: DampingInput) -> float:
        """The bound on this level's step: max_norm (or the level's), less what the base uses."""
        budget = inp.norm_budget if self.max_norm is None else remaining_norm(self.max_norm, inp.base)
        if not np.isfinite(budget):
            raise TaskqpError(
                f"{type(self).__name__} needs a finite bound on the solution norm: pass max_norm=... "
                "or give the level a max_norm"
            )
        return budget

    def solve(self, inp: DampingInput) -> DampedStep:
        budget = self.budget(inp)
        if budget <= 0.0:
            return _zero_step(inp)
        damping, iterations = self._damping(inp, budget)
        return DampedStep(damped_step(inp, damping), damping, iterations)

    def damping_factor(self, inp: DampingInput) -> float:
        return self.solve(inp).damping

    @abstractmethod
    def _damping(self, inp: DampingInput, budget: float) -> tuple[float, int]:
        """(lambda, iterations) for a finite positive bound ``budget``."""


class MaciejewskiDamping(NormBoundedDamping):
    """Maciejewski & Klein, Eq. (4.9)-(4.11): lambda = sqrt(s_min (s_d1 - s_min)) inside the
    fixed singular region s_min < s_d1 = 1 / ||qdot||_max (Eq. 4.10), 0 outside.

    Inside the region the least singular direction's filter factor is exactly 1 / s_d1 =
    ||qdot||_max, so its speed is at most ||qdot||_max |gamma_r|; the other directions share
    the same lambda and are not bounded by it, so Eq. (4.11) is not guaranteed even for unit
    task velocities. lambda -> 0 as s_min -> 0, which is what makes it chatter when the error
    cannot vanish (thesis, Eq. 4.23).
    """

    name = "maciejewski"

    def threshold(self, budget: float) -> float:
        """s_d1 of Eq. (4.10)."""
        return 1.0 / budget

    def _damping(self, inp: DampingInput, budget: float) -> tuple[float, int]:
        s_min, threshold = inp.s_min, self.threshold(budget)
        if s_min >= threshold:
            return 0.0, 0
        return float(np.sqrt(s_min * (threshold - s_min))), 0


class BaerlocherDamping(NormBoundedDamping):
    """Baerlocher, Eq. (4.18)-(4.19): the threshold s_d3 = ||x_r|| / ||qdot||_max follows the
    reference rate; lambda = 0 for s_min >= s_d3, sqrt(s_min (s_d3 - s_min)) for
    s_d3/2 <= s_min < s_d3, and s_d3/2 below.

    Every filter factor is then at most 1 / s_d3, so ||qdot|| <= ||qdot||_max always.
    """

    name = "baerlocher"

    def threshold(self, inp: DampingInput, budget: float) -> float:
        """s_d3 of Eq. (4.19)."""
        return float(np.linalg.norm(inp.residual)) / budget

    def _damping(self, inp: DampingInput, budget: float) -> tuple[float, int]:
        return baerlocher_damping(inp.s_min, self.threshold(inp, budget)), 0


class IterativeBaerlocherDamping(BaerlocherDamping):
    """Baerlocher's iterative variant, Eq. (4.20): inside the singular region (Eq. 4.18 gives
    lambda_0 > 0), ``iterations`` fixed-gain steps lambda_{k+1} = lambda_k + gain
    (||qdot_k|| - ||qdot||_max), floored at 0, stopping early once
    | ||qdot_k|| - ||qdot||_max | <= tolerance ||qdot||_max.

    Eq. (4.20) is printed with the opposite sign, (||qdot||_max - ||qdot_k||); with it lambda
    would grow while the norm is below the bound and the norm could never fill it, which is
    what the thesis reports this method doing (Fig. 4.10(c)). Converges when
    gain |d||qdot||/d lambda| < 2, so a gain right for one configuration may be wrong for
    another (the thesis' metric IV, Fig. 4.11).
    """

    name = "iterative-baerlocher"

    def __init__(
        self, max_norm: float | None = None, gain: float = 1e-2, iterations: int = 40, tolerance: float = 0.0
    ) -> None:
        super().__init__(max_norm)
        owner = type(self).__name__
        self.gain = _parameter(owner, "gain", gain, positive=True)
        self.iterations = _count(owner, "iterations", iterations)
        self.tolerance = _parameter(owner, "tolerance", tolerance, nonnegative=True)

    def _damping(self, inp: DampingInput, budget: float) -> tuple[float, int]:
        damping, _ = super()._damping(inp, budget)
        if damping == 0.0:
            return 0.0, 0
        for k in range(self.iterations):
            excess = step_norm(inp, damping) - budget
            if abs(excess) <= self.tolerance * budget:
                return damping, k
            damping = max(damping + self.gain * excess, 0.0)
        return damping, self.iterations


class DeoWalkerDamping(NormBoundedDamping):
    """Deo & Walker, Eq. (4.12)-(4.16): when the undamped step exceeds ||qdot||_max, the
    optimal mu = lambda^2 with ||qdot_mu|| = ||qdot||_max, by the iteration
    mu_{k+1} = mu_k - (||qdot_k|| / ||qdot||_max) phi(mu_k) / phi'(mu_k) from mu_0 = 0, where
    phi = ||qdot_mu|| - ||qdot||_max (Eq. 4.15) and
    phi' = -(1 / ||qdot_mu||) sum s_i^2 gamma_i^2 / (s_i^2 + mu)^3.

    Eq. (4.16) prints the exponent as 2; 3 is the derivative of Eq. (4.15). The scaled step is
    Newton's method on 1/||qdot_mu|| (Hebden-More), which rises monotonically to the root, so
    ||qdot|| ends within ``tolerance`` above the bound. Stops at ``max_iterations``.
    The result solves the trust-region problem min ||x_r - A qdot|| s.t. ||qdot|| <= bound:
    the best a norm bound allows at each sample.
    """

    name = "deo-walker"

    def __init__(
        self, max_norm: float | None = None, tolerance: float = 1e-10, max_iterations: int = 50
    ) -> None:
        super().__init__(max_norm)
        owner = type(self).__name__
        self.tolerance = _parameter(owner, "tolerance", tolerance, positive=True)
        self.max_iterations = _count(owner, "max_iterations", max_iterations)

    def _damping(self, inp: DampingInput, budget: float) -> tuple[float, int]:
        s2, gamma = inp.s * inp.s, inp.gamma
        factors = damping_factors(inp.s, 0.0)
        norm = float(np.linalg.norm(factors * gamma))
        if norm <= budget:
            return 0.0, 0
        mu = 0.0
        for k in range(1, self.max_iterations + 1):
            weights = (factors * gamma) ** 2  # s^2 gamma^2 / (s^2 + mu)^2
            keep = factors != 0.0
            slope = -float(np.sum(weights[keep] / (s2[keep] + mu))) / norm  # phi'(mu)
            mu -= (norm / budget) * (norm - budget) / slope
            factors = damping_factors(inp.s, float(np.sqrt(mu)))
            norm = float(np.linalg.norm(factors * gamma))
            if norm - budget <= self.tolerance * budget:
                return float(np.sqrt(mu)), k
        return float(np.sqrt(mu)), self.max_iterations


class SugiharaDamping(DampingStrategy):
    """Sugihara's Levenberg-Marquardt damping, Eq. (4.21)-(4.22), with W_E = task_weight I and
    W_N = E I + bias I, E = task_weight ||x_r||^2 / 2: then
    (J^T W_E J + W_N)^{-1} J^T W_E x_r is Eq. (4.8) with lambda^2 = (E + bias) / task_weight.

    Always damped (never lambda = 0), and with no bound on ||qdot||. ``bias`` is w_N [m^2]
    (thesis: 1e-2 ... 1e-3 l^2 for a typical link length l). A non-scalar W_E is a row scaling
    W_E^(1/2) of the level matrix and residual, done by the caller before the SVD.
    """

    name = "sugihara"

    def __init__(self, bias: float = 1e-2, task_weight: float = 1.0) -> None:
        owner = type(self).__name__
        self.bias = _parameter(owner, "bias", bias, positive=True)
        self.task_weight = _parameter(owner, "task_weight", task_weight, positive=True)

    def damping_factor(self, inp: DampingInput) -> float:
        energy = 0.5 * self.task_weight * float(inp.residual @ inp.residual)
        return float(np.sqrt((energy + self.bias) / self.task_weight))


class PerJointLimitDamping(DampingStrategy):
    """Beyond §4.2: every component within its own bound, |base_j + step_j| <= max_abs_j, the
    binding one at it (to ``tolerance``), and no chattering at a singularity.

    The thesis closes §4.2 noting that the real constraint of an arm is on each joint, not on
    the norm. Two parts, both from the one SVD:

    1. A singular floor: Baerlocher's rule (Eq. 4.18) with the threshold taken where it
       matters, s_c = |gamma_r| / L_r, gamma_r = u_r^T x_r the demand along the least singular
       direction and L_r = min_j (max_abs_j - |base_j|) / |v_rj| the largest speed the joint
       bounds allow along v_r. The v_r speed is then gamma_r / s_r (undamped) down to s_c,
       exactly L_r on [s_c/2, s_c], and falls linearly to 0 below, so a stretched arm facing
       an unreachable target settles instead of chattering (Eq. 4.23). Eq. (4.19) divides
       the whole ||x_r|| by the norm bound instead, which damps every direction when the
       error is large.
    2. The per-joint bounds: if the floor's step breaks one, the smallest larger mu = lambda^2
       that keeps them all, by safeguarded Newton steps on max_abs_j / |qdot_j(mu)| for the
       worst component j (nearly linear in mu near a singularity, as 1 / ||qdot|| is for
       Deo-Walker).

    Cost over the pseudo-inverse: O(n) for the floor, one check of n components; where a bound
    binds, a few Newton steps, each one product of V with two k-vectors. A component the levels
    above already push past its bound is held at |base_j| (never made worse). ``max_abs``
    overrides the level's bounds.
    """

    name = "per-joint"

    def __init__(self, max_abs=None, tolerance: float = 1e-6, max_iterations: int = 30) -> None:
        owner = type(self).__name__
        if max_abs is None:
            self.max_abs = None
        else:
            limits = np.atleast_1d(np.asarray(max_abs, dtype=float))
            if limits.ndim != 1 or np.any(np.isnan(limits)) or np.any(limits <= 0):
                raise TaskqpError(
                    f"{owner}: max_abs must be a vector of positive numbers (inf allowed), got {max_abs!r}"
                )
            self.max_abs = limits
        self.tolerance = _parameter(owner, "tolerance", tolerance, positive=True)
        self.max_iterations = _count(owner, "max_iterations", max_iterations)

    def _limits(self, inp: DampingInput) -> np.ndarray:
        limits = self.max_abs if self.max_abs is not None else inp.max_abs
        nv = inp.Vt.shape[1]
        if limits is None or np.shape(limits) != (nv,):
            raise TaskqpError(
                f"PerJointLimitDamping needs max_abs: {nv} per-component bounds (from the level or "
                f"max_abs=...), got {limits!r}"
            )
        return np.asarray(limits, dtype=float)

    def damping_factor(self, inp: DampingInput) -> float:
        return self.solve(inp).damping

    @staticmethod
    def singular_floor(inp: DampingInput, slack: np.ndarray) -> float:
        """Part 1: Eq. (4.18) with threshold s_c = |gamma_r| / L_r (0 if nothing may move)."""
        if not inp.s.size:
            return 0.0
        v_r = inp.Vt[-1]
        speed = np.divide(slack, np.abs(v_r), out=np.full_like(slack, np.inf), where=v_r != 0.0)
        top_speed = float(np.min(speed))
        if not 0.0 < top_speed < np.inf:
            return 0.0
        return baerlocher_damping(inp.s_min, abs(float(inp.gamma[-1])) / top_speed)

    def solve(self, inp: DampingInput) -> DampedStep:
        nv = inp.Vt.shape[1]
        base = np.zeros(nv) if inp.base is None else inp.base
        room = np.maximum(self._limits(inp), np.abs(base))
        scale = np.where(np.isfinite(room), 1.0 / room, 0.0)  # |x_j| * scale_j <= 1 is feasible
        slack = room - np.abs(base)
        floor = self.singular_floor(inp, slack)
        step = damped_step(inp, floor)
        if np.max(np.abs(base + step) * scale, initial=0.0) <= 1.0:
            return DampedStep(step, floor, 0)
        finite_slack = float(np.min(slack[np.isfinite(slack)], initial=np.inf))
        if not finite_slack > 0.0:  # a base component already at its bound: scale the step down
            return DampedStep(_scaled_into(base, step, room), floor, 0)
        upper = float(np.linalg.norm(inp.gamma)) * float(inp.s[0]) / finite_slack  # feasible mu
        return self._search(inp, base, scale, floor * floor, max(upper, floor * floor))

    def _search(
        self, inp: DampingInput, base: np.ndarray, scale: np.ndarray, lower: float, upper: float
    ) -> DampedStep:
        """Part 2: safeguarded Newton on mu, keeping the bracket (infeasible at ``lower``,
        feasible at ``upper``), on psi(mu) = 1 / ratio_j(mu) - 1 for the worst component j."""
        mu = lower
        for k in range(1, self.max_iterations + 1):
            x, dx = self._solution_and_slope(inp, base, mu)
            ratios = np.abs(x) * scale
            j = int(np.argmax(ratios))
            worst = float(ratios[j])
            if worst <= 1.0:
                upper = mu
                if worst >= 1.0 - self.tolerance:
                    return DampedStep(x - base, float(np.sqrt(mu)), k)
            else:
                lower = mu
            slope = -np.sign(x[j]) * dx[j] * scale[j] / (worst * worst) if worst > 0.0 else 0.0
            candidate = mu - (1.0 / worst - 1.0) / slope if slope > 0.0 else -1.0
            if not lower < candidate < upper:
                candidate = float(np.sqrt(lower * upper)) if lower > 0.0 else upper / 16.0
            mu = float(candidate)
        damping = float(np.sqrt(upper))
        return DampedStep(damped_step(inp, damping), damping, self.max_iterations)

    @staticmethod
    def _solution_and_slope(inp: DampingInput, base: np.ndarray, mu: float) -> tuple[np.ndarray, np.ndarray]:
        """base + step(mu) and its derivative in mu = lambda^2, as one product of V with two
        k-vectors (the truncated pseudo-inverse at mu = 0)."""
        factors = damping_factors(inp.s, float(np.sqrt(mu)))
        denominator = np.where(factors != 0.0, inp.s * inp.s + mu, 1.0)
        pair = inp.Vt.T @ np.column_stack((factors * inp.gamma, -factors * inp.gamma / denominator))
        return base + pair[:, 0], pair[:, 1]


class SingularFloorDamping(SingularRegionDamping):
    """Beyond §4.2: Eq. (4.17) with the singular floor of :class:`PerJointLimitDamping`,
    lambda = max(lambda_4.17, lambda_floor), the bounds left to the solver's saturation.

    The floor (Eq. 4.18 with s_c = |gamma_r| / L_r, :meth:`PerJointLimitDamping.singular_floor`)
    is 0 while the demand gamma_r along the least singular direction fits the speed L_r the
    component bounds allow along v_r, so away from that the step is Eq. (4.17)'s. Where it does
    not fit (a large error at a near-singular level: an unreachable target) it caps the v_r speed
    at L_r and brings it to 0 at the singularity, so the closed loop settles instead of jumping
    between the bounds every step (thesis Table 4.1, metric I). Unlike the per-joint strategy it
    does not raise lambda to keep every component within its bound: that is the saturation's job
    (STPIK's null-space saturation keeps the progress a larger lambda would damp away). Measured
    in docs/stpik.md ("Chattering"). Without per-component bounds (``max_abs`` None) it is
    Eq. (4.17) alone. Runs on the Python level path (the compiled kernel covers Eq. 4.17 only).
    """

    name = "singular-floor"

    def damping_factor(self, inp: DampingInput) -> float:
        damping = super().damping_factor(inp)
        if inp.max_abs is None or not inp.s.size:
            return damping
        base = np.zeros(inp.Vt.shape[1]) if inp.base is None else inp.base
        room = np.maximum(np.asarray(inp.max_abs, dtype=float), np.abs(base))
        return max(damping, PerJointLimitDamping.singular_floor(inp, room - np.abs(base)))


def _scaled_into(base: np.ndarray, step: np.ndarray, room: np.ndarray) -> np.ndarray:
    """c * step with the largest c in [0, 1] keeping |base + c step| <= room componentwise."""
    bound = np.where(step > 0.0, room - base, -room - base)
    moving = (step != 0.0) & np.isfinite(room)
    c = np.min(bound[moving] / step[moving], initial=1.0)
    return max(min(c, 1.0), 0.0) * step


#: The strategies by name, for hierarchy files and the experiments (``make_damping``).
STRATEGIES: dict[str, type[DampingStrategy]] = {
    "none": NoDamping,
    "constant": ConstantDamping,
    "singular-region": SingularRegionDamping,
    "caccavale": SingularRegionDamping,
    "maciejewski": MaciejewskiDamping,
    "deo-walker": DeoWalkerDamping,
    "baerlocher": BaerlocherDamping,
    "iterative-baerlocher": IterativeBaerlocherDamping,
    "sugihara": SugiharaDamping,
    "per-joint": PerJointLimitDamping,
    "singular-floor": SingularFloorDamping,
}


def make_damping(name: str, **params) -> DampingStrategy:
    """The strategy registered as ``name`` built with ``params``, e.g.
    ``make_damping("iterative-baerlocher", gain=1e-2, iterations=40)``."""
    try:
        cls = STRATEGIES[name]
    except KeyError:
        raise TaskqpError(f"unknown damping strategy {name!r}; available: {', '.join(STRATEGIES)}") from None
    signature = inspect.signature(cls.__init__)
    accepted = [p for p in signature.parameters if p != "self"]
    unknown = sorted(set(params) - set(accepted))
    if unknown:
        raise TaskqpError(
            f"damping {name!r} has no parameter {', '.join(unknown)}; its parameters: {', '.join(accepted) or '(none)'}"
        )
    return cls(**params)
