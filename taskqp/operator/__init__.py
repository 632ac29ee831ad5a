"""The assistive ROV framework of thesis §4.3 and its web console.

- :mod:`taskqp.operator.scenario` — Girona 500 (vehicle only) over a height-map seabed, a panel, obstacles.
- :mod:`taskqp.operator.sensors` — frontal planar laser scanner, bottom altimeter, depth meter, camera.
- :mod:`taskqp.operator.assistance` — the task toggles and their rules, operator commands, telemetry.
- :mod:`taskqp.operator.vehicle_sim` — kinematic or dynamic driving, switchable at run time.
- :mod:`taskqp.operator.realtime` — the 100 Hz real-time loop that never waits for a client.
- :mod:`taskqp.operator.server` — the console: HTTP + WebSocket server and the shipped page.
"""

from taskqp.operator.assistance import AssistiveFramework, OperatorCommand
from taskqp.operator.scenario import Scenario, default_scenario, vehicle_only

__all__ = ["AssistiveFramework", "OperatorCommand", "Scenario", "default_scenario", "vehicle_only"]
