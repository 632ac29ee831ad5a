"""Dynamic control of the vehicle (thesis ch. 3): adaptive law and baselines, code-generated with CasADi.

- :mod:`taskqp.control.laws` — AdaptiveLaw (3.1)-(3.5), (3.47); PID and VelocityPI baselines.
- :mod:`taskqp.control.regressors` — Y of (3.18), (3.22) and the full (2.21).
- :mod:`taskqp.control.closed_loop` — law + allocation + actuators + RK4 plant, numpy or compiled.
- :mod:`taskqp.control.codegen` — C generation, compilation, on-disk cache, VM fallback.
- :mod:`taskqp.control.references` — trapezoidal velocity profiles for pose references.
"""

from taskqp.control.closed_loop import ClosedLoop, ClosedLoopLog
from taskqp.control.codegen import CompiledFunction, cache_dir, compile_function, find_compiler
from taskqp.control.laws import PID, AdaptiveLaw, VelocityPI
from taskqp.control.regressors import regressor, true_parameters

__all__ = [
    "PID",
    "AdaptiveLaw",
    "ClosedLoop",
    "ClosedLoopLog",
    "CompiledFunction",
    "VelocityPI",
    "cache_dir",
    "compile_function",
    "find_compiler",
    "regressor",
    "true_parameters",
]
