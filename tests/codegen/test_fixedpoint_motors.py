"""Exact integer conversions: thresholds, sensor scaling (Python vs the emitted C) and motor units."""

from __future__ import annotations

import ctypes
import math
import subprocess
import tempfile
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from circuitc.codegen.fixedpoint import LinearScale, exact, raw_above, raw_below, round_half_away
from circuitc.codegen.motors import check_table, default_table, load_table, scale_table
from circuitc.codegen.targets import TARGETS
from circuitc.errors import CircuitcError
from tests.strategies import decimal_texts


@given(decimal_texts(4, 0, 1), st.integers(0, 1023))
def test_thresholds_are_exact(text, raw):
    t = Fraction(text)
    assert (Fraction(raw, 1023) > t) == (raw > raw_above(t))
    assert (t > Fraction(raw, 1023)) == (raw < raw_below(t))


def test_round_half_away():
    assert [round_half_away(Fraction(n, 2)) for n in range(-5, 6)] == [-3, -2, -2, -1, -1, 0, 1, 1, 2, 2, 3]
    assert round_half_away(Fraction(75, 8)) == 9 and round_half_away(Fraction(-75, 8)) == -9


def test_exact_reads_decimals_not_binary_doubles():
    assert exact(0.1) == Fraction(1, 10) and exact("0.35") == Fraction(7, 20) and exact(1) == 1


SCALES = [LinearScale(0, 1023), LinearScale(0, 1023, True), LinearScale(0, 100), LinearScale(0, 100, True),
          LinearScale(0, 10, True), LinearScale(-20, 300)]


def test_scale_c_matches_python_for_every_reading(host_cc):
    """The C scaling functions the glue uses give exactly LinearScale.apply, also out of range."""
    src = "\n\n".join(s.c_function(f"scale{i}") for i, s in enumerate(SCALES))
    src += "\n\nunsigned short apply(int i, long v);\nunsigned short apply(int i, long v)\n{\n    switch (i) {\n"
    src += "".join(f"    case {i}: return scale{i}(v);\n" for i in range(len(SCALES)))
    src += "    }\n    return 0;\n}\n"
    with tempfile.TemporaryDirectory() as d:
        Path(d, "s.c").write_text(src)
        r = subprocess.run([host_cc, "-std=c89", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-fPIC", "-shared",
                            "s.c", "-o", "s.so"], cwd=d, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        lib = ctypes.CDLL(str(Path(d, "s.so")))
        lib.apply.restype = ctypes.c_ushort
        lib.apply.argtypes = [ctypes.c_int, ctypes.c_long]
        for i, s in enumerate(SCALES):
            for v in range(s.lo - 5, s.hi + 6):
                assert lib.apply(i, v) == s.apply(v), (s, v)
            assert s.apply(s.lo) == (1023 if s.inverted else 0) and s.apply(s.hi) == (0 if s.inverted else 1023)


def test_motor_units_per_target():
    full = [(Fraction(1), Fraction(-1)), (Fraction(1, 2), Fraction(-1, 2)), (Fraction(0), Fraction(1, 4)),
            (Fraction(-1), Fraction(1))]
    got = {name: [(r.left, r.right) for r in scale_table(full, TARGETS[name].motors)] for name in TARGETS}
    assert got["rcx"] == [(255, -255), (128, -128), (0, 64), (-255, 255)]      # magnitude + direction
    assert got["nxt"] == [(100, -100), (50, -50), (0, 25), (-100, 100)]        # percent
    assert got["ev3"] == [(573, -573), (287, -287), (0, 143), (-573, 573)]     # counts/s, 10 rad/s
    assert got["khepera"] == [(9, -9), (5, -5), (0, 2), (-9, 9)]              # 8 mm/s units, 75 mm/s
    assert got["khepera4"] == [(111, -111), (55, -55), (0, 28), (-111, 111)]   # 0.6781 mm/s units


def test_default_table_shape_and_range():
    for k in range(1, 6):
        t = default_table(k)
        assert len(t) == 2 ** k and all(-1 <= x <= 1 for row in t for x in row)
    assert default_table(2) == ((1, 1), (-1, 1), (1, -1), (-1, -1))
    assert default_table(3)[4] == (Fraction(1, 2), Fraction(1, 2))


def test_table_errors_name_the_entry(tmp_path):
    with pytest.raises(CircuitcError, match="needs 4"):
        check_table([[1, 1]], 2)
    assert len(check_table([[1, 1]] * 8, 2)) == 4  # a task's 8 rows serve a 2-output brain
    with pytest.raises(CircuitcError) as e:
        check_table([[1, 1], [1, 2]], 1)
    assert e.value.where == "motor table[1].right" and "outside [-1, 1]" in e.value.what
    assert load_table("[[1, 1], [-0.5, 0.25]]", 1) == ((1, 1), (Fraction(-1, 2), Fraction(1, 4)))
    f = tmp_path / "t.json"
    f.write_text('{"motor_table": [[1, 1], [0.1, 0]]}')
    assert load_table(str(f), 1)[1] == (Fraction(1, 10), 0)
    with pytest.raises(CircuitcError, match="not valid JSON"):
        load_table("[[1, 1", 1)


@pytest.mark.parametrize("tau", [0.05, 0.3, 0.678, 2.5])
def test_motor_filter_c_matches_python_and_settles(host_cc, tau):
    from circuitc.codegen.fixedpoint import MotorFilter

    f = MotorFilter(0.1, tau)
    src = f.c_function() + "\n\nint run(long *y, int u);\nint run(long *y, int u)\n{\n    return motor_filter(y, u);\n}\n"
    with tempfile.TemporaryDirectory() as d:
        Path(d, "f.c").write_text(src)
        r = subprocess.run([host_cc, "-std=c89", "-pedantic", "-Wall", "-Wextra", "-Werror", "-O2", "-fPIC", "-shared",
                            "f.c", "-o", "f.so"], cwd=d, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        lib = ctypes.CDLL(str(Path(d, "f.so")))
        lib.run.restype = ctypes.c_int
        lib.run.argtypes = [ctypes.POINTER(ctypes.c_long), ctypes.c_int]
        rng = np.random.default_rng(1)
        y_c, y_py = ctypes.c_long(0), 0
        commands = list(rng.integers(-1050, 1051, 200)) + [573] * 200 + [-255] * 200
        for u in commands:
            out_c = lib.run(ctypes.byref(y_c), int(u))
            y_py, out_py = f.step(y_py, int(u))
            assert (y_c.value, out_c) == (y_py, out_py)
        assert out_py == -255  # settles exactly on a held command
    # symmetric: the negated command sequence gives the negated outputs
    y1 = y2 = 0
    for u in (100, 250, -40, 17, 0, 0, 0):
        y1, o1 = f.step(y1, u)
        y2, o2 = f.step(y2, -u)
        assert o1 == -o2


@pytest.mark.parametrize("dt, tau", [(0.1, 2.5), (0.01, 2.5), (0.005, 2.5), (0.001, 2.5), (0.1, 60.0), (0.001, 60.0)])
def test_motor_filter_settles_exactly_on_a_held_command_at_any_period(dt, tau):
    from circuitc.codegen.fixedpoint import MotorFilter

    f = MotorFilter(dt, tau)
    for u in (255, 100, 573, -1050, 1, -1):
        y, out, last = 0, 0, 0
        for _ in range(200_000):
            y, out = f.step(y, u)
            assert abs(y) <= abs(u) * f.FRACTION and (y - last) * u >= 0   # toward u, never past it
            last = y
            if y == u * f.FRACTION:
                break
        assert (y, out) == (u * f.FRACTION, u), (dt, tau, u)


@pytest.mark.parametrize("a", [1, 2, 7, 161, 4095, 4096])
def test_motor_filter_steps_follow_the_lag_to_within_one_fraction_unit(a):
    # each step is the exact lag's step (d A / 4096) rounded up in magnitude: at most one 1/64 unit more
    from circuitc.codegen.fixedpoint import MotorFilter

    f = MotorFilter(-math.log1p(-a / 4096) if a < 4096 else 1e9, 1.0)
    assert f.coefficient == a
    rng = np.random.default_rng(a)
    for y, u in zip(rng.integers(-67200, 67201, 500), rng.integers(-1050, 1051, 500)):
        d = int(u) * 64 - int(y)
        step = f.step(int(y), int(u))[0] - int(y)
        assert 0 <= abs(step) - abs(d) * a / 4096 < 1 and step * d >= 0
