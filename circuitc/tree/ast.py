"""The controller AST: immutable nodes of a circuit tree.

One table says it all (every node is a frozen dataclass; ``children`` of a node are listed in
the order they print)::

    node         op      children                 prints as
    ----------   -----   ----------------------   -------------------------------
    Prog         PROG    1+ Boolean nodes         (PROG b1 ... bK)
    Gate         AND     2+ Boolean nodes         (AND b1 b2 ...)
    Gate         OR      2+ Boolean nodes         (OR b1 b2 ...)
    Gate         NOT     1 Boolean node           (NOT b)
    Gate         DELAY   1 Boolean node           (DELAY b)   one-step delay, starts at 0
    Compare      GT      2 operands               (> a b)     true when a exceeds b
    Sensor       -       leaf operand             IR3, LIGHT0 (fixed body) / IR 0.97 (positioned)
    Const        -       leaf operand             0.52 (a threshold)

Boolean nodes are ``Gate`` and ``Compare``; operands are ``Sensor`` and ``Const``. Numbers
(thresholds and sensor positions) are kept as the exact ``Fraction`` of their literal together
with the literal's text, so a tree prints back exactly as written. Source positions
(``line``, ``column``) are carried for error messages but take no part in equality.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Iterator, Union


class Op(enum.Enum):
    """Operators of the notation, valued by their spelling."""

    PROG = "PROG"
    AND = "AND"
    OR = "OR"
    NOT = "NOT"
    DELAY = "DELAY"
    GT = ">"


class SensorKind(enum.Enum):
    """Kinds of sensor a terminal can read, valued by their spelling."""

    IR = "IR"
    LIGHT = "LIGHT"


@dataclass(frozen=True)
class Pos:
    """A 1-based line and column in the source text."""

    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.line}:{self.column}"


class _Interior:
    """Equality and hashing for interior nodes that work at any depth.

    The structural hash is computed once, from the children's cached hashes, when the node is
    built; equality walks both trees with an explicit stack. Neither recurses, so a tree nested
    thousands deep can still be compared, hashed and used as a dict key.
    """

    __slots__ = ()

    # set once by _init_hash (object.__setattr__: the nodes are frozen)
    _hash: int
    _size: int
    _depth: int

    if TYPE_CHECKING:
        # what every interior node provides (a field of Gate, a class constant or property of
        # Prog and Compare)
        @property
        def op(self) -> Op: ...

        @property
        def children(self) -> tuple[Node, ...]: ...

    def _init_hash(self) -> None:
        kids = self.children
        # the op's spelling (a str, whose hash Python caches) rather than the enum member
        object.__setattr__(self, "_hash", hash((type(self).__name__, self.op._value_, tuple(map(hash, kids)))))
        # the subtree's size (every node) and depth (edges), from the children's
        size, depth = 1, 0
        for c in kids:
            if isinstance(c, _Interior):
                size += c._size
                if c._depth + 1 > depth:
                    depth = c._depth + 1
            else:
                size += 1
                if depth < 1:
                    depth = 1
        object.__setattr__(self, "_size", size)
        object.__setattr__(self, "_depth", depth)

    @property
    def size(self) -> int:
        """The number of nodes of this subtree, terminals included (worked out when built)."""
        return self._size

    @property
    def depth(self) -> int:
        """The number of edges on the longest path from this node down to a terminal."""
        return self._depth

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, _Interior):
            return NotImplemented
        stack: list[tuple[object, object]] = [(self, other)]
        pop, extend = stack.pop, stack.extend
        while stack:
            a, b = pop()
            if a is b:
                continue
            if type(a) is not type(b):
                return False
            if isinstance(a, _Interior) and isinstance(b, _Interior):
                # the cached structural hashes first: unequal trees almost always differ there
                if a._hash != b._hash or a.op is not b.op or len(a.children) != len(b.children):
                    return False
                extend(zip(a.children, b.children))
            elif a != b:
                return False
        return True

    def __repr__(self) -> str:
        # late: circuitc.tree.printer imports this module (a true cycle)
        from circuitc.tree.printer import to_text

        assert isinstance(self, (Prog, Gate, Compare))
        return f"{type(self).__name__}<{to_text(self)}>"


@dataclass(frozen=True)
class Const:
    """A numerical threshold: ``value`` is the exact Fraction of ``text``."""

    value: Fraction
    text: str
    pos: Pos | None = field(default=None, compare=False, repr=False)

    def __hash__(self) -> int:
        # equal constants have equal literals; a str hash is cached, a Fraction's is not
        return hash(self.text)

    @staticmethod
    def of(value: Fraction | int | str) -> "Const":
        """Return a Const for *value*; a Fraction or int gets a canonical decimal text."""
        if isinstance(value, str):
            return Const(Fraction(value), value)
        value = Fraction(value)
        return Const(value, format_decimal(value))


@dataclass(frozen=True)
class Sensor:
    """A sensor reading terminal.

    A fixed-body sensor has ``index`` (``IR3``) and ``position`` None; a positioned sensor has
    ``position`` in [0, 1) of a revolution counter-clockwise from the heading (``IR 0.97``),
    with ``text`` the literal of the position, and ``index`` None.
    """

    kind: SensorKind
    index: int | None = None
    position: Fraction | None = None
    text: str | None = None
    pos: Pos | None = field(default=None, compare=False, repr=False)

    def __hash__(self) -> int:
        # consistent with equality (equal sensors have equal kind, index and literal), and cheap
        return hash((self.kind._value_, self.index, self.text))

    @property
    def positioned(self) -> bool:
        """True for a sensor at a perimeter position, False for a fixed-body sensor index."""
        return self.position is not None

    @property
    def key(self) -> tuple:
        """Identity of the physical sensor, independent of how its number was written."""
        if self.positioned:
            return (self.kind.value, "p", self.position)
        return (self.kind.value, "i", self.index)

    @property
    def name(self) -> str:
        """Printed form of the terminal (``IR3`` or ``IR 0.97``)."""
        if self.positioned:
            return f"{self.kind.value} {self.text}"
        return f"{self.kind.value}{self.index}"

    @staticmethod
    def fixed(kind: SensorKind | str, index: int) -> "Sensor":
        """Return the fixed-body sensor *kind* number *index* (``Sensor.fixed("IR", 3)``)."""
        return Sensor(SensorKind(kind), index=int(index))

    @staticmethod
    def at(kind: SensorKind | str, position: Fraction | str | float) -> "Sensor":
        """Return a positioned sensor; a string position keeps its literal text."""
        if isinstance(position, str):
            return Sensor(SensorKind(kind), position=Fraction(position), text=position)
        value = Fraction(position)
        return Sensor(SensorKind(kind), position=value, text=format_decimal(value))


Operand = Union[Sensor, Const]


@dataclass(frozen=True, eq=False, repr=False)
class Compare(_Interior):
    """The comparator ``(> left right)``: true when *left* exceeds *right*."""

    left: Operand
    right: Operand
    pos: Pos | None = field(default=None, compare=False, repr=False)

    op = Op.GT

    def __post_init__(self) -> None:
        self._init_hash()

    @property
    def children(self) -> tuple[Operand, Operand]:
        """The child nodes, in print order."""
        return (self.left, self.right)


@dataclass(frozen=True, eq=False, repr=False)
class Gate(_Interior):
    """A logic gate: AND/OR (2+ children), NOT or DELAY (one child)."""

    op: Op
    children: tuple["Boolean", ...]
    pos: Pos | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self.children, tuple):
            object.__setattr__(self, "children", tuple(self.children))
        self._init_hash()


Boolean = Union[Gate, Compare]


@dataclass(frozen=True, eq=False, repr=False)
class Prog(_Interior):
    """The dummy root: its outputs, read as bits 0..K-1, index the motor-command table."""

    outputs: tuple[Boolean, ...]
    pos: Pos | None = field(default=None, compare=False, repr=False)

    op = Op.PROG

    def __post_init__(self) -> None:
        if not isinstance(self.outputs, tuple):
            object.__setattr__(self, "outputs", tuple(self.outputs))
        self._init_hash()

    @property
    def children(self) -> tuple[Boolean, ...]:
        """The child nodes, in print order."""
        return self.outputs


Node = Union[Prog, Gate, Compare, Sensor, Const]
#: the nodes with an operator and children
Interior = Union[Prog, Gate, Compare]


def children_of(node: Node) -> tuple:
    """Return the child nodes of *node* in print order (empty for a terminal)."""
    if isinstance(node, (Sensor, Const)):
        return ()
    return node.children


def is_boolean(node: Node) -> bool:
    """True when *node* yields a truth value (a gate or a comparator)."""
    return isinstance(node, (Gate, Compare))


def walk(node: Node) -> Iterator[Node]:
    """Yield every node of the tree under *node* in pre-order, with an explicit stack."""
    stack = [node]
    while stack:
        current = stack.pop()
        yield current
        stack.extend(reversed(children_of(current)))


def postorder(node: Node) -> list[Node]:
    """Return every node under *node* in post-order (children before parents), iteratively."""
    out: list[Node] = []
    stack: list[tuple[Node, bool]] = [(node, False)]
    while stack:
        current, expanded = stack.pop()
        if expanded:
            out.append(current)
            continue
        stack.append((current, True))
        for child in reversed(children_of(current)):
            stack.append((child, False))
    return out


def format_decimal(value: Fraction) -> str:
    """Return the shortest plain decimal literal (no exponent) equal to *value*.

    Takes a Fraction; raises ValueError when its denominator has prime factors other than 2
    and 5, since such a value has no finite decimal form and the notation has no fractions.
    """
    value = Fraction(value)
    sign = "-" if value < 0 else ""
    value = abs(value)
    den = value.denominator
    twos = fives = 0
    while den % 2 == 0:
        den //= 2
        twos += 1
    while den % 5 == 0:
        den //= 5
        fives += 1
    if den != 1:
        raise ValueError(f"{value} has no finite decimal form")
    digits = max(twos, fives)
    if digits == 0:
        return f"{sign}{value.numerator}"
    scaled = value * 10**digits
    text = str(scaled.numerator).rjust(digits + 1, "0")
    return f"{sign}{text[:-digits]}.{text[-digits:]}"
