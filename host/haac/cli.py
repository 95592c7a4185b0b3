"""The ``haac`` command: one entry point, one module per subcommand.

The subcommands and their summaries are listed in ``haac.commands.COMMANDS``;
only the command that runs is imported (``haac --help`` imports none of them).
A command whose module cannot be imported fails with one line naming the
command and the import error (the traceback with ``--debug``), never by
vanishing from the help. Errors derived from ``haac.errors.HaacError`` become
one line on stderr and their exit code; anything else too, unless ``--debug``
asks for the traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn

from haac import __version__
from haac.commands import COMMANDS
from haac.errors import HaacError, one_line


class _Parser(argparse.ArgumentParser):
    """argparse with exit status 2 and a one-line message for bad arguments."""

    def error(self, message: str) -> NoReturn:
        """Exit with status 2 and one line naming the program and the problem."""
        self.exit(2, f"{self.prog}: error: {one_line(message)}\n")


class CommandImportError(HaacError):
    """A command's module failed to import (a missing dependency, a broken install)."""


#: Imports that an extra of host/pyproject.toml provides, and the extra's name.
OPTIONAL_PACKAGES = {"dask": "dask", "distributed": "dask", "asammdf": "mdf"}


def missing_extra(error: BaseException) -> str | None:
    """The install line for an optional package that `error` (or an error it came from) did not find.

    Parameters
    ----------
    error : BaseException
        Any error; its ``__cause__`` and ``__context__`` chain is searched.

    Returns
    -------
    str or None
        ``"needs the optional package 'asammdf': pip install 'haac[mdf]'"``, or None when no
        error of the chain is a ModuleNotFoundError of a package in ``OPTIONAL_PACKAGES``.
    """
    seen: set[int] = set()
    e: BaseException | None = error
    while e is not None and id(e) not in seen:
        seen.add(id(e))
        if isinstance(e, ModuleNotFoundError) and e.name:
            top = e.name.split(".")[0]
            if top in OPTIONAL_PACKAGES:
                return f"needs the optional package {top!r}: pip install 'haac[{OPTIONAL_PACKAGES[top]}]'"
        e = e.__cause__ or e.__context__
    return None


def load_command(name: str) -> ModuleType:
    """The module of command `name`.

    Parameters
    ----------
    name : str
        A key of ``haac.commands.COMMANDS``.

    Returns
    -------
    types.ModuleType
        ``haac.commands.<name>``.

    Raises
    ------
    CommandImportError
        Its import failed; the message names the command and the error (chained to it).
    """
    try:
        return importlib.import_module(f"haac.commands.{name}")
    except Exception as e:  # noqa: BLE001 - any import failure of a command is reported the same way
        raise CommandImportError(missing_extra(e) or f"cannot load the command: {type(e).__name__}: {e}") from e


def _selected(argv: Sequence[str]) -> str | None:
    """The command named in argv (the top level's options take no values), or None."""
    for a in argv:
        if not a.startswith("-"):
            return a if a in COMMANDS else None
    return None


def build_parser(argv: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``haac``.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments it will parse: only the command they name gets its module imported
        and its arguments defined. None: every command's (imports them all).

    Returns
    -------
    argparse.ArgumentParser
        The parser; a parsed command carries its ``run`` function as ``_run``.

    Raises
    ------
    CommandImportError
        A command that had to be loaded failed to import.
    """
    parser = _Parser(prog="haac", description="Host tools of the HAAC joint drive: simulation, "
                     "paper reproduction, hardware-in-the-loop runs over CAN, vibration reports.")
    parser.add_argument("--version", action="version", version=f"haac {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    wanted = COMMANDS if argv is None else [_selected(argv)]
    for name, summary in COMMANDS.items():
        p = sub.add_parser(name, help=summary, description=summary)
        if name in wanted:
            mod = load_command(name)
            p.description = getattr(mod, "DESCRIPTION", summary)
            mod.add_arguments(p)
            p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``haac`` with `argv` (default: the process's arguments); returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser(argv)
    except CommandImportError as e:
        if "--debug" in argv:
            raise
        print(f"haac {_selected(argv)}: error: {e}", file=sys.stderr)
        return e.exit_code
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args._run(args) or 0)
    except HaacError as e:
        if args.debug:
            raise
        print(f"haac {args.command}: error: {e}", file=sys.stderr)
        return e.exit_code
    except KeyboardInterrupt:
        print(f"haac {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # noqa: BLE001 - one line unless --debug
        if args.debug:
            raise
        hint = missing_extra(e)
        if hint is not None:
            print(f"haac {args.command}: error: {hint}", file=sys.stderr)
            return 1
        print(f"haac {args.command}: internal error: {one_line(f'{type(e).__name__}: {e}')} "
              f"(run with --debug for the traceback)", file=sys.stderr)
        return 1
