"""Dynamic control of the vehicle (thesis ch. 3): adaptive law and baselines, code-generated with CasADi.

- :mod:`taskqp.control.laws` — AdaptiveLaw (3.1)-(3.5), (3.47); PID and VelocityPI baselines.
- :mod:`taskqp.control.regressors` — Y of (3.18), (3.22) and the full (2.21).
- :mod:`taskqp.control.closed_loop` — law + allocation + actuators + RK4 plant, numpy or compiled.
- :mod:`taskqp.control.codegen` — C generation, compilation, on-disk cache, VM fallback.
- :mod:`taskqp.control.references` — trapezoidal velocity profiles for pose references.
- :mod:`taskqp.control.recursive` — the UVMS recursive regressor Y_bar (3.34)-(3.43).
- :mod:`taskqp.control.uvms_law` — RecursiveAdaptiveLaw (3.44)-(3.45), with/without arm knowledge.
- :mod:`taskqp.control.joint_control` — JointPID and ComputedTorque for the arm.
- :mod:`taskqp.control.stack` — ClosedStack: solver -> references -> dynamic control -> allocation -> plant.
- :mod:`taskqp.control.uvms_symbolic` — the coupled plant in CasADi, for the compiled stack.
"""

from taskqp.control.closed_loop import ClosedLoop, ClosedLoopLog
from taskqp.control.codegen import CompiledFunction, cache_dir, compile_function, find_compiler
from taskqp.control.joint_control import ComputedTorque, JointPID
from taskqp.control.laws import PID, AdaptiveLaw, VelocityPI
from taskqp.control.regressors import regressor, true_parameters
from taskqp.control.stack import ClosedStack, StackLog
from taskqp.control.uvms_law import RecursiveAdaptiveLaw

__all__ = [
    "PID",
    "AdaptiveLaw",
    "ClosedLoop",
    "ClosedLoopLog",
    "ClosedStack",
    "CompiledFunction",
    "ComputedTorque",
    "JointPID",
    "RecursiveAdaptiveLaw",
    "StackLog",
    "VelocityPI",
    "cache_dir",
    "compile_function",
    "find_compiler",
    "regressor",
    "true_parameters",
]
