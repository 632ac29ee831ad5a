"""The Kinova Gen3 7-DOF (Kinova's URDF) on a BlueROV2 Heavy, STPIK with its joint limits and an
end-effector target. Run: ``python examples/gen3_on_bluerov2.py [--view]``."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from arm_on_bluerov2 import run

import robots

#: Kinova's "home" pose (0, 15°, 180°, -130°, 0, 55°, 90°) [rad].
HOME = [0.0, 0.26, 3.14, -2.27, 0.0, 0.96, 1.57]


def main(argv: list[str] | None = None) -> dict:
    arm = robots.arms.kinova_gen3_7dof_urdf()
    return run(arm, HOME, [0.15, 0.1, 0.1], argv, description=__doc__.splitlines()[0])


if __name__ == "__main__":
    main()
