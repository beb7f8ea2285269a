"""C emission of the circuit core: ``circuit.h`` and ``circuit.c`` from a :class:`CircuitIR`.

The core follows the fixed contract of ``docs/c-contract.md``: C89, no ``stdint.h``, no
floating point, one ``circuit_state`` struct (a dummy member when the circuit has no state),
``circuit_init`` and ``circuit_step``. Each live gate becomes one ``unsigned char`` variable
assigned once, in the IR's topological order; comparators compare raw readings with the
IR's integer thresholds, so the C agrees with the reference on every reading. State bits are
read where their STATE gate stands and written only after every gate is computed, so a delay
always yields the previous step's value.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

from circuitc import __version__
from circuitc.codegen.ir import AND, CONST, GT, GT2, NOT, OR, RAW_MAX, STATE, CircuitIR, used_gates
from circuitc.codegen.render import render
from circuitc.errors import CircuitcError

#: ``circuit_step`` returns the word as ``unsigned``, 16 bits on the RCX's H8/300
MAX_OUTPUTS = 16


@dataclass(frozen=True)
class CoreSources:
    """The two files of the circuit core, as text."""

    header: str
    source: str

    def files(self) -> dict[str, str]:
        """Return ``{"circuit.h": ..., "circuit.c": ...}``."""
        return {"circuit.h": self.header, "circuit.c": self.source}


def _expr(ir: CircuitIR, i: int) -> tuple[str, str]:
    """Return ``(C expression, comment)`` computing gate *i*."""
    g = ir.gates[i]
    if g.op == CONST:
        return str(g.value), "constant"
    if g.op == GT:
        s = g.args[0]
        name = ir.sensors[s]
        if cast(int, g.value) < 0:
            # raw >= 0 always exceeds -1; writing the comparison would draw -Wtype-limits
            return "1", f"{name} > -1: always true"
        return f"raw[{s}] > {g.value}", f"{name} > {g.value}/{RAW_MAX}"
    if g.op == GT2:
        a, b = g.args
        if a == b:
            return "0", f"{ir.sensors[a]} > itself: always false"
        return f"raw[{a}] > raw[{b}]", f"{ir.sensors[a]} > {ir.sensors[b]}"
    if g.op == NOT:
        return f"!g{g.args[0]}", ""
    if g.op in (AND, OR):
        joiner = " & " if g.op == AND else " | "
        return joiner.join(f"g{a}" for a in g.args), ""
    if g.op == STATE:
        return f"s->d[{g.value}]", f"delay {g.value}: last step's value"
    raise ValueError(f"unknown op {g.op!r}")


def _wrap_names(names: list[str], indent: str, width: int = 96) -> list[str]:
    """Break a comma-separated list of names into lines of at most *width* characters."""
    lines, current = [], ""
    for name in names:
        piece = name if not current else f", {name}"
        if current and len(indent) + len(current) + len(piece) + 1 > width:
            lines.append(current + ",")
            current = name
        else:
            current += piece
    if current:
        lines.append(current)
    return lines


def emit_core(ir: CircuitIR, *, title: str = "") -> CoreSources:
    """Return the C89 core (``circuit.h``, ``circuit.c``) computing *ir*.

    *title* is a one-line description for the file comments (the controller's source).
    Raises :class:`CircuitcError` when the circuit has more outputs than ``unsigned`` holds on
    every target (16).
    """
    ir.validate()
    if ir.n_outputs > MAX_OUTPUTS:
        raise CircuitcError("outputs", f"the circuit has {ir.n_outputs} outputs; circuit_step returns them as an "
                                       f"unsigned word, which holds at most {MAX_OUTPUTS} bits on every target")
    live = used_gates(ir)
    statements = []
    for i in range(len(ir.gates)):
        if not live[i]:
            continue
        expr, comment = _expr(ir, i)
        statements.append({"lhs": f"g{i}", "expr": expr, "comment": comment})
    names = [f"g{i}" for i in range(len(ir.gates)) if live[i]]
    outputs = [{"bit": k, "gate": f"g{o}"} for k, o in enumerate(ir.outputs)]
    updates = [{"bit": b, "gate": f"g{s}"} for b, s in enumerate(ir.next_state)]
    read = set(ir.sensors_read)
    sensors = [{"index": i, "name": name, "read": i in read} for i, name in enumerate(ir.sensors)]
    context = dict(
        version=__version__,
        title=title or ir.source,
        n_sensors=ir.n_sensors,
        n_outputs=ir.n_outputs,
        n_state=ir.n_state,
        sensors=sensors,
        n_read=len(read),
        decl_lines=_wrap_names(names, "    unsigned char "),
        statements=statements,
        outputs=outputs,
        updates=updates,
        uses_raw=bool(read),
        uses_state=ir.n_state > 0,
        raw_len="CIRCUIT_NUM_SENSORS" if ir.n_sensors > 0 else "1",
    )
    return CoreSources(render("c/circuit.h.j2", **context), render("c/circuit.c.j2", **context))
