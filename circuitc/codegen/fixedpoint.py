"""Exact integer arithmetic for firmware: thresholds, sensor scaling and motor units.

No firmware computes with floating point. Three conversions need care:

* **Thresholds.** A decimal threshold t of the tree compares with raw/1023. For integer raw,
  ``raw/1023 > t  <=>  raw > floor(1023 t)`` and ``t > raw/1023  <=>  raw < ceil(1023 t)``
  (computed from the exact Fraction of the decimal, so nothing rounds). The logic netlist
  carries these integers; :func:`raw_above` and :func:`raw_below` are the same rules.
* **Sensor scaling.** Each target's hardware reading v, an integer in [lo, hi], becomes raw
  0..1023 by :class:`LinearScale`: ``raw = ((v - lo) * 1023 + (hi - lo) / 2) / (hi - lo)``
  (or from ``hi - v`` when a high reading means "far" or "dark"), clamped first, computed in
  ``unsigned long`` so it cannot overflow a 16-bit ``int``. :meth:`LinearScale.apply` is the
  same integer formula in Python, and tests check the C against it for every v.
* **Motor units.** A normalized command x in [-1, 1] becomes ``round(x * full_scale)`` in
  the target's units, rounding half away from zero, from the exact Fraction of x's decimal
  text (:func:`round_half_away`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from circuitc.tree.interpret import RAW_MAX, raw_threshold_above, raw_threshold_below


def raw_above(t: Fraction) -> int:
    """Return T with ``raw/1023 > t  <=>  raw > T`` for every integer raw (T in -1..1023)."""
    return raw_threshold_above(Fraction(t))


def raw_below(t: Fraction) -> int:
    """Return C with ``t > raw/1023  <=>  raw < C`` for every integer raw (C in 0..1024)."""
    return raw_threshold_below(Fraction(t))


def exact(value) -> Fraction:
    """Return the exact Fraction of *value*: an int, a Fraction, a decimal string, or a float
    taken by its shortest decimal text (``0.1`` is 1/10, not the binary double)."""
    if isinstance(value, bool):
        raise TypeError("a boolean is not a number")
    if isinstance(value, (int, Fraction)):
        return Fraction(value)
    if isinstance(value, float):
        return Fraction(repr(value))
    return Fraction(str(value).strip())


def round_half_away(x: Fraction) -> int:
    """Round the Fraction *x* to the nearest integer, halves away from zero."""
    x = Fraction(x)
    n = (abs(x.numerator) * 2 + x.denominator) // (2 * x.denominator)
    return n if x >= 0 else -n


@dataclass(frozen=True)
class LinearScale:
    """Map a hardware reading v in [lo, hi] onto raw 0..1023, exactly in integers.

    ``inverted`` maps ``hi`` to 0 and ``lo`` to 1023 (a reading that grows with distance, or
    an A/D value that falls as light grows). Readings outside [lo, hi] are clamped first.
    """

    lo: int
    hi: int
    inverted: bool = False

    def __post_init__(self) -> None:
        if not self.hi > self.lo:
            raise ValueError("a scale needs hi > lo")

    @property
    def identity(self) -> bool:
        """True when the reading already is raw 0..1023 (only clamping is needed)."""
        return (self.lo, self.hi, self.inverted) == (0, RAW_MAX, False)

    def apply(self, v: int) -> int:
        """Return raw 0..1023 for the integer reading *v* (the formula the C uses)."""
        v = min(max(int(v), self.lo), self.hi)
        d = (self.hi - v) if self.inverted else (v - self.lo)
        span = self.hi - self.lo
        return (d * RAW_MAX + span // 2) // span

    def c_function(self, name: str, arg_type: str = "long") -> str:
        """Return a static C89 function ``unsigned short name(arg_type v)`` computing :meth:`apply`."""
        span = self.hi - self.lo
        diff = f"(unsigned long)({self.hi}L - v)" if self.inverted else f"(unsigned long)(v - {self.lo}L)"
        lines = [
            f"static unsigned short {name}({arg_type} v)",
            "{",
            f"    if (v < {self.lo}L) v = {self.lo}L;",
            f"    if (v > {self.hi}L) v = {self.hi}L;",
        ]
        if self.identity:
            lines.append("    return (unsigned short)v;")
        else:
            lines.append(f"    return (unsigned short)(({diff} * {RAW_MAX}UL + {span // 2}UL) / {span}UL);")
        lines.append("}")
        return "\n".join(lines)

    def describe(self) -> str:
        """One line for READMEs: how the reading maps onto raw."""
        if self.identity:
            return "reading 0..1023 used as raw (clamped)"
        ends = f"{self.hi} -> 0, {self.lo} -> 1023" if self.inverted else f"{self.lo} -> 0, {self.hi} -> 1023"
        return f"reading {self.lo}..{self.hi} mapped linearly onto raw 0..1023 ({ends}, rounded, integer only)"


def ir_response(x: Fraction | float) -> float:
    """The simulator's analytic IR response at normalised distance x = d / range: 1 touching,
    0 from the range on (``(4 / (1 + x)^2 - 1) / 3``, the formula of ``sim.sensors``)."""
    g = 1.0 + min(max(float(x), 0.0), 1.0)
    return (4.0 / (g * g) - 1.0) * (1.0 / 3.0)


@dataclass(frozen=True)
class LookupScale:
    """Map an integer reading lo..lo+len(table)-1 onto raw 0..1023 through a table.

    For a sensor whose reading is a distance, the table holds the simulated IR sensor's raw
    value at that distance (:func:`distance_table`), so a threshold on raw fires at the same
    distance on the robot as in the simulator. Readings below ``lo`` take the first entry,
    readings past the table its last.
    """

    lo: int
    table: tuple[int, ...]
    what: str = ""

    def __post_init__(self) -> None:
        if not self.table or not all(0 <= v <= RAW_MAX for v in self.table):
            raise ValueError("a lookup scale needs entries in 0..1023")

    @property
    def hi(self) -> int:
        """The last reading with its own table entry."""
        return self.lo + len(self.table) - 1

    identity = False

    def apply(self, v: int) -> int:
        """Return raw 0..1023 for the integer reading *v* (the lookup the C does)."""
        v = min(max(int(v), self.lo), self.hi)
        return self.table[v - self.lo]

    def c_function(self, name: str, arg_type: str = "long") -> str:
        """Return a static C89 function ``unsigned short name(arg_type v)`` computing :meth:`apply`."""
        rows = []
        for i in range(0, len(self.table), 12):
            rows.append("        " + ", ".join(str(v) for v in self.table[i:i + 12]))
        return "\n".join([
            f"static unsigned short {name}({arg_type} v)",
            "{",
            f"    static const unsigned short table[{len(self.table)}] = {{",
            ",\n".join(rows),
            "    };",
            f"    if (v < {self.lo}L) v = {self.lo}L;",
            f"    if (v > {self.hi}L) v = {self.hi}L;",
            f"    return table[v - {self.lo}L];",
            "}",
        ])

    def describe(self) -> str:
        """One line for READMEs: how the reading maps onto raw."""
        return (f"reading {self.lo}..{self.hi} through a {len(self.table)}-entry table onto raw "
                f"({self.lo} -> {self.table[0]}, {self.hi} -> {self.table[-1]}){': ' + self.what if self.what else ''}")


def distance_table(readings: int, cm_per_reading: Fraction, range_cm: Fraction | int) -> tuple[int, ...]:
    """Return the simulated IR sensor's raw value for each reading 0..readings-1 of a distance
    sensor whose reading k means ``k * cm_per_reading`` cm, against a simulated range of
    *range_cm*: ``floor(1023 * ir_response(d / range) + 0.5)``, the simulator's noiseless
    quantisation. The table stops at its first 0 (every farther reading is 0 too)."""
    out: list[int] = []
    for k in range(readings):
        if out and out[-1] == 0:
            break
        x = Fraction(k) * Fraction(cm_per_reading) / Fraction(range_cm)
        out.append(int(min(max(math.floor(RAW_MAX * ir_response(x) + 0.5), 0), RAW_MAX)))
    return tuple(out)


@dataclass(frozen=True)
class MotorFilter:
    """A first-order low-pass on motor commands, in integers: the firmware side of a slow motor.

    A LEGO motor reaches speed in milliseconds; an evolved body may ask for a motor time
    constant of seconds (the build sheet says how much, ``firmware_time_constant_s``). Each
    control step the glue moves its command y toward the table's command u by
    ``y += (u - y) * A / 4096`` with ``A = round(4096 (1 - exp(-dt / tau)))`` (the exact
    discretisation of a first-order lag held over one period; the coefficient is computed here,
    the firmware only multiplies and divides integers). y is kept in 1/64 of a motor unit (so
    ``long`` arithmetic cannot overflow for commands up to 2000 units). The step's division
    rounds its magnitude up, on both signs: every step moves y at least 1/64 unit toward 64 u and
    never past it (A <= 4096), so the filter is symmetric and settles exactly on u at any period
    and time constant. (Rounded half away, a step of less than half a 1/64 unit would be 0, and y
    would stop short: at A = 2, a 1 ms period with tau 2.5 s, by up to 16 units.) The output
    rounds y half away from zero. A is an integer, so the filter's own time constant
    (:attr:`effective_tau_s`) is off tau by up to about 1 / (2A) of it.
    """

    dt_s: float
    tau_s: float

    SHIFT = 4096
    FRACTION = 64

    @property
    def coefficient(self) -> int:
        """The integer A (1..4096) of the update."""
        a = 1.0 - math.exp(-self.dt_s / self.tau_s) if self.tau_s > 0 else 1.0
        return max(1, min(self.SHIFT, round(a * self.SHIFT)))

    @property
    def effective_tau_s(self) -> float:
        """The time constant the integer coefficient gives: ``-dt / ln(1 - A/4096)`` (0 for A = 4096)."""
        a = self.coefficient
        return 0.0 if a >= self.SHIFT else -self.dt_s / math.log1p(-a / self.SHIFT)

    @staticmethod
    def _div_round(num: int, den: int) -> int:
        q = (abs(num) + den // 2) // den
        return q if num >= 0 else -q

    @staticmethod
    def _div_up(num: int, den: int) -> int:
        q = (abs(num) + den - 1) // den
        return q if num >= 0 else -q

    def step(self, y: int, u: int) -> tuple[int, int]:
        """Advance the state *y* (1/64 units) toward command *u*; return ``(new y, output)``."""
        d = u * self.FRACTION - y
        y = y + self._div_up(d * self.coefficient, self.SHIFT)
        return y, self._div_round(y, self.FRACTION)

    def c_function(self) -> str:
        """Return ``static int motor_filter(long *y, int u)``, the same update in C89."""
        a, s, f = self.coefficient, self.SHIFT, self.FRACTION
        return "\n".join([
            f"/* first-order command filter: tau {self.tau_s:g} s at dt {self.dt_s:g} s, A = {a}/{s} */",
            "static long div_round(long num, long den)",
            "{",
            "    return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);",
            "}",
            "",
            "/* the step's magnitude rounded up: at least 1/64 unit toward u, never past it */",
            "static long div_up(long num, long den)",
            "{",
            "    return num >= 0 ? (num + den - 1) / den : -((-num + den - 1) / den);",
            "}",
            "",
            "static int motor_filter(long *y, int u)",
            "{",
            f"    *y += div_up(((long)u * {f}L - *y) * {a}L, {s}L);",
            f"    return (int)div_round(*y, {f}L);",
            "}",
        ])
