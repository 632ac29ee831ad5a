"""Mission control of the ROBUST architecture (thesis §3.4, Fig. 3.23-3.24): actions as bundled
hierarchies, the HOLD-based state machine, mission files and the vehicle-only mission loop."""

from taskqp.mission.actions import ACTIONS, action_spec
from taskqp.mission.machine import Event, MissionControl
from taskqp.mission.mission_file import ActionCommand, Mission, load_mission, mission_from_dict
from taskqp.mission.runner import MissionLog, run_mission

__all__ = [
    "ACTIONS",
    "ActionCommand",
    "Event",
    "Mission",
    "MissionControl",
    "MissionLog",
    "action_spec",
    "load_mission",
    "mission_from_dict",
    "run_mission",
]
