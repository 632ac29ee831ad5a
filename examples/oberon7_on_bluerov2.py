"""The Oberon7 underwater arm (uuv_simulator URDF, gripper locked) on a BlueROV2 Heavy, STPIK
with its joint limits and an end-effector target. Run: ``python examples/oberon7_on_bluerov2.py [--view]``."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from arm_on_bluerov2 import run

import robots


def main(argv: list[str] | None = None) -> dict:
    arm = robots.arms.oberon7_urdf()
    return run(
        arm, [0.0, 0.6, -0.9, 0.0, 0.6, 0.0], [0.25, 0.15, 0.15], argv, description=__doc__.splitlines()[0]
    )


if __name__ == "__main__":
    main()
