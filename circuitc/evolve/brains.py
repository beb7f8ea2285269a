"""Many brains stepped at once: a whole population's controllers in one compiled call per time
step.

A brain's outputs are independent circuits (a PROG output and the delays inside it depend on
nothing outside it), so each output is compiled on its own, once, to a **truth table** over its
inputs: its distinct comparator atoms (``(> IR2 0.52)`` is the atom ``raw2 > 531``) and its
delay bits. A step of every (robot, output) pair is then

1. read both operands of every atom (a raw reading or a constant), compare them and pack the
   bits with the delay state into a table index;
2. look the index up in the concatenated tables of all outputs: the entry holds the output bit
   and the next delay state.

An output with more than :data:`MAX_TABLE_INPUTS` inputs (its table would be too large to
build) is laid out as a **gate block** instead: its binary gates in topological order, evaluated
one after the other.

:class:`PopulationController` lays both out as one :class:`sim.policy.TablePolicy`, and a step
of the whole population is one call of :func:`sim.kernels.table_indices`, a few nanoseconds per
(robot, output) pair; the simulator's whole-trial rollout runs the same policy inside its loop.

Compiling is cached by output: a PROG output is compiled once per sensor layout, however many
trees carry it (crossover changes one output of a parent and keeps the others).

Semantics are those of the reference interpreter (raw readings, exact thresholds, delays
starting at 0); the tests compare the two on random trees and inputs.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from circuitc.evolve import caches
from circuitc.tree.ast import Compare, Const, Node, Op, Operand, Prog, Sensor
from circuitc.tree.interpret import RAW_MAX, SensorLayout, flatten, layout_of_sensors
from circuitc.tree.validate import distinct_sensors, sensor_order_key
from sim.kernels import table_indices
from sim.policy import TablePolicy

#: outputs with more atoms + delays than this become gate blocks
MAX_TABLE_INPUTS = 12

# netlist node kinds
_ATOM, _CONST, _DELAY, _GATE = 0, 1, 2, 3


@dataclass(frozen=True)
class GateArrays:
    """One output as binary gates in topological order.

    ``kind[i]``: atom / constant / delay / gate; ``arg[i]``: the atom index, the constant, the
    delay slot (within the output), or for a gate its first input; ``arg2[i]``: a gate's second
    input; ``orf[i]``, ``inv[i]``: a gate computes ``((a & b) | (orf & (a | b))) ^ inv`` (AND:
    0, 0; OR: 1, 0; NOT a: b = a, inv 1). ``root``: the output node; ``delay_inputs[s]``: the
    node whose value delay s stores for the next step.
    """

    kind: np.ndarray
    arg: np.ndarray
    arg2: np.ndarray
    orf: np.ndarray
    inv: np.ndarray
    root: int
    delay_inputs: tuple[int, ...]


@dataclass(frozen=True)
class CompiledOutput:
    """One PROG output: its atoms, its delays, and a truth table (or a netlist when too big).

    ``atoms[k]`` = (left column, left constant, left is sensor, right column, right constant,
    right is sensor) on the raw 0..1023 scale: the atom is ``L > R`` with L = raw[column] if a
    sensor else the constant. ``table[code]`` = bit | next_state << 1, code = atom bits |
    state << len(atoms).
    """

    atoms: tuple[tuple[int, int, int, int, int, int], ...]
    n_delays: int
    table: np.ndarray | None
    netlist: GateArrays | None


@dataclass(frozen=True)
class CompiledBrain:
    """A brain compiled for :class:`PopulationController`: its layout and outputs."""

    layout: SensorLayout
    outputs: tuple[CompiledOutput, ...]

    @property
    def n_outputs(self) -> int:
        return len(self.outputs)

    @property
    def n_delays(self) -> int:
        return sum(o.n_delays for o in self.outputs)

    @property
    def tabled(self) -> bool:
        """True when every output has a truth table."""
        return all(o.table is not None for o in self.outputs)


def _operand(node: Operand, layout: SensorLayout, left: bool) -> tuple[int, int, int]:
    """(column, constant, is_sensor) of a comparator operand on the raw 0..1023 scale."""
    if isinstance(node, Sensor):
        return layout.index(node), 0, 1
    key = (node.text, left)
    raw_const = caches.active().raw_const
    hit = raw_const.get(key)
    if hit is None:
        t = node.value * RAW_MAX
        # left constant t:  t > raw  <=>  ceil(1023 t) > raw;   right: raw > t  <=>  raw > floor(1023 t);
        # clamped to -1 ... 1024, which changes no comparison with a raw reading 0 ... 1023
        c = math.ceil(t) if left else math.floor(t)
        hit = raw_const[key] = (0, max(-1, min(RAW_MAX + 1, c)), 0)
    return hit


def _atom_key(node: Compare, layout: SensorLayout) -> tuple[int, ...] | None:
    """The comparator's atom (both operands on the raw scale), None when it compares constants."""
    a, b = node.left, node.right
    if isinstance(a, Const) and isinstance(b, Const):
        return None
    return _operand(a, layout, True) + _operand(b, layout, False)


def _folded(node: Compare) -> bool:
    """The value of a comparator of two constants (one :func:`_atom_key` gives None)."""
    a, b = node.left, node.right
    assert isinstance(a, Const) and isinstance(b, Const)
    return a.value > b.value


def _compile_output(root: Node, layout: SensorLayout, max_inputs: int) -> CompiledOutput:
    order, children = flatten(root)
    atom_index: dict[tuple, int] = {}
    atoms: list[tuple] = []
    n_delays = 0
    for node, slot in order:
        if slot is not None:
            n_delays += 1
        if isinstance(node, Compare):
            key = _atom_key(node, layout)
            if key is not None and key not in atom_index:
                atom_index[key] = len(atoms)
                atoms.append(key)
    A = len(atoms)
    if A + n_delays <= max_inputs:
        return CompiledOutput(tuple(atoms), n_delays, _table(order, children, layout, atom_index, A, n_delays), None)
    return CompiledOutput(tuple(atoms), n_delays, None, _netlist(order, children, layout, atom_index))


def _table(order, children, layout, atom_index, A: int, n_delays: int) -> np.ndarray:
    """The truth table of one output: entry c (atom bits, then delay bits) holds the output bit
    and, from bit 1 up, the delays' next state. Each node's column of the table is a Python int
    used as a bit set (bit c for input code c), so a gate is one integer operation."""
    width = A + n_delays
    size = 1 << width
    full = (1 << size) - 1
    var = _input_columns(width)
    vals: list = [0] * len(order)
    new_state: list = [0] * n_delays
    for i in range(len(order) - 1, -1, -1):
        node, slot = order[i]
        if isinstance(node, (Sensor, Const)):
            continue
        if isinstance(node, Compare):
            key = _atom_key(node, layout)
            if key is None:
                vals[i] = full if _folded(node) else 0
            else:
                vals[i] = var[atom_index[key]]
        elif node.op is Op.AND:
            v = full
            for j in children[i]:
                v &= vals[j]
            vals[i] = v
        elif node.op is Op.OR:
            v = 0
            for j in children[i]:
                v |= vals[j]
            vals[i] = v
        elif node.op is Op.NOT:
            vals[i] = full ^ vals[children[i][0]]
        else:  # DELAY: outputs its stored bit, stores its input
            vals[i] = var[A + slot]
            new_state[slot] = vals[children[i][0]]
    entry = _bits(vals[0], size)
    for s, v in enumerate(new_state):
        entry |= _bits(v, size) << (1 + s)
    return entry


def _bits(column: int, size: int) -> np.ndarray:
    """The bit set *column* as an int32 array of its *size* bits (bit c at index c)."""
    raw = np.frombuffer(column.to_bytes((size + 7) // 8, "little"), dtype=np.uint8)
    return np.unpackbits(raw, count=size, bitorder="little").astype(np.int32)


@functools.lru_cache(maxsize=None)
def _input_columns(width: int) -> tuple[int, ...]:
    """For each input bit k of a *width*-bit code, the bit set of the codes that have it."""
    size = 1 << width
    out = []
    for k in range(width):
        half = 1 << k
        column, span = ((1 << half) - 1) << half, 2 * half  # codes 0 .. 2^(k+1) - 1
        while span < size:
            column |= column << span
            span *= 2
        out.append(column)
    return tuple(out)


def _netlist(order, children, layout, atom_index) -> GateArrays:
    kind: list[int] = []
    arg: list[int] = []
    arg2: list[int] = []
    orf: list[int] = []
    inv: list[int] = []

    def add(k: int, a: int = 0, b: int = 0, o: int = 0, v: int = 0) -> int:
        kind.append(k)
        arg.append(a)
        arg2.append(b)
        orf.append(o)
        inv.append(v)
        return len(kind) - 1

    node_id: list[int] = [-1] * len(order)
    delay_inputs: dict[int, int] = {}
    for i in range(len(order) - 1, -1, -1):
        node, slot = order[i]
        if isinstance(node, (Sensor, Const)):
            continue
        kids = [node_id[j] for j in children[i]]
        if isinstance(node, Compare):
            key = _atom_key(node, layout)
            if key is None:
                node_id[i] = add(_CONST, int(_folded(node)))
            else:
                node_id[i] = add(_ATOM, atom_index[key])
        elif node.op is Op.DELAY:
            node_id[i] = add(_DELAY, slot)
            delay_inputs[slot] = kids[0]
        elif node.op is Op.NOT:
            node_id[i] = add(_GATE, kids[0], kids[0], 0, 1)
        else:
            o = 1 if node.op is Op.OR else 0
            level = list(kids)
            while len(level) > 1:  # a balanced binary tree of 2-input gates
                nxt = []
                for a, b in zip(level[0::2], level[1::2]):
                    nxt.append(add(_GATE, a, b, o, 0))
                if len(level) % 2:
                    nxt.append(level[-1])
                level = nxt
            node_id[i] = level[0]
    arr = lambda xs: np.asarray(xs, dtype=np.int64)  # noqa: E731
    return GateArrays(arr(kind), arr(arg), arr(arg2), arr(orf), arr(inv), node_id[0],
                   tuple(delay_inputs[s] for s in range(len(delay_inputs))))


def compile_brain(tree: Prog, layout: SensorLayout | None = None, max_inputs: int = MAX_TABLE_INPUTS) -> CompiledBrain:
    """Compile *tree* for :class:`PopulationController`, over the inputs of *layout* (default:
    the tree's own :func:`~circuitc.tree.interpret.sensor_layout`)."""
    outs = tree.outputs if isinstance(tree, Prog) else (tree,)
    layout = layout or _layout_of(outs)
    return CompiledBrain(layout, tuple(_cached_output(o, layout, max_inputs) for o in outs))


def _layout_of(outs: Sequence[Node]) -> SensorLayout:
    """Return :func:`~circuitc.tree.interpret.sensor_layout` of the tree with outputs *outs*,
    from each output's distinct sensors (cached: most outputs are shared with a parent)."""
    seen: dict[tuple, Sensor] = {}
    cache = caches.active().output_sensors
    for o in outs:
        used = cache.get(o)
        if used is None:
            if len(cache) >= caches.OUTPUTS_SIZE:
                cache.clear()
            used = cache[o] = tuple(distinct_sensors(o))
        for sensor in used:
            # the first occurrence in the tree's pre-order, as distinct_sensors keeps it
            seen.setdefault(sensor.key, sensor)
    return layout_of_sensors(sorted(seen.values(), key=sensor_order_key))


def _cached_output(root: Node, layout: SensorLayout, max_inputs: int) -> CompiledOutput:
    """Return the compiled output *root* over *layout*, compiling it once per run (:mod:`~circuitc.evolve.caches`)."""
    key = (root, layout, max_inputs)
    cache = caches.active().outputs
    hit = cache.get(key)
    if hit is None:
        if len(cache) >= caches.OUTPUTS_SIZE:
            cache.clear()
        hit = _compile_output(root, layout, max_inputs)
        if hit.table is not None:
            hit.table.flags.writeable = False
        cache[key] = hit
    return hit


class PopulationController:
    """Step n robots, robot r running brain ``brain_of[r]``, in one call per time step.

    *brains*: compiled brains; *brain_of*: each robot's brain index; *columns*: for each brain,
    the column of the batch's raw readings feeding each of its layout inputs (default: the
    identity). :meth:`step` takes the raw readings ``[n, M]`` (int) of all robots and returns
    their output words; the delay state lives inside (:meth:`reset` zeroes it).
    """

    def __init__(self, brains: Sequence[CompiledBrain], brain_of: Sequence[int],
                 columns: Sequence[Sequence[int]] | None = None):
        self.brains = list(brains)
        robot_brain = np.asarray(brain_of, dtype=np.int64)
        self.n = n = len(robot_brain)
        if columns is None:
            columns = [list(range(len(b.layout))) for b in self.brains]
        cols = [np.asarray(c, dtype=np.int64) for c in columns]
        # (robot, output) pairs: robot r runs every output of brain brain_of[r]
        n_out = np.asarray([b.n_outputs for b in self.brains], np.int64)
        first = np.concatenate([[0], np.cumsum(n_out)])
        counts = n_out[robot_brain] if n else np.zeros(0, np.int64)
        pair_robot = np.repeat(np.arange(n, dtype=np.int64), counts)
        pair_bit = np.arange(len(pair_robot), dtype=np.int64) - np.repeat(np.cumsum(counts) - counts, counts)
        pair_brain = robot_brain[pair_robot]
        tabled = np.asarray([o.table is not None for b in self.brains for o in b.outputs], bool)
        on_table = tabled[first[pair_brain] + pair_bit] if len(pair_robot) else np.zeros(0, bool)
        tables = self._build_tables(pair_robot[on_table], pair_bit[on_table], pair_brain[on_table], cols)
        nl_units = list(zip(pair_brain[~on_table].tolist(), pair_bit[~on_table].tolist(),
                            pair_robot[~on_table].tolist()))
        self._policy = TablePolicy(**tables, **self._build_netlists(nl_units, cols))
        node_kind = self._policy.node_kind
        assert node_kind is not None   # TablePolicy fills in the arrays a caller leaves out
        self._value = np.zeros(len(node_kind), np.int64)  # gate values, scratch

    # ------------------------------------------------------------------ table path
    def _build_tables(self, robots: np.ndarray, bits: np.ndarray, brains: np.ndarray, cols) -> dict:
        """Lay out the table path (pairs: robot, output bit, brain, in robot order): one unit per
        distinct (brain, output), its atoms' operands in reading columns (-1 for a constant) and
        its table's place in one concatenated table; return them as
        :class:`sim.policy.TablePolicy` keyword arguments."""
        units: dict[tuple[int, int], int] = {}
        pair_unit = np.empty(len(robots), np.int64)
        for i, key in enumerate(zip(brains.tolist(), bits.tolist())):
            u = units.get(key)
            if u is None:
                u = units[key] = len(units)
            pair_unit[i] = u
        outs = [self.brains[b].outputs[o] for b, o in units]
        width = max([len(o.atoms) for o in outs] or [0]) or 1
        U = max(len(outs), 1)
        lcol = np.full((U, width), -1, np.int64)
        rcol = np.full((U, width), -1, np.int64)
        lval = np.zeros((U, width), np.int64)
        rval = np.zeros((U, width), np.int64)
        n_atoms = np.zeros(U, np.int64)
        offset = np.zeros(U, np.int64)
        pieces: list[np.ndarray] = []
        at, placed = 0, {}
        for u, ((b, _), out) in enumerate(zip(units, outs)):
            c = cols[b]
            for k, (lcl, lconst, ls, rcl, rconst, rs) in enumerate(out.atoms):
                if ls:
                    lcol[u, k] = c[lcl]
                else:
                    lval[u, k] = lconst
                if rs:
                    rcol[u, k] = c[rcl]
                else:
                    rval[u, k] = rconst
            n_atoms[u] = len(out.atoms)
            # outputs shared by several brains share one copy of their table
            if id(out) not in placed:
                assert out.table is not None   # the pairs given are those with a table
                placed[id(out)] = at
                pieces.append(out.table)
                at += len(out.table)
            offset[u] = placed[id(out)]
        robots = np.ascontiguousarray(robots, np.int64)
        return dict(pair_start=np.searchsorted(robots, np.arange(self.n + 1)).astype(np.int64), unit=pair_unit,
                    bit=np.ascontiguousarray(bits, np.int64), state=np.zeros(len(robots), np.int64),
                    n_atoms=n_atoms, lcol=lcol, lval=lval, rcol=rcol, rval=rval, shift=n_atoms.copy(),
                    offset=offset,
                    table=np.concatenate(pieces).astype(np.int64) if pieces else np.zeros(1, np.int64))

    # ------------------------------------------------------------------ gate blocks
    def _build_netlists(self, units, cols) -> dict:
        """Lay out the gate blocks of the outputs without a table (units: (brain, output, robot)
        in robot order); return them as :class:`sim.policy.TablePolicy` keyword arguments."""
        if not units:
            return {}
        # one block per (brain, output, robot): node i of the block is base + i
        kinds: list[np.ndarray] = []
        args: list[np.ndarray] = []
        args2: list[np.ndarray] = []
        orfs: list[np.ndarray] = []
        invs: list[np.ndarray] = []
        lcols: list[np.ndarray] = []
        lvals: list[np.ndarray] = []
        rcols: list[np.ndarray] = []
        rvals: list[np.ndarray] = []
        roots: list[int] = []
        root_robot: list[int] = []
        root_bit: list[int] = []
        d_out: list[int] = []
        d_in: list[int] = []
        blocks: list[tuple[int, int, int, int]] = []
        base = 0
        for b, o, r in units:
            out = self.brains[b].outputs[o]
            nl = out.netlist
            assert nl is not None   # the units given are those without a table
            c = cols[b]
            m = len(nl.kind)
            gate = nl.kind == _GATE
            kinds.append(nl.kind)
            args.append(np.where(gate, nl.arg + base, nl.arg))
            args2.append(np.where(gate, nl.arg2 + base, 0))
            orfs.append(nl.orf)
            invs.append(nl.inv)
            # an atom leaf's operands: a reading column, or -1 and the constant
            atom = nl.kind == _ATOM
            ops = np.asarray([(c[lcl] if ls else -1, 0 if ls else lconst, c[rcl] if rs else -1, 0 if rs else rconst)
                              for lcl, lconst, ls, rcl, rconst, rs in out.atoms], np.int64).reshape(-1, 4)
            node_ops = np.zeros((m, 4), np.int64)
            node_ops[:, 0] = node_ops[:, 2] = -1
            node_ops[atom] = ops[nl.arg[atom]]
            for dest, k in zip((lcols, lvals, rcols, rvals), range(4)):
                dest.append(node_ops[:, k])
            roots.append(base + nl.root)
            root_robot.append(r)
            root_bit.append(o)
            blocks.append((base, base + m, len(d_out), len(d_out) + len(nl.delay_inputs)))
            for s, src in enumerate(nl.delay_inputs):
                d_out.append(base + int(np.flatnonzero((nl.kind == _DELAY) & (nl.arg == s))[0]))
                d_in.append(base + src)
            base += m
        cat = lambda xs: np.ascontiguousarray(np.concatenate(xs), np.int64)  # noqa: E731
        delay_nodes = np.asarray(d_out, np.int64)
        node_slot = np.zeros(base, np.int64)
        node_slot[delay_nodes] = np.arange(len(delay_nodes))
        block_rows = np.asarray(blocks, np.int64)
        return dict(
            block_start=np.searchsorted(np.asarray(root_robot, np.int64), np.arange(self.n + 1)).astype(np.int64),
            block_nodes=np.ascontiguousarray(block_rows[:, :2]), block_delays=np.ascontiguousarray(block_rows[:, 2:]),
            block_root=np.asarray(roots, np.int64), block_bit=np.asarray(root_bit, np.int64),
            node_kind=cat(kinds), node_a=cat(args), node_b=cat(args2), node_orf=cat(orfs), node_inv=cat(invs),
            node_lcol=cat(lcols), node_lval=cat(lvals), node_rcol=cat(rcols), node_rval=cat(rvals),
            node_slot=node_slot, delay_src=np.asarray(d_in, np.int64), gate_state=np.zeros(len(delay_nodes), np.int64))

    @property
    def netlist_outputs(self) -> int:
        """How many (robot, output) pairs are gate blocks (outputs without a table)."""
        roots = self._policy.block_root
        assert roots is not None   # TablePolicy fills in the arrays a caller leaves out
        return len(roots)

    def reset(self) -> None:
        """Set every robot's delay state to 0 (the start of a trial)."""
        gate_state = self._policy.gate_state
        assert gate_state is not None   # TablePolicy fills in the arrays a caller leaves out
        self._policy.state[:] = 0
        gate_state[:] = 0

    def table_policy(self) -> TablePolicy:
        """The controllers as a :class:`sim.policy.TablePolicy` (table pairs and gate blocks) for
        a compiled rollout; it shares this controller's delay state."""
        return self._policy

    def step(self, raw: np.ndarray) -> np.ndarray:
        """Return the output words ``[n]`` (int64) for raw readings ``[n, M]``, advancing the state."""
        raw = np.asarray(raw)
        if raw.shape[0] != self.n:
            raise ValueError(f"expected readings for {self.n} robots, got {raw.shape[0]}")
        if raw.ndim != 2 or not np.issubdtype(raw.dtype, np.integer):
            raw = np.asarray(raw, np.int64).reshape(self.n, -1)
        words = np.zeros(self.n, np.int64)
        P = self._policy
        table_indices(0, self.n, raw, P.pair_start, P.unit, P.bit, P.state, P.n_atoms, P.lcol, P.lval, P.rcol,
                      P.rval, P.shift, P.offset, P.table, P.block_start, P.block_nodes, P.block_delays,
                      P.block_root, P.block_bit, P.node_kind, P.node_a, P.node_b, P.node_orf, P.node_inv,
                      P.node_lcol, P.node_lval, P.node_rcol, P.node_rval, P.node_slot, P.delay_src, P.gate_state,
                      self._value, words)
        return words
