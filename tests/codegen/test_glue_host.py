"""Each target's glue (``main.c``) compiled for this machine against the stand-in SDK headers
and linked with small fakes of the SDK calls (``tests/codegen/fakes/``): a fake clock, calls
printed one a line, reads that fail on demand. Driving the real glue this way checks the
control period (absolute deadlines), RCX braking and light scaling, NXT sonar start-up and
what every target does when a read fails.
"""

from __future__ import annotations

import os
import re
import subprocess
from fractions import Fraction
from pathlib import Path

import pytest

from circuitc.codegen.firmware import build_firmware
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.codegen.ports import parse_port_option
from circuitc.codegen.targets import TARGETS
from circuitc.tree import parse
from tests.toolchain import require_tool

HERE = Path(__file__).resolve().parent
STUBS = HERE.parent / "sdk_stubs"
FAKES = HERE / "fakes"
SPIN = [["1", "1"], ["-1", "1"]]  # word 0: forward, word 1: left wheel backward


def run_glue(tmp_path: Path, name: str, tree: str, env: dict, *, table=SPIN, ports=(), defines=()) -> list[str]:
    """Build *tree*'s firmware for target *name* with *table*, compile its main.c for the host
    against the stand-ins, link the fake SDK, run it with the scenario *env*; return its lines."""
    gcc = require_tool("gcc")
    target = TARGETS[name]
    rows = [tuple(Fraction(x) for x in row) for row in table]
    fw = build_firmware(compile_for_firmware(parse(tree)).ir, target, table=rows,
                        ports=[parse_port_option(p) for p in ports])
    folder = tmp_path / name
    folder.mkdir(parents=True)
    for file, text in {**fw.files, **target.check_files}.items():
        (folder / file).write_text(text)
    includes = [f"-I{d}" for d in target.include_dirs(STUBS / name)]
    steps = [
        [gcc, "-std=gnu99", "-Wall", "-Werror", "-Wno-main", *defines, *includes, "-c", "main.c", "-o", "main.o"],
        [gcc, "-std=c89", "-pedantic", "-Wall", "-Werror", "-c", "circuit.c", "-o", "circuit.o"],
        [gcc, "-std=gnu99", "-Wall", "-Werror", "-Wno-unused-function", f"-I{FAKES}", "-c", str(FAKES / f"{name}.c"),
         "-o", "fake.o"],
        [gcc, "main.o", "circuit.o", "fake.o", "-o", "glue"],
    ]
    for cmd in steps:
        r = subprocess.run(cmd, cwd=folder, capture_output=True, text=True)
        assert r.returncode == 0, (cmd, r.stderr)
    run_env = {**os.environ, **{k: str(v) for k, v in env.items()}}
    r = subprocess.run([str(folder / "glue")], cwd=folder, capture_output=True, text=True, env=run_env, timeout=20)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout.splitlines()


def waits(lines: list[str]) -> list[tuple[int, int]]:
    """The (from, until) milliseconds of every wait the glue made."""
    return [(int(m[1]), int(m[2])) for m in (re.match(r"wait from (\d+) until (\d+)", l) for l in lines) if m]


def left_commands(lines: list[str], pattern: str) -> list[int]:
    """The left wheel's commands, from the lines matching *pattern* (its group 1)."""
    return [int(m[1]) for m in (re.match(pattern, l) for l in lines) if m]


LEFT = {"rcx": None, "nxt": r"nxt_motor_set_speed 1 (-?\d+) 1", "ev3": r"set_tacho_speed_sp 1 (-?\d+)",
        "khepera4": r"kh4_set_speed (-?\d+) -?\d+", "khepera": r"mot_new_speed_2m (-?\d+) -?\d+"}


@pytest.mark.parametrize("name", ["rcx", "nxt", "ev3", "khepera4", "khepera"])
def test_the_period_is_kept_by_absolute_deadlines(tmp_path, name):
    """14 ms of work a step: every wait ends on the 100 ms grid, so it lasts 86 ms."""
    lines = run_glue(tmp_path, name, "(PROG (> IR 0.5 0.3))", {"FAKE_STEPS": 8, "FAKE_WORK_MS": 14})
    w = waits(lines)
    assert len(w) == 8
    deadlines = [until for _, until in w]
    assert all(b - a == 100 for a, b in zip(deadlines, deadlines[1:])), w
    assert all(until - start == 86 for start, until in w[1:]), w


@pytest.mark.parametrize("name", ["rcx", "nxt", "ev3", "khepera4", "khepera"])
def test_an_overrun_period_is_not_caught_up(tmp_path, name):
    """Step 1 works 150 ms: no wait, and the next period starts then (no burst of short ones)."""
    lines = run_glue(tmp_path, name, "(PROG (> IR 0.5 0.3))", {"FAKE_STEPS": 3, "FAKE_WORK_MS": "20,150,20"})
    (a0, d0), (a1, d1), (a2, d2) = waits(lines)
    assert d0 - a0 == 80 and a1 == d0 + 150 + 20 and d1 == d0 + 150 + 100 and d2 == d1 + 100


def test_rcx_brake_holds_the_motor_at_full_duty(tmp_path):
    """brickOS drives the brake pattern only while the duty's running sum carries: a stopped
    wheel is dir brake with MAX_SPEED, not speed 0 (which coasts)."""
    lines = run_glue(tmp_path, "rcx", "(PROG (> 0.3 0.2))", {"FAKE_STEPS": 2},
                     table=[["1", "1"], ["0", "-1"]])
    a = [l for l in lines if l.startswith("motor_a_")]
    c = [l for l in lines if l.startswith("motor_c_")]
    assert a[:2] == ["motor_a_dir 3", "motor_a_speed 255"]
    assert c[:2] == ["motor_c_dir 2", "motor_c_speed 255"]


def test_rcx_light_sensor_spans_its_raw_range(tmp_path):
    """LIGHT_RAW_WHITE (0x5080) is raw 1023 and LIGHT_RAW_BLACK (0xffc0) raw 0: white passes a
    0.99 threshold, black does not pass 0.01."""
    white = run_glue(tmp_path / "w", "rcx", "(PROG (> IR 0.5 0.99))", {"FAKE_STEPS": 2, "FAKE_READINGS": 0x5080})
    black = run_glue(tmp_path / "b", "rcx", "(PROG (> IR 0.5 0.01))", {"FAKE_STEPS": 2, "FAKE_READINGS": 0xFFC0})
    assert "motor_a_dir 2" in white and "motor_a_dir 1" not in white  # word 1
    assert "motor_a_dir 1" in black and "motor_a_dir 2" not in black  # word 0


def test_nxt_sonar_is_started_before_the_first_step(tmp_path):
    """nxtOSEK returns the previous transaction's distance (0 before any): without starting the
    sonar at device init the first step would see an object touching. 50 cm is far."""
    lines = run_glue(tmp_path, "nxt", "(PROG (> IR 0.5 0.3))", {"FAKE_STEPS": 4, "FAKE_READINGS": 50},
                     ports=["IR 0.5=S2:sonar"])
    assert lines.index("init_sonar 1") < lines.index("get_sonar 1 -> 0") < lines.index("wait from 5000 until 5050")
    assert left_commands(lines, LEFT["nxt"]) == [100, 100, 100]


def test_nxt_sonar_failure_keeps_the_last_distance(tmp_path):
    lines = run_glue(tmp_path, "nxt", "(PROG (> IR 0.5 0.3))",
                     {"FAKE_STEPS": 6, "FAKE_READINGS": 3, "FAKE_FAIL": 2}, ports=["IR 0.5=S2:sonar"])
    assert "get_sonar 1 -> -1" in lines
    assert left_commands(lines, LEFT["nxt"]) == [-100] * 5  # 3 cm is near, before and after


@pytest.mark.parametrize("name, far", [("ev3", 50), ("khepera4", 0)])
def test_a_failed_read_keeps_the_last_reading(tmp_path, name, far):
    """ev3dev-c's get_sensor_value and libkhepera's kh4_proximity_ir fail on step 2 (ev3dev-c
    stores 0 then, which reads as touching; libkhepera leaves the buffer as it is)."""
    lines = run_glue(tmp_path, name, "(PROG (> IR 0.5 0.3))",
                     {"FAKE_STEPS": 5, "FAKE_READINGS": far, "FAKE_FAIL": 2})
    full = {"ev3": 573, "khepera4": 111}[name]
    assert left_commands(lines, LEFT[name]) == [full] * 5


def test_ev3_ir_proximity_follows_the_simulated_range(tmp_path):
    """IR-PROX 10 is about 7 cm: past most of the simulated 10 cm range (raw 131 < 0.3); 3 is
    about 2 cm (raw 591 > 0.3)."""
    lines = run_glue(tmp_path, "ev3", "(PROG (> IR 0.5 0.3))", {"FAKE_STEPS": 4, "FAKE_READINGS": "10,3"})
    assert left_commands(lines, LEFT["ev3"]) == [573, -573, -573, -573]


@pytest.mark.parametrize("name, pattern, full", [("rcx", r"motor_a_speed (\d+)", 255), ("nxt", LEFT["nxt"], 100)])
def test_pwm_gain_scales_each_wheel(tmp_path, name, pattern, full):
    """MOTOR_GAIN_LEFT (per mille) scales the left wheel's duty, rounded half away from zero."""
    lines = run_glue(tmp_path, name, "(PROG (> 0.2 0.3))", {"FAKE_STEPS": 2}, defines=["-DMOTOR_GAIN_LEFT=500"])
    assert left_commands(lines, pattern)[0] == (full + 1) // 2


def test_khepera_wheel_order_can_be_swapped(tmp_path):
    """mot_new_speed_2m's argument order is unconfirmed: (left, right) unless MOT_RIGHT_FIRST."""
    table = [["1", "0.5"], ["1", "0.5"]]
    plain = run_glue(tmp_path / "a", "khepera", "(PROG (> 0.2 0.3))", {"FAKE_STEPS": 2}, table=table)
    swapped = run_glue(tmp_path / "b", "khepera", "(PROG (> 0.2 0.3))", {"FAKE_STEPS": 2}, table=table,
                       defines=["-DMOT_RIGHT_FIRST=1"])
    assert "mot_new_speed_2m 9 5" in plain and "mot_new_speed_2m 5 9" in swapped
