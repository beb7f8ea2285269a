"""Canonical comparator atoms, and lowering a tree to Boolean functions over them.

Every comparator of a tree reads 10-bit raw sensor values (integers 0..1023 standing for
raw/1023), so each is equivalent to one of two canonical atoms over the input columns of the
tree's :class:`~circuitc.tree.interpret.SensorLayout`:

* :class:`SensorAbove` ``(col, T)``: ``raw[col] > T`` with T an integer 0..1022. A tree's
  ``(> s t)`` becomes ``raw > floor(1023 t)``, so ``IR2 > 0.52`` and ``IR2 > 0.5199`` are the same
  atom ``IR2 > 531``; ``(> t s)`` becomes ``NOT (raw > ceil(1023 t) - 1)``. Thresholds that fall
  off the ends (T = -1: always true; T >= 1023: never) fold to constants.
* :class:`SensorAboveSensor` ``(col, col2)``: ``raw[col] > raw[col2]``, col != col2. ``(> s s)`` is
  false, and a comparison of two numbers folds to a constant.

:func:`lower` turns a tree into an :class:`~circuitc.logic.aig.Aig` whose inputs are the atoms
(sorted) followed by one state input per DELAY occurrence (pre-order, as in the interpreter),
and whose outputs are the PROG outputs followed by the next-state value of every delay. The
delays are thereby cut: their outputs are state inputs, their inputs state outputs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable, Union

from circuitc.logic.aig import Aig
from circuitc.tree.ast import Compare, Const, Gate, Node, Op, Prog, Sensor, walk
from circuitc.tree.interpret import RAW_MAX, SensorLayout, flatten, raw_threshold_above, raw_threshold_below, sensor_layout


@dataclass(frozen=True)
class SensorAbove:
    """The atom ``raw[col] > threshold`` (threshold an integer 0..1022)."""

    col: int
    threshold: int

    @property
    def sort_key(self) -> tuple:
        """Atoms sort by sensor column, then thresholds ascending, then sensor comparisons."""
        return (self.col, 0, self.threshold)

    @property
    def cols(self) -> tuple[int, ...]:
        """The input columns the atom reads."""
        return (self.col,)

    def holds(self, raw) -> bool:
        """Return the atom's value on one raw vector (indexable by column)."""
        return int(raw[self.col]) > self.threshold

    def label(self, layout: SensorLayout) -> str:
        """Readable form, ``IR2 > 531`` (raw scale)."""
        return f"{layout.sensors[self.col].name} > {self.threshold}"

    def ident(self, layout: SensorLayout) -> str:
        """Identifier-safe name for BLIF/AIGER/Verilog, ``IR2_gt_531``."""
        return f"{_ident(layout.sensors[self.col].name)}_gt_{self.threshold}"


@dataclass(frozen=True)
class SensorAboveSensor:
    """The atom ``raw[col] > raw[col2]`` (two different columns)."""

    col: int
    col2: int

    @property
    def sort_key(self) -> tuple:
        """See :attr:`SensorAbove.sort_key`."""
        return (self.col, 1, self.col2)

    @property
    def cols(self) -> tuple[int, ...]:
        """The input columns the atom reads."""
        return (self.col, self.col2)

    def holds(self, raw) -> bool:
        """Return the atom's value on one raw vector (indexable by column)."""
        return int(raw[self.col]) > int(raw[self.col2])

    def label(self, layout: SensorLayout) -> str:
        """Readable form, ``IR2 > IR5``."""
        return f"{layout.sensors[self.col].name} > {layout.sensors[self.col2].name}"

    def ident(self, layout: SensorLayout) -> str:
        """Identifier-safe name, ``IR2_gt_IR5``."""
        return f"{_ident(layout.sensors[self.col].name)}_gt_{_ident(layout.sensors[self.col2].name)}"


Atom = Union[SensorAbove, SensorAboveSensor]


def _ident(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.]", "_", name.replace(" ", "_"))


def atom_of_compare(node: Compare, layout: SensorLayout) -> tuple[Atom | bool, bool]:
    """Return ``(atom, negated)`` for a comparator, or ``(constant, False)`` when it folds.

    Takes a ``(> a b)`` node and the layout giving sensor columns. The comparator's value is
    ``atom XOR negated``; a constant result is a Python bool in place of the atom.
    """
    a, b = node.left, node.right
    if isinstance(a, Const) and isinstance(b, Const):
        return bool(a.value > b.value), False
    if isinstance(a, Sensor) and isinstance(b, Sensor):
        ca, cb = layout.index(a), layout.index(b)
        if ca == cb:
            return False, False
        return SensorAboveSensor(ca, cb), False
    if isinstance(a, Sensor) and isinstance(b, Const):
        return _above(layout.index(a), raw_threshold_above(b.value)), False
    assert isinstance(a, Const) and isinstance(b, Sensor)
    # t > raw  <=>  raw < C  <=>  NOT (raw > C - 1)
    atom = _above(layout.index(b), raw_threshold_below(a.value) - 1)
    if isinstance(atom, bool):
        return (not atom), False
    return atom, True


def _above(col: int, threshold: int) -> Atom | bool:
    if threshold < 0:
        return True
    if threshold >= RAW_MAX:
        return False
    return SensorAbove(col, threshold)


def tree_atoms(tree: Node, layout: SensorLayout | None = None) -> list[Atom]:
    """Return the distinct atoms of *tree*'s comparators, sorted (constants left out)."""
    layout = layout or sensor_layout(tree)
    found = set()
    for node in walk(tree):
        if isinstance(node, Compare):
            atom, _ = atom_of_compare(node, layout)
            if not isinstance(atom, bool):
                found.add(atom)
    return sorted(found, key=lambda a: a.sort_key)


@dataclass(frozen=True)
class StateInput:
    """The present value of delay (state bit) ``slot``, a free Boolean input of the core."""

    slot: int


#: the tree's combinational gates as AIG literals: (aig, the children's literals) -> literal
_AIG_GATE: dict[Op, Callable[[Aig, list[int]], int]] = {
    Op.AND: lambda aig, kids: aig.and_many(kids),
    Op.OR: lambda aig, kids: aig.or_many(kids),
    Op.NOT: lambda aig, kids: kids[0] ^ 1,
}


def lower(tree: Node, layout: SensorLayout | None = None):
    """Lower *tree* to an AIG over its atoms; return ``(aig, n_outputs, n_state)``.

    The AIG's inputs are the tree's atoms (sorted by :attr:`SensorAbove.sort_key`) then one
    :class:`StateInput` per DELAY occurrence; its outputs are the PROG outputs then the
    next-state value of each delay. Only structural hashing and constant folding are applied.
    """
    layout = layout or sensor_layout(tree)
    order, children = flatten(tree)
    n_state = sum(slot is not None for _, slot in order)
    aig = Aig()
    atom_lit = {atom: aig.add_input(atom) for atom in tree_atoms(tree, layout)}
    state_lit = [aig.add_input(StateInput(k)) for k in range(n_state)]
    next_state: list[int] = [0] * n_state
    value: list[int] = [0] * len(order)
    for i in range(len(order) - 1, -1, -1):
        node, slot = order[i]
        kids = [value[j] for j in children[i]]
        if isinstance(node, Compare):
            atom, neg = atom_of_compare(node, layout)
            if isinstance(atom, bool):
                value[i] = int(atom)
            else:
                value[i] = atom_lit[atom] ^ int(neg)
        elif isinstance(node, Gate):
            if slot is None:
                value[i] = _AIG_GATE[node.op](aig, kids)
            else:  # a DELAY (flatten numbers every DELAY): the state input, its input stored
                value[i] = state_lit[slot]
                next_state[slot] = kids[0]
        elif isinstance(node, Prog):
            value[i] = 0
    outs = [value[j] for j in children[0]] if isinstance(tree, Prog) else [value[0]]
    aig.outputs = outs + next_state
    return aig, len(outs), n_state
