"""Where the firmware's native parts are: the in-process drive library and the Linux drive.

Each is looked for, in this order:

1. the file named by its environment variable (``HAAC_SIL_LIB``, ``HAAC_DRIVE_BIN``);
2. the copy inside the installed package (``haac/drive/native/``), which a wheel built from a
   checkout of the project carries (host/setup.py runs the project's Makefile for it);
3. in a checkout of the project (an editable install), ``build/host-gcc/``, made with the
   project's Makefile when it is missing or older than its sources (asked once per process with
   ``make -q``: a library left from another branch would otherwise load and fail with
   "undefined symbol", or run other code).

When none applies, `ensure` raises one line that says which were tried and what to set.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

from haac.errors import HaacError

_PACKAGE_DIR = Path(str(resources.files("haac.drive"))) / "native"
_CHECKOUT = Path(__file__).resolve().parents[3]
_CHECKOUT_BUILD = _CHECKOUT / "build" / "host-gcc"
_FRESH: set[Path] = set()  # checkout builds found up to date (or rebuilt) by this process


@dataclass(frozen=True)
class Artefact:
    """One native part of the firmware.

    Attributes
    ----------
    file : str
        Its file name (in the package and in the build directory).
    env : str
        The environment variable that names another file.
    what : str
        What it is, for messages.
    """

    file: str
    env: str
    what: str


SIL_LIB = Artefact("libhaac_sil.so", "HAAC_SIL_LIB", "in-process drive library")
DRIVE_BIN = Artefact("haac-drive", "HAAC_DRIVE_BIN", "Linux drive")


def in_checkout() -> bool:
    """Whether this package runs from a checkout of the project (its Makefile and firmware)."""
    return (_CHECKOUT / "Makefile").is_file() and (_CHECKOUT / "firmware" / "proto" / "haac.dbc").is_file()


def locate(part: Artefact) -> Path:
    """The path where `part` is or will be made (see the module's order); it may not exist yet.

    Parameters
    ----------
    part : Artefact
        `SIL_LIB` or `DRIVE_BIN`.

    Returns
    -------
    pathlib.Path
        The environment variable's file, the package's copy, or the checkout's build output.
    """
    named = os.environ.get(part.env)
    if named:
        return Path(named)
    packaged = _PACKAGE_DIR / part.file
    if packaged.is_file() or not in_checkout():
        return packaged
    return _CHECKOUT_BUILD / part.file


def _make_error(stderr: str) -> str:
    """One line of a failed make: its ``error:`` lines (the build's checks name what is wrong), else
    its last line."""
    lines = [line.strip() for line in stderr.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("error:")]
    return "; ".join(errors) if errors else (lines[-1] if lines else "make failed")


def _make_fresh(path: Path) -> None:
    """Make the checkout build `path` if it is missing or stale; HaacError if that fails."""
    rel = path.relative_to(_CHECKOUT)
    cmd = ["make", "-s", "-C", str(_CHECKOUT), "CC=gcc", str(rel)]
    if path.is_file():
        try:
            asked = subprocess.run([*cmd[:2], "-q", *cmd[2:]], capture_output=True, text=True)
        except FileNotFoundError:
            return  # no make here: what was built is all there is
        if asked.returncode == 0:
            _FRESH.add(path)
            return
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 or not path.is_file():
        raise HaacError(f"cannot build {rel}: {_make_error(r.stderr)}")
    _FRESH.add(path)


def ensure(part: Artefact, path: Path | None = None) -> Path:
    """The path of `part`; a checkout build is made with the project's Makefile if it is missing or
    stale (once per process).

    Parameters
    ----------
    part : Artefact
        `SIL_LIB` or `DRIVE_BIN`.
    path : pathlib.Path, optional
        Where it was located (default: `locate` now).

    Returns
    -------
    pathlib.Path
        An existing file.

    Raises
    ------
    haac.errors.HaacError
        One line: the environment variable names no file, the build failed, or this
        installation has no `part` (a wheel built outside a checkout) and no variable names one.
    """
    path = locate(part) if path is None else Path(path)
    checkout_build = in_checkout() and path.parent == _CHECKOUT_BUILD
    if checkout_build and path not in _FRESH:
        _make_fresh(path)
    if path.is_file():
        return path
    named = os.environ.get(part.env)
    if named and Path(named) == path:
        raise HaacError(f"{part.env}={path}: no such file (the {part.what} it should name)")
    raise HaacError(f"no {part.what} ({part.file}): this haac was installed without one (its wheel was "
                    f"built outside a checkout of the project) and {part.env} is not set; build it with "
                    f"`make build/host-gcc/{part.file}` in a checkout and set {part.env} to its path")
