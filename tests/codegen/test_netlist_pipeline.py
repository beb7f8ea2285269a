"""The shipped pipeline end to end: tree -> logic netlist (simplified) -> IR -> C -> host build.

Same differential checks as ``test_host_diff`` (random readings, every threshold's T-1/T/T+1,
input sequences for trees with delays), but through ``circuitc.logic.compile_tree`` and the
netlist adapter, the path ``circuitc compile`` takes.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from circuitc.codegen.cemit import emit_core
from circuitc.codegen.host import HostCircuit
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.logic import compile_tree
from circuitc.tree import PAPER_BRAIN, BatchInterpreter, parse
from tests.codegen.test_host_diff import boundary_vectors
from tests.strategies import trees


def pipeline(tree_list):
    compiled = [compile_for_firmware(t) for t in tree_list]
    hosts = HostCircuit.build_many([emit_core(c.ir) for c in compiled], layouts=[c.layout for c in compiled])
    return [(c, h, BatchInterpreter(t, c.layout)) for t, c, h in zip(tree_list, compiled, hosts)]


@settings(max_examples=8)
@given(tree_list=st.lists(trees(sequential=True), min_size=6, max_size=6), seed=st.integers(0, 2**32 - 1))
def test_netlist_c_matches_interpreter(host_cc, tree_list, seed):
    rng = np.random.default_rng(seed)
    for tree, (compiled, host, ref) in zip(tree_list, pipeline(tree_list)):
        m = len(ref.layout)
        edges = boundary_vectors(tree, ref.layout, rng)
        raw = np.concatenate([rng.integers(0, 1024, (48, m)), edges])
        np.testing.assert_array_equal(host.step(raw)[0], ref.step(raw, raw=True)[0])
        steps, n = 10, 12
        seq = rng.integers(0, 1024, (steps, n, m))
        pick = rng.random((steps, n)) < 0.5
        seq[pick] = edges[rng.integers(0, len(edges), (steps, n))][pick]
        np.testing.assert_array_equal(host.run(seq), ref.run(seq, raw=True))
        # the IR's own evaluation and the netlist's agree with the C too
        w_ir, _ = compiled.ir.evaluate_batch(raw)
        w_net, _ = compiled.compiled.netlist.evaluate_batch(raw)
        np.testing.assert_array_equal(w_ir, host.step(raw)[0])
        np.testing.assert_array_equal(np.asarray(w_net), w_ir)


def test_paper_brain_through_the_netlist(host_cc):
    tree = parse(PAPER_BRAIN)
    [(compiled, host, ref)] = pipeline([tree])
    assert compiled.ir.n_outputs == 3 and compiled.ir.n_state == 0
    rng = np.random.default_rng(11)
    raw = np.concatenate([rng.integers(0, 1024, (4000, 8)), boundary_vectors(tree, ref.layout, rng)])
    np.testing.assert_array_equal(host.step(raw)[0], ref.step(raw, raw=True)[0])


@settings(max_examples=20, deadline=None)
@given(tree=trees(sequential=True))
def test_firmware_from_a_circuit_compiled_earlier_is_the_same_ir(tree):
    # circuitc run compiles once (the tree's own layout, simplified) and hands that circuit on
    earlier = compile_tree(tree)
    given_circuit = compile_for_firmware(tree, compiled=earlier)
    assert given_circuit.compiled is earlier
    assert given_circuit.ir == compile_for_firmware(tree).ir
    assert given_circuit.layout == earlier.layout
