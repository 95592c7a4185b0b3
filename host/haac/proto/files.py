"""Writing generated files: only when the text changed, and never half a file."""

from __future__ import annotations

import sys
from collections.abc import Callable, Container, Iterable, Sequence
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


def generator_main(argv: Sequence[str] | None, usage: str, generate: Callable[..., Iterable[object]], *,
                   nargs: Container[int] = (0,), errors: tuple[type[Exception], ...] = (),
                   source: str = "") -> int:
    """The command line of one generator: check the argument count, generate, list what changed.

    Parameters
    ----------
    argv : sequence of str or None
        The arguments (None: ``sys.argv[1:]``), passed to `generate` as positional arguments.
    usage : str
        The usage line printed, with exit status 2, for a wrong argument count.
    generate : callable
        Writes the files and returns those it wrote.
    nargs : container of int
        The argument counts accepted.
    errors : tuple of exception types
        The errors of the generator's input: printed in one line prefixed by `source`, exit status 1.
    source : str
        The input file named in the error line and in the up-to-date line.

    Returns
    -------
    int
        The exit status.
    """
    args = list(sys.argv[1:] if argv is None else argv)
    if len(args) not in nargs:
        print(f"usage: {usage}", file=sys.stderr)
        return 2
    try:
        paths = list(generate(*args))
    except errors as e:
        print(f"{source}: {e}" if source else str(e), file=sys.stderr)
        return 1
    for p in paths:
        print(f"generated {_shown(p)}")
    if not paths and source:
        print(f"{source}: the generated files are up to date")
    return 0


def _shown(path: object) -> str:
    p = Path(str(path))
    try:
        return str(p.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(p)
