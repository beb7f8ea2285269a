"""Checks that need more than syntax, and the figures a tree is summarised by.

The parser already enforces arity, nesting, the position range and one sensor style per
tree. Here a tree is checked against the sensors a body offers (:class:`SensorRules`): a
Khepera has fixed sensors IR0..IR7 and LIGHT0..LIGHT7; an evolved body places its sensors
where the tree says, so it takes positioned sensors only.

Depth counts edges on the longest root-to-leaf path (a lone terminal has depth 0, the paper's
brain has depth 5); size counts every node, terminals included.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, NoReturn

from circuitc.errors import CircuitcError
from circuitc.tree.ast import Compare, Const, Gate, Node, Op, Prog, Sensor, SensorKind, children_of, walk


@dataclass(frozen=True)
class SensorRules:
    """Which sensor terminals a body offers.

    ``fixed_counts`` maps a sensor kind to how many numbered sensors of that kind the body has
    (None: the body has no numbered sensors); ``positioned`` says whether sensors may be placed
    at perimeter positions.
    """

    body_name: str
    fixed_counts: Mapping[SensorKind, int] | None
    positioned: bool


KHEPERA_RULES = SensorRules("a Khepera", {SensorKind.IR: 8, SensorKind.LIGHT: 8}, positioned=False)
EVOLVED_BODY_RULES = SensorRules("an evolved body", None, positioned=True)


@dataclass(frozen=True)
class TreeSummary:
    """Figures describing a tree: outputs, depth, size, sensors and the like."""

    outputs: int
    depth: int
    size: int
    comparators: int
    gates: int
    delays: int
    thresholds: int
    sensors: tuple[str, ...] = field(default=())

    @property
    def sequential(self) -> bool:
        """True when the tree holds at least one delay node."""
        return self.delays > 0

    def as_dict(self) -> dict:
        """Return the summary as a JSON-ready dict."""
        return {
            "outputs": self.outputs,
            "depth": self.depth,
            "size": self.size,
            "comparators": self.comparators,
            "gates": self.gates,
            "delays": self.delays,
            "thresholds": self.thresholds,
            "sensors": list(self.sensors),
            "sequential": self.sequential,
        }


def depth(node: Node) -> int:
    """Return the depth of the tree under *node* (edges on its longest path; a leaf is 0)."""
    best = 0
    stack = [(node, 0)]
    while stack:
        current, d = stack.pop()
        best = max(best, d)
        for child in children_of(current):
            stack.append((child, d + 1))
    return best


def size(node: Node) -> int:
    """Return the number of nodes under *node*, terminals included."""
    return sum(1 for _ in walk(node))


def distinct_sensors(node: Node) -> list[Sensor]:
    """Return the distinct sensors read under *node*, in input order.

    Input order is the order of :func:`circuitc.tree.interpret.sensor_layout`: numbered
    sensors by kind (IR before LIGHT) then index; positioned sensors by position, then kind.
    Two spellings of one position (``IR 0.5`` and ``IR 0.50``) are one sensor.
    """
    seen: dict[tuple, Sensor] = {}
    for current in walk(node):
        if isinstance(current, Sensor) and current.key not in seen:
            seen[current.key] = current
    return sorted(seen.values(), key=sensor_order_key)


def sensor_order_key(sensor: Sensor) -> tuple:
    """Sort key putting sensors in input order (see :func:`distinct_sensors`)."""
    kind_rank = 0 if sensor.kind is SensorKind.IR else 1
    if sensor.positioned:
        return (1, sensor.position, kind_rank)
    return (0, kind_rank, sensor.index)


def summarize(tree: Node) -> TreeSummary:
    """Return the :class:`TreeSummary` of *tree*."""
    comparators = gates = delays = thresholds = 0
    for node in walk(tree):
        if isinstance(node, Compare):
            comparators += 1
        elif isinstance(node, Gate):
            gates += 1
            delays += node.op is Op.DELAY
        elif isinstance(node, Const):
            thresholds += 1
    outputs = len(tree.outputs) if isinstance(tree, Prog) else 1
    return TreeSummary(
        outputs=outputs,
        depth=depth(tree),
        size=size(tree),
        comparators=comparators,
        gates=gates,
        delays=delays,
        thresholds=thresholds,
        sensors=tuple(s.name for s in distinct_sensors(tree)),
    )


def validate(tree: Node, rules: SensorRules | None = None, where: str = "",
             max_depth: int | None = None) -> TreeSummary:
    """Check *tree* against the sensors of a body and an optional depth limit.

    Takes the tree, the body's :class:`SensorRules` (None: no body-specific checks), a
    location prefix for errors (a file name) and a depth limit. Returns the tree's summary;
    raises :class:`CircuitcError` at the offending terminal's ``line:column`` otherwise.
    """
    prefix = f"{where}:" if where else ""

    def fail(node: Node, what: str) -> NoReturn:
        loc = f"{prefix}{node.pos}" if node.pos else (where or "tree")
        raise CircuitcError(loc, what)

    if rules is not None:
        for node in walk(tree):
            if not isinstance(node, Sensor):
                continue
            if node.positioned and not rules.positioned:
                fail(node, f"{node.name} is a positioned sensor; {rules.body_name} has fixed sensors only "
                           f"(write {node.kind.value}<k>)")
            if not node.positioned:
                counts = rules.fixed_counts
                if counts is None:
                    fail(node, f"{node.name} names a fixed sensor; {rules.body_name} takes positioned "
                               f"sensors (write {node.kind.value} <p> with p in [0, 1))")
                count = counts.get(node.kind, 0)
                if count == 0:
                    fail(node, f"{rules.body_name} has no {node.kind.value} sensors")
                if node.index is None or node.index >= count:
                    fail(node, f"{node.name} does not exist: {rules.body_name} has "
                               f"{node.kind.value}0..{node.kind.value}{count - 1}")
    summary = summarize(tree)
    if max_depth is not None and summary.depth > max_depth:
        loc = f"{prefix}{tree.pos}" if tree.pos else (where or "tree")
        raise CircuitcError(loc, f"tree depth {summary.depth} exceeds the limit of {max_depth}")
    return summary
