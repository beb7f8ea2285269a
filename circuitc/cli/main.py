"""Entry point of the ``circuitc`` command.

Each command lives in its own module under :mod:`circuitc.cli` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` to the function that runs it.
``func(args)`` returns the exit status. A :class:`~circuitc.errors.CircuitcError` anywhere below
is printed as one line, ``circuitc: error: WHERE: WHAT``, and the command exits with status 2;
so is an ``OSError`` (a file the system refuses to read or write), naming the file, and a failed
write to standard output. Under ``--json`` the error is also printed on stdout, as
``{"error": {"where", "what", "message", "status"}}`` (unless stdout is what failed). Ctrl-C exits
with status 130, printing the command that resumes the job when the command set one
(:data:`circuitc.outputs.resume_hint`); SIGTERM (``kill``, a job scheduler's time limit) the
same way with status 143, so that the files being written are cleaned up as after Ctrl-C.
"""

from __future__ import annotations

import argparse
import importlib
import json
import re
import signal
import sys
from typing import Sequence

from circuitc import __version__
from circuitc import notices, outputs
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


class _StandardOutput:
    """sys.stdout, with a failed write (a full disk, a closed pipe) raised as an error naming it."""

    def __init__(self, stream):
        self._stream = stream

    def _open_stream(self):
        if self._stream is None:  # started with standard output closed
            raise CircuitcError("standard output", "cannot write: it is closed")
        return self._stream

    def __getattr__(self, name):
        return getattr(self._open_stream(), name)  # (sys.stdout.buffer, say)

    def _guard(self, method: str, *args):
        call = getattr(self._open_stream(), method)
        try:
            return call(*args)
        except BrokenPipeError:
            raise
        except OSError as err:
            raise CircuitcError("standard output", f"cannot write: {err.strerror or err}") from None

    def write(self, text):
        """Write *text*; return the count written."""
        return self._guard("write", text)

    def flush(self):
        """Flush the stream (nothing to flush when it is closed and nothing was written)."""
        return None if self._stream is None else self._guard("flush")


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors follow the one-line error convention."""

    def error(self, message: str):  # noqa: D401 - argparse API
        # the top-level parser's errors need no place: the line starts "circuitc: error:" already
        where = self.prog.replace("circuitc ", "", 1) if self.prog != "circuitc" else ""
        missing = re.fullmatch(r"argument (?:-\w/)?(--[\w-]+)(?:/\S+)?: expected one argument", message)
        if missing:  # (argparse reads a value such as -1,0,3 as an option)
            message += f"; if its value starts with '-', write it {missing.group(1)}=VALUE"
        raise CircuitcError(where, message)


def build_parser() -> argparse.ArgumentParser:
    """Return the full ``circuitc`` argument parser with every command registered."""
    parser = OneLineParser(
        prog="circuitc",
        description="Evolve robot controllers and bodies; compile, verify and export them.",
    )
    parser.add_argument("--version", action="version", version=f"circuitc {__version__}")
    parser.add_argument("--warnings-as-errors", action="store_true",
                        help="make every warning an error (exit 2); may also follow the command")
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
    if as_json and err.where != "standard output":
        try:
            print(json.dumps({"error": {"where": err.where, "what": " ".join(err.what.split()),
                                        "message": err.one_line(), "status": EXIT_USAGE}}), flush=True)
        except (CircuitcError, OSError):  # stdout itself is failing: the line on stderr stands
            pass
    return EXIT_USAGE


#: the exit status when standard output's reader has gone: 128 + SIGPIPE, what a shell shows for a program that
#: SIGPIPE ends, so that ``set -o pipefail`` does not take a cut-off check for a pass
EXIT_BROKEN_PIPE = 128 + 13


class _Terminated(BaseException):
    """SIGTERM, raised in the main process so that its cleanup runs (as KeyboardInterrupt's does)."""


def _on_sigterm(signum, frame):
    # ignored from here on: a second SIGTERM must not cut the cleanup of the first short
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    raise _Terminated()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``circuitc`` command with *argv* (default: ``sys.argv[1:]``); return the exit status."""
    as_program = argv is None
    outputs.resume_hint = ""
    outputs.command_line = list(sys.argv[1:] if argv is None else argv)
    argv = [a for a in outputs.command_line if a != "--warnings-as-errors"]
    notices.strict = len(argv) != len(outputs.command_line)
    as_json = wants_json(argv)
    real_stdout = sys.stdout
    sys.stdout = _StandardOutput(real_stdout)
    before = signal.signal(signal.SIGTERM, _on_sigterm) if as_program else None
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a full disk shows here, while the error can still be reported
        return status
    except CircuitcError as err:
        return report_error(err, as_json)
    except OSError as err:  # a file the system would not let us read or write
        if isinstance(err, BrokenPipeError):  # the reader stopped early (| head): not a success, as for
            return EXIT_BROKEN_PIPE          # a program that SIGPIPE ends, whatever the command had found
        where = err.filename if err.filename is not None else "circuitc"
        return report_error(CircuitcError(where, err.strerror or str(err)), as_json)
    except (KeyboardInterrupt, _Terminated) as stop:
        terminated = isinstance(stop, _Terminated)  # (SIGTERM already ignores a second one)
        if as_program and not terminated:  # the program itself: a second Ctrl-C must not cut the shutdown short
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        hint = f"; resume with: {outputs.resume_hint}" if outputs.resume_hint else ""
        print(f"circuitc: error: {'terminated' if terminated else 'interrupted'}{hint}", file=sys.stderr)
        return 143 if terminated else 130
    finally:
        sys.stdout = real_stdout
        if before is not None:
            signal.signal(signal.SIGTERM, before)


if __name__ == "__main__":
    raise SystemExit(main())
