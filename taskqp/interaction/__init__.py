"""Interaction with the environment (thesis §4.4, DexROV): panel and valve, contact, wrist sensor, admittance.

- :class:`Panel`, :class:`ValveParameters`: the mock-up panel with a flat valve on a revolute
  axis with friction and stops;
- :class:`GripperPanelContact`, :class:`ContactParameters`, :class:`Gripper`: compliant contact
  (spring-damper normal force, regularised Coulomb friction);
- :class:`WrenchSensor`: the wrist force/torque sensor (sensor frame, seeded noise, bias);
- :class:`AdmittanceFilter`: Eq. (4.40)-(4.41) with the selection matrix K_f;
- :class:`ValveTurningSchedule`, :class:`ManipulationLoop`, :func:`dexrov_hierarchy`: the
  "turn the valve" operation through admittance -> STPIK -> robot -> contact.
"""

from taskqp.interaction.admittance import PHASE_SELECTIONS, AdmittanceFilter, AdmittanceOutput
from taskqp.interaction.contact import (
    HANDLE_CONTACT,
    PANEL_CONTACT,
    ContactParameters,
    ContactResult,
    Gripper,
    GripperPanelContact,
)
from taskqp.interaction.dexrov import DexrovWalls, InteractionLog, ManipulationLoop, dexrov_hierarchy
from taskqp.interaction.panel import Panel, Valve, ValveParameters
from taskqp.interaction.schedule import PHASES, PoseSegment, ValveTurningSchedule
from taskqp.interaction.sensor import WrenchSensor, wrench_at_point

__all__ = [
    "HANDLE_CONTACT",
    "PANEL_CONTACT",
    "PHASES",
    "PHASE_SELECTIONS",
    "AdmittanceFilter",
    "AdmittanceOutput",
    "ContactParameters",
    "ContactResult",
    "DexrovWalls",
    "Gripper",
    "GripperPanelContact",
    "InteractionLog",
    "ManipulationLoop",
    "Panel",
    "PoseSegment",
    "Valve",
    "ValveParameters",
    "ValveTurningSchedule",
    "WrenchSensor",
    "dexrov_hierarchy",
    "wrench_at_point",
]
