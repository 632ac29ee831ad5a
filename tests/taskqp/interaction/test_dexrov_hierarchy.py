"""The DexROV hierarchy and the manipulation loop's argument checks."""

import numpy as np
import pytest

import robots
from taskqp.errors import TaskqpError
from taskqp.interaction import (
    AdmittanceFilter,
    ManipulationLoop,
    Panel,
    ValveTurningSchedule,
    dexrov_hierarchy,
)
from tasks import JointLimit, ManipulabilityLimit, VehiclePose, VirtualWall

PANEL = Panel((1.77, 0.3, 1.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0))
STATION = (np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]))


@pytest.fixture(scope="module")
def dexrov() -> robots.UVMS:
    return robots.UVMS(
        robots.arms.intervention_6dof(), mount=robots.mount_from((0.9, 0.3, 0.6), (np.pi, 0, 0))
    )


def test_levels_are_safety_station_keeping_then_the_end_effector(dexrov):
    """Level 0 holds the five joint limits, both walls and the manipulability minimum; then station, EE pose."""
    levels = dexrov_hierarchy(dexrov, PANEL, STATION).levels
    assert len(levels) == 3
    kinds = [type(task) for task in levels[0]]
    assert (
        kinds.count(JointLimit) == 5
        and kinds.count(VirtualWall) == 2
        and kinds.count(ManipulabilityLimit) == 1
    )
    assert isinstance(levels[1][0], VehiclePose) and levels[2][0].name == "ee_pose"


def test_panel_wall_normal_points_to_the_robot(dexrov):
    """Eq. (4.38)'s normal of the panel wall is the panel's outward normal: positive distance on the robot side."""
    wall = dexrov_hierarchy(dexrov, PANEL, STATION).task("panel_wall")
    np.testing.assert_allclose(wall.normal, PANEL.normal, atol=1e-12)
    assert wall.value(dexrov.state(q=np.array([0.0, -0.3, 0.3, 0.0, 1.0, 0.0])))[0] > 0.1


def test_fixed_base_and_mismatched_sampling_are_refused(dexrov):
    """A fixed-base arm has no station to keep; the filter must run at the loop's sampling time."""
    with pytest.raises(TaskqpError, match="floating"):
        dexrov_hierarchy(robots.UVMS.fixed_base(robots.arms.intervention_6dof()), PANEL, STATION)
    hierarchy = dexrov_hierarchy(dexrov, PANEL, STATION)
    p, R = dexrov.frame_pose(dexrov.state(q=np.array([0.0, -0.3, 0.3, 0.0, 1.0, 0.0])))
    schedule = ValveTurningSchedule(PANEL, (p.copy(), R.copy()))
    filt = AdmittanceFilter(1.0, 10.0, 10.0, 0.005)
    with pytest.raises(TaskqpError, match="dt"):
        ManipulationLoop(dexrov, hierarchy, PANEL, schedule, admittance=filt, dt=0.01)
