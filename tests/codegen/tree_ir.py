"""Test helper: the code generator's IR built straight from a tree's structure.

This is NOT a compiler (no simplification, no sharing): each node occurrence becomes one gate,
in the reference interpreter's own order, so the emitted C can be checked against the
interpreter end to end independently of ``circuitc.logic``. The shipped ``compile`` command
emits from the logic netlist (``circuitc.codegen.netlist``).
"""

from __future__ import annotations

from circuitc.codegen.ir import CircuitIR, IRGate
from circuitc.tree.ast import Compare, Const, Op, Prog, Sensor
from circuitc.tree.interpret import flatten, raw_threshold_above, raw_threshold_below, sensor_layout
from circuitc.tree.printer import to_text


def ir_from_tree(tree, layout=None) -> CircuitIR:
    """Return the gate-per-node IR of *tree* (DELAY occurrences numbered as the interpreter does)."""
    layout = layout or sensor_layout(tree)
    order, children = flatten(tree)
    gates: list[IRGate] = []
    gate_of = [-1] * len(order)
    n_delays = sum(slot is not None for _, slot in order)
    next_state = [-1] * n_delays

    def add(g: IRGate) -> int:
        gates.append(g)
        return len(gates) - 1

    for i in range(len(order) - 1, -1, -1):
        node, slot = order[i]
        if isinstance(node, (Sensor, Const, Prog)):
            continue
        kids = [gate_of[j] for j in children[i]]
        if isinstance(node, Compare):
            a, b = node.left, node.right
            if isinstance(a, Const) and isinstance(b, Const):
                gate_of[i] = add(IRGate.const(a.value > b.value))
            elif isinstance(a, Sensor) and isinstance(b, Sensor):
                gate_of[i] = add(IRGate.gt2(layout.index(a), layout.index(b)))
            elif isinstance(a, Sensor):
                gate_of[i] = add(IRGate.gt(layout.index(a), raw_threshold_above(b.value)))
            else:  # t > raw  <=>  raw < C  <=>  not (raw > C - 1)
                c = raw_threshold_below(a.value)
                gate_of[i] = add(IRGate.not_(add(IRGate.gt(layout.index(b), c - 1))))
        elif node.op is Op.DELAY:
            gate_of[i] = add(IRGate.state(slot))
            next_state[slot] = kids[0]
        elif node.op is Op.NOT:
            gate_of[i] = add(IRGate.not_(kids[0]))
        elif node.op is Op.AND:
            gate_of[i] = add(IRGate.and_(*kids))
        else:
            gate_of[i] = add(IRGate.or_(*kids))
    outputs = [gate_of[j] for j in children[0]] if isinstance(tree, Prog) else [gate_of[0]]
    return CircuitIR(tuple(layout.names), tuple(gates), tuple(outputs), tuple(next_state), to_text(tree)).validate()
