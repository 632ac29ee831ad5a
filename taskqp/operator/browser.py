"""Headless Chromium for the console's browser tests and its real-time benchmark.

The Debian ``chromium`` package (``apt-get install -y chromium``, as root; ``.ci/run`` does it)
driven by Playwright for Python through ``executable_path``, with software GL (SwiftShader).
Never ``playwright install``: it downloads a browser.
"""

from __future__ import annotations

from pathlib import Path

from taskqp.errors import TaskqpError

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ("--no-sandbox", "--use-gl=swiftshader", "--enable-unsafe-swiftshader")


def launch_chromium(playwright):
    """A headless Chromium from a started ``sync_playwright()`` object; raises TaskqpError saying
    how to install Chromium when it is missing."""
    if not CHROMIUM.exists():
        raise TaskqpError(
            f"headless Chromium is missing at {CHROMIUM}: run `apt-get install -y chromium` as root"
        )
    return playwright.chromium.launch(executable_path=str(CHROMIUM), args=list(CHROMIUM_ARGS))
