"""The operator console: an HTTP + WebSocket server (aiohttp) on its own thread, serving the page
shipped in ``taskqp/operator/web`` (no CDN, nothing downloaded) and streaming telemetry.

Several browsers may watch; one drives. The first to connect drives; a viewer may take control
("drive" request); when the driver leaves, the oldest viewer drives. Requests from a viewer, and
bad requests (unknown task, non-numeric or out-of-range value, malformed JSON) are refused with
a message the page shows; the simulation is never touched by a refused request.
Each client has its own sender that reads the newest snapshot when the client is ready: a slow
client skips snapshots, nothing queues and the simulation never waits.
"""

from __future__ import annotations

import asyncio
import itertools
import json
import logging
import threading
from collections.abc import Callable
from importlib import resources
from pathlib import Path

from aiohttp import WSMsgType, web

from taskqp.errors import TaskqpError
from taskqp.operator.realtime import ConsoleSession

LOG = logging.getLogger(__name__)
#: Telemetry rate to each browser [Hz].
SEND_RATE = 20.0
#: A browser that has not accepted a snapshot within this time is dropped [s].
SEND_TIMEOUT = 2.0
WEB_FILES = ("index.html", "console.js", "render.js", "plots.js", "console.css")


def web_dir() -> Path:
    return Path(str(resources.files("taskqp.operator") / "web"))


class _Client:
    def __init__(self, number: int, ws: web.WebSocketResponse) -> None:
        self.number = number
        self.ws = ws
        self.replies: list[dict] = []


class ConsoleServer:
    """``ConsoleServer(session, port=...).start()`` serves http://host:port/ until :meth:`stop`."""

    def __init__(
        self, session: ConsoleSession | None = None, *, host: str = "127.0.0.1", port: int = 8765
    ) -> None:
        self.session = ConsoleSession() if session is None else session
        self.host = host
        self.port = int(port)
        if not 0 <= self.port <= 65535:
            raise TaskqpError(f"port must be in 0..65535 (0: any free port), got {port}")
        self.clients: list[_Client] = []
        self.driver: _Client | None = None
        self._numbers = itertools.count(1)
        self._loop: asyncio.AbstractEventLoop | None = None
        self._runner: web.AppRunner | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    # ------------------------------------------------------------------ lifecycle
    def start(self) -> ConsoleServer:
        """Start the simulation and the server threads; returns once the port is listening."""
        self.session.start()
        self._thread = threading.Thread(target=self._serve, name="taskqp-console-http", daemon=True)
        self._thread.start()
        self._ready.wait(timeout=10.0)
        if self._error is not None:
            self.session.stop()
            raise TaskqpError(f"the console server could not start on {self.host}:{self.port}: {self._error}")
        return self

    def stop(self) -> None:
        if self._loop is not None and self._runner is not None:
            future = asyncio.run_coroutine_threadsafe(self._shutdown(), self._loop)
            try:
                future.result(timeout=5.0)
            except Exception as err:
                LOG.warning("console shutdown: %s", err)
            self._loop.call_soon_threadsafe(self._loop.stop)
        if self._thread is not None:
            self._thread.join(timeout=5.0)
        self.session.stop()

    def _serve(self) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        asyncio.set_event_loop(loop)
        try:
            loop.run_until_complete(self._startup())
        except OSError as err:
            self._error = err
            self._ready.set()
            return
        self._ready.set()
        loop.run_forever()
        loop.close()

    async def _startup(self) -> None:
        app = web.Application()
        app.router.add_get("/", self._index)
        app.router.add_get("/ws", self._websocket)
        app.router.add_get("/api/state", self._state)
        app.router.add_static("/static/", web_dir(), show_index=False)
        self._runner = web.AppRunner(app, access_log=None)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.port)
        await site.start()
        addresses = self._runner.addresses  # the bound socket tells the real port when 0 was asked
        if addresses:
            self.port = int(addresses[0][1])

    async def _shutdown(self) -> None:
        for client in list(self.clients):
            await client.ws.close()
        if self._runner is not None:
            await self._runner.cleanup()

    # ------------------------------------------------------------------ handlers
    async def _index(self, _request: web.Request) -> web.StreamResponse:
        return web.FileResponse(web_dir() / "index.html")

    async def _state(self, _request: web.Request) -> web.Response:
        """The latest telemetry snapshot plus the hierarchy as the solver sees it."""
        session = self.session
        with session.lock:
            hierarchy = session.framework.hierarchy
            enabled = [t.name for level in hierarchy.enabled_levels() for t in level]
            snapshot = json.loads(session.snapshot)
        snapshot["hierarchy_enabled"] = enabled
        snapshot["clients"] = len(self.clients)
        snapshot["driver"] = None if self.driver is None else self.driver.number
        return web.json_response(snapshot)

    async def _websocket(self, request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(heartbeat=10.0)
        await ws.prepare(request)
        client = _Client(next(self._numbers), ws)
        self.clients.append(client)
        if self.driver is None:
            self.driver = client
        await ws.send_str(json.dumps(self.session.scene()))
        sender = asyncio.ensure_future(self._send_loop(client))
        try:
            async for message in ws:
                if message.type == WSMsgType.TEXT:
                    client.replies.append(self._handle(client, message.data))
                elif message.type == WSMsgType.ERROR:
                    break
        finally:
            sender.cancel()
            self.clients.remove(client)
            if self.driver is client:
                self.driver = self.clients[0] if self.clients else None
                with self.session.lock:
                    self.session.framework.set_command([0.0] * 6)  # a lost driver must not keep flying
        return ws

    def _handle(self, client: _Client, text: str) -> dict:
        try:
            message = json.loads(text)
        except json.JSONDecodeError as err:
            return {"type": "refused", "message": f"not JSON: {err.msg}"}
        if not isinstance(message, dict):
            return {"type": "refused", "message": "a request must be a JSON object"}
        if message.get("type") == "drive":
            self.driver = client
            return {"type": "ack", "message": f"console {client.number} drives"}
        if client is not self.driver:
            return {"type": "refused", "message": "this console is a viewer: press 'Take control' to drive"}
        try:
            reply = self.session.request(message)
        except TaskqpError as err:
            return {"type": "refused", "message": str(err)}
        return {"type": "ack", "message": reply, "quiet": message.get("type") == "command"}

    async def _send_loop(self, client: _Client) -> None:
        last = None
        ws = client.ws
        try:
            while not ws.closed:
                replies, client.replies = client.replies, []
                for reply in replies:
                    await asyncio.wait_for(ws.send_str(json.dumps(reply)), SEND_TIMEOUT)
                snapshot = self.session.snapshot
                if snapshot is not last:
                    role = "driver" if client is self.driver else "viewer"
                    header = json.dumps(
                        {"type": "role", "role": role, "console": client.number, "viewers": len(self.clients)}
                    )
                    await asyncio.wait_for(ws.send_str(header), SEND_TIMEOUT)
                    await asyncio.wait_for(ws.send_str(snapshot), SEND_TIMEOUT)
                    last = snapshot
                await asyncio.sleep(1.0 / SEND_RATE)
        except (TimeoutError, ConnectionResetError):
            LOG.info("console %d too slow or gone: closing", client.number)
            await ws.close()


def run_console(
    *,
    host: str = "127.0.0.1",
    port: int = 8765,
    mode: str = "kinematic",
    announce: Callable[[str], None] | None = None,
) -> int:
    """``taskqp console``: serve until Ctrl-C.

    Args:
        host: the address to listen on.
        port: the TCP port (0: any free one).
        mode: the initial driving, "kinematic" or "dynamic".
        announce: called with the page's URL once the server listens (the CLI prints it);
            None logs it.

    Returns:
        The exit status (0).
    """
    import time

    server = ConsoleServer(ConsoleSession(mode=mode), host=host, port=port).start()
    (announce or (lambda url: LOG.warning("taskqp console: open %s (Ctrl-C to stop)", url)))(server.url)
    try:
        while server.session.running:
            time.sleep(0.5)
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
    return 0
