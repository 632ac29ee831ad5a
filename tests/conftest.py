"""Shared fixtures: the preset robots, fixed-base and floating."""

import numpy as np
import pytest

import robots


@pytest.fixture(scope="session")
def jaco2() -> robots.UVMS:
    return robots.UVMS.fixed_base(robots.arms.jaco2_7dof_spherical())


@pytest.fixture(scope="session")
def uvms() -> robots.UVMS:
    """The 13-DOF UVMS: BlueROV2-Heavy-sized body carrying the Jaco2 under its hull."""
    return robots.UVMS(
        robots.arms.jaco2_7dof_spherical(), mount=robots.mount_from([0.2, 0.0, 0.15], [np.pi, 0.0, 0.0])
    )


@pytest.fixture(params=["fixed", "floating"], scope="session")
def robot(request, jaco2, uvms) -> robots.UVMS:
    return jaco2 if request.param == "fixed" else uvms
