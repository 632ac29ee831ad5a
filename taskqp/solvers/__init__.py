"""Kinematic solvers behind one interface (:class:`taskqp.solvers.base.Solver`).

- ``base``: the protocol, DEFAULT_DT, velocity bounds, :func:`make_solver` (entry points
  ``taskqp.solvers``); ``builtin``: the factories taskqp registers; ``report``: the reports;
- ``evaluation``: the one per-step evaluation of the tasks every solver consumes;
- ``stpik``: set-based task-priority IK (``levels`` Eq. 2.48-2.50, ``tree`` Algorithm 1,
  ``saturation``, ``solver``); ``damping``: the DLS strategies;
- ``hqp``: the QP cascade, its backends and DAQP's native hierarchy; ``mink``: mink's QP.
"""
