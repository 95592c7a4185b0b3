"""The host tools' error types: each becomes one line on stderr and an exit code.

Exit status 2: bad arguments or bad input data (``UsageError``, ``InputError``);
exit status 1: a failure at run time (``HaacError``: the drive refused, the disk
is full, ...). The message of every error is made one line: line breaks and
other control characters (in a file name, in a quoted bad header, ...) are
escaped as ``\\n``, ``\\x00``, ..., so a hostile input can never print a
second line or drive the terminal.
"""

from __future__ import annotations

import unicodedata

_ESCAPE_CATEGORIES = {"Cc", "Cs", "Zl", "Zp"}  # controls, lone surrogates (undecodable file names), line separators


def one_line(text: object) -> str:
    """``text`` with line breaks and control characters backslash-escaped."""
    text = str(text)
    if text.isprintable():
        return text
    return "".join(ch.encode("unicode_escape", "backslashreplace").decode("ascii")
                   if unicodedata.category(ch) in _ESCAPE_CATEGORIES else ch for ch in text)


class HaacError(Exception):
    """A failure the user can act on; printed as one line, exit status 1."""

    exit_code = 1

    def __init__(self, message: object = "") -> None:
        super().__init__(one_line(message))


class UsageError(HaacError):
    """Bad arguments or bad input data (file, line): exit status 2."""

    exit_code = 2


class InputError(UsageError):
    """An input file that cannot be used; the message names file and line.

    Parameters
    ----------
    path : object
        The file.
    message : str
        What is wrong.
    line : int, optional
        The line (record) it is on.
    """

    def __init__(self, path: object, message: str, line: int | None = None) -> None:
        where = f"{path}:{line}" if line is not None else f"{path}"
        super().__init__(f"{where}: {message}")
        self.path = path
        self.line = line
