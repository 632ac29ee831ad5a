"""Statistics of the solver comparison: binomial confidence intervals and paired tests.

- :func:`wilson_interval`: the Wilson score interval of a success rate (Wilson 1927; Agresti
  and Coull 1998 recommend it over the Wald interval for small n or rates near 0 or 1).
- :func:`mcnemar_exact`: the paired comparison of two solvers on the same scenes: only the
  discordant scenes (one succeeds, the other not) carry information; under "no difference"
  each is a fair coin, so the two-sided p-value is the exact binomial (sign) test on them.
"""

from __future__ import annotations

import math

from taskqp.errors import TaskqpError

#: z of a two-sided 95 % interval.
Z_95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval of successes / n.

    Args:
        successes: the number of successes (0 <= successes <= n).
        n: the number of trials (>= 0; n = 0 gives (0, 1)).
        z: the normal quantile (default: 95 %).

    Returns:
        (lower, upper), within [0, 1].

    Raises:
        TaskqpError: successes outside [0, n].
    """
    if n < 0 or not 0 <= successes <= n:
        raise TaskqpError(f"wilson_interval needs 0 <= successes <= n, got {successes} of {n}")
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def mcnemar_exact(only_a: int, only_b: int) -> float:
    """Two-sided exact McNemar (sign) test.

    Args:
        only_a: scenes where solver A succeeds and B does not.
        only_b: scenes where B succeeds and A does not.

    Returns:
        The p-value (1.0 with no discordant scene).

    Raises:
        TaskqpError: a negative count.
    """
    if only_a < 0 or only_b < 0:
        raise TaskqpError(f"mcnemar_exact needs counts >= 0, got {only_a}, {only_b}")
    n = only_a + only_b
    if n == 0:
        return 1.0
    k = min(only_a, only_b)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n
    return min(1.0, 2.0 * tail)


def paired_comparison(a: list[bool], b: list[bool]) -> dict:
    """A against B on the same scenes.

    Args:
        a: per scene, whether solver A succeeded.
        b: the same for B (same length and order).

    Returns:
        {"scenes", "both", "only_a", "only_b", "neither", "p_value"} (exact McNemar).

    Raises:
        TaskqpError: the lists differ in length.
    """
    if len(a) != len(b):
        raise TaskqpError(f"paired_comparison needs equal-length lists, got {len(a)} and {len(b)}")
    only_a = sum(x and not y for x, y in zip(a, b))
    only_b = sum(y and not x for x, y in zip(a, b))
    both = sum(x and y for x, y in zip(a, b))
    return {
        "scenes": len(a),
        "both": both,
        "only_a": only_a,
        "only_b": only_b,
        "neither": len(a) - both - only_a - only_b,
        "p_value": mcnemar_exact(only_a, only_b),
    }


__all__ = ["Z_95", "mcnemar_exact", "paired_comparison", "wilson_interval"]
