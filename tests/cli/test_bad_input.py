"""Bad input on every command: one line on stderr, exit status 2, nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from circuitc.cli.main import main
from circuitc.tree import PAPER_BRAIN

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BOX = str(EXAMPLES / "evolved-box-pushing.json")
COEVOLVED = str(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json")
TINY = ["--generations", "1", "--pop", "4", "--islands", "1", "--trials", "1", "--steps", "10", "--quiet"]


def _files(tmp: Path) -> dict[str, str]:
    made = {
        "brain": PAPER_BRAIN,
        "long": "(PROG (> IR0 0." + "5" * 500 + "))",
        "huge": "(PROG (> IR0 1e400))",
        "nine": "(PROG " + " ".join(f"(> IR{i % 8} 0.{i:02d})" for i in range(9)) + ")",
        "ascii.toml": 'base = "obstacle-avoidance"\nname = "x"\n',
        "dt.toml": 'base = "obstacle-avoidance"\nname = "x"\n[evaluation]\ndt = 1e300\n',
        "nan.toml": 'base = "obstacle-avoidance"\nname = "x"\n[world.inline]\narena = [nan, 1.0]\n',
        "start.toml": 'base = "obstacle-avoidance"\nname = "x"\n[world.inline]\narena = [1.0, 1.0]\n'
                      '[world.inline.start]\nregion = [5.0, 5.0, 6.0, 6.0]\n',
        "crowded.toml": 'base = "obstacle-avoidance"\nname = "x"\n[world.inline]\narena = [1.0, 1.0]\n'
                        '[[world.inline.obstacles]]\nshape = "circle"\ncenter = [0.5, 0.5]\nradius = 5.0\n',
        "mars.toml": 'base = "obstacle-avoidance"\nname = "x"\n[world]\ntest = "mars"\n',
        "nobase.toml": 'base = "nope"\nname = "x"\n',
    }
    out = {}
    for name, text in made.items():
        (tmp / name).write_text(text)
        out[name.replace(".toml", "_toml")] = str(tmp / name)
    (tmp / "binary.toml").write_bytes(b"\xff\xfe")
    out["binary_toml"] = str(tmp / "binary.toml")
    ind = json.loads(Path(BOX).read_text())
    (tmp / "bigfit.json").write_text(json.dumps(ind).replace('"fitness": ', '"fitness": 1' + "0" * 400 + ", \"x\": "))
    out["bigfit"] = str(tmp / "bigfit.json")
    (tmp / "table.json").write_text(json.dumps({**ind, "motor_table": [[5, 5]] * 8}))
    out["table"] = str(tmp / "table.json")
    (tmp / "notask.json").write_text(json.dumps({**ind, "task": "nope"}))
    out["notask"] = str(tmp / "notask.json")
    out["dir"] = str(tmp)
    out["run"] = str(tmp / "run")
    return out


CASES = [
    (["parse", "{long}"], "at most 40"),
    (["parse", "{huge}"], "out of range"),
    (["check", "{bigfit}"], "401 digits"),
    (["check", "{table}"], "motor_table[0].left"),
    (["sim", "{nine}", "--task", "obstacle-avoidance", "--trials", "1", "--steps", "5"], "9 outputs (512 commands)"),
    (["eval", "{brain}", "--normalized=-0.1,0,0,0,0,0,0,0"], "not a number in [0, 1]"),
    (["eval", "{brain}", "--raw", "1_0,0,0,0,0,0,0,0"], "'1_0' is not an integer"),
    (["export", "{brain}", "--format", "blif", "-o", "{dir}"], "is a folder, not a file"),
    (["export", "{brain}", "--format", "blif", "-o", ""], "the output file name is empty"),
    (["export", "{brain}", "--format", "blif", "-o", "/dev/null"], "is a character device, not a regular file"),
    (["export", "{brain}", "--format", "blif", "-o", "{brain}/x.blif"], "is not a folder"),
    (["show", "{brain}", "-o", "/proc/x.svg"], "/proc/x.svg: cannot write here"),
    (["sim", BOX, "--plot", "{dir}/x.txt"], "must end in .png or .svg"),
    (["compile", BOX, "-t", "host", "-o", "{run}", "--sdk", "{dir}/none"], "not an existing folder"),
    (["coupling", COEVOLVED, "--sizes=-5", "--trials", "1"], "outside the buildable range"),
    (["evolve", "obstacle-avoidance", "--seed=-1", "--out", "{run}", *TINY], "argument --seed"),
    (["evolve", "{binary_toml}", "--out", "{run}", *TINY], "not a UTF-8 text file"),
    (["evolve", "{dt_toml}", "--out", "{run}", *TINY], "evaluation.dt: must be a number <= 1.0"),
    (["evolve", "{nan_toml}", "--out", "{run}", *TINY], "nan.toml: world: arena[0]: must be a number"),
    (["evolve", "{start_toml}", "--out", "{run}", *TINY], "start.region: [5.0, 5.0, 6.0, 6.0] reaches outside"),
    (["evolve", "{crowded_toml}", "--out", "{run}", *TINY], "crowded.toml: world: start: found no free start pose"),
    (["evolve", "{mars_toml}", "--out", "{run}", *TINY], "mars.toml: test world: unknown world 'mars'"),
    (["experiment", "{nan_toml}", "--runs", "1", "--out", "{run}", *TINY], "arena[0]"),
    (["run", "{nan_toml}", "--out", "{run}", "--generations", "1"], "arena[0]"),
    (["sim", BOX, "--trials", "1", "--steps", "5", "--body", "{binary_toml}"], "--body: "),
    (["sim", BOX, "--trials", "1", "--steps", "5", "--body", "{dir}"], "cannot read"),
    (["compile", BOX, "-t", "host", "-o", "{run}", "--motor-table", "{binary_toml}"], "not UTF-8 text"),
    # an empty value is an error, not the option's default
    (["check", ""], "file: the file name is empty"),
    (["sim", BOX, "--task", "", "--trials", "1"], "argument --task: is empty"),
    (["sim", BOX, "--body", "", "--trials", "1"], "argument --body: is empty"),
    (["transfer", BOX, "--task", ""], "argument --task: is empty"),
    (["verify", BOX, "--task", ""], "argument --task: is empty"),
    (["compile", BOX, "-t", "host", "-o", "{run}", "--motor-table", ""], "argument --motor-table: is empty"),
    (["compile", BOX, "-t", "nxt", "-o", "{run}", "--sdk", "", "--check"], "argument --sdk: '' is not an existing"),
    (["build-check", "{brain}", "--ldraw", ""], "argument --ldraw: is empty"),
    (["build-sheet", COEVOLVED, "--kit", "nxt", "-o", "{run}", "--task", ""], "argument --task: is empty"),
    (["evolve", "obstacle-avoidance", "--config", "", "--out", "{run}", *TINY], "argument --config: is empty"),
    (["bench", ""], "argument name: is empty"),
    (["check", "/dev/zero"], "/dev/zero: is a device, not a file"),
    # an unknown task names where it was named
    (["sim", "{notask}", "--trials", "1"], "notask.json: task: unknown task 'nope'"),
    (["sim", BOX, "--trials", "1", "--task", "nope"], "--task: unknown task 'nope'"),
    (["evolve", "{nobase_toml}", "--out", "{run}", *TINY], "nobase.toml: base: unknown task 'nope'"),
    (["run", "obstacle-avoidance", "--out", "{run}", "--resume", "--generations", "1"], "no run to resume"),
]


@pytest.mark.parametrize("argv,expected", CASES, ids=[" ".join(a[:2]) + f" #{i}" for i, (a, _) in enumerate(CASES)])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, argv, expected):
    files = _files(tmp_path)
    argv = [a.format(**files) for a in argv]
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("circuitc: error: "), err
    assert expected in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no run folder, no partial file


def test_check_summarises_a_tree_of_very_many_outputs(tmp_path, capsys):
    tree = tmp_path / "wide.txt"
    tree.write_text("(PROG " + "(> IR0 0.5) " * 14300 + ")")  # 2**14300 has more digits than int() prints
    assert main(["check", str(tree)]) == 0
    assert "  outputs      14300 (motor table of 2**14300 commands)" in capsys.readouterr().out.splitlines()


def test_deep_trees_print_as_json(tmp_path, capsys):
    tree = tmp_path / "deep.txt"
    tree.write_text("(PROG " + "(NOT " * 990 + "(> IR0 0.5)" + ")" * 990 + ")")
    assert main(["parse", "--json", str(tree)]) == 0
    out = capsys.readouterr().out.strip()
    assert out.count('{"op": "NOT", "children": [') == 990
    assert out.startswith('{"op": "PROG", "children": [') and out.endswith("]}" * 992)


def test_a_json_file_that_is_no_object_is_not_read_as_a_tree(tmp_path, capsys):
    from circuitc.cli.main import main

    for text, kind in (("[1, 2, 3]", "an array"), ("null", "null")):
        path = tmp_path / "robot.json"
        path.write_text(text)
        assert main(["check", str(path)]) == 2
        err = capsys.readouterr().err
        assert err == f"circuitc: error: {path}: an individual must be a JSON object, got {kind}\n"


@pytest.mark.parametrize("args, redirect, status, said", [
    ("check TREE", ">&-", 2, "circuitc: error: standard output: cannot write: it is closed"),
    ("export TREE --format svg -o -", ">&-", 2, "circuitc: error: standard output: cannot write: it is closed"),
    ("export TREE --format blif -o OUT", ">&-", 0, ""),  # prints nothing: a closed stdout is no matter
    ("parse -", "<&-", 2, "circuitc: error: <stdin>: standard input is closed; give a file instead of -"),
])
def test_a_closed_standard_stream_is_one_line(tmp_path, args, redirect, status, said):
    import os
    import shlex
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[2]
    tree = tmp_path / "t.txt"
    tree.write_text("(PROG (> IR0 0.5))")
    command = args.replace("TREE", shlex.quote(str(tree))).replace("OUT", shlex.quote(str(tmp_path / "x.blif")))
    line = f"{shlex.quote(sys.executable)} -m circuitc {command} {redirect}"
    res = subprocess.run(["sh", "-c", line], cwd=root, capture_output=True, text=True, timeout=120,
                         env={**os.environ, "PYTHONPATH": str(root)})
    assert res.returncode == status and res.stderr == (said + "\n" if said else ""), res.stderr
    if status == 0:
        assert ".model circuit" in (tmp_path / "x.blif").read_text()


def test_a_value_that_looks_like_an_option_says_how_to_give_it(tmp_path, capsys):
    tree = tmp_path / "t.txt"
    tree.write_text("(PROG (> IR0 0.5))")
    assert main(["eval", "--raw", "-1,0,0,0,0,0,0,0", str(tree)]) == 2
    assert capsys.readouterr().err == ("circuitc: error: eval: argument --raw: expected one argument; if its value "
                                       "starts with '-', write it --raw=VALUE\n")
