"""Regenerate docs/replay.png: the Oberon7 example's replay in the viser viewer, photographed by
headless Chromium through Playwright at the step closest to the guard (the gripper and the guard
turn amber: past the activation threshold). Run from the repository root:
``python docs/replay_png.py``."""

import sys
from pathlib import Path

import numpy as np
from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "examples"))

from arm_on_bluerov2 import build  # noqa: E402

import robots  # noqa: E402
import taskqp  # noqa: E402
from taskqp import viz  # noqa: E402


def main() -> None:
    hierarchy, state = build(robots.arms.oberon7_urdf(), [0.0, 0.6, -0.9, 0.0, 0.6, 0.0], [0.25, 0.15, 0.15])
    log = taskqp.simulate(taskqp.STPIK(hierarchy), state, 6.0)
    viewer = viz.replay(log, hierarchy)
    robot = hierarchy.robot
    centre = 0.5 * (robot.frame_pose(state, "base")[0] + robot.frame_pose(state)[0])
    viewer.look_at(centre, distance=1.6, direction=(0.3, -0.9, -0.6))
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path="/usr/bin/chromium",
            args=["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"],
        )
        page = browser.new_page(viewport={"width": 1100, "height": 650})
        page.goto(viewer.url)
        page.wait_for_selector("canvas", timeout=30000)
        page.wait_for_timeout(3000)
        viewer.slider.value = int(np.argmin(log.values["ee_guard_distance"][:, 0]))
        page.wait_for_timeout(2000)
        page.add_style_tag(
            content="[class*=Notification-root]{display:none !important}"
        )  # software-GL notice
        page.wait_for_timeout(500)
        page.screenshot(path=str(ROOT / "docs" / "replay.png"))
        browser.close()
    viewer.close()


if __name__ == "__main__":
    main()
