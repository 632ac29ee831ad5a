"""The viewer in a real browser: headless Chromium (Debian's, through Playwright) loads the
viser page served on 127.0.0.1, connects, and draws the robot (its yellow hull is on screen)."""

import sys
from pathlib import Path

import numpy as np
import pytest

import robots
import taskqp
from taskqp import viz

CHROMIUM = Path("/usr/bin/chromium")
EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def run():
    sys.path.insert(0, str(EXAMPLES))
    try:
        from arm_on_bluerov2 import build
    finally:
        sys.path.remove(str(EXAMPLES))
    hierarchy, state = build(robots.arms.oberon7_urdf(), [0.0, 0.6, -0.9, 0.0, 0.6, 0.0], [0.25, 0.15, 0.15])
    return hierarchy, taskqp.simulate(taskqp.STPIK(hierarchy), state, 1.0)


def test_replay_page_shows_the_robot_in_chromium(run, tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    if not CHROMIUM.exists():
        pytest.skip("Debian chromium is not installed (.ci/run installs it)")
    hierarchy, log = run
    viewer = viz.replay(log, hierarchy)
    try:
        assert viewer.url.startswith("http://127.0.0.1:")
        with sync_api.sync_playwright() as playwright:
            browser = playwright.chromium.launch(
                executable_path=str(CHROMIUM),
                args=["--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"],
            )
            page = browser.new_page(viewport={"width": 900, "height": 600})
            page.goto(viewer.url)
            page.wait_for_selector("canvas", timeout=30000)
            for _ in range(100):  # until the page's websocket reaches the server
                if viewer.server.get_clients():
                    break
                page.wait_for_timeout(100)
            assert len(viewer.server.get_clients()) == 1
            viewer.slider.value = len(log.t) - 1  # the slider moves the robot to the last step
            page.wait_for_timeout(1500)
            shot = tmp_path / "replay.png"
            page.screenshot(path=str(shot))
            browser.close()
    finally:
        viewer.close()
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=int)
    hull = (
        (pixels[..., 0] > 180)
        & (pixels[..., 1] > 130)
        & (pixels[..., 2] < 140)
        & (pixels[..., 0] - pixels[..., 2] > 80)
    )
    assert hull.sum() > 500, "the hull is not on screen"
    vehicle = viewer._nodes["/robot/vehicle"]
    np.testing.assert_allclose(vehicle.position, log.position[-1], atol=1e-9)
