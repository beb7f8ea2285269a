"""Entry point of the ``circuitc`` command.

Each command lives in its own module under :mod:`circuitc.cli` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to the function that runs it.
``func(args)`` returns the exit status. A :class:`~circuitc.errors.CircuitcError` anywhere below
is printed as one line, ``circuitc: error: WHERE: WHAT``, and the command exits with status 2;
so is an ``OSError`` (a file the system refuses to read or write), naming the file. Under
``--json`` the error is also printed on stdout, as ``{"error": {"where", "what", "message",
"status"}}``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from typing import Sequence

from circuitc import __version__
from circuitc.errors import CircuitcError

#: command modules, in the order ``--help`` lists them
COMMAND_MODULES = [
    "circuitc.cli.cmd_tree",
    "circuitc.cli.cmd_logic",
    "circuitc.cli.cmd_firmware",
    "circuitc.cli.cmd_sim",
    "circuitc.cli.cmd_transfer",
    "circuitc.cli.cmd_evolve",
    "circuitc.cli.cmd_build",
    "circuitc.cli.cmd_run",
    "circuitc.cli.cmd_bench",
]

EXIT_USAGE = 2


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors follow the one-line error convention."""

    def error(self, message: str):  # noqa: D401 - argparse API
        # the top-level parser's errors need no place: the line starts "circuitc: error:" already
        where = self.prog.replace("circuitc ", "", 1) if self.prog != "circuitc" else ""
        raise CircuitcError(where, message)


def build_parser() -> argparse.ArgumentParser:
    """Return the full ``circuitc`` argument parser with every command registered."""
    parser = OneLineParser(
        prog="circuitc",
        description="Evolve robot controllers and bodies; compile, verify and export them.",
    )
    parser.add_argument("--version", action="version", version=f"circuitc {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    subparsers.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(subparsers)
    return parser


def wants_json(argv: Sequence[str]) -> bool:
    """True when the command line asks for JSON output (``--json`` before any ``--``)."""
    argv = list(argv)
    return "--json" in (argv[:argv.index("--")] if "--" in argv else argv)


def report_error(err: CircuitcError, as_json: bool) -> int:
    """Print *err* as the one line on stderr (and, under --json, as a JSON object on stdout);
    return the exit status."""
    print(f"circuitc: error: {err.one_line()}", file=sys.stderr)
    if as_json:
        print(json.dumps({"error": {"where": err.where, "what": " ".join(err.what.split()),
                                    "message": err.one_line(), "status": EXIT_USAGE}}))
    return EXIT_USAGE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``circuitc`` command with *argv* (default: ``sys.argv[1:]``); return the exit status."""
    as_json = wants_json(sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        return int(args.func(args) or 0)
    except CircuitcError as err:
        return report_error(err, as_json)
    except OSError as err:  # a file the system would not let us read or write
        if isinstance(err, BrokenPipeError):
            return 0
        where = err.filename if err.filename is not None else "circuitc"
        return report_error(CircuitcError(where, err.strerror or str(err)), as_json)
    except KeyboardInterrupt:
        print("circuitc: error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
