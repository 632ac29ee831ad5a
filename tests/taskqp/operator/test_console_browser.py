"""The console page in a real headless Chromium (Debian ``chromium``) driven by Playwright,
against the real server on localhost. No browser mock: if Chromium or Playwright is missing
these tests fail with the command that installs it (CI installs both)."""

import json
import time
import urllib.request

import pytest

from taskqp.operator.browser import CHROMIUM, launch_chromium
from taskqp.operator.server import ConsoleServer

WAIT_MS = 10_000


def _require_browser():
    if not CHROMIUM.exists():
        pytest.fail(
            f"headless Chromium is missing at {CHROMIUM}: run `apt-get install -y chromium` (as root; .ci/run does)"
        )
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.fail(
            "Playwright is missing: `pip install -e '.[test]'` installs it (never `playwright install`)"
        )
    return sync_playwright


@pytest.fixture(scope="module")
def server():
    console = ConsoleServer(port=0).start()
    yield console
    console.stop()


@pytest.fixture(scope="module")
def browser():
    sync_playwright = _require_browser()
    with sync_playwright() as p:
        chromium = launch_chromium(p)
        yield chromium
        chromium.close()


@pytest.fixture(scope="module")
def page(server, browser):
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.goto(server.url)
    page.wait_for_function("window.consoleState.framesRendered > 2", timeout=WAIT_MS)
    yield page
    assert errors == [], f"JavaScript errors on the page: {errors}"
    page.close()


def _until(condition, timeout=5.0, what="condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _distinct_colours(page, canvas_id: str) -> int:
    return page.evaluate(
        """id => {
            const c = document.getElementById(id);
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            const s = new Set();
            for (let i = 0; i < d.length; i += 16) s.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
            return s.size;
        }""",
        canvas_id,
    )


def test_page_loads_and_shows_the_scene(page):
    """The page connects as the driver and draws the 3-D scene and the camera view (many colours)."""
    assert page.evaluate("window.consoleState.role") == "driver"
    assert _distinct_colours(page, "scene") > 200
    assert _distinct_colours(page, "camera") > 50
    assert page.locator("#toggle-auto_depth").count() == 1
    assert "depth" in page.locator("#telemetry").inner_text()


def test_toggling_auto_depth_on_the_page_changes_the_servers_hierarchy(page, server):
    """Clicking auto-depth enables the task in the server's hierarchy; clicking again disables it."""
    hierarchy = server.session.framework.hierarchy
    assert not hierarchy.is_enabled("auto_depth")
    page.click("#toggle-auto_depth")
    _until(lambda: hierarchy.is_enabled("auto_depth"), what="auto_depth enabled on the server")
    page.wait_for_function("document.getElementById('toggle-auto_depth').checked", timeout=WAIT_MS)
    page.click("#toggle-auto_depth")
    _until(lambda: not hierarchy.is_enabled("auto_depth"), what="auto_depth disabled on the server")


def test_a_keyboard_command_moves_the_vehicle(page, server):
    """Holding W (surge) for a second moves the vehicle forward: the page's telemetry shows it."""
    x0 = page.evaluate("window.consoleState.telemetry.position[0]")
    page.keyboard.down("w")
    _until(lambda: server.session.framework.command_tasks["body"].command()[0] > 0, what="the surge command")
    time.sleep(1.0)
    page.keyboard.up("w")
    page.wait_for_function(f"window.consoleState.telemetry.position[0] > {x0 + 0.2}", timeout=WAIT_MS)
    assert page.evaluate("window.consoleState.telemetry.position[0]") > x0 + 0.2
    _until(
        lambda: server.session.framework.command_tasks["body"].command()[0] == 0, what="the command released"
    )


@pytest.mark.parametrize(("typed", "message"), [("abc", "must be a number"), ("9999", "must be in")])
def test_an_invalid_parameter_is_refused_on_the_page_and_the_simulation_runs_on(page, server, typed, message):
    """A non-numeric or out-of-range depth typed on the page shows a refusal; the parameter is
    unchanged and the simulation keeps stepping."""
    session = server.session
    before = session.framework.parameters["depth_target"]
    page.fill("#param-depth_target", typed)
    page.press("#param-depth_target", "Enter")
    page.wait_for_function(
        f"document.getElementById('message').className.includes('refused') && "
        f"document.getElementById('message').textContent.includes({json.dumps(message)})",
        timeout=WAIT_MS,
    )
    assert page.locator("#message").is_visible()
    steps = session.steps
    _until(lambda: session.steps > steps + 20, what="the simulation stepping on")
    assert session.framework.parameters["depth_target"] == before
    assert session.running
    state = json.loads(urllib.request.urlopen(server.url + "api/state", timeout=5).read())
    assert state["stats"]["steps"] > 0


def test_a_second_browser_watches_but_does_not_drive(server, browser, page):
    """A second page is a viewer: its toggle is refused with a message, the hierarchy unchanged."""
    viewer = browser.new_page()
    try:
        viewer.goto(server.url)
        viewer.wait_for_function("window.consoleState.role === 'viewer'", timeout=WAIT_MS)
        viewer.click("#toggle-heading")
        viewer.wait_for_function(
            "(window.consoleState.lastRefusal || '').includes('viewer')", timeout=WAIT_MS
        )
        assert not server.session.framework.hierarchy.is_enabled("heading")
    finally:
        viewer.close()
    _until(lambda: len(server.clients) == 1, what="the viewer gone")


def test_a_screenshot_is_written(page, tmp_path):
    """The test run writes a screenshot of the console to its tmp dir."""
    path = tmp_path / "console.png"
    page.screenshot(path=str(path), full_page=True)
    assert path.stat().st_size > 20_000
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
