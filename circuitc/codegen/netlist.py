"""From the logic compiler's netlist to the code generator's IR.

``compile`` emits firmware from the simplified shared-gate netlist of :mod:`circuitc.logic`
(``compile_tree(tree) -> CompiledCircuit``), never from the tree directly. This module is the
one adapter between the two: it lists the netlist's gates in topological order as a
:class:`~circuitc.codegen.ir.CircuitIR`.
"""

from __future__ import annotations

from dataclasses import dataclass

from circuitc.codegen.ir import CircuitIR, IRGate
from circuitc.logic import compile_tree
from circuitc.logic.compile import CompiledCircuit
from circuitc.tree.interpret import SensorLayout
from circuitc.tree.printer import to_text


@dataclass(frozen=True)
class CompiledForFirmware:
    """The IR to emit plus what the logic compiler reported about the circuit."""

    ir: CircuitIR
    compiled: CompiledCircuit
    layout: SensorLayout


def compile_for_firmware(tree, *, layout=None, simplify: bool = True, compiled=None) -> CompiledForFirmware:
    """Compile *tree* with the logic compiler and return the IR of its netlist.

    *compiled*, a :class:`~circuitc.logic.compile.CompiledCircuit` of *tree* made earlier, is
    used as it is instead of compiling again (*layout* and *simplify* are then its own).
    """
    if compiled is None:
        compiled = compile_tree(tree, layout=layout, simplify=simplify)
    return CompiledForFirmware(ir_from_netlist(compiled.netlist, source=to_text(tree)), compiled, compiled.layout)


def ir_from_netlist(net, source: str = "") -> CircuitIR:
    """Return the IR of a :class:`circuitc.logic.netlist.Netlist`.

    Walks ``net.topological()`` (every gate after its fanins, delay gates first as state
    sources) and maps each gate one to one: ``const`` -> CONST, ``cmp`` -> GT (``raw[col] > T``)
    or GT2 (``raw[col] > raw[col2]``), ``delay`` -> STATE of its slot, ``and``/``or``/``not``
    -> AND/OR/NOT. Outputs and next-state drivers are carried over; the sensor names are the
    netlist layout's.
    """
    index: dict[int, int] = {}
    gates: list[IRGate] = []
    for g in net.topological():
        if g.kind == "const":
            gate = IRGate.const(bool(g.value))
        elif g.kind == "cmp":
            gate = IRGate.gt2(g.col, g.col2) if g.col2 is not None else IRGate.gt(g.col, g.threshold)
        elif g.kind == "delay":
            gate = IRGate.state(g.slot)
        elif g.kind in ("and", "or", "not"):
            args = tuple(index[f] for f in g.fanins)
            gate = {"and": IRGate.and_, "or": IRGate.or_}[g.kind](*args) if g.kind != "not" else IRGate.not_(args[0])
        else:
            raise ValueError(f"netlist gate {g.id}: unknown kind {g.kind!r}")
        index[g.id] = len(gates)
        gates.append(gate)
    next_state = []
    for slot, driver in enumerate(net.next_state()):
        if driver not in index:
            raise ValueError(f"netlist state bit {slot} has no driver")
        next_state.append(index[driver])
    outputs = tuple(index[o] for o in net.outputs)
    return CircuitIR(tuple(net.layout.names), tuple(gates), outputs, tuple(next_state), source).validate()
