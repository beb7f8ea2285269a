"""The notation: the paper's brain round-trips, malformed input gets a located one-line error."""

from __future__ import annotations

import json
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from circuitc.errors import CircuitcError
from circuitc.tree import (
    MAX_NESTING,
    PAPER_BRAIN,
    KHEPERA_RULES,
    Compare,
    Const,
    Gate,
    Op,
    Prog,
    Sensor,
    parse,
    parse_node,
    to_json,
    to_text,
    validate,
)
from circuitc.tree.printer import to_json_text
from tests.strategies import trees


def test_paper_brain_round_trips_character_for_character():
    assert to_text(parse(PAPER_BRAIN)) == PAPER_BRAIN


def test_paper_brain_structure():
    tree = parse(PAPER_BRAIN)
    assert len(tree.outputs) == 3
    first = tree.outputs[0]
    assert isinstance(first, Compare)
    assert first.left == Sensor.at("IR", "0.97") and first.right == Sensor.at("IR", "0.52")
    assert tree.outputs[1].op is Op.OR


def test_whitespace_and_line_breaks_are_free():
    spaced = "\n\t( PROG\n  (>   IR 0.97\tIR 0.52 )  ; first output\n (NOT(> IR 0.1 0.5)))\n"
    assert to_text(parse(spaced)) == "(PROG (> IR 0.97 IR 0.52) (NOT (> IR 0.1 0.5)))"


def test_numbers_print_as_written():
    text = "(PROG (AND (> IR0 0.50) (> .5 IR1) (> IR2 1) (> IR3 2e-1) (> IR4 +0.25)))"
    assert to_text(parse(text)) == text
    tree = parse(text)
    assert tree.outputs[0].children[0].right.value == tree.outputs[0].children[1].left.value


def test_positions_are_exact_fractions_and_spelling_does_not_split_a_sensor():
    tree = parse("(PROG (> IR 0.5 IR 0.50))")
    left, right = tree.outputs[0].left, tree.outputs[0].right
    assert left.key == right.key and left.text != right.text


def test_delay_node_parses():
    tree = parse("(PROG (DELAY (> IR0 0.5)) (OR (> IR1 IR2) (DELAY (NOT (> 0.3 IR3)))))")
    assert tree.outputs[0].op is Op.DELAY


# (input, expected "line:column", fragment of the message)
MALFORMED = [
    ("(PROG (> IR0 0.5)", "1:1", "never closed"),
    ("(PROG (> IR0 0.5)))", "1:19", "unexpected ')'"),
    ("(PROG (XOR (> IR0 0.5) (> IR1 0.5)))", "1:8", "unknown operator 'XOR'"),
    ("(PROG (> (AND (> IR0 0.5) (> IR1 0.5)) 0.5))", "1:10", "operands must be sensors or numbers"),
    ("(PROG (> IR 1.5 0.5))", "1:13", "position 1.5 is outside [0, 1)"),
    ("(PROG (> IR -0.1 0.5))", "1:13", "outside [0, 1)"),
    ("", "1:1", "empty input"),
    ("   \n  ; only a comment\n", "1:1", "empty input"),
    ("(PROG (AND (> IR0 0.5)))", "1:7", "AND takes at least 2 inputs, got 1"),
    ("(PROG (NOT (> IR0 0.5) (> IR1 0.5)))", "1:7", "NOT takes exactly 1 input, got 2"),
    ("(PROG (> IR0))", "1:7", "takes 2 operands, got 1"),
    ("(PROG (> IR0 0.5 0.6))", "1:7", "takes 2 operands, got 3"),
    ("(PROG (AND 0.5 (> IR1 0.5)))", "1:12", "AND inputs must be Boolean"),
    ("(PROG IR3)", "1:7", "PROG inputs must be Boolean"),
    ("(PROG (OR (PROG (> IR0 0.5)) (> IR1 0.5)))", "1:12", "PROG may only appear at the root"),
    ("(AND (> IR0 0.5) (> IR1 0.5))", "1:1", "must start with (PROG"),
    ("(PROG (> IR0 0.5)) (PROG (> IR1 0.5))", "1:20", "after the end of the tree"),
    ("(PROG (> IR3 IR 0.5))", "1:14", "not both"),
    ("(PROG (> IR AND))", "1:13", "IR must be followed by a sensor position"),
    ("(PROG ())", "1:7", "empty parentheses"),
    ("(PROG (> IR0 0.5.3))", "1:14", "malformed number '0.5.3'"),
    ("(PROG)", "1:1", "PROG takes at least 1 output, got 0"),
    ("(PROG ((> IR0 0.5)))", "1:8", "unknown operator '('"),
    ("(PROG (> IR0 0.5)\n  (> SONAR1 0.5))", "2:6", "unknown terminal 'SONAR1'"),
    ("(PROG (> IR0 0.5) #)", "1:19", "unexpected character '#'"),
    ("(PROG (> IR0 0.5\x00))", "1:17", "unexpected character U+0000"),
    ("(PROG (> IR03 0.5))", "1:10", "leading zeros"),
    ("0.5", "1:1", "expected '(' to start"),
    ("(PROG (> IR0 0.5) AND)", "1:19", "AND must follow '('"),
    ("(prog (> IR0 0.5))", "1:2", "unknown operator 'prog'"),
]


@pytest.mark.parametrize("text,where,fragment", MALFORMED, ids=[m[2][:30] for m in MALFORMED])
def test_malformed_input_gives_located_one_line_error(text, where, fragment):
    with pytest.raises(CircuitcError) as info:
        parse(text, source="brain.txt")
    err = info.value
    assert err.where == f"brain.txt:{where}"
    assert fragment in err.what
    assert "\n" not in err.one_line()


def test_sensor_out_of_range_for_khepera_is_located():
    tree = parse("(PROG (> IR2 0.5)\n      (> IR9 0.3))", source="b.txt")
    with pytest.raises(CircuitcError) as info:
        validate(tree, KHEPERA_RULES, where="b.txt")
    assert info.value.where == "b.txt:2:10"
    assert "IR9 does not exist" in info.value.what


def test_positioned_sensor_on_khepera_is_rejected():
    tree = parse("(PROG (> IR 0.25 0.5))")
    with pytest.raises(CircuitcError, match="positioned sensor"):
        validate(tree, KHEPERA_RULES)


def test_hundred_thousand_deep_nesting_is_an_error_not_a_crash():
    text = "(PROG " + "(NOT " * 100_000 + "(> IR0 0.5)" + ")" * 100_001
    with pytest.raises(CircuitcError) as info:
        parse(text)
    assert f"nesting deeper than {MAX_NESTING}" in info.value.what
    assert info.value.where == f"1:{6 + 5 * (MAX_NESTING - 1) + 1}"


def test_unbalanced_deep_open_parentheses():
    with pytest.raises(CircuitcError):
        parse("(" * 100_000)


def test_deep_but_allowed_nesting_parses_prints_and_compares_without_recursion():
    depth = MAX_NESTING - 2
    text = "(PROG " + "(NOT " * depth + "(> IR0 0.5)" + ")" * (depth + 1)
    tree = parse(text)
    assert to_text(tree) == text
    assert tree == parse(text) and hash(tree) == hash(parse(text))
    assert validate(tree).depth == depth + 2


@settings(max_examples=100, deadline=None)
@given(trees())
def test_json_text_is_json_dumps_of_to_json(tree):
    assert to_json_text(tree) == json.dumps(to_json(tree))


def test_json_text_of_the_deepest_allowed_tree():
    depth = MAX_NESTING - 2
    tree = parse("(PROG " + "(NOT " * depth + "(> IR0 0.5)" + ")" * (depth + 1))
    text = to_json_text(tree)   # json.dumps would need twice the default recursion limit
    leaf = '{"op": ">", "children": [{"sensor": "IR", "index": 0}, {"const": "0.5"}]}'
    assert text == '{"op": "PROG", "children": [' + '{"op": "NOT", "children": [' * depth + leaf + "]}" * (depth + 1)


def test_wide_trees_parse():
    inner = " ".join(f"(> IR{i % 8} 0.{i:03d})" for i in range(5000))
    tree = parse(f"(PROG (OR {inner}))")
    assert len(tree.outputs[0].children) == 5000


@settings(max_examples=200, deadline=None)
@given(trees())
def test_print_then_parse_gives_the_same_tree(tree):
    text = to_text(tree)
    again = parse(text)
    assert again == tree
    assert to_text(again) == text


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=200))
def test_random_bytes_raise_only_the_project_error(data):
    from circuitc.tree.parser import decode_source

    try:
        parse(decode_source(data, "fuzz"), source="fuzz")
    except CircuitcError as err:
        assert err.where.startswith("fuzz")


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="()PROGANDTIRLH>0123456789. \n-", max_size=120))
def test_random_token_soup_raises_only_the_project_error(text):
    try:
        tree = parse(text)
    except CircuitcError:
        return
    assert to_text(parse(to_text(tree))) == to_text(tree)


def test_mutated_paper_brain_never_crashes():
    rng = random.Random(7)
    alphabet = "() >PROGANDORNOTIR0123456789.;\n"
    for _ in range(2000):
        chars = list(PAPER_BRAIN)
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(len(chars))
            action = rng.random()
            if action < 0.4:
                del chars[i]
            elif action < 0.8:
                chars[i] = rng.choice(alphabet)
            else:
                chars.insert(i, rng.choice(alphabet))
        try:
            parse("".join(chars))
        except CircuitcError:
            pass


def test_parse_node_accepts_subexpressions():
    node = parse_node("(AND (> IR0 0.5) (NOT (> IR1 IR2)))")
    assert isinstance(node, Gate) and node.op is Op.AND
    assert isinstance(parse_node("(> 0.3 0.2)").left, Const)
    assert isinstance(parse("(PROG (> IR0 0.5))"), Prog)


@settings(max_examples=50, deadline=None)
@given(trees(light=True))
def test_pretty_printing_parses_back_to_the_same_tree(tree):
    from circuitc.tree import to_pretty

    assert parse(to_pretty(tree, width=30)) == tree
