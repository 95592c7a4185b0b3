"""The ``haac`` command: one entry point, one module per subcommand.

Each module in ``haac.commands`` has ``NAME``, ``HELP``, ``add_arguments(parser)``
and ``run(args) -> int``. Errors derived from ``haac.errors.HaacError`` become
one line on stderr and their exit code; anything else too, unless ``--debug``
asks for the traceback.
"""

import argparse
import importlib
import sys

from haac import __version__
from haac.errors import HaacError

COMMANDS = ["sim", "sweep", "paper", "hil", "vib", "rig", "bench"]


class _Parser(argparse.ArgumentParser):
    """argparse with exit status 2 and a one-line message for bad arguments."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser():
    parser = _Parser(prog="haac", description="Host tools of the HAAC joint drive: simulation, "
                     "paper reproduction, hardware-in-the-loop runs over CAN, vibration reports.")
    parser.add_argument("--version", action="version", version=f"haac {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"haac.commands.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"haac.commands.{name}":
                continue  # not built yet
            raise
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=getattr(mod, "DESCRIPTION", mod.HELP))
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv=None):
    parser = build_parser()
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
        from haac.errors import one_line
        print(f"haac {args.command}: internal error: {one_line(f'{type(e).__name__}: {e}')} "
              f"(run with --debug for the traceback)", file=sys.stderr)
        return 1
