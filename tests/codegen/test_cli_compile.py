"""``circuitc compile``: outputs, --check/--json, clear errors, atomic writes, Makefiles."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from circuitc.cli.main import main
from circuitc.codegen.targets import TARGETS
from circuitc.tree import PAPER_BRAIN, BatchInterpreter, parse
from tests.toolchain import require_tool

STUBS = Path(__file__).resolve().parent.parent / "sdk_stubs"


def write(tmp_path, text, name="brain.txt"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_compile_host_writes_the_contract_files(tmp_path, capsys):
    src = write(tmp_path, "(PROG (> IR2 0.3) (DELAY (> 0.6 IR5)))")
    out = tmp_path / "fw"
    assert main(["compile", str(src), "--target", "host", "-o", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir() if not p.name.startswith(".circuitc."))  # not the folder marker and lock
    assert names == ["Makefile", "README.md", "circuit.c", "circuit.h", "circuit_host.c", "main.c"]
    header = (out / "circuit.h").read_text()
    assert "#define CIRCUIT_NUM_SENSORS 8" in header and "#define CIRCUIT_NUM_OUTPUTS 2" in header
    assert "unsigned circuit_step(circuit_state *s, const unsigned short raw[CIRCUIT_NUM_SENSORS]);" in header
    assert "wrote 6 files" in capsys.readouterr().out


def test_rcx_with_the_paper_brain_is_one_line_error_and_writes_nothing(tmp_path, capsys):
    src = write(tmp_path, PAPER_BRAIN)
    out = tmp_path / "rcx"
    assert main(["compile", str(src), "--target", "rcx", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("circuitc: error: target rcx:")
    assert "reads 8 sensors" in err and "only 3 sensor ports" in err
    assert not out.exists()


def test_bad_motor_table_writes_nothing(tmp_path, capsys):
    src = write(tmp_path, "(PROG (> IR2 0.3))")
    out = tmp_path / "fw"
    assert main(["compile", str(src), "-t", "nxt", "-o", str(out), "--motor-table", "[[1, 1], [1, 3]]"]) == 2
    assert "--motor-table[1].right: 3 is outside" in capsys.readouterr().err and not out.exists()


@pytest.mark.parametrize("name", ["rcx", "nxt", "ev3", "khepera", "khepera4", "host"])
def test_check_and_json_report_sizes_per_section(tmp_path, capsys, name):
    target = TARGETS[name]
    require_tool(target.cc)
    require_tool(target.size_tool)
    src = write(tmp_path, "(PROG (> IR 0.1 0.5) (OR (> IR 0.5 IR 0.9) (DELAY (> 0.3 IR 0.5))))")
    args = ["compile", str(src), "-t", name, "-o", str(tmp_path / name), "--check", "--json",
            "--motor-table", "[[1,1],[0.5,-0.5],[0,1],[-1,-1]]"]
    if name != "host":
        args += ["--sdk", str(STUBS / name)]
    assert main(args) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["check"]["status"] == "ok"
    assert report["sizes"]["circuit.o"][".text"] > 0 and "main.o" in report["sizes"]
    assert [w["sensor"] for w in report["wiring"]] == ["IR 0.1", "IR 0.5", "IR 0.9"]
    assert report["motor_table"][1]["normalized"] == ["0.5", "-0.5"]


def test_check_without_sdk_checks_the_core_only(tmp_path, capsys):
    require_tool("h8300-hms-gcc")
    src = write(tmp_path, "(PROG (> IR2 0.3))")
    assert main(["compile", str(src), "-t", "rcx", "-o", str(tmp_path / "o"), "--check"]) == 0
    out = capsys.readouterr().out
    assert "check (h8300-hms-gcc): ok" in out and "no SDK given" in out and "circuit.o: .text" in out


def test_port_pins_reach_the_glue(tmp_path):
    src = write(tmp_path, "(PROG (> IR 0.1 0.5) (> IR 0.5 0.2))")
    out = tmp_path / "nxt"
    assert main(["compile", str(src), "-t", "nxt", "-o", str(out), "--port", "IR 0.5=S4:sonar"]) == 0
    main_c = (out / "main.c").read_text()
    assert "ecrobot_init_sonar_sensor(NXT_PORT_S4)" in main_c and "ecrobot_get_sonar_sensor(NXT_PORT_S4)" in main_c
    assert "ecrobot_set_light_sensor_active(NXT_PORT_S1)" in main_c


def test_host_makefile_builds_a_driver_that_agrees_with_the_interpreter(tmp_path):
    require_tool("make")
    require_tool("gcc")
    text = "(PROG (> IR 0.1 0.5) (OR (> IR 0.5 IR 0.9) (DELAY (> 0.3 IR 0.5))))"
    src = write(tmp_path, text)
    out = tmp_path / "host"
    assert main(["compile", str(src), "-t", "host", "-o", str(out)]) == 0
    r = subprocess.run(["make", "-s", "CC=gcc", "circuit", "check"], cwd=out, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rng = np.random.default_rng(3)
    seq = rng.integers(0, 1024, (50, 3))
    lines = "\n".join(" ".join(map(str, row)) for row in seq) + "\n"
    run = subprocess.run(["./circuit"], cwd=out, input=lines, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    words = [int(line.split()[0]) for line in run.stdout.splitlines()]
    expected = BatchInterpreter(parse(text)).run(seq[:, None, :], raw=True)[:, 0]
    assert words == list(expected)
    bad = subprocess.run(["./circuit"], cwd=out, input="1 2\n", capture_output=True, text=True)
    assert bad.returncode == 2 and "expected 3 raw readings" in bad.stderr


@pytest.mark.parametrize("name", ["khepera", "khepera4", "rcx", "nxt", "ev3"])
def test_generated_makefile_check_target(tmp_path, name):
    target = TARGETS[name]
    require_tool("make")
    require_tool(target.cc)
    src = write(tmp_path, "(PROG (> IR2 0.3) (OR (> IR3 IR0) (DELAY (> 0.6 IR0))))")
    out = tmp_path / name
    assert main(["compile", str(src), "-t", name, "-o", str(out)]) == 0
    for generated, text in target.check_files.items():  # what nxtOSEK's sg writes from the OIL
        (out / generated).write_text(text)
    cc = [] if name in ("rcx", "nxt") else [f"CC={target.cc}"]  # brickOS and nxtOSEK name their own
    r = subprocess.run(["make", "-s", "check", *cc, f"{target.sdk_var}={STUBS / name}"],
                       cwd=out, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (out / "circuit.o").exists() and (out / "main.o").exists()


def test_build_record_sets_scale_filter_and_ports(tmp_path, capsys):
    ind = {"format": "circuitc.individual/1", "brain": "(PROG (> IR 0.1 0.5) (> IR 0.5 IR 0.9))",
           "body": {"motor_time_constant": 0.68, "wheel_base": 10.53, "wheel_radius": 1.56, "body_size": 14.5},
           "build": {"kit": "nxt", "command_scale": 0.9608, "firmware_time_constant_s": 0.6787,
                     "sensors": [{"terminal": "IR 0.1", "port": "3"}, {"terminal": "IR 0.5", "port": "1"},
                                 {"terminal": "IR 0.9", "port": "2"}]}}
    src = write(tmp_path, json.dumps(ind), "built-body.json")
    out = tmp_path / "nxt"
    assert main(["compile", str(src), "-t", "nxt", "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["command_scale"] == "0.9608" and report["motor_filter"]["time_constant_s"] == 0.6787
    assert [(w["sensor"], w["port"]) for w in report["wiring"]] == [("IR 0.1", "S3"), ("IR 0.5", "S1"),
                                                                    ("IR 0.9", "S2")]
    assert report["motor_table"][0]["left"] == 96  # 0.9608 * 100 %
    assert "motor_filter(&filter_left, left)" in (out / "main.c").read_text()
    # another kit's record does not apply; a multiplexer port is a clear error
    assert main(["compile", str(src), "-t", "ev3", "-o", str(tmp_path / "ev3"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["command_scale"] == "1"
    ind["build"]["sensors"][0]["port"] = "1.2"
    src.write_text(json.dumps(ind))
    assert main(["compile", str(src), "-t", "nxt", "-o", str(tmp_path / "mux")]) == 2
    assert "multiplexer" in capsys.readouterr().err and not (tmp_path / "mux").exists()


def test_sdk_must_be_the_targets_root(tmp_path, capsys):
    """--sdk takes the SDK's root: the ev3dev-c root for ev3 is not a brickOS tree."""
    src = write(tmp_path, "(PROG (> IR2 0.3))")
    out = tmp_path / "o"
    assert main(["compile", str(src), "-t", "rcx", "-o", str(out), "--check", "--sdk", str(STUBS / "ev3")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--sdk" in err[0] and "Makefile.user" in err[0]
    assert not out.exists()


@pytest.mark.parametrize("name", ["rcx", "nxt", "ev3", "khepera4", "khepera"])
def test_check_with_the_sdk_root_compiles_the_glue(tmp_path, capsys, name):
    require_tool(TARGETS[name].cc)
    src = write(tmp_path, "(PROG (> IR2 0.3))")
    assert main(["compile", str(src), "-t", name, "-o", str(tmp_path / "o"), "--check", "--json",
                 "--sdk", str(STUBS / name)]) == 0
    report = json.loads(capsys.readouterr().out)["check"]
    assert report["status"] == "ok" and set(report["objects"]) == {"circuit.c", "main.c"}


def test_nxt_readme_names_the_real_output(tmp_path):
    src = write(tmp_path, "(PROG (> IR2 0.3))")
    assert main(["compile", str(src), "-t", "nxt", "-o", str(tmp_path / "o")]) == 0
    for f in ("README.md", "Makefile"):
        text = (tmp_path / "o" / f).read_text()
        assert "circuit_rxe.rxe" not in text and "NXTOSEK_ROOT" not in text
    assert "circuit.rxe" in (tmp_path / "o" / "README.md").read_text()


def test_a_motor_filter_its_coefficient_cannot_hold_is_warned_of(tmp_path, capsys):
    brain = tmp_path / "brain.txt"
    brain.write_text(PAPER_BRAIN)
    args = ["compile", str(brain), "--target", "host", "--motor-filter-s", "2.5"]
    assert main(args + ["--period-ms", "100", "-o", str(tmp_path / "a")]) == 0
    assert "warning" not in capsys.readouterr().err
    assert main(args + ["--period-ms", "1", "-o", str(tmp_path / "b")]) == 0
    err = capsys.readouterr().err
    assert "--motor-filter-s: at a 1 ms period the filter's coefficient 2/4096 gives a time constant of 2.05 s" in err
    assert main(["--warnings-as-errors"] + args + ["--period-ms", "1", "-o", str(tmp_path / "c")]) == 2
    assert not (tmp_path / "c").exists()
