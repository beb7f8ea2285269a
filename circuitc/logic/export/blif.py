"""BLIF at the Boolean level: inputs are the atoms, each gate one ``.names`` table.

:func:`netlist_blif` writes a compiled netlist: model ``circuit``, one input per comparator
atom (named after it, ``IR2_gt_531``), outputs ``y0 .. y{k-1}``, an AND or OR wider than
:data:`MAX_TABLE_INPUTS` as a tree of narrower tables, and each delay as
``.latch d_k q_k 0`` (initial value 0), so the file is sequential exactly like the tree.
With ``combinational=True`` the delays are cut instead: ``q_k`` become inputs and ``d_k``
outputs (the form equivalence checkers and the ABC comparison use).
:func:`aig_blif` writes an AIG the same way, one two-input table per AND node.
"""

from __future__ import annotations

from typing import Callable, Sequence

from circuitc.logic.netlist import GateInfo, GateKind, Netlist


def _table(out: str, ins: Sequence[str], rows: Sequence[str]) -> str:
    head = ".names " + " ".join([*ins, out])
    return "\n".join([head, *rows]) if rows else head


def aig_blif(aig, input_names: Sequence[str], output_names: Sequence[str], model: str = "circuit",
             latches: Sequence[tuple[int, int]] = ()) -> str:
    """Return BLIF text for *aig* (an :class:`~circuitc.logic.aig.Aig`).

    Takes the names of its inputs and outputs (in order) and optional latches as pairs
    ``(output position of the next state, input position of the present state)``; a latched
    input and output are then internal signals, not ports.
    """
    latch_in = {i for _, i in latches}
    latch_out = {o for o, _ in latches}
    ins = [n for i, n in enumerate(input_names) if i not in latch_in]
    outs = [n for i, n in enumerate(output_names) if i not in latch_out]
    lines = [f".model {model}", ".inputs " + " ".join(ins) if ins else ".inputs", ".outputs " + " ".join(outs)]
    for o, i in latches:
        lines.append(f".latch {output_names[o]} {input_names[i]} 0")
    name = {n: input_names[k] for k, n in enumerate(aig.inputs)}
    mark = aig.reachable()
    for n in range(1, aig.size):
        if mark[n] and aig.is_and(n):
            name[n] = f"n{n}"
            a, b = aig.f0[n], aig.f1[n]
            row = ("0" if a & 1 else "1") + ("0" if b & 1 else "1") + " 1"
            lines.append(_table(name[n], [name[a >> 1], name[b >> 1]], [row]))
    for out, lit in zip(output_names, aig.outputs):
        node = lit >> 1
        if node == 0:
            lines.append(_table(out, [], ["1"] if lit & 1 else []))
        else:
            lines.append(_table(out, [name[node]], ["0 1" if lit & 1 else "1 1"]))
    lines.append(".end")
    return "\n".join(lines) + "\n"


#: per logic gate kind, the rows of its ``.names`` table given the gate and its number of inputs
_ROWS: dict[GateKind, Callable[[GateInfo, int], list[str]]] = {
    GateKind.CONST: lambda g, n: ["1"] if g.value else [],
    GateKind.NOT: lambda g, n: ["0 1"],
    GateKind.AND: lambda g, n: ["1" * n + " 1"],
    GateKind.OR: lambda g, n: ["-" * i + "1" + "-" * (n - i - 1) + " 1" for i in range(n)],
}


#: the most inputs a ``.names`` table gets: Yosys's ``read_blif`` refuses wider input planes ("fewer than 13
#: signals"), and an OR's table grows as the square of its width
MAX_TABLE_INPUTS = 12


def _gate_tables(out: str, kind: GateKind, gate: GateInfo, ins: list[str]) -> list[str]:
    """The ``.names`` tables of one gate driving *out*: a wide AND or OR is a tree of tables of at most
    :data:`MAX_TABLE_INPUTS` inputs (its inner signals ``<out>_<k>``), as both are associative."""
    lines: list[str] = []
    level = list(ins)
    k = 0
    while len(level) > MAX_TABLE_INPUTS:
        merged = []
        for start in range(0, len(level), MAX_TABLE_INPUTS):
            part = level[start:start + MAX_TABLE_INPUTS]
            if len(part) == 1:
                merged.append(part[0])
                continue
            inner = f"{out}_{k}"
            k += 1
            lines.append(_table(inner, part, _ROWS[kind](gate, len(part))))
            merged.append(inner)
        level = merged
    lines.append(_table(out, level, _ROWS[kind](gate, len(level))))
    return lines


def netlist_blif(net: Netlist, combinational: bool = False, model: str = "circuit") -> str:
    """Return BLIF text for a :class:`~circuitc.logic.netlist.Netlist` (see the module doc).

    Inputs are the comparator atoms the netlist reads (named by their ident, in atom order);
    outputs ``y0..``; delays ``.latch d<k> q<k> 0``, or with *combinational* inputs ``q<k>``
    and outputs ``d<k>``.
    """
    name: dict[int, str] = {}
    atoms = net.comparators()
    for g in atoms:
        name[g.id] = g.cmp_atom.ident(net.layout)
    for g in net.delays():
        name[g.id] = f"q{g.slot}"
    lines = _netlist_header(net, [name[g.id] for g in atoms], combinational, model)
    for g in net.topological():
        if g.kind in (GateKind.CMP, GateKind.DELAY):
            continue
        name[g.id] = f"n{g.id}"
        lines += _gate_tables(name[g.id], g.kind, g, [name[f] for f in g.fanins])
    for i, o in enumerate(net.outputs):
        lines.append(_table(f"y{i}", [name[o]], ["1 1"]))
    for k, d in enumerate(net.next_state()):
        lines.append(_table(f"d{k}", [name[d]], ["1 1"]))
    lines.append(".end")
    return "\n".join(lines) + "\n"


def _netlist_header(net: Netlist, ins: list[str], combinational: bool, model: str) -> list[str]:
    """The comments, ports and latches of :func:`netlist_blif` (*ins*: the atoms' names)."""
    outs = [f"y{i}" for i in range(net.n_outputs)]
    if combinational:
        ins = ins + [f"q{k}" for k in range(net.n_state)]
        outs += [f"d{k}" for k in range(net.n_state)]
    labels = ", ".join(f"{name} = {g.cmp_atom.label(net.layout)}" for name, g in zip(ins, net.comparators()))
    lines = [f"# circuitc netlist; atoms: {labels or 'none'}",
             "# state bit k is q<k> (the k-th DELAY of the tree in pre-order), reset value 0",
             f".model {model}", ".inputs " + " ".join(ins) if ins else ".inputs", ".outputs " + " ".join(outs)]
    if not combinational:
        for k in range(net.n_state):
            lines.append(f".latch d{k} q{k} 0")
    return lines
