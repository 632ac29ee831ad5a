"""The Kinova Jaco2 7-DOF (Kinova's j2s7s300 URDF, fingers locked) on a BlueROV2 Heavy, STPIK
with its joint limits and an end-effector target. Run: ``python examples/jaco2_on_bluerov2.py [--view]``."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from arm_on_bluerov2 import run

import robots


def main(argv: list[str] | None = None) -> dict:
    arm = robots.arms.jaco2_j2s7s300_urdf()
    return run(arm, robots.arms.JACO2_URDF_HOME, [0.15, 0.1, 0.1], argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    main()
