"""Exports: BLIF and AIGER at the atom level, Verilog at the bit level, Graphviz drawings.

The differential check of the must-show list: tree interpreter == netlist == exported Verilog,
the Verilog simulated with Icarus Verilog on random and threshold-boundary readings (over a
sequence, so the state is exercised), and proven with ABC's cec after Yosys.
"""

import re
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings

from circuitc.errors import CircuitcError
from circuitc.logic import compile_tree
from circuitc.logic.corpus import evolved_like
from circuitc.logic.export.aiger import netlist_aiger
from circuitc.logic.export.blif import netlist_blif
from circuitc.logic.export.dot import netlist_dot, render, side_by_side, tree_dot
from circuitc.logic.export.verilog import _BitBuilder, _Writer, above_chain, bit_gates, greater_chain, netlist_verilog
from circuitc.logic.external import abc_cec, abc_stats, yosys_blif
from circuitc.logic.netlist import GateKind
from circuitc.logic.prove import boundary_readings
from circuitc.tree import PAPER_BRAIN, BatchInterpreter, parse
from tests.logic.helpers import eval_aag, eval_bit_verilog, eval_blif, parse_blif, verilog_testbench
from tests.strategies import trees
from tests.toolchain import require_tool

CASES = [
    PAPER_BRAIN,
    "(PROG (AND (> IR2 0.9) (> IR2 0.5) (DELAY (> IR3 IR1))) (OR (> 0.9 IR2) (> IR3 0.1)) "
    "(DELAY (AND (> IR1 0.1) (NOT (DELAY (> IR1 0.05))))))",
    "(PROG (OR (> IR0 IR7) (> 0.5 IR3)))",
    "(PROG (AND (> IR1 0.5) (NOT (> IR1 0.5))))",
]


def compiled_cases():
    out = [compile_tree(parse(t)) for t in CASES]
    out += [compile_tree(evolved_like(seed, 8 + seed, 6 + 3 * seed, delays=0.15)) for seed in range(4)]
    return out


@pytest.fixture(scope="module")
def compiled():
    return compiled_cases()


def atom_vectors(c, seed=0):
    """Atom values and states from raw boundary readings (feasible atom combinations)."""
    raw = boundary_readings([c.netlist, c.original], n_random=64, seed=seed)
    rng = np.random.default_rng(seed)
    state = rng.integers(0, 2, size=(len(raw), c.netlist.n_state)).astype(bool)
    return raw, state


def test_blif_matches_the_netlist(compiled):
    for c in compiled:
        for net in (c.netlist, c.original):
            text = netlist_blif(net, combinational=True)
            inputs, outputs, latches, _ = parse_blif(text)
            assert outputs[: net.n_outputs] == [f"y{i}" for i in range(net.n_outputs)] and not latches
            raw, state = atom_vectors(c)
            words, nxt = net.evaluate_batch(raw, state)
            names = {g.atom.ident(net.layout): g.atom for g in net.comparators()}
            for r, s, w, ns in zip(raw[:80], state, words, nxt):
                values = {n: a.holds(r) for n, a in names.items()}
                values.update({f"q{k}": bool(b) for k, b in enumerate(s)})
                val = eval_blif(text, values)
                assert sum(val[f"y{i}"] << i for i in range(net.n_outputs)) == w
                assert [val[f"d{k}"] for k in range(net.n_state)] == ns.tolist()
            seq = netlist_blif(net)
            assert len(parse_blif(seq)[2]) == net.n_state


def test_aiger_matches_the_netlist(compiled):
    for c in compiled:
        net = c.netlist
        text = netlist_aiger(net)
        header = text.splitlines()[0].split()
        assert header[0] == "aag" and int(header[5]) == net.metrics()["aig_ands"]
        atoms = [g.atom for g in net.comparators()]
        for k, a in enumerate(atoms):
            assert f"i{k} {a.ident(net.layout)}" in text
        raw, state = atom_vectors(c, 1)
        words, nxt = net.evaluate_batch(raw, state)
        for r, s, w, ns in zip(raw[:80], state, words, nxt):
            outs, latch = eval_aag(text, [a.holds(r) for a in atoms], list(s))
            assert sum(b << i for i, b in enumerate(outs)) == w and latch == ns.tolist()


def test_abc_reads_the_blif_with_the_same_size(compiled):
    require_tool("berkeley-abc")
    for c in compiled:
        before, _ = abc_stats(netlist_blif(c.netlist), script="strash")
        assert before.ands <= c.metrics_after["aig_ands"]
        assert before.latches == c.netlist.n_state


def test_yosys_reads_the_aiger_as_abc_reads_the_blif(compiled, tmp_path):
    require_tool("yosys")
    require_tool("berkeley-abc")
    for k, c in enumerate(compiled):
        aag = tmp_path / f"c{k}.aag"
        aag.write_text(netlist_aiger(c.netlist))
        out = tmp_path / f"c{k}.blif"
        subprocess.run(["yosys", "-q", "-p", f"read_aiger -module_name circuit {aag}; write_blif {out}"],
                       check=True, capture_output=True)
        # yosys names AIGER's inputs and outputs after the symbol table
        assert abc_cec(out.read_text(), netlist_blif(c.netlist))


def test_verilog_signature():
    c = compile_tree(parse(PAPER_BRAIN))
    sig = ("module circuit(input clk, input rst, " + ", ".join(f"input [9:0] s{i}" for i in range(8))
           + ", output [2:0] y);")
    bits, operators = netlist_verilog(c.netlist), netlist_verilog(c.netlist, comparators="operators")
    assert sig in bits and sig in operators
    assert re.search(r"s7 > s3;", operators)
    code = [line.split("//")[0] for line in bits.splitlines()]
    assert not any(">" in line for line in code if "wire" in line)   # no comparator operators
    assert re.search(r"wire n\d+ = \S+ [|&] \S+;  // IR 0.97 > IR 0.52", bits)
    with pytest.raises(ValueError):
        netlist_verilog(c.netlist, comparators="gates")


def test_bit_level_comparators_exhaustively():
    """x > T for every threshold over every reading, x > y over every pair of readings."""
    x = np.arange(1024)
    for t in range(0, 1023):
        w = _Writer()
        lit = above_chain(w, [f"s0[{j}]" for j in range(10)], t, "n0", "")
        text = "\n".join(w.lines) + f"\n  assign y[0] = {lit};\n"
        got = eval_bit_verilog(text, x[:, None])[:, 0]
        assert (got == (x > t)).all(), t
        assert w.count == 10 - ((t + 1) & -(t + 1)).bit_length()   # bits above the lowest set bit of T+1
    w = _Writer()
    fwd = greater_chain(w, [f"s0[{j}]" for j in range(10)], [f"s1[{j}]" for j in range(10)], "n0", "")
    back = greater_chain(w, [f"s1[{j}]" for j in range(10)], [f"s0[{j}]" for j in range(10)], "n1", "")
    assert w.count == 37 + 19        # y > x shares the bit terms of x > y above bit 0
    pairs = np.stack(np.meshgrid(x, x, indexing="ij"), -1).reshape(-1, 2)
    text = "\n".join(w.lines) + f"\n  assign y[0] = {fwd};\n  assign y[1] = {back};\n"
    got = eval_bit_verilog(text, pairs)
    assert (got[:, 0] == (pairs[:, 0] > pairs[:, 1])).all()
    assert (got[:, 1] == (pairs[:, 1] > pairs[:, 0])).all()


@pytest.mark.parametrize("text", [
    "(AND (> IR0 0.82) (> IR2 IR0))",                          # x >= 839: x[9], x[8] set
    "(OR (> IR0 0.3) (> IR0 IR1) (> IR1 0.9))",                 # x > y counts where x <= 306
    "(AND (> IR1 IR0) (> IR0 0.6) (> IR1 0.7) (NOT (> IR1 0.99)))",
    "(AND (> IR0 0.6) (OR (> IR0 0.7) (> IR1 IR0)) (NOT (> IR0 0.9)))",
])
def test_specialised_comparators_exact_over_every_reading(text):
    """Comparators specialised to the readings their gate lets matter: the bit-level form
    equals the netlist over all 1024 x 1024 readings of the two sensors, with fewer gates."""
    c = compile_tree(parse(f"(PROG {text})"), simplify=False)
    net = c.netlist
    gates = bit_gates(net)
    assert gates.specialised
    assert gates.ands < _BitBuilder(net, specialise=False).run().ands
    x = np.arange(1024)
    pairs = np.stack(np.meshgrid(x, x, indexing="ij"), -1).reshape(-1, 2)
    raw = np.zeros((len(pairs), len(net.layout)), dtype=np.int64)
    raw[:, net.sensors_read()] = pairs
    want, _ = net.evaluate_batch(raw)
    got = eval_bit_verilog(netlist_verilog(net), raw)
    assert (got[:, 0] == (want & 1).astype(bool)).all()


def test_bit_level_and_operator_verilog_proven_equal(compiled):
    require_tool("yosys")
    require_tool("berkeley-abc")
    for c in compiled:
        for net in (c.netlist, c.original):
            assert abc_cec(yosys_blif(netlist_verilog(net), keep_state=True),
                           yosys_blif(netlist_verilog(net, comparators="operators"), keep_state=True))


def test_verilog_simulates_like_the_interpreter(compiled, tmp_path):
    require_tool("iverilog")
    require_tool("vvp")
    for k, c in enumerate(compiled):
        n = len(c.layout)
        raw = boundary_readings([c.netlist], n_random=48, seed=k)
        vec = tmp_path / f"v{k}.hex"
        vec.write_text("\n".join(f"{v:03x}" for row in raw for v in row) + "\n")
        src = tmp_path / f"c{k}.v"
        src.write_text(netlist_verilog(c.netlist) + verilog_testbench(n, c.netlist.n_outputs, str(vec), len(raw)))
        exe = tmp_path / f"c{k}.vvp"
        subprocess.run(["iverilog", "-o", str(exe), str(src)], check=True, capture_output=True)
        out = subprocess.run(["vvp", "-n", str(exe)], check=True, capture_output=True, text=True).stdout
        got = [int(x) for x in out.split() if x.isdigit()]
        want = BatchInterpreter(c.tree, c.layout).run(raw[:, None, :], raw=True)[:, 0].tolist()
        assert got == want


def test_verilog_proven_with_abc_after_yosys(compiled):
    require_tool("yosys")
    require_tool("berkeley-abc")
    for c in compiled:
        simplified = yosys_blif(netlist_verilog(c.netlist), keep_state=True)
        original = yosys_blif(netlist_verilog(c.original), keep_state=True)
        assert abc_cec(simplified, original)


def test_dot_draws_shared_gates_once(tmp_path):
    c = compile_tree(parse("(PROG (AND (> IR1 0.5) (> IR2 0.5)) (OR (AND (> IR1 0.5) (> IR2 0.5)) (> IR3 0.1)) "
                           "(NOT (AND (> IR1 0.5) (> IR2 0.5))))"))
    text = netlist_dot(c.netlist)
    ands = re.findall(r"(n\d+) \[label=\"AND\"", text)
    assert len(ands) == 1
    assert len(re.findall(rf"{ands[0]} -> ", text)) >= 2
    assert "rankdir=BT" in tree_dot(c.tree)


def test_svg_and_png_render(tmp_path):
    require_tool("dot")
    c = compile_tree(parse(PAPER_BRAIN))
    svg = render(side_by_side(c.tree, c.netlist), "svg")
    assert b"<svg" in svg and b"IR 0.97 &gt; IR 0.52" in svg
    png = render(tree_dot(c.tree), "png")
    assert png.startswith(b"\x89PNG")


def simulate_verilog(c, raw, workdir) -> list[int]:
    vec = workdir / "v.hex"
    vec.write_text("\n".join(f"{v:03x}" for row in raw for v in row) + "\n")
    src = workdir / "c.v"
    src.write_text(netlist_verilog(c.netlist) + verilog_testbench(len(c.layout), c.netlist.n_outputs, str(vec), len(raw)))
    exe = workdir / "c.vvp"
    subprocess.run(["iverilog", "-o", str(exe), str(src)], check=True, capture_output=True)
    out = subprocess.run(["vvp", "-n", str(exe)], check=True, capture_output=True, text=True).stdout
    return [int(x) for x in out.split() if x.isdigit()]


@settings(max_examples=25)
@given(trees(max_leaves=10))
def test_hypothesis_trees_interpreter_netlist_verilog(tree):
    require_tool("iverilog")
    c = compile_tree(tree)
    raw = boundary_readings([c.netlist, c.original], n_random=24, seed=1)
    want = BatchInterpreter(tree, c.layout).run(raw[:, None, :], raw=True)[:, 0].tolist()
    s = np.zeros((1, c.netlist.n_state), dtype=bool)
    mine = []
    for row in raw:
        w, s = c.netlist.evaluate_batch(row[None, :], s)
        mine.append(int(w[0]))
    assert mine == want
    with tempfile.TemporaryDirectory() as tmp:
        assert simulate_verilog(c, raw, Path(tmp)) == want


@settings(max_examples=8)
@given(trees(max_leaves=8))
def test_hypothesis_trees_verilog_cec(tree):
    require_tool("yosys")
    require_tool("berkeley-abc")
    c = compile_tree(tree)
    assert abc_cec(yosys_blif(netlist_verilog(c.netlist), keep_state=True),
                   yosys_blif(netlist_verilog(c.original), keep_state=True))


CONSTANT_REGISTER = "(PROG (OR (> IR0 IR0) (> IR0 IR0) (DELAY (> IR0 IR1))) (DELAY (> IR0 IR0)))"
DEAD_REGISTER = "(PROG (> IR0 IR0) (> IR0 IR0) (AND (> IR0 IR1) (> IR1 IR0) (DELAY (> IR0 IR1))))"


def _verilog_blifs(a, b, keep_state=True):
    return yosys_blif(netlist_verilog(a), keep_state=keep_state), yosys_blif(netlist_verilog(b), keep_state=keep_state)


@pytest.mark.parametrize("text", [CONSTANT_REGISTER, DEAD_REGISTER])
def test_verilog_cec_when_yosys_would_drop_a_register_on_one_side(text):
    """A delay of a constant or of a value nothing reads: Yosys drops the register in one
    version of the circuit only, unless the state is kept; then cec pairs the latches."""
    require_tool("yosys")
    require_tool("berkeley-abc")
    c = compile_tree(parse(text))
    assert abc_cec(*_verilog_blifs(c.netlist, c.original))


def test_verilog_cec_falls_back_to_a_sequential_check_and_tells_circuits_apart():
    require_tool("yosys")
    require_tool("berkeley-abc")
    c = compile_tree(parse(CONSTANT_REGISTER))
    assert abc_cec(*_verilog_blifs(c.netlist, c.original, keep_state=False))  # latches differ: dsec
    other = compile_tree(parse("(PROG (OR (> IR1 IR0) (DELAY (> IR0 IR1))) (DELAY (> IR0 IR0)))"))
    assert not abc_cec(*_verilog_blifs(c.netlist, other.original, keep_state=False))
    assert not abc_cec(*_verilog_blifs(c.netlist, other.original))


WIDE = ("(PROG (OR " + " ".join(f"(> IR 0.{i:02d} 0.5)" for i in range(30)) + ") (AND "
        + " ".join(f"(> IR 0.{i:02d} 0.{i + 10:02d})" for i in range(14)) + "))")


def test_wide_gates_are_blif_tables_yosys_reads_and_abc_proves_equal(tmp_path, monkeypatch):
    # a 30-input OR was one table of 30 rows of 30 columns: Yosys's read_blif takes at most 12 inputs
    from circuitc.logic.export.blif import MAX_TABLE_INPUTS

    c = compile_tree(parse(WIDE))
    for net in (c.netlist, c.original):
        assert max(len(g.fanins) for g in net.topological() if g.kind in (GateKind.AND, GateKind.OR)) > 12
        text = netlist_blif(net, combinational=True)
        assert max(len(line.split()) - 2 for line in text.splitlines() if line.startswith(".names")) <= 12
        raw, state = atom_vectors(c)
        words, _ = net.evaluate_batch(raw, state)
        names = {g.atom.ident(net.layout): g.atom for g in net.comparators()}
        for r, w in zip(raw[:200], words):
            val = eval_blif(text, {n: a.holds(r) for n, a in names.items()})
            assert sum(val[f"y{i}"] << i for i in range(net.n_outputs)) == w
    assert MAX_TABLE_INPUTS == 12
    require_tool("yosys")
    path = tmp_path / "wide.blif"
    path.write_text(netlist_blif(c.netlist))
    done = subprocess.run(["yosys", "-q", "-p", f"read_blif {path}; write_blif {tmp_path / 'again.blif'}"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    require_tool("berkeley-abc")
    split = netlist_blif(c.netlist)
    monkeypatch.setattr("circuitc.logic.export.blif.MAX_TABLE_INPUTS", 1000)      # one table a gate, as before
    assert abc_cec(split, netlist_blif(c.netlist))


def _deep_chain(depth: int) -> str:
    s = "(> IR1 0.3)"
    for i in range(depth):
        s = f"({'AND' if i % 2 else 'OR'} (> IR{i % 8} 0.{(i * 37) % 1000:03d}) {s})"
    return f"(PROG {s})"


def test_a_tree_near_the_nesting_limit_exports_as_verilog_icarus_compiles(tmp_path):
    # the bit-level builder called itself once a netlist level: about 495 levels hit Python's recursion limit
    c = compile_tree(parse(_deep_chain(995)))
    text = netlist_verilog(c.netlist)
    assert "module circuit" in text
    require_tool("iverilog")
    (tmp_path / "d.v").write_text(text)
    done = subprocess.run(["iverilog", "-Wall", "-o", str(tmp_path / "d.vvp"), str(tmp_path / "d.v")],
                          capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr


def test_graphviz_taking_too_long_is_a_one_line_error(monkeypatch):
    require_tool("dot")
    monkeypatch.setattr("circuitc.logic.export.dot.DOT_TIMEOUT_S", 0.001)
    with pytest.raises(CircuitcError, match="Graphviz 'dot' took more than 0.001 s to lay out the graph"):
        render(tree_dot(parse(_deep_chain(300))), "svg", "show")
