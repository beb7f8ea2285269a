"""The command line: parse, eval, check, and the one-line error convention."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from circuitc import __version__
from circuitc.body import PAPER_BODY
from circuitc.cli.main import main
from circuitc.individual import FORMAT
from circuitc.tree import PAPER_BRAIN


@pytest.fixture
def paper_tree(tmp_path):
    path = tmp_path / "paper.txt"
    path.write_text(PAPER_BRAIN + "\n")
    return path


@pytest.fixture
def paper_individual(tmp_path):
    path = tmp_path / "paper.json"
    path.write_text(json.dumps({"format": FORMAT, "brain": PAPER_BRAIN, "body": PAPER_BODY.as_dict(),
                                "task": "coevolve-obstacle-avoidance", "fitness": None, "seed": 1}))
    return path


def run_cli(*args, stdin: bytes | None = None):
    """Run the installed module in a subprocess, as a user would."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run([sys.executable, "-m", "circuitc", *map(str, args)], input=stdin,
                          capture_output=True, env=env, timeout=60)


def test_version_and_help():
    res = run_cli("--version")
    assert res.returncode == 0 and res.stdout.decode().strip() == f"circuitc {__version__}"
    res = run_cli("--help")
    assert res.returncode == 0
    for command in ("parse", "eval", "check", "bench"):
        assert command in res.stdout.decode()


def test_parse_prints_canonical_text(paper_tree, capsys):
    assert main(["parse", str(paper_tree)]) == 0
    assert capsys.readouterr().out == PAPER_BRAIN + "\n"


def test_parse_stdin_and_json(capsys):
    res = run_cli("parse", "-", "--json", stdin=b"(PROG\n (> IR2 0.52))")
    assert res.returncode == 0
    ast = json.loads(res.stdout)
    assert ast == {"op": "PROG", "children": [{"op": ">", "children": [{"sensor": "IR", "index": 2}, {"const": "0.52"}]}]}


def test_parse_individual_file(paper_individual, capsys):
    assert main(["parse", str(paper_individual)]) == 0
    assert capsys.readouterr().out.strip() == PAPER_BRAIN


def test_eval_word_and_bits(tmp_path, capsys):
    tree = tmp_path / "t.txt"
    tree.write_text("(PROG (> IR0 0.5) (> IR1 0.5) (DELAY (> IR0 0.5)))")
    assert main(["eval", str(tree), "--raw", "900,0,0,0,0,0,0,0", "--raw", "0,900,0,0,0,0,0,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [s["word"] for s in out["steps"]] == [0b001, 0b110]
    assert out["steps"][1]["bits"] == [0, 1, 1]
    assert main(["eval", str(tree), "--normalized", "0.9,0,0,0,0,0,0,0"]) == 0
    assert capsys.readouterr().out.strip() == "word 1  y0=1 y1=0 y2=0"


def test_check_summarises(paper_individual, capsys):
    assert main(["check", str(paper_individual), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["outputs"] == 3 and info["depth"] == 5 and len(info["sensors"]) == 8
    assert info["body"]["wheel_base"] == 10.53
    assert main(["check", str(paper_individual)]) == 0
    assert "motor table of 8 commands" in capsys.readouterr().out


ERROR_CASES = [
    (["parse", "{missing}"], "{missing}: no such file"),
    (["parse", "{dir}"], "is a folder"),
    (["parse", "{empty}"], "{empty}:1:1: empty input"),
    (["parse", "{junk}"], "not UTF-8 text"),
    (["check", "{ir9}"], "{ir9}:1:22: IR9 does not exist"),
    (["check", "{badjson}"], "{badjson}:1:2: not valid JSON"),
    (["check", "{badbody}"], "{badbody}: body.wheel_radius: 9 cm is outside"),
    (["eval", "{ir9ok}", "--raw", "1,2"], "--raw: expected 8 readings"),
    (["eval", "{ir9ok}", "--raw", "1,2,x,4,5,6,7,8"], "--raw: item 3 'x' is not an integer"),
    (["eval", "{ir9ok}", "--raw", "1,2,3,4,5,6,7,2000"], "--raw: raw reading 2000 is outside 0..1023"),
    (["eval", "{ir9ok}"], "one of the arguments --raw --normalized is required"),
    (["frobnicate"], "invalid choice"),
    ([], "required"),
]


@pytest.mark.parametrize("argv,expected", ERROR_CASES, ids=[" ".join(a) or "none" for a, _ in ERROR_CASES])
def test_errors_are_one_line_exit_2_no_traceback(tmp_path, argv, expected):
    files = {
        "missing": tmp_path / "nope.txt",
        "dir": tmp_path,
        "empty": tmp_path / "empty.txt",
        "junk": tmp_path / "junk.bin",
        "ir9": tmp_path / "ir9.txt",
        "ir9ok": tmp_path / "ir3.txt",
        "badjson": tmp_path / "bad.json",
        "badbody": tmp_path / "badbody.json",
    }
    files["empty"].write_text("")
    files["junk"].write_bytes(bytes(range(256)) * 3)
    files["ir9"].write_text("(PROG (> IR2 0.5) (> IR9 0.3))")
    files["ir9ok"].write_text("(PROG (> IR2 0.5) (> IR3 0.3))")
    files["badjson"].write_text("{,}")
    files["badbody"].write_text(json.dumps({"format": FORMAT, "brain": PAPER_BRAIN,
                                            "body": {**PAPER_BODY.as_dict(), "wheel_radius": 9}}))
    argv = [a.format(**{k: str(v) for k, v in files.items()}) for a in argv]
    expected = expected.format(**{k: str(v) for k, v in files.items()})
    res = run_cli(*argv)
    err = res.stderr.decode()
    assert res.returncode == 2, err
    assert res.stdout == b""
    assert err.count("\n") == 1 and err.startswith("circuitc: error: ")
    assert "Traceback" not in err
    assert expected in err


@pytest.mark.parametrize("reading, word", [("0.1", 2), ("0.3", 1), ("0.10000000000000001", 3), ("-0.0", 2),
                                           ("1e-999", 2), ("1", 1)])
def test_eval_takes_normalized_readings_exactly_as_written(reading, word, tmp_path, capsys):
    # as a binary float 0.1 is above the tree's exact 1/10 and 0.3 below its 3/10
    tree = tmp_path / "t.txt"
    tree.write_text("(PROG (> IR0 0.1) (> 0.3 IR0))")
    assert main(["eval", str(tree), f"--normalized={reading},0,0,0,0,0,0,0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["steps"][0]["word"] == word


@pytest.mark.parametrize("reading", ["-0.1", "1e9999", "1.0000001", "1e1000"])
def test_eval_refuses_normalized_readings_outside_the_unit_interval(reading, tmp_path, capsys):
    tree = tmp_path / "t.txt"
    tree.write_text("(PROG (> IR0 0.1) (> 0.3 IR0))")
    assert main(["eval", str(tree), f"--normalized={reading},0,0,0,0,0,0,0"]) == 2
    assert "is not a number in [0, 1]" in capsys.readouterr().err
