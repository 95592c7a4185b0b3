"""The page's files: package data haac/monitor/static/ and the plotter it shares with trace.html
(haac.web), read through importlib.resources."""

from __future__ import annotations

from importlib import resources

from haac import web


def static(name: str) -> bytes:
    """A file of the page (package data haac/monitor/static/NAME, else haac/web/static/NAME).

    Parameters
    ----------
    name : str
        The file's name.

    Returns
    -------
    bytes
        Its content.
    """
    own = resources.files("haac.monitor").joinpath("static", name)
    return own.read_bytes() if own.is_file() else web.static(name)
