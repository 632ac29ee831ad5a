"""Screenshot of the console mid-survey: ``python -m experiments.operator.console_screenshot docs/console.png``.

The assistive-survey script is flown at full speed up to ``--start`` seconds, then the server
starts in real time, headless Chromium attaches, and the script goes on for ``--watch``
seconds of real time (so the page's plots fill) before the screenshot.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from experiments.operator.assistive_survey import SCRIPT, _apply
from taskqp.operator.browser import launch_chromium
from taskqp.operator.realtime import ConsoleSession
from taskqp.operator.server import ConsoleServer


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("path", type=Path)
    parser.add_argument(
        "--start", type=float, default=95.0, help="simulated seconds flown before the page attaches"
    )
    parser.add_argument("--watch", type=float, default=30.0, help="real-time seconds watched before the shot")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    session = ConsoleSession()
    script = list(SCRIPT)
    while session.t < args.start:
        while script and script[0][0] <= session.t + 1e-9:
            _apply(session, script.pop(0)[1])
        session.step_for(0.01)
    server = ConsoleServer(session, port=0).start()
    try:
        with sync_playwright() as p:
            browser = launch_chromium(p)
            page = browser.new_page(viewport={"width": 1400, "height": 960})
            page.goto(server.url)
            page.wait_for_function("window.consoleState.framesRendered > 2", timeout=20_000)
            end = time.monotonic() + args.watch
            while time.monotonic() < end:
                while script and script[0][0] <= session.t:
                    _apply(session, script.pop(0)[1])
                time.sleep(0.05)
            args.path.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(args.path), full_page=True)
            browser.close()
    finally:
        server.stop()
    return args.path


if __name__ == "__main__":
    main()
