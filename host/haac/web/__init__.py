"""What the package's pages share: the canvas plotter (haac/web/static/plot.js), package data read
through importlib.resources. haac monitor's page and trace.html (haac.drive.trace_html) load it;
it depends on nothing of the package, so both can."""

from __future__ import annotations

from importlib import resources


def static(name: str) -> bytes:
    """A shared file of the pages (package data haac/web/static/NAME).

    Parameters
    ----------
    name : str
        The file's name.

    Returns
    -------
    bytes
        Its content.

    Raises
    ------
    FileNotFoundError
        No such file.
    """
    return resources.files("haac.web").joinpath("static", name).read_bytes()
