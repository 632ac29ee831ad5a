"""``taskqp bench console``: the console's real-time margin — the 100 Hz loop's step compute time
(sense + switching rule + STPIK + vehicle + telemetry snapshot) against its 10 ms period, with no
browser and with one headless Chromium attached and driving, measured one after the other in
one run, on the real server (needs Debian ``chromium`` and Playwright; see taskqp.operator.browser).

The page holds a surge key and enables auto-depth, the minimum altitude and obstacle
avoidance, so the laser, the altimeter and the set-based tasks all work. ``repeat`` / 100 is the
number of seconds measured per case (at least 5).
"""

from __future__ import annotations

import time

import numpy as np

from taskqp.operator.browser import launch_chromium
from taskqp.operator.realtime import PERIOD
from taskqp.operator.server import ConsoleServer
from taskqp.tools.registry import Benchmark


def _row(case: str, server: ConsoleServer, start: int, late: int, overruns: int) -> dict:
    times = np.asarray(list(server.session.step_times))[start:] * 1e3
    cpu = np.asarray(list(server.session.step_cpu_times))[start:] * 1e3
    return {
        "case": case,
        "steps": int(times.size),
        "median_ms": float(np.median(times)),
        "p99_ms": float(np.percentile(times, 99)),
        "max_ms": float(times.max()),
        "cpu_median_ms": float(np.median(cpu)),
        "cpu_p99_ms": float(np.percentile(cpu, 99)),
        "period_ms": PERIOD * 1e3,
        "p99_margin": float(PERIOD * 1e3 / np.percentile(times, 99)),
        "late_steps": server.session.late_steps - late,
        "overruns": server.session.overruns - overruns,
    }


def run(repeat: int) -> list[dict]:
    from playwright.sync_api import sync_playwright

    seconds = max(5.0, int(repeat) / 100.0)
    server = ConsoleServer(port=0).start()
    try:
        session = server.session
        for task in ("auto_depth", "minimum_altitude", "obstacle_avoidance"):
            session.request({"type": "toggle", "task": task, "on": True})
        session.request({"type": "command", "velocity": [0.5, 0, 0, 0, 0, 0.1]})
        time.sleep(1.0)
        start, late, overruns = len(session.step_times), session.late_steps, session.overruns
        time.sleep(seconds)
        rows = [_row("no browser", server, start, late, overruns)]
        session.request({"type": "command", "velocity": [0, 0, 0, 0, 0, 0]})
        with sync_playwright() as p:
            browser = launch_chromium(p)
            page = browser.new_page(viewport={"width": 1400, "height": 1000})
            page.goto(server.url)
            page.wait_for_function("window.consoleState.framesRendered > 2", timeout=20_000)
            page.keyboard.down("w")
            start, late, overruns = len(session.step_times), session.late_steps, session.overruns
            time.sleep(seconds)
            frames = page.evaluate("window.consoleState.framesRendered")
            page.keyboard.up("w")
            rows.append(
                _row("one headless Chromium driving", server, start, late, overruns) | {"page_frames": frames}
            )
            browser.close()
        return rows
    finally:
        server.stop()


BENCHMARK = Benchmark(
    name="console",
    description="console real-time margin: 100 Hz step time vs 10 ms, no browser vs one Chromium attached",
    run=run,
)
