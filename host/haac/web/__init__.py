"""What the package's pages share: the canvas plotter (haac/web/static/plot.js), package data read
through importlib.resources. haac monitor's page and trace.html (haac.drive.trace_html) load it;
it depends on nothing of the package, so both can."""

from __future__ import annotations

from importlib import resources


def static(name: str, page: str | None = None) -> bytes:
    """A file of a page: package data PAGE/static/NAME if there is one, else haac/web/static/NAME.

    Parameters
    ----------
    name : str
        The file's name.
    page : str, optional
        The page's own package (``"haac.monitor"``), searched first.

    Returns
    -------
    bytes
        Its content.

    Raises
    ------
    FileNotFoundError
        No such file.
    """
    if page is not None:
        own = resources.files(page).joinpath("static", name)
        if own.is_file():
            return own.read_bytes()
    return resources.files("haac.web").joinpath("static", name).read_bytes()
