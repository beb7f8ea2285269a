"""The motor table: from the task's normalized commands to each target's motor units.

A controller with K outputs indexes a table of 2^K motor commands (left, right), each in
[-1, 1] of the robot's top wheel speed (1 = full speed forward). Firmware holds the table
already scaled to the target's units (:class:`MotorUnits`), as integer constants.

Until a task supplies its table, :func:`default_table` gives a documented stand-in: output 0
reverses the left wheel, output 1 the right wheel, and every further output that is on halves
both speeds. With one output: forward, or spin left on the spot.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Sequence

from circuitc.codegen.fixedpoint import exact, round_half_away
from circuitc.errors import CircuitcError

Table = tuple[tuple[Fraction, Fraction], ...]

#: (C type, the largest magnitude C89 guarantees it holds, its size on every target), narrowest first
C_TABLE_TYPES = (("signed char", 127, 1), ("short", 32767, 2))


@dataclass(frozen=True)
class MotorUnits:
    """How a target takes a wheel command.

    ``full_scale`` is the command (in target units) for a normalized 1.0, ``limit`` the
    largest magnitude the API accepts; ``unit`` names the unit; ``signed`` is False for an API
    taking a magnitude plus a direction (the RCX). ``source`` cites where the numbers come from.
    """

    unit: str
    full_scale: Fraction
    limit: int
    signed: bool = True
    source: str = ""

    @property
    def c_type(self) -> tuple[str, int]:
        """Return (C type, bytes) of the narrowest integer type C89 guarantees to hold ±``limit``, in which
        the glue keeps its motor tables (each target's ``short`` is 2 bytes)."""
        for name, largest, size in C_TABLE_TYPES:
            if self.limit <= largest:
                return name, size
        raise ValueError(f"no table type holds commands up to {self.limit}")

    def scale(self, x: Fraction) -> int:
        """Return the target command for the normalized *x*: rounded half away, clamped to ±limit."""
        v = round_half_away(Fraction(x) * self.full_scale)
        return max(-self.limit, min(self.limit, v))


def default_table(n_outputs: int) -> Table:
    """Return the stand-in table for *n_outputs* outputs (see the module docstring)."""
    if n_outputs < 1:
        raise ValueError("a controller has at least one output")
    if n_outputs == 1:
        return ((Fraction(1), Fraction(1)), (Fraction(-1), Fraction(1)))
    rows = []
    for word in range(2 ** n_outputs):
        left = Fraction(-1 if word & 1 else 1)
        right = Fraction(-1 if word & 2 else 1)
        halvings = bin(word >> 2).count("1")
        rows.append((left / 2 ** halvings, right / 2 ** halvings))
    return tuple(rows)


def check_table(rows, n_outputs: int, where: str = "motor table") -> Table:
    """Validate a normalized table for *n_outputs* outputs; return its first 2^K rows as Fractions.

    *rows* is a sequence of ``[left, right]`` pairs (numbers or decimal strings), at least 2^K
    of them (as in a task, rows past 2^K are never indexed and are dropped), each value in
    [-1, 1]. Errors name the entry.
    """
    if not isinstance(rows, (list, tuple)):
        raise CircuitcError(where, "must be a list of [left, right] pairs")
    want = 2 ** n_outputs
    if len(rows) < want:
        raise CircuitcError(where, f"the controller has {n_outputs} outputs, so the table needs {want} "
                                   f"[left, right] rows (row i is the command for output word i), got {len(rows)}")
    out = []
    for i, row in enumerate(rows[:want]):
        if not isinstance(row, (list, tuple)) or len(row) != 2:
            raise CircuitcError(f"{where}[{i}]", "must be a [left, right] pair")
        pair = []
        for side, value in zip(("left", "right"), row):
            try:
                x = exact(value)
            except (TypeError, ValueError, ZeroDivisionError):
                raise CircuitcError(f"{where}[{i}].{side}", f"must be a number in [-1, 1], got {value!r}") from None
            if not -1 <= x <= 1:
                raise CircuitcError(f"{where}[{i}].{side}", f"{value} is outside [-1, 1] (1 is the top wheel speed)")
            pair.append(x)
        out.append((pair[0], pair[1]))
    return tuple(out)


def load_table(spec: str, n_outputs: int) -> Table:
    """Read a table given on the command line: inline JSON (``[[1,1],[-1,1]]``) or a JSON file.

    A file may hold the list itself or an object with a ``"motor_table"`` key.
    """
    text = spec.strip()
    where = "--motor-table"
    if not text.startswith("["):
        path = Path(spec)
        try:
            text = path.read_text(encoding="utf-8")
        except OSError as err:
            raise CircuitcError(spec, f"cannot read the motor table: {err.strerror or err}") from None
        except UnicodeDecodeError:
            raise CircuitcError(spec, "cannot read the motor table: not UTF-8 text") from None
        where = spec
    try:
        value = json.loads(text, parse_float=str)
    except json.JSONDecodeError as err:
        raise CircuitcError(where, f"not valid JSON: {err.msg} at line {err.lineno} column {err.colno}") from None
    if isinstance(value, dict):
        if "motor_table" not in value:
            raise CircuitcError(where, "a JSON object must hold the table under \"motor_table\"")
        value = value["motor_table"]
        where = f"{where}: motor_table"
    return check_table(value, n_outputs, where)


@dataclass(frozen=True)
class ScaledRow:
    """One row of the table in target units (``left``/``right`` signed integers)."""

    word: int
    left: int
    right: int
    normalized: tuple[Fraction, Fraction]


def scale_table(table: Sequence[tuple[Fraction, Fraction]], units: MotorUnits) -> tuple[ScaledRow, ...]:
    """Return *table* in *units*, row by row (exact, see :mod:`circuitc.codegen.fixedpoint`)."""
    return tuple(ScaledRow(w, units.scale(l), units.scale(r), (l, r)) for w, (l, r) in enumerate(table))


def format_fraction(x: Fraction) -> str:
    """Print a table value compactly (``1``, ``-0.5``, ``1/3``)."""
    x = Fraction(x)
    if x.denominator == 1:
        return str(x.numerator)
    f = float(x)
    return repr(f) if Fraction(repr(f)) == x else f"{x.numerator}/{x.denominator}"
