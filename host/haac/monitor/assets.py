"""The page's files: package data haac/monitor/static/, read through importlib.resources."""

from __future__ import annotations

from importlib import resources


def static(name: str) -> bytes:
    """A file of the page (package data haac/monitor/static/NAME).

    Parameters
    ----------
    name : str
        The file's name.

    Returns
    -------
    bytes
        Its content.
    """
    return resources.files("haac.monitor").joinpath("static", name).read_bytes()
