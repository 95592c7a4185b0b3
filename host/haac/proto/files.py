"""Writing generated files: only when the text changed, and never half a file."""

from __future__ import annotations

from pathlib import Path


def write_if_changed(path: str | Path, text: str) -> bool:
    """Write `text` to `path` through a temporary file renamed over it, unless it already holds it.

    Parameters
    ----------
    path : str or pathlib.Path
        The file (its directory is made if missing).
    text : str
        Its new contents.

    Returns
    -------
    bool
        Whether the file was written.
    """
    p = Path(path)
    if p.is_file() and p.read_text() == text:
        return False
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(p)
    return True
