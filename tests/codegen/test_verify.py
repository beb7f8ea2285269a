"""``circuitc verify``: tree, netlist and host C in the same simulated trials."""

from __future__ import annotations

import json

import numpy as np

from circuitc.cli.main import main
from circuitc.codegen import verify as verify_mod
from circuitc.codegen.ir import CircuitIR

KHEPERA_TREE = "(PROG (OR (> IR2 0.3) (DELAY (> IR3 IR0))) (AND (NOT (> 0.6 IR5)) (DELAY (DELAY (> IR1 0.05)))))"


def test_verify_khepera_tree_is_identical(host_cc, tmp_path, capsys):
    src = tmp_path / "k.txt"
    src.write_text(KHEPERA_TREE)
    assert main(["verify", str(src), "--trials", "3", "--seed", "4", "--steps", "120", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["identical"] and report["task"] == "obstacle-avoidance" and report["steps"] == 120
    assert [c["controller"] for c in report["controllers"]] == ["tree (interpreter)", "netlist", "host C"]
    assert len({c["mean_penalty"] for c in report["controllers"]}) == 1


def test_verify_paper_robot_table(host_cc, capsys):
    assert main(["verify", "examples/paper-robot.json", "--trials", "2", "--steps", "100"]) == 0
    out = capsys.readouterr().out
    assert "coevolve-obstacle-avoidance" in out and "identical: yes" in out and "host C" in out


def test_verify_reports_a_broken_build_and_exits_1(host_cc, tmp_path, capsys, monkeypatch):
    """A C core that differs from the netlist (output 0 inverted) is caught: exit 1, NO, first step."""
    real = verify_mod.emit_core

    def broken(ir, **kw):
        from circuitc.codegen.ir import IRGate

        gates = list(ir.gates) + [IRGate.not_(ir.outputs[0])]
        outputs = (len(gates) - 1,) + tuple(ir.outputs[1:])
        return real(CircuitIR(ir.sensors, tuple(gates), outputs, ir.next_state, ir.source), **kw)

    monkeypatch.setattr(verify_mod, "emit_core", broken)
    src = tmp_path / "k.txt"
    src.write_text(KHEPERA_TREE)
    assert main(["verify", str(src), "--trials", "2", "--steps", "50"]) == 1
    out = capsys.readouterr().out
    assert "identical: NO" in out and "trial 0 step 0" in out


def test_verify_errors_are_one_line(capsys):
    assert main(["verify", "examples/paper-brain.txt"]) == 2
    assert "needs its body" in capsys.readouterr().err
    assert main(["verify", "examples/paper-robot.json", "--trials", "0"]) == 2


def test_netlist_controller_matches_interpreter():
    from circuitc.logic import compile_tree
    from circuitc.tree import BatchInterpreter, parse

    tree = parse(KHEPERA_TREE)
    compiled = compile_tree(tree)
    ctrl = verify_mod.NetlistController(compiled.netlist, compiled.layout)
    ref = BatchInterpreter(tree)
    rng = np.random.default_rng(0)
    s1 = s2 = None
    for _ in range(10):
        raw = rng.integers(0, 1024, (32, 8))
        w1, s1 = ctrl.step(raw, s1)
        w2, s2 = ref.step(raw, s2, raw=True)
        np.testing.assert_array_equal(w1, w2)


def test_a_compiler_that_fails_is_one_line_naming_it(tmp_path, capsys, monkeypatch):
    """CC set to a program that fails (here one that prints an error and exits 1): exit 2, one
    line naming the compiler and its error, no traceback."""
    cc = tmp_path / "badcc"
    cc.write_text("#!/bin/sh\necho 'note: first' >&2\necho 'badcc: error: cannot compile today' >&2\nexit 1\n")
    cc.chmod(0o755)
    monkeypatch.setenv("CC", str(cc))
    src = tmp_path / "k.txt"
    src.write_text(KHEPERA_TREE)
    assert main(["verify", str(src), "--trials", "1", "--steps", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert f"host compiler {cc}: could not build the host test library: badcc: error: cannot compile today" in err
