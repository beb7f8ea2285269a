"""The shared-gate netlist: a networkx DiGraph of gates, the compiler's output.

One table says it all (``graph.nodes[id]`` holds ``kind`` and the attributes listed; an edge
``u -> v`` means gate u drives an input of gate v, its ``pin`` the input's position)::

    kind    fanins   attributes          meaning                           C (firmware)
    -----   ------   -----------------   -------------------------------   ------------------------
    const   0        value               constant 0 or 1                   0 / 1
    cmp     0        atom                raw[col] > threshold  or          raw[i] > T
                                         raw[col] > raw[col2]              raw[i] > raw[j]
    delay   1        slot                state bit ``slot``: outputs its   s->q[slot], updated at the
                                         stored value, stores its input    end of the step
    and     2+       -                   conjunction                       a && b && ...
    or      2+       -                   disjunction                       a || b || ...
    not     1        -                   negation                          !a

Gates are structurally hashed: a gate of a given kind over given fanins exists once (fanins of
AND/OR are a set), so outputs share gates. The graph is acyclic except through delay gates.
``outputs[i]`` is the gate driving PROG output i (bit i of the output word). There is one delay
gate per DELAY occurrence of the tree, slot k being the k-th DELAY in pre-order (the state
layout of :class:`~circuitc.tree.interpret.BatchInterpreter`); its fanin drives the next state.

Walking for code generation: :meth:`Netlist.topological` lists every gate with its fanins before
it (delay gates first, as sources: they read the state); :meth:`Netlist.next_state` gives the
gate whose value becomes state bit k; :class:`GateInfo` carries the comparator's column and
integer threshold.
"""

from __future__ import annotations

import enum
import functools
import operator
from dataclasses import dataclass
from typing import Callable, Iterable

import networkx as nx
import numpy as np

from circuitc.logic.aig import Aig
from circuitc.logic.atoms import Atom, SensorAbove, SensorAboveSensor, StateInput, atom_of_compare
from circuitc.tree.ast import Compare, Gate, Node, Op, Prog
from circuitc.tree.interpret import RAW_MAX, SensorLayout, check_raw, flatten, sensor_layout
from circuitc.errors import CircuitcError



class GateKind(enum.StrEnum):
    """The kinds of gate (the module table), valued by their spelling in files and JSON."""

    CONST = "const"
    CMP = "cmp"
    DELAY = "delay"
    AND = "and"
    OR = "or"
    NOT = "not"


KINDS = tuple(GateKind)
LOGIC = (GateKind.AND, GateKind.OR, GateKind.NOT)
#: per gate kind, whether a number of fanins is right for it
_ARITY_OK: dict[GateKind, Callable[[int], bool]] = {
    GateKind.CONST: lambda k: k == 0, GateKind.CMP: lambda k: k == 0, GateKind.DELAY: lambda k: k == 1,
    GateKind.NOT: lambda k: k == 1, GateKind.AND: lambda k: k >= 2, GateKind.OR: lambda k: k >= 2,
}


class NetlistInvalid(Exception):
    """:meth:`Netlist.validate` found a broken invariant (an internal bug, never a user error)."""


@dataclass(frozen=True)
class GateInfo:
    """One gate as code generators see it (see the module table)."""

    id: int
    kind: GateKind
    fanins: tuple[int, ...]
    atom: Atom | None = None
    slot: int | None = None
    value: bool | None = None

    @property
    def cmp_atom(self) -> Atom:
        """Comparator: its atom (:class:`NetlistInvalid` for any other gate)."""
        if self.atom is None:
            raise NetlistInvalid(f"gate {self.id} ({self.kind}) has no atom")
        return self.atom

    @property
    def state_slot(self) -> int:
        """Delay: its state slot (:class:`NetlistInvalid` for any other gate)."""
        if self.slot is None:
            raise NetlistInvalid(f"gate {self.id} ({self.kind}) has no state slot")
        return self.slot

    @property
    def col(self) -> int | None:
        """Comparator: the raw input column on the left of ``>``."""
        return self.atom.col if self.atom is not None else None

    @property
    def threshold(self) -> int | None:
        """Comparator against a number: the integer T of ``raw[col] > T`` (0..1022)."""
        return self.atom.threshold if isinstance(self.atom, SensorAbove) else None

    @property
    def col2(self) -> int | None:
        """Comparator of two sensors: the column on the right of ``>``."""
        return self.atom.col2 if isinstance(self.atom, SensorAboveSensor) else None


class Netlist:
    """A gate netlist over a sensor layout (see the module docstring).

    Build one with the hashing constructors (:meth:`const`, :meth:`cmp`, :meth:`and_`,
    :meth:`or_`, :meth:`not_`, :meth:`delay`), or with :meth:`from_tree` / :meth:`from_aig`.
    """

    def __init__(self, layout: SensorLayout, n_state: int = 0):
        self.graph = nx.DiGraph()
        self.layout = layout
        self.outputs: list[int] = []
        self._delays: list[int] = []
        self._hash: dict[tuple, int] = {}
        self._topo: list[GateInfo] | None = None
        for slot in range(n_state):
            node = self._add(GateKind.DELAY, (), slot=slot)
            self._delays.append(node)

    # -- construction ---------------------------------------------------------------------
    def _add(self, kind: GateKind, fanins: tuple[int, ...], **attrs) -> int:
        kind = GateKind(kind)   # a kind's spelling is accepted too; the graph holds members
        self._topo = None
        node = self.graph.number_of_nodes()
        self.graph.add_node(node, kind=kind, fanins=fanins, **attrs)
        for pin, src in enumerate(fanins):
            self.graph.add_edge(src, node, pin=pin)
        return node

    def _hashed(self, key: tuple, kind: GateKind, fanins: tuple[int, ...], **attrs) -> int:
        node = self._hash.get(key)
        if node is None:
            node = self._add(kind, fanins, **attrs)
            self._hash[key] = node
        return node

    def const(self, value: bool) -> int:
        """The constant gate of *value*."""
        value = bool(value)
        return self._hashed((GateKind.CONST, value), GateKind.CONST, (), value=value)

    def cmp(self, atom: Atom) -> int:
        """The comparator gate of *atom*."""
        return self._hashed((GateKind.CMP, atom), GateKind.CMP, (), atom=atom)

    def not_(self, a: int) -> int:
        """A NOT gate of *a* (no double-negation folding: the tree's NOTs are kept)."""
        return self._hashed((GateKind.NOT, a), GateKind.NOT, (a,))

    def _nary(self, kind: GateKind, fanins: Iterable[int]) -> int:
        items = tuple(sorted(set(fanins)))
        if not items:
            return self.const(kind == GateKind.AND)
        if len(items) == 1:
            return items[0]
        return self._hashed((kind, items), kind, items)

    def and_(self, fanins: Iterable[int]) -> int:
        """An AND gate of *fanins* (a set: repeats dropped; one fanin is that gate itself)."""
        return self._nary(GateKind.AND, fanins)

    def or_(self, fanins: Iterable[int]) -> int:
        """An OR gate of *fanins* (as :meth:`and_`)."""
        return self._nary(GateKind.OR, fanins)

    def delay(self, slot: int) -> int:
        """The delay gate of state bit *slot*."""
        return self._delays[slot]

    def set_next_state(self, slot: int, driver: int) -> None:
        """Connect *driver* to the input of delay *slot*."""
        self._topo = None
        node = self._delays[slot]
        self.graph.nodes[node]["fanins"] = (driver,)
        self.graph.add_edge(driver, node, pin=0)

    @classmethod
    def from_tree(cls, tree: Node, layout: SensorLayout | None = None) -> "Netlist":
        """The unsimplified netlist of *tree*: one gate per distinct tree gate.

        Comparators become canonical atoms (a folded one a constant gate; ``(> t s)`` a NOT
        of ``s > T``), gates are hashed (equal subtrees merge, an AND/OR's repeated children
        merge). Nothing else is simplified.
        """
        layout = layout or sensor_layout(tree)
        order, children = flatten(tree)
        n_state = sum(slot is not None for _, slot in order)
        net = cls(layout, n_state)
        value = [0] * len(order)
        for i in range(len(order) - 1, -1, -1):
            node, slot = order[i]
            kids = [value[j] for j in children[i]]
            if isinstance(node, Compare):
                atom, neg = atom_of_compare(node, layout)
                if isinstance(atom, bool):
                    value[i] = net.const(atom)
                else:
                    g = net.cmp(atom)
                    value[i] = net.not_(g) if neg else g
            elif isinstance(node, Gate):
                if slot is None:
                    value[i] = _TREE_GATE[node.op](net, kids)
                else:  # a DELAY (flatten numbers every DELAY): its gate, its input the next state
                    value[i] = net.delay(slot)
                    net.set_next_state(slot, kids[0])
        net.outputs = [value[j] for j in children[0]] if isinstance(tree, Prog) else [value[0]]
        return net

    @classmethod
    def from_aig(cls, aig: Aig, layout: SensorLayout, n_outputs: int) -> "Netlist":
        """Turn an atom-level AIG (inputs: atoms then state; outputs: PROG outputs then next
        state) into AND/OR/NOT gates.

        AND chains whose inner nodes have one fanout become one n-ary gate; a supergate used
        mostly complemented becomes an OR of the complemented leaves (De Morgan), the other
        polarity, where also needed, a NOT. Converted back to an AIG it has no more AND nodes
        than *aig*.
        """
        n_state = len(aig.outputs) - n_outputs
        net = cls(layout, n_state)
        roots, leaves = aig.supergates()
        demand = {r: [0, 0] for r in roots}
        for l in aig.outputs:
            if (l >> 1) in demand:
                demand[l >> 1][l & 1] += 1
        form: dict[int, GateKind] = {}
        for r in reversed(roots):
            pos, neg = demand[r]
            if pos == 0 and neg == 0:
                continue
            form[r] = GateKind.OR if neg > pos else GateKind.AND
            flip = form[r] == GateKind.OR
            for l in leaves[r]:
                c = l >> 1
                if c in demand:
                    demand[c][(l & 1) ^ flip] += 1
        keys = {n: aig.keys[n] for n in aig.inputs}
        gate: dict[int, int] = {}

        def lit(l: int) -> int:
            c, neg = l >> 1, bool(l & 1)
            if c == 0:
                return net.const(neg)
            if c in gate:
                natural = form[c] == GateKind.OR   # the built gate is the complement of node c
                return gate[c] if neg == natural else net.not_(gate[c])
            key = keys[c]
            if isinstance(key, StateInput):
                base = net.delay(key.slot)
            else:
                assert isinstance(key, (SensorAbove, SensorAboveSensor)), f"AIG input {c}: {key!r}"
                base = net.cmp(key)
            return net.not_(base) if neg else base

        for r in roots:
            if r not in form:
                continue
            if form[r] == GateKind.AND:
                gate[r] = net.and_(lit(l) for l in leaves[r])
            else:
                gate[r] = net.or_(lit(l ^ 1) for l in leaves[r])
        outs = [lit(l) for l in aig.outputs]
        net.outputs = outs[:n_outputs]
        for slot, driver in enumerate(outs[n_outputs:]):
            net.set_next_state(slot, driver)
        return net.pruned()

    def pruned(self) -> "Netlist":
        """A copy without gates that reach no output and no delay input (ids renumbered)."""
        live = self._live()
        new = Netlist(self.layout, len(self._delays))
        remap: dict[int, int] = {d: new._delays[k] for k, d in enumerate(self._delays)}
        for g in self.topological():
            if g.id not in live or g.kind is GateKind.DELAY:
                continue
            remap[g.id] = _COPY[g.kind](new, g, remap)
        new.outputs = [remap[o] for o in self.outputs]
        for slot, d in enumerate(self.next_state()):
            new.set_next_state(slot, remap[d])
        return new

    # -- reading --------------------------------------------------------------------------
    @property
    def n_outputs(self) -> int:
        """Number of PROG outputs (bits of the output word)."""
        return len(self.outputs)

    @property
    def n_state(self) -> int:
        """Number of state bits (delay gates)."""
        return len(self._delays)

    def gate(self, node: int) -> GateInfo:
        """The :class:`GateInfo` of gate *node*."""
        a = self.graph.nodes[node]
        return GateInfo(node, a["kind"], tuple(a["fanins"]), a.get("atom"), a.get("slot"), a.get("value"))

    def delays(self) -> list[GateInfo]:
        """The delay gates, by state slot."""
        return [self.gate(d) for d in self._delays]

    def next_state(self) -> list[int]:
        """Per state slot, the gate whose value becomes that state bit after a step."""
        out = []
        for d in self._delays:
            fanins = self.graph.nodes[d]["fanins"]
            out.append(fanins[0] if fanins else -1)
        return out

    def comparators(self) -> list[GateInfo]:
        """The comparator gates, sorted by atom (column, then threshold)."""
        gs = [self.gate(n) for n, k in self.graph.nodes(data="kind") if k == GateKind.CMP]
        return sorted(gs, key=lambda g: g.cmp_atom.sort_key)

    def topological(self) -> list[GateInfo]:
        """Every gate, fanins before the gates they drive; delay gates first (state sources)."""
        if self._topo is None:
            comb = nx.DiGraph()
            comb.add_nodes_from(self.graph.nodes)
            comb.add_edges_from((u, v) for u, v in self.graph.edges if self.graph.nodes[v]["kind"] != GateKind.DELAY)
            kinds = self.graph.nodes
            order = nx.lexicographical_topological_sort(comb, key=lambda n: (kinds[n]["kind"] != GateKind.DELAY, n))
            self._topo = [self.gate(n) for n in order]
        return list(self._topo)

    def sensors_read(self) -> list[int]:
        """Input columns some comparator reads, ascending."""
        cols: set[int] = set()
        for g in self.comparators():
            cols.update(g.cmp_atom.cols)
        return sorted(cols)

    def _live(self) -> set[int]:
        """Gates in the fanin of an output or a delay input, and every delay gate."""
        seen: set[int] = set()
        stack = list(self.outputs) + [d for d in self.next_state() if d >= 0]
        while stack:
            n = stack.pop()
            if n in seen:
                continue
            seen.add(n)
            if self.graph.nodes[n]["kind"] != GateKind.DELAY:
                stack.extend(self.graph.nodes[n]["fanins"])
        return seen | set(self._delays)

    def label(self, node: int) -> str:
        """A short readable label of a gate (``IR2 > 531``, ``AND``, ``q0``)."""
        g = self.gate(node)
        if g.kind == GateKind.CMP:
            return g.cmp_atom.label(self.layout)
        if g.kind == GateKind.CONST:
            return "1" if g.value else "0"
        if g.kind == GateKind.DELAY:
            return f"DELAY q{g.slot}"
        return g.kind.upper()

    # -- checks -----------------------------------------------------------------------------
    def validate(self) -> "Netlist":
        """Check every invariant (see the module docstring); raise :class:`NetlistInvalid`.

        Returns the netlist, so a pass can be written ``validate(pass(x.validate()))``.
        """
        g = self.graph
        problems: list[str] = []
        seen_keys: dict[tuple, int] = {}
        for n, a in g.nodes(data=True):
            problems += self._gate_problems(n, a, seen_keys)
        slots = [g.nodes[d].get("slot") for d in self._delays]
        if slots != list(range(len(self._delays))):
            problems.append(f"delay slots {slots} are not 0..{len(self._delays) - 1}")
        comb = nx.DiGraph()
        comb.add_nodes_from(g.nodes)
        comb.add_edges_from((u, v) for u, v in g.edges if g.nodes[v].get("kind") != GateKind.DELAY)
        if not nx.is_directed_acyclic_graph(comb):
            problems.append("a combinational cycle (not through a delay)")
        problems += self._output_problems()
        if problems:
            raise NetlistInvalid("; ".join(problems))
        return self

    def _gate_problems(self, n: int, a: dict, seen_keys: dict[tuple, int]) -> list[str]:
        """The broken invariants of gate *n* (attributes *a*); *seen_keys* collects the
        structural keys of the gates seen so far, to find duplicates."""
        kind = a.get("kind")
        fanins = tuple(a.get("fanins", ()))
        if kind not in KINDS:
            return [f"gate {n}: unknown kind {kind!r}"]
        problems: list[str] = []
        if not _ARITY_OK[kind](len(fanins)):
            problems.append(f"gate {n} ({kind}): {len(fanins)} fanins")
        if len(set(fanins)) != len(fanins):
            problems.append(f"gate {n}: repeated fanin")
        preds = {u: self.graph.edges[u, n]["pin"] for u in self.graph.predecessors(n)}
        if set(preds) != set(fanins) or any(fanins[p] != u for u, p in preds.items() if p < len(fanins)):
            problems.append(f"gate {n}: edges do not match fanins")
        if kind == GateKind.CMP:
            problems += self._atom_problems(n, a.get("atom"))
        if kind == GateKind.CONST and not isinstance(a.get("value"), bool):
            problems.append(f"gate {n}: constant without a value")
        if kind != GateKind.DELAY:
            key = (kind, a.get("atom"), a.get("value"), tuple(sorted(fanins)) if kind in (GateKind.AND, GateKind.OR) else fanins)
            if key in seen_keys:
                problems.append(f"gates {seen_keys[key]} and {n} are the same gate")
            seen_keys[key] = n
        return problems

    def _atom_problems(self, n: int, atom: object) -> list[str]:
        """What is wrong with the atom of comparator gate *n* (nothing: an empty list)."""
        cols = len(self.layout)
        if isinstance(atom, SensorAbove):
            if not (0 <= atom.col < cols and 0 <= atom.threshold < RAW_MAX):
                return [f"gate {n}: comparator {atom} out of range"]
        elif isinstance(atom, SensorAboveSensor):
            if not (0 <= atom.col < cols and 0 <= atom.col2 < cols and atom.col != atom.col2):
                return [f"gate {n}: comparator {atom} out of range"]
        else:
            return [f"gate {n}: comparator without an atom"]
        return []

    def _output_problems(self) -> list[str]:
        """Outputs and next-state inputs driven by no gate, no outputs at all, dangling gates."""
        g = self.graph
        problems: list[str] = []
        undriven: list[int | str] = [i for i, o in enumerate(self.outputs) if o not in g]
        undriven += [f"next state {k}" for k, d in enumerate(self.next_state()) if d not in g]
        if undriven:
            problems.append(f"outputs {undriven} are driven by no gate")
        if not self.outputs:
            problems.append("no outputs")
        if not undriven:
            live = self._live()
            dangling = [n for n in g.nodes if n not in live]
            if dangling:
                problems.append(f"dangling gates {dangling[:10]}")
        return problems

    # -- meaning ----------------------------------------------------------------------------
    def evaluate_batch(self, raw: np.ndarray, state: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Evaluate one step on n raw sensor vectors; return ``(words[n] int64, next_state[n, d])``.

        Takes ``raw[n, m]`` integers 0..1023 in the layout's column order and ``state[n, d]``
        (default all 0). Agrees with ``BatchInterpreter(tree).step(raw, state, raw=True)``.
        """
        x = np.asarray(raw)
        if x.ndim != 2 or x.shape[1] != len(self.layout):
            raise CircuitcError("readings", f"expected an array of shape [n, {len(self.layout)}], got {list(x.shape)}")
        check_raw(x)
        x = x.astype(np.int64, copy=False)
        n = x.shape[0]
        old = np.zeros((n, self.n_state), dtype=bool) if state is None else np.asarray(state, dtype=bool)
        if old.shape != (n, self.n_state):
            raise CircuitcError("state", f"expected a state of shape [{n}, {self.n_state}], got {list(old.shape)}")
        val: dict[int, np.ndarray] = {}
        for g in self.topological():
            val[g.id] = _BATCH[g.kind](g, val, x, old)
        words = np.zeros(n, dtype=np.int64)
        for i, o in enumerate(self.outputs):
            words |= val[o].astype(np.int64) << i
        new = np.zeros((n, self.n_state), dtype=bool)
        for slot, d in enumerate(self.next_state()):
            new[:, slot] = val[d]
        return words, new

    def to_aig(self) -> tuple[Aig, list]:
        """The combinational core as an AIG; return ``(aig, input_keys)``.

        Inputs: every comparator atom (sorted), then one :class:`StateInput` per slot; outputs:
        the PROG outputs then the next-state drivers. AND/OR gates become balanced two-input
        trees; NOT is free.
        """
        aig = Aig()
        atoms = [g.cmp_atom for g in self.comparators()]
        lit: dict[int, int] = {}
        for a in atoms:
            lit[self._hash[(GateKind.CMP, a)]] = aig.add_input(a)
        for slot, d in enumerate(self._delays):
            lit[d] = aig.add_input(StateInput(slot))
        for g in self.topological():
            if g.id not in lit:   # the comparators and delays are the inputs, numbered above
                lit[g.id] = _AIG_LITERAL[g.kind](aig, g, lit)
        aig.outputs = [lit[o] for o in self.outputs] + [lit[d] for d in self.next_state()]
        return aig, [aig.keys[n] for n in aig.inputs]

    def metrics(self) -> dict:
        """Figures of the netlist: ``gates`` (AND/OR/NOT), ``aig_ands`` (two-input ANDs of the
        equivalent AIG, inverters free), ``depth`` (AND/OR levels on the longest path; NOT is
        free), ``atoms`` (comparators), ``sensors`` (distinct inputs read), ``delays``."""
        kinds = [k for _, k in self.graph.nodes(data="kind")]
        aig, _ = self.to_aig()
        level: dict[int, int] = {}
        for g in self.topological():
            base = max((level[f] for f in g.fanins), default=0) if g.kind in LOGIC else 0
            level[g.id] = base + (1 if g.kind in (GateKind.AND, GateKind.OR) else 0)
        ends = list(self.outputs) + self.next_state()
        return {
            "gates": sum(1 for k in kinds if k in LOGIC),
            "aig_ands": aig.num_ands(),
            "depth": max((level[e] for e in ends), default=0),
            "atoms": sum(1 for k in kinds if k == GateKind.CMP),
            "sensors": len(self.sensors_read()),
            "delays": self.n_state,
        }

    def to_json(self) -> dict:
        """A JSON-ready description: inputs, gates in topological order, outputs, next state."""
        gates = []
        for g in self.topological():
            item: dict[str, object] = {"id": g.id, "kind": g.kind, "fanins": list(g.fanins)}
            if g.kind == GateKind.CMP:
                item["col"] = g.col
                if g.threshold is not None:
                    item["threshold"] = g.threshold
                else:
                    item["col2"] = g.col2
                item["label"] = g.cmp_atom.label(self.layout)
            elif g.kind == GateKind.DELAY:
                item["slot"] = g.slot
            elif g.kind == GateKind.CONST:
                item["value"] = g.value
            gates.append(item)
        return {
            "format": "circuitc.netlist/1",
            "inputs": self.layout.names,
            "gates": gates,
            "outputs": list(self.outputs),
            "next_state": self.next_state(),
            "metrics": self.metrics(),
        }


#: the tree's combinational gates as netlist gates: (netlist, the children's gates) -> gate
_TREE_GATE: dict[Op, Callable[[Netlist, list[int]], int]] = {
    Op.AND: lambda net, kids: net.and_(kids),
    Op.OR: lambda net, kids: net.or_(kids),
    Op.NOT: lambda net, kids: net.not_(kids[0]),
}


def _all(values: Iterable[np.ndarray]) -> np.ndarray:
    return functools.reduce(operator.and_, values)


def _any(values: Iterable[np.ndarray]) -> np.ndarray:
    return functools.reduce(operator.or_, values)


def _above_batch(atom: Atom, x: np.ndarray) -> np.ndarray:
    return x[:, atom.col] > (atom.threshold if isinstance(atom, SensorAbove) else x[:, atom.col2])


#: per gate kind, its values on a batch: (gate, the values of the gates before it, the raw
#: readings [n, m], the state [n, d]) -> bool[n] (see :meth:`Netlist.evaluate_batch`)
_BATCH: dict[GateKind, Callable[[GateInfo, dict[int, np.ndarray], np.ndarray, np.ndarray], np.ndarray]] = {
    GateKind.DELAY: lambda g, val, x, old: old[:, g.state_slot],
    GateKind.CONST: lambda g, val, x, old: np.full(x.shape[0], g.value, dtype=bool),
    GateKind.CMP: lambda g, val, x, old: _above_batch(g.cmp_atom, x),
    GateKind.NOT: lambda g, val, x, old: ~val[g.fanins[0]],
    GateKind.AND: lambda g, val, x, old: _all(val[f] for f in g.fanins),
    GateKind.OR: lambda g, val, x, old: _any(val[f] for f in g.fanins),
}

#: per gate kind (but the inputs), its AIG literal: (aig, gate, the literals of the gates before
#: it) -> literal (see :meth:`Netlist.to_aig`)
_AIG_LITERAL: dict[GateKind, Callable[[Aig, GateInfo, dict[int, int]], int]] = {
    GateKind.CONST: lambda aig, g, lit: 1 if g.value else 0,
    GateKind.NOT: lambda aig, g, lit: lit[g.fanins[0]] ^ 1,
    GateKind.AND: lambda aig, g, lit: aig.and_many(lit[f] for f in g.fanins),
    GateKind.OR: lambda aig, g, lit: aig.or_many(lit[f] for f in g.fanins),
}

#: per gate kind (but delays, which a copy has from the start), the gate's copy in another
#: netlist: (new netlist, gate, old id -> new id) -> new id (see :meth:`Netlist.pruned`)
_COPY: dict[GateKind, Callable[[Netlist, GateInfo, dict[int, int]], int]] = {
    GateKind.CONST: lambda new, g, remap: new.const(bool(g.value)),
    GateKind.CMP: lambda new, g, remap: new.cmp(g.cmp_atom),
    GateKind.NOT: lambda new, g, remap: new.not_(remap[g.fanins[0]]),
    GateKind.AND: lambda new, g, remap: new.and_(remap[f] for f in g.fanins),
    GateKind.OR: lambda new, g, remap: new.or_(remap[f] for f in g.fanins),
}


#: per gate kind without fanins, its text (plain, or LaTeX when the flag is set) and precedence
#: in :func:`expression_strings`: (gate, layout, latex) -> (text, precedence)
_LEAF_TEXT: dict[GateKind, Callable[[GateInfo, SensorLayout, bool], tuple[str, float]]] = {
    GateKind.DELAY: lambda g, layout, latex: ((f"q_{{{g.slot}}}" if latex else f"q{g.slot}"), 3),
    GateKind.CONST: lambda g, layout, latex: (("1" if g.value else "0"), 3),
    GateKind.CMP: lambda g, layout, latex: (
        (_latex_atom(g.cmp_atom, layout) if latex else g.cmp_atom.label(layout)), 2.5),
}


def expression_strings(net, max_chars: int = 20000, latex: bool = False) -> list[str]:
    """Infix text of each output: ``&``, ``|``, ``~``, comparisons in parentheses.

    With *latex*, the same in LaTeX (``\\wedge``, ``\\vee``, ``\\neg``, sensor names upright).
    Walks the netlist once in topological order (no recursion, any depth); an expression
    longer than *max_chars* is cut short with `` ...``.
    """
    if latex:
        and_op, or_op, not_op = r" \wedge ", r" \vee ", r"\neg "
    else:
        and_op, or_op, not_op = " & ", " | ", "~"
    text: dict[int, str] = {}
    prec: dict[int, float] = {}   # 3 state/constant, 2.5 comparison, 2 not, 1 and, 0 or
    for g in net.topological():
        k = g.kind
        if k in _LEAF_TEXT:
            text[g.id], prec[g.id] = _LEAF_TEXT[k](g, net.layout, latex)
        elif k is GateKind.NOT:
            f = g.fanins[0]
            inner = text[f] if prec[f] >= 3 else f"({text[f]})"
            text[g.id], prec[g.id] = not_op + inner, 2
        else:
            op = and_op if k is GateKind.AND else or_op
            # leaves (comparisons in atom order, negations, state bits) first, compound terms
            # after; every child but a NOT or a state bit/constant gets parentheses
            kids = sorted(g.fanins, key=lambda f: (prec[f] < 2, _atom_order(net, f), text[f]))
            parts = [text[f] if prec[f] in (2, 3) else f"({text[f]})" for f in kids]
            text[g.id], prec[g.id] = op.join(parts), (1 if k is GateKind.AND else 0)
        if len(text[g.id]) > max_chars:
            text[g.id] = text[g.id][:max_chars] + " ..."
    return [text[o] for o in net.outputs]


def _latex_atom(atom, layout) -> str:
    left = layout.sensors[atom.col].name.replace(" ", r"\,")
    if isinstance(atom, SensorAbove):
        return rf"\mathrm{{{left}}} > {atom.threshold}"
    right = layout.sensors[atom.col2].name.replace(" ", r"\,")
    return rf"\mathrm{{{left}}} > \mathrm{{{right}}}"


def _atom_order(net, node: int) -> tuple:
    """Sort key: a comparator (or the negation of one) by its atom, anything else last."""
    g = net.gate(node)
    if g.kind == GateKind.NOT:
        g = net.gate(g.fanins[0])
    return g.atom.sort_key if g.atom is not None else (1 << 30,)
