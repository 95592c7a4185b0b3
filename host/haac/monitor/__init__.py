"""``haac monitor``: every drive on a bus, live in the browser, served on localhost.

`Monitor` (haac.monitor.core) decodes what the drives send; `MonitorServer` (haac.monitor.server)
serves the page and its WebSocket; haac.monitor.record writes the record button's files;
haac.drive.trace_html makes trace.html with the same plotter (haac.web). docs/monitor.md has the
whole.
"""

from haac.monitor.core import Monitor, NodeView, ParamResult
from haac.monitor.server import MonitorServer

__all__ = ["Monitor", "MonitorServer", "NodeView", "ParamResult"]
