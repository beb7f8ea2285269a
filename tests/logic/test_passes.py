"""Every pass on its own: the AIG checked, the netlist built from it validated, and the result
equal to the tree on every reading (the passes are exact on the theory's care set)."""

import pytest
from hypothesis import given, settings

from circuitc.logic.atoms import lower
from circuitc.logic.corpus import evolved_like
from circuitc.logic.netlist import Netlist
from circuitc.logic.passes import (CareSets, Options, PassLog, absorb_implied, compose, cut_points, dc_resynthesis,
                                   multi_output_flat, optimize, partition, resynthesize, share_ands, theory_of)
from tests.logic.helpers import assert_agrees
from tests.strategies import trees


def run_passes(tree):
    """Yield (name, aig) after each pass, starting from the lowered tree."""
    aig, _, _ = lower(tree)
    theory = theory_of(aig)
    yield "lower", aig
    start = aig.cleanup()
    yield "cleanup", start
    opts = Options()
    cares = CareSets(theory, opts)
    yield "dc_resynthesis", dc_resynthesis(start, theory, opts, cares=cares)
    small = Options(flat_bdd=8)   # force cut points even on small trees
    cuts = cut_points(start, small.flat_bdd, small.bdd_nodes)
    if cuts:
        parts = partition(start, cuts)
        yield "partition", parts
        yield "compose", compose(parts, len(start.outputs), start)
    yield "resynthesize by parts", resynthesize(start, theory, small, PassLog(), CareSets(theory, small))
    flat = multi_output_flat(start, theory, opts, cares)
    if flat is not None:
        yield "multi_output_flat", flat
    yield "share_ands", share_ands(start)
    yield "absorb_implied", absorb_implied(start, theory)
    yield "optimize", optimize(aig)


def check_tree(tree):
    _, n_out, _ = lower(tree)
    layout = Netlist.from_tree(tree).layout
    for name, aig in run_passes(tree):
        aig.check()
        if name == "partition":
            continue   # cut inputs are not circuit inputs; compose is checked instead
        net = Netlist.from_aig(aig, layout, n_out).validate()
        assert net.metrics()["aig_ands"] <= aig.num_ands(), name
        assert_agrees(tree, net)


@settings(max_examples=40)
@given(trees(max_leaves=14))
def test_each_pass_on_hypothesis_trees(tree):
    check_tree(tree)


@pytest.mark.parametrize("seed", range(4))
def test_each_pass_on_evolved_like_trees(seed):
    check_tree(evolved_like(seed, 9 + seed, 10 + 8 * seed, delays=0.1))


def test_absorb_implied_keeps_the_strongest_threshold_per_sensor():
    from circuitc.tree.parser import parse

    terms = " ".join(f"(> IR{k % 4} 0.{10 + k:02d})" for k in range(40))
    tree = parse(f"(PROG (AND {terms} (> IR5 IR6) (> IR5 0.5)) (OR (> IR0 0.2) (> IR0 0.7) (> 0.3 IR1) (> 0.8 IR1)))")
    aig, _, _ = lower(tree)
    theory = theory_of(aig)
    out = absorb_implied(share_ands(aig.cleanup()), theory)
    # AND: one threshold per sensor IR0..IR3 plus the two IR5 atoms; OR: IR0 > 0.2, 0.8 > IR1
    assert out.num_ands() == 5 + 1
    check_tree(tree)


def test_absorb_implied_finds_contradictions():
    from circuitc.tree.parser import parse

    tree = parse("(PROG (AND (> IR0 0.6) (> 0.4 IR0) (> IR1 0.5)) (> IR2 0.5))")
    aig, _, _ = lower(tree)
    out = absorb_implied(aig.cleanup(), theory_of(aig))
    assert out.outputs[0] == 0 and out.num_ands() == 0
    check_tree(tree)
