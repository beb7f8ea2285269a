"""The simplify, export and show commands."""

import json
import os
import re
import subprocess
import sys

import pytest

from circuitc.cli.main import main
from circuitc.tree import PAPER_BRAIN
from tests.toolchain import require_tool

REDUNDANT = "(PROG (AND (> IR2 0.9) (> IR2 0.5)) (OR (> IR5 0.2) (AND (> IR5 0.1) (> IR7 0.3))) (> IR3 IR3))"


@pytest.fixture
def tree_file(tmp_path):
    path = tmp_path / "brain.txt"
    path.write_text(REDUNDANT + "\n")
    return path


def test_simplify_text(tree_file, capsys):
    assert main(["simplify", str(tree_file)]) == 0
    out = capsys.readouterr().out
    assert "y0 = IR2 > 920" in out and "y2 = 0" in out
    assert "sensors dropped: IR3" in out and "proof: equivalent" in out
    assert "before:" in out and "after:" in out


def test_simplify_json(tree_file, capsys):
    assert main(["simplify", str(tree_file), "--json", "--latex"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["outputs"][0] == "IR2 > 920" and data["equivalent"] is True
    for key in ("before", "after"):
        assert set(data[key]) == {"gates", "aig_ands", "depth", "atoms", "sensors"}
    assert data["sensors_dropped"] == ["IR3"] and len(data["latex"]) == 3
    assert data["after"]["aig_ands"] < data["before"]["aig_ands"]


def test_simplify_individual(capsys, tmp_path):
    path = tmp_path / "ind.json"
    body = {"motor_time_constant": 0.68, "wheel_base": 10.53, "wheel_radius": 1.56, "body_size": 10.53}
    path.write_text(json.dumps({"format": "circuitc.individual/1", "brain": PAPER_BRAIN, "body": body}))
    assert main(["simplify", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["after"]["aig_ands"] == 3


@pytest.mark.parametrize("fmt, marker", [
    ("blif", ".model circuit"), ("aiger", "aag "), ("verilog", "module circuit(input clk, input rst"),
    ("dot", "digraph circuit"), ("json", '"format": "circuitc.netlist/1"'),
])
def test_export_formats(tree_file, tmp_path, fmt, marker):
    out = tmp_path / f"out.{fmt}"
    assert main(["export", str(tree_file), "--format", fmt, "-o", str(out)]) == 0
    assert marker in out.read_text()


def test_export_no_simplify_and_tree_graph(tree_file, tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["export", str(tree_file), "--format", "json", "-o", str(a)]) == 0
    assert main(["export", str(tree_file), "--format", "json", "-o", str(b), "--no-simplify"]) == 0
    assert json.loads(a.read_text())["metrics"]["aig_ands"] < json.loads(b.read_text())["metrics"]["aig_ands"]
    g = tmp_path / "t.dot"
    assert main(["export", str(tree_file), "--format", "dot", "--graph", "tree", "-o", str(g)]) == 0
    assert "PROG" in g.read_text()


def test_export_pictures_and_show(tree_file, tmp_path):
    require_tool("dot")
    svg, png, show = tmp_path / "n.svg", tmp_path / "n.png", tmp_path / "show.svg"
    assert main(["export", str(tree_file), "--format", "svg", "-o", str(svg)]) == 0
    assert main(["export", str(tree_file), "--format", "png", "-o", str(png)]) == 0
    assert main(["show", str(tree_file), "-o", str(show)]) == 0
    assert svg.read_text().lstrip().startswith("<?xml") and png.read_bytes()[:4] == b"\x89PNG"
    text = show.read_text()
    assert "cluster_tree" in text and "cluster_netlist" in text


def run_cli(*args, env=None):
    env = dict(os.environ if env is None else env, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run([sys.executable, "-m", "circuitc", *map(str, args)], capture_output=True, text=True,
                          env=env, timeout=120)


def test_bad_input_is_one_line_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("(PROG (AND (> IR2 0.5))")
    out = tmp_path / "x.v"
    r = run_cli("export", bad, "--format", "verilog", "-o", out)
    assert r.returncode == 2 and r.stderr.startswith("circuitc: error: ") and r.stderr.count("\n") == 1
    assert "Traceback" not in r.stderr and not out.exists()
    r = run_cli("simplify", tmp_path / "missing.txt")
    assert r.returncode == 2 and r.stderr.count("\n") == 1


def test_show_needs_a_picture_extension(tree_file, tmp_path):
    r = run_cli("show", tree_file, "-o", tmp_path / "x.txt")
    assert r.returncode == 2 and "use .svg or .png" in r.stderr


def test_missing_dot_is_a_clear_error(tree_file, tmp_path):
    env = dict(os.environ, PATH=str(tmp_path))   # no graphviz on this PATH
    out = tmp_path / "x.svg"
    r = run_cli("export", tree_file, "--format", "svg", "-o", out, env=env)
    assert r.returncode == 2 and "Graphviz 'dot' is not installed" in r.stderr and r.stderr.count("\n") == 1
    assert not out.exists()


def test_a_failed_proof_is_reported_not_exported(tree_file, tmp_path, capsys, monkeypatch):
    """If a proof ever failed, simplify shows the counterexample and exits 1; export refuses."""
    import circuitc.logic.compile as compile_module
    from circuitc.logic.prove import _prove_bits
    from circuitc.logic.netlist import Netlist
    from circuitc.tree import parse

    wrong = Netlist.from_tree(parse("(PROG (> IR2 0.8) (> IR5 0.2) (> IR3 IR3))"))
    monkeypatch.setattr(compile_module, "prove_equivalent", lambda a, b: _prove_bits(a, wrong, 0.0))
    assert main(["simplify", str(tree_file)]) == 1
    out = capsys.readouterr().out
    assert "NOT EQUIVALENT; counterexample raw IR0=" in out
    target = tmp_path / "x.v"
    assert main(["export", str(tree_file), "--format", "verilog", "-o", str(target)]) == 2
    assert "could not be proven" in capsys.readouterr().err and not target.exists()


def test_export_verilog_comparator_forms(tree_file, tmp_path):
    bits, ops = tmp_path / "bits.v", tmp_path / "ops.v"
    assert main(["export", str(tree_file), "--format", "verilog", "-o", str(bits)]) == 0
    assert main(["export", str(tree_file), "--format", "verilog", "--comparators", "operators", "-o", str(ops)]) == 0
    code = lambda p: [line.split("//")[0] for line in p.read_text().splitlines() if "wire" in line]  # noqa: E731
    assert not any(">" in line for line in code(bits))           # comparators as gates on the bits
    assert any(re.search(r"s\d+ > (10'd\d+|s\d+)", line) for line in code(ops))
