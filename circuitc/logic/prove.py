"""Equivalence proofs over every real sensor reading, with counterexamples.

Two netlists over the same layout and state are equivalent when, for every raw reading
vector (each sensor an integer 0..1023) and every state, they give the same output word and
the same next state. That covers the sequential behaviour too: with the same state layout,
equal combinational cores step for step give equal runs from the zero state.

The default method, ``"bits"``, is independent of the atom theory: each sensor is a 10-bit
unsigned integer (exactly the range 0..1023), every comparator a bit-level comparison circuit
(``raw > T`` a chain over the bits of raw against the constant's bits, ``raw[i] > raw[j]`` a
ripple comparator), both netlists are encoded into one CNF (Tseitin, with structural hashing,
so comparators common to both are shared) and a miter asks picosat for any input on which an
output or a next-state bit differs. UNSAT is a proof; a model is a counterexample raw vector.

The method ``"atoms"`` works at the level of the atoms plus the theory (a lazy SMT loop):
the miter over atom variables is solved, each model's atom values are checked by
:meth:`~circuitc.logic.theory.Theory.conflict`, an infeasible one is excluded by a clause
from its negative cycle, a feasible one becomes a counterexample through
:meth:`~circuitc.logic.theory.Theory.witness`. Tests run both and check they agree.

Before either, a quick simulation on random and threshold-boundary readings looks for a
counterexample, which is common for wrong circuits and cheap.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
from pyeda.boolalg import picosat

from circuitc.logic.atoms import SensorAbove
from circuitc.logic.netlist import Netlist
from circuitc.logic.theory import Theory
from circuitc.tree.interpret import RAW_MAX

BITS = 10


@dataclass(frozen=True)
class Counterexample:
    """Raw readings (layout order) and a state on which two circuits differ."""

    raw: tuple[int, ...]
    state: tuple[bool, ...]
    expected: tuple[int, tuple[bool, ...]]   # (word, next state) of the first circuit
    got: tuple[int, tuple[bool, ...]]        # ... of the second

    def describe(self, layout) -> str:
        """One line naming each reading, the state and both results."""
        reads = ", ".join(f"{n}={v}" for n, v in zip(layout.names, self.raw))
        state = "".join("1" if b else "0" for b in self.state) or "-"
        return (f"raw {reads}; state {state}: word {self.expected[0]} vs {self.got[0]}, "
                f"next state {''.join('1' if b else '0' for b in self.expected[1]) or '-'} vs "
                f"{''.join('1' if b else '0' for b in self.got[1]) or '-'}")


@dataclass(frozen=True)
class Proof:
    """The verdict of an equivalence check."""

    equivalent: bool
    counterexample: Counterexample | None
    method: str
    seconds: float
    detail: dict = field(default_factory=dict)

    def as_dict(self, layout=None) -> dict:
        """A JSON-ready form (counterexample readings named when a layout is given)."""
        out = {"equivalent": self.equivalent, "method": self.method, "seconds": round(self.seconds, 4)}
        if self.counterexample is not None:
            cx = self.counterexample
            out["counterexample"] = {
                "raw": list(cx.raw), "state": [int(b) for b in cx.state],
                "expected_word": cx.expected[0], "got_word": cx.got[0],
            }
            if layout is not None:
                out["counterexample"]["inputs"] = layout.names
        return out


class _Cnf:
    """A CNF under construction: literals are DIMACS ints, variable 1 is constant true."""

    def __init__(self) -> None:
        self.nvars = 1
        self.clauses: list[tuple[int, ...]] = [(1,)]
        self._hash: dict[tuple, int] = {}

    TRUE = 1
    FALSE = -1

    def var(self) -> int:
        """A fresh variable."""
        self.nvars += 1
        return self.nvars

    def and_(self, lits) -> int:
        """A literal equal to the conjunction of *lits* (Tseitin clauses, hashed)."""
        items = set()
        for l in lits:
            if l == self.FALSE:
                return self.FALSE
            if l == self.TRUE:
                continue
            if -l in items:
                return self.FALSE
            items.add(l)
        if not items:
            return self.TRUE
        if len(items) == 1:
            return next(iter(items))
        key = ("and", frozenset(items))
        hit = self._hash.get(key)
        if hit is not None:
            return hit
        v = self.var()
        for l in items:
            self.clauses.append((-v, l))
        self.clauses.append((v, *(-l for l in items)))
        self._hash[key] = v
        return v

    def or_(self, lits) -> int:
        """A literal equal to the disjunction of *lits*."""
        return -self.and_(-l for l in lits)

    def xor(self, a: int, b: int) -> int:
        """A literal equal to ``a XOR b``."""
        if a == b:
            return self.FALSE
        if a == -b:
            return self.TRUE
        key = ("xor", frozenset((a, b)))
        hit = self._hash.get(key)
        if hit is not None:
            return hit
        v = self.var()
        self.clauses += [(-v, a, b), (-v, -a, -b), (v, -a, b), (v, a, -b)]
        self._hash[key] = v
        return v


class _BitEncoder:
    """Encodes netlists over shared sensor bits and state variables."""

    def __init__(self, n_cols: int, n_state: int):
        self.cnf = _Cnf()
        self.bits = [[self.cnf.var() for _ in range(BITS)] for _ in range(n_cols)]  # LSB first
        self.state = [self.cnf.var() for _ in range(n_state)]
        self._cmp: dict = {}

    def comparator(self, atom) -> int:
        """The literal of a comparator atom as a bit-level circuit (shared per atom)."""
        hit = self._cmp.get(atom)
        if hit is not None:
            return hit
        cnf = self.cnf
        g = cnf.FALSE
        x = self.bits[atom.col]
        if isinstance(atom, SensorAbove):
            t = atom.threshold
            for i in range(BITS):
                g = cnf.and_((x[i], g)) if (t >> i) & 1 else cnf.or_((x[i], g))
        else:
            y = self.bits[atom.col2]
            for i in range(BITS):
                # x[i:0] > y[i:0]  =  (x_i & ~y_i) | (g & ~(~x_i & y_i))
                g = cnf.or_((cnf.and_((x[i], -y[i])), cnf.and_((g, -cnf.and_((-x[i], y[i]))))))
        self._cmp[atom] = g
        return g

    def encode(self, net: Netlist) -> list[int]:
        """Literals of the outputs then the next-state drivers of *net*."""
        return _encode_gates(self.cnf, net, self.state, self.comparator)


def _compatible(a: Netlist, b: Netlist) -> None:
    if len(a.layout) != len(b.layout) or a.n_outputs != b.n_outputs or a.n_state != b.n_state:
        raise ValueError("netlists differ in inputs, outputs or state bits")


def _counterexample(a: Netlist, b: Netlist, raw, state) -> Counterexample:
    r = np.asarray([raw], dtype=np.int64)
    s = np.asarray([state], dtype=bool).reshape(1, a.n_state)
    wa, na = a.evaluate_batch(r, s)
    wb, nb = b.evaluate_batch(r, s)
    return Counterexample(tuple(int(v) for v in raw), tuple(bool(v) for v in state),
                          (int(wa[0]), tuple(bool(v) for v in na[0])), (int(wb[0]), tuple(bool(v) for v in nb[0])))


def boundary_readings(nets, n_random: int = 512, seed: int = 0) -> np.ndarray:
    """Raw test vectors: random ones, and ones sitting on every comparator's boundary.

    For ``raw > T`` the column reads T and T + 1; for ``raw[i] > raw[j]`` the two columns are
    equal, or one apart either way. Other columns are random. Returns ``[n, m]`` integers.
    """
    rng = np.random.default_rng(seed)
    m = len(nets[0].layout)
    rows = [rng.integers(0, RAW_MAX + 1, size=(n_random, m))]
    rows.append(np.zeros((1, m), dtype=np.int64))
    rows.append(np.full((1, m), RAW_MAX, dtype=np.int64))
    atoms = {g.atom for net in nets for g in net.comparators()}
    for atom in sorted(atoms, key=lambda a: a.sort_key):
        block = rng.integers(0, RAW_MAX + 1, size=(4, m))
        if isinstance(atom, SensorAbove):
            block[0:2, atom.col] = atom.threshold
            block[2:4, atom.col] = atom.threshold + 1
        else:
            base = rng.integers(1, RAW_MAX, size=4)
            block[:, atom.col] = base
            block[:, atom.col2] = base + np.array([0, 0, 1, -1])
        rows.append(block)
    return np.concatenate(rows).astype(np.int64)


def simulate_check(a: Netlist, b: Netlist, seed: int = 0) -> Counterexample | None:
    """Look for a counterexample on random and boundary readings with random states."""
    raw = boundary_readings([a, b], seed=seed)
    rng = np.random.default_rng(seed + 1)
    state = rng.integers(0, 2, size=(len(raw), a.n_state)).astype(bool)
    wa, na = a.evaluate_batch(raw, state)
    wb, nb = b.evaluate_batch(raw, state)
    bad = np.nonzero((wa != wb) | np.any(na != nb, axis=1))[0]
    if len(bad):
        i = int(bad[0])
        return _counterexample(a, b, raw[i].tolist(), state[i].tolist())
    return None


def prove_equivalent(a: Netlist, b: Netlist, method: str = "bits") -> Proof:
    """Prove netlists *a* and *b* equivalent over every raw reading and state (module doc).

    Takes two netlists with the same layout, outputs and state bits and the method
    (``"bits"`` or ``"atoms"``); returns a :class:`Proof`.
    """
    _compatible(a, b)
    start = time.perf_counter()
    cx = simulate_check(a, b)
    if cx is not None:
        return Proof(False, cx, "simulation", time.perf_counter() - start)
    if method == "bits":
        return _prove_bits(a, b, start)
    if method == "atoms":
        return _prove_atoms(a, b, start)
    raise ValueError(f"unknown proof method {method!r}")


def _prove_bits(a: Netlist, b: Netlist, start: float) -> Proof:
    enc = _BitEncoder(len(a.layout), a.n_state)
    outs_a = enc.encode(a)
    outs_b = enc.encode(b)
    cnf = enc.cnf
    diffs = [cnf.xor(x, y) for x, y in zip(outs_a, outs_b)]
    diffs = [d for d in diffs if d != cnf.FALSE]
    if not diffs:
        return Proof(True, None, "bits", time.perf_counter() - start, {"vars": cnf.nvars, "clauses": len(cnf.clauses)})
    clauses = cnf.clauses + [tuple(diffs)]
    model = picosat.satisfy_one(cnf.nvars, clauses)
    detail = {"vars": cnf.nvars, "clauses": len(clauses)}
    if model is None:
        return Proof(True, None, "bits", time.perf_counter() - start, detail)

    def value(v: int) -> bool:
        return model[v - 1] > 0

    raw = [sum(1 << i for i, v in enumerate(col) if value(v)) for col in enc.bits]
    state = [value(v) for v in enc.state]
    return Proof(False, _counterexample(a, b, raw, state), "bits", time.perf_counter() - start, detail)



def _encode_gates(cnf: "_Cnf", net: Netlist, state: Sequence[int], comparator: Callable) -> list[int]:
    """Tseitin-encode *net*'s gates into *cnf*: delay k reads ``state[k]``, a comparator gate
    ``comparator(atom)``. Return the literals of the outputs, then of the next-state drivers."""
    lit: dict[int, int] = {}
    for g in net.topological():
        k = g.kind
        if k == "delay":
            lit[g.id] = state[g.slot]
        elif k == "const":
            lit[g.id] = cnf.TRUE if g.value else cnf.FALSE
        elif k == "cmp":
            lit[g.id] = comparator(g.atom)
        elif k == "not":
            lit[g.id] = -lit[g.fanins[0]]
        elif k == "and":
            lit[g.id] = cnf.and_(lit[f] for f in g.fanins)
        else:
            lit[g.id] = cnf.or_(lit[f] for f in g.fanins)
    return [lit[o] for o in net.outputs] + [lit[d] for d in net.next_state()]

def _prove_atoms(a: Netlist, b: Netlist, start: float) -> Proof:
    atoms = sorted({g.atom for net in (a, b) for g in net.comparators()}, key=lambda x: x.sort_key)
    theory = Theory(atoms)
    cnf = _Cnf()
    atom_var = {atom: cnf.var() for atom in atoms}
    state_var = [cnf.var() for _ in range(a.n_state)]

    def encode(net: Netlist) -> list[int]:
        """Literals of the outputs then next states of *net*, over atom variables."""
        return _encode_gates(cnf, net, state_var, atom_var.__getitem__)

    diffs = [cnf.xor(x, y) for x, y in zip(encode(a), encode(b))]
    diffs = [d for d in diffs if d != cnf.FALSE]
    clauses = list(cnf.clauses) + ([tuple(diffs)] if diffs else [(-1,)])
    lemmas = 0
    while True:
        model = picosat.satisfy_one(cnf.nvars, clauses)
        if model is None:
            return Proof(True, None, "atoms", time.perf_counter() - start, {"theory_lemmas": lemmas})
        lits = [(i, model[atom_var[atom] - 1] > 0) for i, atom in enumerate(atoms)]
        conflict = theory.conflict(lits)
        if conflict is None:
            raw = theory.witness(lits, len(a.layout))
            state = [model[v - 1] > 0 for v in state_var]
            return Proof(False, _counterexample(a, b, raw, state), "atoms", time.perf_counter() - start,
                         {"theory_lemmas": lemmas})
        clauses.append(tuple(-atom_var[atoms[i]] if value else atom_var[atoms[i]] for i, value in conflict))
        lemmas += 1
