"""``taskqp console`` as a user starts it: a subprocess serving the page until Ctrl-C."""

import signal
import subprocess
import sys
import urllib.request

from helpers import default_sigint

from taskqp.operator.server import ConsoleServer
from taskqp.tools import cli


def test_taskqp_console_serves_the_page_and_stops_on_ctrl_c():
    """The command prints its address, serves the shipped page there, and exits 0 on SIGINT."""
    process = subprocess.Popen(
        [sys.executable, "-m", "taskqp.tools.cli", "console", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    try:
        line = process.stdout.readline()
        assert "open http://127.0.0.1:" in line, line + process.stderr.read()
        url = line.split("open ", 1)[1].split()[0]
        page = urllib.request.urlopen(url, timeout=10).read().decode()
        assert "taskqp assistive ROV console" in page
        assert b"Render" in urllib.request.urlopen(url + "static/render.js", timeout=10).read()
    finally:
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=15) == 0


def test_a_busy_port_is_an_error_not_a_crash(capsys):
    """Asking for a port already in use ends with a one-line error and exit status 2."""
    server = ConsoleServer(port=0).start()
    try:
        assert cli.main(["console", "--port", str(server.port)]) == 2
        assert "could not start" in capsys.readouterr().err
    finally:
        server.stop()
