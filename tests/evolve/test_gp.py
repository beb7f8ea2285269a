"""GP operators keep trees valid, typed and within the depth limits."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from circuitc.evolve import gp
from circuitc.tree.rules import Terminals, TreeRules
from circuitc.tree.ast import Compare, Const, Gate, Prog, Sensor, SensorKind, walk
from circuitc.tree.parser import parse
from circuitc.tree.printer import to_text
from circuitc.tree.validate import EVOLVED_BODY_RULES, KHEPERA_RULES, depth, validate

FIXED = TreeRules()
POSITIONED = TreeRules(terminals=Terminals(positioned=True))
LIGHT = TreeRules(terminals=Terminals(kinds=(SensorKind.IR, SensorKind.LIGHT)))


def _population(rules: TreeRules, n: int, seed: int) -> list[Prog]:
    return gp.ramped_half_and_half([np.random.default_rng([seed, i]) for i in range(n)], rules)


def _check(tree: Prog, rules: TreeRules, max_depth: int) -> None:
    body_rules = EVOLVED_BODY_RULES if rules.terminals.positioned else KHEPERA_RULES
    validate(tree, body_rules, max_depth=max_depth)
    assert isinstance(tree, Prog) and len(tree.outputs) == rules.outputs
    # the printed text parses back to the same tree (positions and thresholds exact)
    assert parse(to_text(tree)) == tree
    for node in walk(tree):
        if isinstance(node, Const):
            assert rules.terminals.threshold_range[0] <= node.value <= rules.terminals.threshold_range[1]
            assert (node.value * 10 ** rules.terminals.threshold_digits).denominator == 1
        if isinstance(node, Sensor):
            assert node.positioned == rules.terminals.positioned
            if node.positioned:
                assert 0 <= node.position < 1
                assert (node.position * 10 ** rules.terminals.position_digits).denominator == 1


@pytest.mark.parametrize("rules", [FIXED, POSITIONED, LIGHT], ids=["khepera", "positioned", "light"])
def test_ramped_half_and_half_depths(rules):
    trees = _population(rules, 100, 1)
    depths = [depth(t) for t in trees]
    assert min(depths) == 2 and max(depths) == 6
    # the full method reaches the planned depth exactly
    for i, t in enumerate(trees):
        planned = 2 + (i // 2) % 5
        assert depth(t) <= planned
        if i % 2 == 0:
            assert depth(t) == planned
        _check(t, rules, 6)


def test_initial_comparators_read_a_sensor():
    for t in _population(FIXED, 60, 2):
        for node in walk(t):
            if isinstance(node, Compare):
                assert isinstance(node.left, Sensor) or isinstance(node.right, Sensor)


@settings(max_examples=40)
@given(st.integers(0, 2**32 - 1), st.sampled_from([FIXED, POSITIONED, LIGHT]))
def test_operators_keep_trees_valid_and_within_depth(seed, rules):
    rng = np.random.default_rng(seed)
    pop = _population(rules, 20, seed % 1000)
    for _ in range(150):
        a = pop[int(rng.integers(len(pop)))]
        b = pop[int(rng.integers(len(pop)))]
        op = rng.integers(3)
        if op == 0:
            child = gp.crossover(rng, a, b, rules.max_depth)
        elif op == 1:
            child = gp.averaging(rng, a, b, rules.terminals)
        else:
            child = gp.mutate(rng, a, rules)
        _check(child, rules, 13)
        pop[int(rng.integers(len(pop)))] = child


def test_crossover_respects_a_tight_depth_limit():
    rng = np.random.default_rng(5)
    pop = _population(FIXED, 30, 5)
    for _ in range(300):
        a, b = pop[int(rng.integers(30))], pop[int(rng.integers(30))]
        limit = max(depth(a), 3)
        assert depth(gp.crossover(rng, a, b, limit)) <= limit


def test_crossover_swaps_like_for_like():
    a = parse("(PROG (AND (> IR0 0.5) (> IR1 IR2)))")
    b = parse("(PROG (OR (> IR3 0.25) (NOT (> 0.75 IR4))))")
    rng = np.random.default_rng(0)
    seen_bool = seen_operand = False
    for _ in range(200):
        child = gp.crossover(rng, a, b)
        # the child is a's shape with one like-for-like replacement: still valid everywhere
        validate(child, KHEPERA_RULES)
        gate = child.outputs[0]
        if isinstance(gate, Gate) and gate.op.value == "AND" and to_text(child) != to_text(a):
            texts = [to_text(c) for c in gate.children]
            if any(t in ("(OR (> IR3 0.25) (NOT (> 0.75 IR4)))", "(> IR3 0.25)", "(NOT (> 0.75 IR4))", "(> 0.75 IR4)")
                   for t in texts):
                seen_bool = True
            else:
                seen_operand = True
    assert seen_bool and seen_operand


def test_averaging_thresholds_and_positions():
    rng = np.random.default_rng(3)
    a = parse("(PROG (> IR 0.95 0.20))")
    b = parse("(PROG (> IR 0.05 0.60))")
    terms = Terminals(positioned=True)
    results = {to_text(gp.averaging(rng, a, b, terms)) for _ in range(100)}
    # the threshold averages to 0.4; the positions 0.95 and 0.05 meet at 0 on the circle
    assert results == {"(PROG (> IR 0.95 0.4))", "(PROG (> IR 0 0.20))"}


def test_average_positions_on_the_circle():
    f = Fraction
    assert gp.average_positions(f("0.1"), f("0.3"), 2) == f("0.2")
    assert gp.average_positions(f("0.9"), f("0.2"), 2) == f("0.05")
    assert gp.average_positions(f("0.99"), f("0.97"), 2) == f("0.98")
    # 0.745 is rounded half to even
    assert gp.average_positions(f("0.97"), f("0.52"), 2) == f("0.74")


def test_mutation_changes_one_point():
    rng = np.random.default_rng(11)
    tree = _population(FIXED, 10, 11)[9]
    changed = sum(gp.mutate(rng, tree, FIXED) != tree for _ in range(50))
    assert changed > 40


def test_operators_never_change_their_parents():
    rng = np.random.default_rng(2)
    pop = _population(POSITIONED, 10, 2)
    texts = [to_text(t) for t in pop]
    for _ in range(50):
        gp.crossover(rng, pop[0], pop[1])
        gp.averaging(rng, pop[2], pop[3], POSITIONED.terminals)
        gp.mutate(rng, pop[4], POSITIONED)
    assert [to_text(t) for t in pop] == texts


# --------------------------------------------------------------------- sensor budget

from hypothesis import given, settings  # noqa: E402

from circuitc.evolve.gp import limit_sensors, replace_sensor  # noqa: E402
from circuitc.tree import distinct_sensors  # noqa: E402
from tests.strategies import trees  # noqa: E402


def test_limit_sensors_merges_the_closest_pair_into_the_more_used_one():
    tree = parse("(PROG (> IR 0.10 IR 0.5) (> IR 0.12 0.3) (AND (> IR 0.10 0.2) (> IR 0.9 IR 0.5)))")
    limited = limit_sensors(tree, 3)
    assert [s.name for s in distinct_sensors(limited)] == ["IR 0.10", "IR 0.5", "IR 0.9"]
    assert limit_sensors(tree, 4) is tree and limit_sensors(tree, None) is tree
    # across 0: 0.95 and 0.02 are closer than anything else
    wrap = parse("(PROG (> IR 0.95 IR 0.5) (> IR 0.02 IR 0.30) (> IR 0.95 0.1))")
    # then 0.30 and 0.5 (used once each: the later, 0.5, goes)
    assert [s.name for s in distinct_sensors(limit_sensors(wrap, 2))] == ["IR 0.30", "IR 0.95"]


def test_replace_sensor_keeps_untouched_subtrees_shared():
    tree = parse("(PROG (> IR 0.1 0.5) (> IR 0.2 0.5))")
    out = replace_sensor(tree, tree.outputs[1].left.key, tree.outputs[0].left)
    assert out.outputs[0] is tree.outputs[0] and out.outputs[1].left.key == tree.outputs[0].left.key


@settings(max_examples=100, deadline=None)
@given(trees(positioned=True, light=True, max_leaves=16))
def test_limited_trees_are_valid_and_within_budget(tree):
    from circuitc.tree import EVOLVED_BODY_RULES

    for budget in (2, 3, 4):
        out = limit_sensors(tree, budget)
        assert len(distinct_sensors(out)) <= budget
        validate(out, EVOLVED_BODY_RULES)
        assert len(out.outputs) == len(tree.outputs)


@settings(max_examples=60, deadline=None)
@given(trees())
def test_cached_sizes_depths_and_point_heights_match_a_walk(tree):
    from circuitc.tree.validate import size

    assert gp.size_and_depth(tree) == (size(tree), depth(tree))
    for p in gp.points(tree):
        assert p.height == depth(p.node)
        node = tree
        for k in p.path:
            node = node.children[k]
        assert node is p.node and p.depth == len(p.path)
