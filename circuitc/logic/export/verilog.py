"""Verilog of the compiled circuit, exactly the module signature of DESIGN.md::

    module circuit(input clk, input rst, input [9:0] s0, ..., input [9:0] s{n-1}, output [k-1:0] y);

``s<i>`` is the raw 10-bit reading of input column i of the tree's sensor layout (all columns
are ports, also those the circuit does not read); ``y[i]`` is PROG output i. ``y`` is
combinational in the present inputs and state, like the value ``circuit_step`` returns; the
state register ``q`` (bit k: the k-th DELAY of the tree in pre-order) takes the next state on
the rising edge of ``clk``, so a step is: set the inputs, read ``y``, pulse ``clk``. ``rst``
is a synchronous, active-high reset to 0 (the state a tree starts in). Without delays ``clk``
and ``rst`` are present but unused.

The netlist's gates are wires ``n<id>`` as in the netlist; the comparators inside come in two
forms (``comparators=``):

``"bits"`` (default)
    every comparator written out over the bits of its readings, the form a synthesizer is
    handed: ``raw > T`` as the chain from the least significant bit up (bit j of ``T + 1``
    set: ``x[j] & r``, clear: ``x[j] | r``; trailing zero bits cost nothing, so ``x > 511`` is
    ``x[9]`` and each comparator takes at most nine two-input gates), ``raw[a] > raw[b]`` as
    the carry chain of ``a - b`` (four gates a bit). The gates are hashed, so comparators on
    one sensor share their low stages, and ``a > b`` and ``b > a`` share their bit terms.
    Each comparator is also specialised to the readings its gate lets matter (the theory at
    the bit level): inside ``AND(x > 832, z > x)`` the comparison ``z > x`` only counts when
    ``x >= 833``, where ``x[9]`` and ``x[8]`` are 1, so the top two stages of its carry chain
    fold away; a comparator those bounds decide becomes a constant. The specialised copies
    are kept only when they leave fewer two-input gates in all (see :func:`bit_gates`).
``"operators"``
    ``s2 > 10'd531`` and ``s0 > s3`` (unsigned), the readable form; a synthesizer builds the
    comparators itself, each on its own.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Generator

from circuitc.logic.atoms import SensorAbove
from circuitc.logic.netlist import GateInfo, GateKind
from circuitc.logic.theory import reading_bounds
from circuitc.logic.trampoline import drive
from circuitc.tree.interpret import RAW_MAX

BITS = 10
ONE, ZERO = "1'b1", "1'b0"


def netlist_verilog(net, module: str = "circuit", header: str = "", comparators: str = "bits") -> str:
    """Return Verilog text for a :class:`~circuitc.logic.netlist.Netlist` (module docstring)."""
    if comparators not in ("bits", "operators"):
        raise ValueError(f"comparators must be 'bits' or 'operators', not {comparators!r}")
    n, k, d = len(net.layout), net.n_outputs, net.n_state
    ports = ["input clk", "input rst"] + [f"input [9:0] s{i}" for i in range(n)] + [f"output [{k - 1}:0] y"]
    lines = []
    if header:
        lines += [f"// {line}" for line in header.splitlines()]
    lines.append("// inputs: " + ", ".join(f"s{i} = {name}" for i, name in enumerate(net.layout.names)))
    lines.append("// rst: synchronous, active high; state bit k = k-th DELAY of the tree in pre-order")
    if comparators == "bits":
        lines.append("// comparators bit by bit (s<i>[0] the least significant bit)")
    lines.append(f"module {module}(" + ", ".join(ports) + ");")
    if d:
        lines.append(f"  reg [{d - 1}:0] q;")
    if comparators == "bits":
        gates = bit_gates(net)
        lines += gates.lines
        outs, nexts = gates.outputs, gates.next_state
    else:
        body, outs, nexts = _operator_lines(net)
        lines += body
    for i, o in enumerate(outs):
        lines.append(f"  assign y[{i}] = {o};")
    if d:
        lines.append("  always @(posedge clk) begin")
        lines.append(f"    if (rst) q <= {d}'d0;")
        lines.append("    else begin")
        for slot, drv in enumerate(nexts):
            lines.append(f"      q[{slot}] <= {drv};")
        lines.append("    end")
        lines.append("  end")
    lines.append("endmodule")
    return "\n".join(lines) + "\n"


#: per logic gate kind, its Verilog expression over the wires named so far: (gate, names) -> text
_OPERATOR_EXPR: dict[GateKind, Callable[[GateInfo, dict[int, str]], str]] = {
    GateKind.CONST: lambda g, name: ONE if g.value else ZERO,
    GateKind.NOT: lambda g, name: f"~{name[g.fanins[0]]}",
    GateKind.AND: lambda g, name: " & ".join(name[f] for f in g.fanins),
    GateKind.OR: lambda g, name: " | ".join(name[f] for f in g.fanins),
}


def _operator_lines(net) -> tuple[list[str], list[str], list[str]]:
    """Wire lines with the comparators as Verilog operators, the outputs, the next states."""
    lines: list[str] = []
    name: dict[int, str] = {}
    for g in net.topological():
        if g.kind is GateKind.DELAY:
            name[g.id] = f"q[{g.slot}]"
            continue
        w = f"n{g.id}"
        name[g.id] = w
        if g.kind is GateKind.CMP:
            a = g.cmp_atom
            rhs = f"10'd{g.threshold}" if g.threshold is not None else f"s{g.col2}"
            lines.append(f"  wire {w} = s{a.col} > {rhs};  // {a.label(net.layout)}")
        else:
            lines.append(f"  wire {w} = {_OPERATOR_EXPR[g.kind](g, name)};")
    return lines, [name[o] for o in net.outputs], [name[d] for d in net.next_state()]


# -- the bit-level form ---------------------------------------------------------------------
def _neg(lit: str) -> str:
    if lit == ONE:
        return ZERO
    if lit == ZERO:
        return ONE
    return lit[1:] if lit.startswith("~") else "~" + lit


@dataclass
class BitGates:
    """The bit-level form of a netlist: Verilog wire lines, the output and next-state
    literals, and ``ands``, the two-input gates they take (inverters free)."""

    lines: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    next_state: list[str] = field(default_factory=list)
    ands: int = 0
    specialised: bool = False


class _Writer:
    """Hashed two-input gates over literals (``s3[4]``, ``~b7``, ``n12``, constants), written
    as Verilog wires; ``a | b`` is the complement of ``~a & ~b`` and hashed as that."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.nodes: dict[tuple[str, str], str] = {}
        self.wide = 0          # two-input gates of the netlist's wide AND/OR gates beyond one
        self.count = 0

    def and2(self, a: str, b: str, name: str | None = None, comment: str = "", as_or: bool = False) -> str:
        """The literal of ``a & b``: folded, an existing gate, or a new wire (*name*, else
        ``b<k>``; *as_or*: written as ``~a | ~b``, the wire holding the complement)."""
        if ZERO in (a, b) or a == _neg(b):
            return ZERO
        if a == ONE or a == b:
            return b
        if b == ONE:
            return a
        key = (a, b) if a < b else (b, a)
        hit = self.nodes.get(key)
        if hit is not None:
            return hit
        self.count += 1
        w = name or f"b{self.count}"
        tail = f"  // {comment}" if comment else ""
        if as_or:
            self.lines.append(f"  wire {w} = {_neg(a)} | {_neg(b)};{tail}")
            self.nodes[key] = "~" + w
        else:
            self.lines.append(f"  wire {w} = {a} & {b};{tail}")
            self.nodes[key] = w
        return self.nodes[key]

    def or2(self, a: str, b: str, name: str | None = None, comment: str = "") -> str:
        return _neg(self.and2(_neg(a), _neg(b), name, comment, as_or=True))

    def wire(self, name: str, lit: str, comment: str = "") -> str:
        """Name *lit* (a gate result that folded or already existed)."""
        tail = f"  // {comment}" if comment else ""
        self.lines.append(f"  wire {name} = {lit};{tail}")
        return name

    def named(self, lit: str, name: str, comment: str) -> str:
        """*lit* under *name*: the literal itself when the last gate already took the name."""
        return lit if lit == name else self.wire(name, lit, comment)


def above_chain(w: _Writer, xb: list[str], threshold: int, name: str, comment: str) -> str:
    """``x > threshold`` over the bit literals *xb* (least significant first): ``x >= T + 1``
    from the lowest bit up."""
    c = threshold + 1
    r = ONE
    for j in range(BITS):
        last = (name, comment) if j == BITS - 1 else (None, "")
        r = (w.and2 if c >> j & 1 else w.or2)(xb[j], r, *last)
    return w.named(r, name, comment)


def greater_chain(w: _Writer, xb: list[str], yb: list[str], name: str, comment: str) -> str:
    """``x > y`` over bit literals: the carry chain ``g = x&~y | g&(x|~y)`` from bit 0 up."""
    g = ZERO
    for j in range(BITS):
        a, nb = xb[j], _neg(yb[j])
        last = (name, comment) if j == BITS - 1 else (None, "")
        if g == ZERO:     # no carry yet (the lowest bits, or bits fixed equal)
            g = w.and2(a, nb, *last)
        elif g == ONE:
            g = w.or2(a, nb, *last)
        else:
            g = w.or2(w.and2(a, nb), w.and2(g, w.or2(a, nb)), *last)
    return w.named(g, name, comment)


def fixed_bits(lo: int, hi: int) -> tuple[tuple[int, int], ...]:
    """The bits every reading in ``lo..hi`` has: the common high bits of lo and hi, as
    ``(bit, value)`` pairs."""
    out = []
    for j in range(BITS - 1, -1, -1):
        if lo >> j != hi >> j:
            break
        out.append((j, lo >> j & 1))
    return tuple(out)


class _BitBuilder:
    """One bit-level form of a netlist; *specialise*: comparators specialised to their gate."""

    def __init__(self, net, specialise: bool):
        self.net = net
        self.specialise = specialise
        self.w = _Writer()
        self.gates = {g.id: g for g in net.topological()}
        self.uses: dict[int, int] = {}
        for g in self.gates.values():
            for f in g.fanins:
                self.uses[f] = self.uses.get(f, 0) + 1
        for o in list(net.outputs) + net.next_state():
            self.uses[o] = self.uses.get(o, 0) + 2
        self.built: dict[int, str] = {}
        self.versions: dict[tuple, str] = {}     # (comparator gate, fixed bits) -> literal
        self.n_versions: dict[int, int] = {}

    # the comparator of gate *gid* and its bounds ---------------------------------------
    def _atom_literal(self, gid: int):
        """``(comparator gate, value)`` when gate *gid* is a comparator or the NOT of one."""
        g = self.gates[gid]
        if g.kind is GateKind.CMP:
            return gid, True
        if g.kind is GateKind.NOT and self.gates[g.fanins[0]].kind is GateKind.CMP:
            return g.fanins[0], False
        return None

    def _signature(self, cmp_gid: int, bounds) -> tuple:
        """What *bounds* fix for a comparator: ``("const", value)``, the fixed bits per column
        it reads, or ``()`` (nothing: the plain comparator)."""
        if not self.specialise or not bounds:
            return ()
        atom = self.gates[cmp_gid].atom
        lo, hi = bounds.get(atom.col, (0, RAW_MAX))
        if isinstance(atom, SensorAbove):
            if lo > atom.threshold or hi <= atom.threshold:
                return ("const", lo > atom.threshold)
        else:
            lo2, hi2 = bounds.get(atom.col2, (0, RAW_MAX))
            if lo > hi2 or hi <= lo2:
                return ("const", lo > hi2)
        fixed = tuple((c, fixed_bits(*bounds[c])) for c in atom.cols if c in bounds)
        return tuple((c, f) for c, f in fixed if f)

    def comparator(self, cmp_gid: int, bounds, sig: tuple | None = None) -> str:
        """The literal of comparator *cmp_gid* where only readings within *bounds* matter
        (*sig*: its :meth:`_signature` there, when the caller has it already)."""
        if sig is None:
            sig = self._signature(cmp_gid, bounds)
        hit = self.versions.get((cmp_gid, sig))
        if hit is not None:
            return hit
        atom = self.gates[cmp_gid].atom
        layout = self.net.layout
        if sig and sig[0] == "const":
            lit = ONE if sig[1] else ZERO
        else:
            if sig:
                k = self.n_versions[cmp_gid] = self.n_versions.get(cmp_gid, 0) + 1
                name = f"n{cmp_gid}_{k}"
                where = ", ".join(f"{layout.sensors[c].name} in {bounds[c][0]}..{bounds[c][1]}" for c, _ in sig)
                comment = f"{atom.label(layout)}, where {where}"
            else:
                name, comment = f"n{cmp_gid}", atom.label(layout)
            fixed = dict(sig)

            def bits(col: int) -> list[str]:
                xb = [f"s{col}[{j}]" for j in range(BITS)]
                for j, v in fixed.get(col, ()):
                    xb[j] = ONE if v else ZERO
                return xb

            if isinstance(atom, SensorAbove):
                lit = above_chain(self.w, bits(atom.col), atom.threshold, name, comment)
            else:
                lit = greater_chain(self.w, bits(atom.col), bits(atom.col2), name, comment)
        self.versions[cmp_gid, sig] = lit
        return lit

    # gates ----------------------------------------------------------------------------
    def build(self, gid: int, bounds=None) -> str:
        """The literal of gate *gid*, where only readings within *bounds* matter (None: all).

        A gate used once takes the bounds its user passes; a shared gate is built once for
        every use, so with none. The walk down the netlist runs on an explicit stack
        (:func:`~circuitc.logic.trampoline.drive`), so any depth the notation allows builds.
        """
        return drive(self._build, gid, bounds)

    def _build(self, gid: int, bounds) -> Generator[tuple, str, str]:
        """:meth:`build` as a step of :func:`drive`: yields ``(fanin, bounds)`` for each input it needs."""
        g = self.gates[gid]
        if g.kind is GateKind.CMP:
            return self.comparator(gid, bounds)
        if g.kind is GateKind.CONST:
            return ONE if g.value else ZERO
        if g.kind is GateKind.DELAY:
            return f"q[{g.slot}]"
        if gid in self.built:
            return self.built[gid]
        if self.uses.get(gid, 0) > 1:
            bounds = None
        if g.kind is GateKind.NOT:
            inner = yield (g.fanins[0], bounds)
            lit = self.w.wire(f"n{gid}", _neg(inner))
        else:
            lit = yield from self._gate(g, bounds)
        self.built[gid] = lit
        return lit

    def _gate(self, g, bounds) -> Generator[tuple, str, str]:
        """An AND or OR gate: each input built where the others let it matter.

        A comparator input held at the value that lets the others matter (true in an AND,
        false in an OR) bounds the readings for the other inputs. The inputs are taken in
        order; one already specialised bounds nothing for the later ones (its copy is only
        exact within its own bounds), so the whole stays exact (as in dc_resynthesis).
        """
        is_or = g.kind is GateKind.OR
        lits = [self._atom_literal(f) for f in g.fanins]
        holds = [None if l is None else (self.gates[l[0]].cmp_atom, l[1] ^ is_or) for l in lits]
        operands = []
        for i, f in enumerate(g.fanins):
            inner = self._input_bounds(i, holds, bounds) if self.specialise else None
            lit_i = lits[i]
            if lit_i is not None:
                cmp_gid, positive = lit_i
                sig = self._signature(cmp_gid, inner)
                if sig:
                    holds[i] = None
                lit = self.comparator(cmp_gid, inner, sig)
                operands.append(lit if positive else _neg(lit))
            else:
                operands.append((yield (f, inner)))
        return self._join(g.id, operands, is_or)

    @staticmethod
    def _input_bounds(i: int, holds: list, bounds):
        """The bounds for input *i* of a gate: those the other inputs' held comparators imply
        within *bounds* (just *bounds* when they clash: this input then never matters)."""
        others = [h for j, h in enumerate(holds) if j != i and h is not None]
        inner = reading_bounds(others, bounds) if (others or bounds) else None
        return bounds if inner is None else inner

    def _join(self, gid: int, operands: list[str], is_or: bool) -> str:
        """The wire of gate *gid* joining *operands* with ``|`` or ``&``: constants folded,
        repeats dropped, a literal beside its complement absorbing."""
        absorbing, neutral = (ONE, ZERO) if is_or else (ZERO, ONE)
        kept: list[str] = []
        for o in operands:
            if o == absorbing or _neg(o) in kept:
                return self.w.wire(f"n{gid}", absorbing)
            if o != neutral and o not in kept:
                kept.append(o)
        if not kept:
            return self.w.wire(f"n{gid}", neutral)
        self.w.wide += len(kept) - 1
        op = " | " if is_or else " & "
        return self.w.wire(f"n{gid}", op.join(kept))

    def run(self) -> BitGates:
        outs = [self.build(o) for o in self.net.outputs]
        nexts = [self.build(d) for d in self.net.next_state()]
        return BitGates(self.w.lines, outs, nexts, self.w.count + self.w.wide, self.specialise)


def bit_gates(net) -> BitGates:
    """The bit-level form of *net* (module docstring): comparators specialised to the readings
    their gates let matter when that leaves fewer two-input gates, plain otherwise."""
    plain = _BitBuilder(net, specialise=False).run()
    special = _BitBuilder(net, specialise=True).run()
    return special if special.ands <= plain.ands else plain
