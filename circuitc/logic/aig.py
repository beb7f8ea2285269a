"""And-inverter graphs: the working form of the optimizer.

An :class:`Aig` holds node 0 (constant false), input nodes and two-input AND nodes, each
created after its fanins (so node ids are a topological order). Edges are *literals* as in
AIGER: ``2 * node + negated``; literal 0 is false, 1 is true. :meth:`Aig.and_` folds constants,
``a & a`` and ``a & ~a``, and hashes structurally, so each distinct AND exists once.

Inputs carry a key (an atom or a state input); outputs are literals. Nothing here knows about
sensors: the theory comes in through the passes.
"""

from __future__ import annotations

from typing import Hashable, Iterable, Sequence

FALSE = 0
TRUE = 1


class Aig:
    """A structurally hashed and-inverter graph (see the module docstring)."""

    __slots__ = ("f0", "f1", "keys", "inputs", "outputs", "_hash")

    def __init__(self) -> None:
        self.f0: list[int] = [-1]      # fanin literals of AND nodes; -1 for const and inputs
        self.f1: list[int] = [-1]
        self.keys: list[Hashable | None] = [None]   # input key per node (None for ANDs)
        self.inputs: list[int] = []    # input node ids, in input order
        self.outputs: list[int] = []   # output literals
        self._hash: dict[tuple[int, int], int] = {}

    # -- building -------------------------------------------------------------------------
    def add_input(self, key: Hashable) -> int:
        """Add an input with *key*; return its (positive) literal."""
        node = len(self.f0)
        self.f0.append(-1)
        self.f1.append(-1)
        self.keys.append(key)
        self.inputs.append(node)
        return node << 1

    def and_(self, a: int, b: int) -> int:
        """Return the literal of ``a AND b``, folding trivial cases and reusing equal nodes."""
        if a > b:
            a, b = b, a
        if a == 0:
            return 0
        if a == 1:
            return b
        if a == b:
            return a
        if a ^ 1 == b:
            return 0
        key = (a, b)
        node = self._hash.get(key)
        if node is None:
            node = len(self.f0)
            self.f0.append(a)
            self.f1.append(b)
            self.keys.append(None)
            self._hash[key] = node
        return node << 1

    def or_(self, a: int, b: int) -> int:
        """Return the literal of ``a OR b``."""
        return self.and_(a ^ 1, b ^ 1) ^ 1

    def and_many(self, lits: Iterable[int]) -> int:
        """Return the AND of *lits* as a balanced tree (true for none)."""
        items = list(lits)
        if not items:
            return TRUE
        while len(items) > 1:
            nxt = [self.and_(items[i], items[i + 1]) for i in range(0, len(items) - 1, 2)]
            if len(items) % 2:
                nxt.append(items[-1])
            items = nxt
        return items[0]

    def or_many(self, lits: Iterable[int]) -> int:
        """Return the OR of *lits* as a balanced tree (false for none)."""
        return self.and_many(l ^ 1 for l in lits) ^ 1

    def mux(self, s: int, a: int, b: int) -> int:
        """Return ``s ? a : b``."""
        return self.or_(self.and_(s, a), self.and_(s ^ 1, b))

    # -- reading --------------------------------------------------------------------------
    @property
    def size(self) -> int:
        """Number of nodes (constant, inputs and ANDs, reachable or not)."""
        return len(self.f0)

    def is_and(self, node: int) -> bool:
        """True for an AND node."""
        return self.f0[node] >= 0

    def input_index(self) -> dict[int, int]:
        """Return node id -> position in :attr:`inputs`."""
        return {n: i for i, n in enumerate(self.inputs)}

    def reachable(self, roots: Iterable[int] | None = None) -> list[bool]:
        """Return a mask of nodes in the transitive fanin of *roots* (default: the outputs)."""
        mark = [False] * len(self.f0)
        stack = [l >> 1 for l in (self.outputs if roots is None else roots)]
        while stack:
            n = stack.pop()
            if mark[n]:
                continue
            mark[n] = True
            if self.f0[n] >= 0:
                stack.append(self.f0[n] >> 1)
                stack.append(self.f1[n] >> 1)
        return mark

    def num_ands(self) -> int:
        """Number of AND nodes reachable from the outputs (the figure ABC prints)."""
        mark = self.reachable()
        return sum(1 for n in range(len(self.f0)) if mark[n] and self.f0[n] >= 0)

    def fanout_counts(self) -> list[int]:
        """Fanout count per node over reachable ANDs and the outputs."""
        mark = self.reachable()
        fo = [0] * len(self.f0)
        for n in range(len(self.f0)):
            if mark[n] and self.f0[n] >= 0:
                fo[self.f0[n] >> 1] += 1
                fo[self.f1[n] >> 1] += 1
        for l in self.outputs:
            fo[l >> 1] += 1
        return fo

    def levels(self) -> list[int]:
        """AND depth of every node (inputs and constant at level 0)."""
        lev = [0] * len(self.f0)
        for n in range(len(self.f0)):
            if self.f0[n] >= 0:
                lev[n] = 1 + max(lev[self.f0[n] >> 1], lev[self.f1[n] >> 1])
        return lev

    def depth(self) -> int:
        """Largest AND depth over the outputs."""
        lev = self.levels()
        return max((lev[l >> 1] for l in self.outputs), default=0)

    def supports(self) -> list[int]:
        """Structural support of every node as a bitmask over input positions."""
        pos = self.input_index()
        sup = [0] * len(self.f0)
        for n in range(1, len(self.f0)):
            if self.f0[n] >= 0:
                sup[n] = sup[self.f0[n] >> 1] | sup[self.f1[n] >> 1]
            else:
                sup[n] = 1 << pos[n]
        return sup

    def supergates(self) -> tuple[list[int], dict[int, list[int]]]:
        """Return ``(roots, leaves)``: the AND supergates and their leaf literals.

        A root is a reachable AND node that is an output, is used complemented, or has several
        fanouts; its supergate expands non-complemented single-fanout AND fanins. Leaves are
        literals of inputs, constants or other roots. Roots come in topological order.
        """
        fo = self.fanout_counts()
        mark = self.reachable()
        absorbed = [False] * self.size
        for n in range(self.size):
            if mark[n] and self.is_and(n):
                for lit in (self.f0[n], self.f1[n]):
                    c = lit >> 1
                    if not (lit & 1) and self.is_and(c) and fo[c] == 1:
                        absorbed[c] = True
        for lit in self.outputs:
            absorbed[lit >> 1] = False
        roots = [n for n in range(self.size) if mark[n] and self.is_and(n) and not absorbed[n]]
        leaves: dict[int, list[int]] = {}
        for r in roots:
            out: list[int] = []
            stack = [self.f1[r], self.f0[r]]
            while stack:
                lit = stack.pop()
                if not (lit & 1) and absorbed[lit >> 1]:
                    stack.append(self.f1[lit >> 1])
                    stack.append(self.f0[lit >> 1])
                else:
                    out.append(lit)
            leaves[r] = out
        return roots, leaves

    def check(self) -> "Aig":
        """Check the invariants (fanins before nodes, literals in range, hashing); return self.

        Raises AssertionError on an internal bug.
        """
        assert self.f0[0] == -1 and self.keys[0] is None
        seen: set[tuple[int, int]] = set()
        for n in range(1, len(self.f0)):
            if self.f0[n] < 0:
                assert self.f1[n] < 0 and self.keys[n] is not None, f"node {n}: input without a key"
                continue
            a, b = self.f0[n], self.f1[n]
            assert a <= b and (b >> 1) < n, f"node {n}: fanins {a}, {b} not before it"
            assert (a, b) not in seen, f"node {n}: duplicate AND"
            seen.add((a, b))
        assert [n for n in range(len(self.f0)) if self.f0[n] < 0 and n > 0] == self.inputs
        assert all(0 <= (l >> 1) < len(self.f0) for l in self.outputs)
        return self

    # -- rebuilding -----------------------------------------------------------------------
    def fresh_like(self) -> tuple["Aig", list[int]]:
        """Return an empty AIG with the same inputs, and the node -> literal map seeded with them."""
        new = Aig()
        m = [-1] * len(self.f0)
        m[0] = 0
        for n in self.inputs:
            m[n] = new.add_input(self.keys[n])
        return new, m

    def copy_into(self, new: "Aig", m: list[int], roots: Iterable[int]) -> list[int]:
        """Copy the cones of literals *roots* into *new* (map *m*: node -> literal); return new literals."""
        roots = list(roots)
        mark = self.reachable(roots)
        for n in range(len(self.f0)):
            if mark[n] and self.f0[n] >= 0 and m[n] < 0:
                a, b = self.f0[n], self.f1[n]
                m[n] = new.and_(m[a >> 1] ^ (a & 1), m[b >> 1] ^ (b & 1))
        return [m[l >> 1] ^ (l & 1) for l in roots]

    def cleanup(self) -> "Aig":
        """Return a compacted copy holding only the cones of the outputs (ids renumbered)."""
        new, m = self.fresh_like()
        new.outputs = self.copy_into(new, m, self.outputs)
        return new

    # -- simulation -----------------------------------------------------------------------
    def evaluate(self, inputs: Sequence[bool]) -> list[bool]:
        """Evaluate the outputs on one input vector (for tests and counterexamples)."""
        val = [False] * len(self.f0)
        for n, x in zip(self.inputs, inputs):
            val[n] = bool(x)
        for n in range(len(self.f0)):
            if self.f0[n] >= 0:
                a, b = self.f0[n], self.f1[n]
                val[n] = (val[a >> 1] ^ bool(a & 1)) and (val[b >> 1] ^ bool(b & 1))
        return [val[l >> 1] ^ bool(l & 1) for l in self.outputs]
