"""The monitor's server: the page, its scripts and one WebSocket, on localhost (websockets).

GET ``/`` is the page, ``/static/NAME`` its files (package data, read through
importlib.resources; nothing is fetched from elsewhere, so it works offline). ``/ws`` is a
WebSocket of JSON messages (docs/monitor.md): the server sends ``hello`` (signals, parameters,
window) and then ``update`` every `period_s` (the drives' views, the new samples of the signals
the page plots, the recording's state); the page sends ``plot`` (which signals), ``param`` (a
read or write, answered with the drive's Ack or refusal) and ``record`` (start / stop).
A WebSocket from a page of another origin is refused.
"""

from __future__ import annotations

import asyncio
import http
import json
import threading
from pathlib import Path
from typing import Any

from haac.monitor import record
from haac.web import static
from haac.monitor.core import Monitor

_TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
          ".css": "text/css; charset=utf-8"}
# the page may only talk to where it came from
_CSP = "default-src 'self'; connect-src 'self'; img-src 'self' data:; object-src 'none'; base-uri 'none'"


class MonitorServer:
    """The live view of a `Monitor`, served in a thread of its own.

    Parameters
    ----------
    monitor : Monitor
        What it shows.
    host : str, default "127.0.0.1"
        The address it listens on.
    port : int, default 0
        The port (0: one the system picks; `start` returns it).
    out : str or pathlib.Path, default "."
        Where the record button writes.
    period_s : float, default 0.04
        The update period of the page (25 Hz).
    mdf : bool, optional
        Record MDF4 too; by default when asammdf is installed.
    """

    def __init__(self, monitor: Monitor, host: str = "127.0.0.1", port: int = 0, out: str | Path = ".",
                 period_s: float = 0.04, mdf: bool | None = None) -> None:
        self.monitor = monitor
        self.host = host
        self.port = port
        self.out = Path(out)
        self.period_s = period_s
        self.mdf = record.have_mdf() if mdf is None else mdf
        self.files: list[str] = []
        self.error: str | None = None
        self.updates = 0
        self.clients = 0  # pages connected, until their update task has ended
        self._loop: asyncio.AbstractEventLoop | None = None
        self._ready = threading.Event()
        self._thread: threading.Thread | None = None
        self._stop: asyncio.Event | None = None

    # ---- HTTP -------------------------------------------------------------------------

    def _process_request(self, connection: Any, request: Any) -> Any:
        path = request.path.split("?", 1)[0]
        if path == "/ws":
            origin = request.headers.get("Origin")
            host = request.headers.get("Host", "")
            if origin is not None and origin != f"http://{host}":
                return self._respond(connection, http.HTTPStatus.FORBIDDEN, b"another origin\n", ".txt")
            return None
        if path in ("/", "/index.html"):
            return self._respond(connection, http.HTTPStatus.OK, static("index.html", "haac.monitor"), ".html")
        if path.startswith("/static/"):
            name = path[len("/static/"):]
            if "/" in name or name.startswith("."):
                return self._respond(connection, http.HTTPStatus.NOT_FOUND, b"not found\n", ".txt")
            try:
                body = static(name, "haac.monitor")
            except (FileNotFoundError, IsADirectoryError):
                return self._respond(connection, http.HTTPStatus.NOT_FOUND, b"not found\n", ".txt")
            return self._respond(connection, http.HTTPStatus.OK, body, Path(name).suffix)
        return self._respond(connection, http.HTTPStatus.NOT_FOUND, b"not found\n", ".txt")

    @staticmethod
    def _respond(connection: Any, status: http.HTTPStatus, body: bytes, suffix: str) -> Any:
        resp = connection.respond(status, "")
        for h in ("Content-Type", "Content-Length"):
            del resp.headers[h]
        resp.headers["Content-Type"] = _TYPES.get(suffix, "text/plain; charset=utf-8")
        resp.headers["Content-Length"] = str(len(body))
        resp.headers["Content-Security-Policy"] = _CSP
        resp.headers["Cache-Control"] = "no-store"
        resp.body = body
        return resp

    # ---- the WebSocket ----------------------------------------------------------------

    def hello(self) -> dict[str, Any]:
        """The first message to a page: signals, parameters, nodes, window, recording."""
        m = self.monitor
        return {"type": "hello", "signals": m.signals, "params": m.parameter_names(), "nodes": m.wanted,
                "window_s": m.window_s, "period_s": self.period_s, "mdf": self.mdf, "t_s": m.now()}

    def update(self, seq: int, wanted: list[str] | None) -> tuple[int, dict[str, Any]]:
        """The next update after sample `seq`: its new sequence number and the message.

        Parameters
        ----------
        seq : int
            The last sample's sequence number the page has (0: everything kept).
        wanted : list of str or None
            Only these signals; None for all.
        """
        m = self.monitor
        now = m.now()
        last, series = m.samples_since(seq, wanted, since_s=now - m.window_s)
        rec = m.recorder
        return last, {"type": "update", "t_s": now, "nodes": m.status(), "series": series, "frames": m.frames,
                      "recording": rec.on, "recorded": len(rec.rows), "files": self.files}

    def toggle_record(self, on: bool) -> dict[str, Any]:
        """Start or stop the recording; on stop, write it (Parquet, and MDF4 when possible)."""
        rec = self.monitor.recorder
        if on and not rec.on:
            rec.start(self.monitor.now())
            return {"type": "record", "recording": True, "files": []}
        if not on and rec.on:
            rows = rec.stop()
            try:
                paths = record.write(rows, self.out, mdf=self.mdf)
            except Exception as e:  # noqa: BLE001 - shown on the page, the server goes on
                return {"type": "record", "recording": False, "error": f"cannot write the recording: {e}"}
            self.files = [str(p) for p in paths]
            return {"type": "record", "recording": False, "files": self.files, "frames": len(rows)}
        return {"type": "record", "recording": rec.on, "files": self.files}

    async def _handler(self, ws: Any) -> None:
        await ws.send(json.dumps(self.hello()))
        state: dict[str, Any] = {"seq": 0, "wanted": None}

        from websockets.exceptions import ConnectionClosed

        async def push() -> None:
            loop = asyncio.get_running_loop()
            due = loop.time()
            try:
                while True:
                    state["seq"], msg = self.update(state["seq"], state["wanted"])
                    self.updates += 1
                    await ws.send(json.dumps(msg))
                    due = max(due + self.period_s, loop.time())  # a fixed cadence; late ones are not made up
                    await asyncio.sleep(due - loop.time())
            except ConnectionClosed:
                pass

        pusher = asyncio.create_task(push())
        self.clients += 1
        try:
            await self._serve_requests(ws, state)
        except ConnectionClosed:
            pass
        finally:
            pusher.cancel()
            await asyncio.gather(pusher, return_exceptions=True)
            self.clients -= 1

    async def _serve_requests(self, ws: Any, state: dict[str, Any]) -> None:
        async for text in ws:
            try:
                req = json.loads(text)
                kind = req.get("type")
            except (ValueError, AttributeError):
                continue
            if kind == "plot":
                state["wanted"] = [str(s) for s in req.get("signals", [])]
                state["seq"] = 0  # the page starts its plots again with what is kept
            elif kind == "param":
                asyncio.create_task(self._param(ws, req))
            elif kind == "record":
                msg = await asyncio.to_thread(self.toggle_record, bool(req.get("on")))
                await ws.send(json.dumps(msg))

    async def _param(self, ws: Any, req: dict[str, Any]) -> None:
        try:
            node, name, index = int(req["node"]), str(req["name"]), int(req.get("index", 0))
            value = None if req.get("op") == "get" else float(req["value"])
        except (KeyError, TypeError, ValueError) as e:
            await ws.send(json.dumps({"type": "param", "id": req.get("id"), "ok": False, "result": "Invalid",
                                      "message": f"bad request: {e}"}))
            return
        from websockets.exceptions import ConnectionClosed

        r = await asyncio.to_thread(self.monitor.param, node, name, index, value)
        try:
            await ws.send(json.dumps({"type": "param", "id": req.get("id"), "op": req.get("op"), **r.__dict__}))
        except ConnectionClosed:
            pass  # the page is gone

    # ---- lifetime ---------------------------------------------------------------------

    async def _main(self) -> None:
        from websockets.asyncio.server import serve

        self._stop = asyncio.Event()
        async with serve(self._handler, self.host, self.port, process_request=self._process_request,
                         max_size=2 ** 20) as server:
            self.port = server.sockets[0].getsockname()[1]
            self._ready.set()
            await self._stop.wait()

    def _run(self) -> None:
        self._loop = asyncio.new_event_loop()
        try:
            self._loop.run_until_complete(self._main())
        except Exception as e:  # noqa: BLE001 - reported by start
            self.error = str(e)
            self._ready.set()
        finally:
            self._loop.close()

    def start(self) -> int:
        """Serve in a thread; returns the port.

        Raises
        ------
        OSError
            The address cannot be listened on.
        """
        self._thread = threading.Thread(target=self._run, name="haac-monitor-http", daemon=True)
        self._thread.start()
        self._ready.wait(10.0)
        if self.error is not None:
            raise OSError(f"cannot serve on {self.host}:{self.port}: {self.error}")
        return self.port

    @property
    def url(self) -> str:
        """The page's address."""
        return f"http://{self.host}:{self.port}/"

    def stop(self) -> None:
        """Stop serving (open pages lose their connection)."""
        if self._loop is not None and self._stop is not None and self._loop.is_running():
            self._loop.call_soon_threadsafe(self._stop.set)
        if self._thread is not None:
            self._thread.join(timeout=5.0)
