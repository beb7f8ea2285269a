"""``circuitc parse``, ``circuitc eval`` and ``circuitc check``: reading and running trees."""

from __future__ import annotations

import json
import re
import sys
from fractions import Fraction
from typing import Any

from circuitc.body import BodyPlan
from circuitc.cli.inputs import load_controller
from circuitc.errors import CircuitcError
from circuitc.tree.interpret import evaluate, sensor_layout
from circuitc.tree.printer import to_json_text, to_pretty, to_text


def register(subparsers) -> None:
    """Add the ``parse``, ``eval`` and ``check`` commands to *subparsers*."""
    p = subparsers.add_parser("parse", help="print a tree in canonical form (or its AST as JSON)",
                              description="Parse a tree or an individual file and print the tree in canonical form.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("--json", action="store_true", help="print the AST as JSON")
    p.add_argument("--pretty", action="store_true", help="indent the tree over several lines")
    p.set_defaults(func=run_parse)

    p = subparsers.add_parser("eval", help="evaluate a tree on sensor readings",
                              description="Evaluate a tree on one or more sensor vectors (repeat --raw for a "
                                          "sequence; delay state carries from one to the next).")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("--raw", action="append", metavar="R0,R1,...",
                       help="raw 10-bit readings 0..1023 in input order (repeat for a sequence)")
    group.add_argument("--normalized", action="append", metavar="X0,X1,...",
                       help="normalized readings (raw/1023) in input order (repeat for a sequence)")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=run_eval)

    p = subparsers.add_parser("check", help="validate a tree or an individual and summarise it",
                              description="Validate a tree or an individual file and print its summary.")
    p.add_argument("file", help="tree file, individual .json, or - for standard input")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run_check)


def run_parse(args) -> int:
    """Print the canonical text (or JSON AST) of the tree in ``args.file``."""
    tree = load_controller(args.file).tree
    if args.json:
        print(to_json_text(tree))
    elif args.pretty:
        print(to_pretty(tree))
    else:
        print(to_text(tree))
    return 0


#: the longest normalized item read; with an exponent of at most three digits, its Fraction stays small
MAX_ITEM_CHARS = 64
_RAW_ITEM = re.compile(r"[0-9]+\Z", re.ASCII)
_NORMALIZED_ITEM = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]{1,3})?\Z", re.ASCII)


def _parse_vector(text: str, option: str, raw: bool) -> list[int] | list[Fraction]:
    """The readings of one ``--raw`` or ``--normalized`` vector: raw integers, or normalized values kept exact as
    written (``0.1`` is 1/10, as in the tree's own numbers, not the nearest binary float)."""
    values: list = []
    for i, item in enumerate(text.split(",")):
        item = item.strip()
        if raw:
            if not _RAW_ITEM.match(item):
                raise CircuitcError(option, f"item {i + 1} {item!r} is not an integer 0..1023")
            if int(item) > 1023:
                raise CircuitcError(option, f"raw reading {item} is outside 0..1023")
            values.append(int(item))
        else:
            value = Fraction(item) if _NORMALIZED_ITEM.match(item) and len(item) <= MAX_ITEM_CHARS else None
            if value is None or not 0 <= value <= 1:
                raise CircuitcError(option, f"item {i + 1} {item!r} is not a number in [0, 1]")
            values.append(value)
    return values


def run_eval(args) -> int:
    """Evaluate the tree on each given vector and print the output word and bits."""
    ctl = load_controller(args.file)
    layout = sensor_layout(ctl.tree)
    raw = args.raw is not None
    vectors = args.raw if raw else args.normalized
    option = "--raw" if raw else "--normalized"
    state = None
    steps: list[dict[str, Any]] = []
    for k, text in enumerate(vectors):
        where = f"{option} #{k + 1}" if len(vectors) > 1 else option
        values = _parse_vector(text, where, raw)
        if len(values) != len(layout):
            raise CircuitcError(where, f"expected {len(layout)} readings ({', '.join(layout.names)}), got {len(values)}")
        try:
            word, state = evaluate(ctl.tree, values, state, raw=raw, layout=layout)
        except CircuitcError as err:
            raise CircuitcError(where, err.what) from None
        bits = [(word >> i) & 1 for i in range(ctl.summary.outputs)]
        steps.append({"word": word, "bits": bits, "state": [int(b) for b in state]})
    if args.json:
        json.dump({"inputs": layout.names, "steps": steps}, sys.stdout)
        sys.stdout.write("\n")
        return 0
    for k, step in enumerate(steps):
        shown = " ".join(f"y{i}={b}" for i, b in enumerate(step["bits"]))
        prefix = f"step {k + 1}: " if len(steps) > 1 else ""
        print(f"{prefix}word {step['word']}  {shown}")
    return 0


def run_check(args) -> int:
    """Validate the file and print its summary (tree figures and, for individuals, the body)."""
    ctl = load_controller(args.file)
    info = {"source": ctl.source, "kind": "individual" if ctl.individual else "tree", **ctl.summary.as_dict()}
    if ctl.individual is not None:
        ind = ctl.individual
        info["body"] = ind.body.as_dict()
        info["task"] = ind.task
        info["fitness"] = ind.fitness
        info["seed"] = ind.seed
    else:
        info["body"] = ctl.body.as_dict() if ctl.body is not None else "evolved body (positioned sensors)"
    if args.json:
        print(json.dumps(info))
        return 0
    print(f"{ctl.source}: ok ({info['kind']})")
    commands = 2 ** info["outputs"] if info["outputs"] <= 64 else f"2**{info['outputs']}"
    print(f"  outputs      {info['outputs']} (motor table of {commands} commands)")
    print(f"  depth        {info['depth']}")
    print(f"  size         {info['size']} nodes: {info['comparators']} comparators, {info['gates']} gates, "
          f"{info['delays']} delays, {info['thresholds']} thresholds")
    print(f"  sensors      {len(info['sensors'])}: {', '.join(info['sensors']) or 'none'}")
    print(f"  sequential   {'yes' if info['sequential'] else 'no'}")
    body = info["body"]
    if isinstance(body, dict):
        plan = BodyPlan(**body)
        print(f"  body         time constant {plan.motor_time_constant:g} s, wheel base {plan.wheel_base:g} cm, "
              f"wheel radius {plan.wheel_radius:g} cm, body size {plan.body_size:g} cm")
    else:
        print(f"  body         {body}")
    if ctl.individual is not None:
        print(f"  task         {info['task'] or '-'}; fitness {info['fitness'] if info['fitness'] is not None else '-'}; "
              f"seed {info['seed'] if info['seed'] is not None else '-'}")
    return 0
