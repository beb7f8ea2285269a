"""The one error type for user mistakes.

Anything a person can fix (a malformed tree, a bad config value, a missing file) raises
:class:`CircuitcError` with *where* (a file, ``file:line:column``, a JSON key path or a
command-line option) and *what* (a sentence a person can act on). The command line prints it
as ``circuitc: error: WHERE: WHAT`` and exits with status 2. Internal bugs are left as the
ordinary Python exceptions they are.
"""

from __future__ import annotations


class CircuitcError(Exception):
    """A user-facing error: ``where`` names the place, ``what`` says what is wrong."""

    def __init__(self, where: str, what: str):
        self.where = str(where)
        self.what = str(what)
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """Return ``WHERE: WHAT`` folded onto a single line."""
        text = f"{self.where}: {self.what}" if self.where else self.what
        return " ".join(text.split())


class ToolFailed(CircuitcError, RuntimeError):
    """A program circuitc runs (a C compiler, a tool) failed: ``where`` names the program,
    ``what`` its first error line; :attr:`details` keeps everything it printed. Also a
    ``RuntimeError``, which is what it was before the command line reported it in one line."""

    def __init__(self, where: str, what: str, details: str = ""):
        self.details = details
        super().__init__(where, what)


def first_error_line(output: str) -> str:
    """Return the line of a tool's *output* that most likely says what went wrong: the first
    one naming an error, else the first non-empty one ("" for none)."""
    lines = [line.strip() for line in output.splitlines() if line.strip()]
    return next((line for line in lines if "error" in line.lower()), lines[0] if lines else "")
