"""Which combinations of atoms no sensor reading can produce.

Every atom literal is a *difference constraint* over the integer readings ``x_c`` (0..1023)
and a zero variable ``z``::

    raw[c] > T        x_c >= T + 1    z - x_c <= -(T+1)     edge c -> z, weight -(T+1)
    NOT raw[c] > T    x_c <= T        x_c - z <= T          edge z -> c, weight T
    raw[a] > raw[b]   x_b <= x_a - 1  x_b - x_a <= -1       edge a -> b, weight -1
    NOT raw[a] > raw[b]               x_a - x_b <= 0        edge b -> a, weight 0
    bounds            0 <= x_c <= 1023                      edges c -> z (0), z -> c (1023)

A set of literals is satisfiable by integer readings exactly when this graph has no negative
cycle (difference constraints with integer weights have integer solutions whenever they have
real ones; shortest-path distances are one). So :meth:`Theory.conflict` (Bellman-Ford) decides
any combination exactly, and :meth:`Theory.witness` turns a satisfiable one into raw readings.

For minimization the infeasible combinations are also listed as *don't-care cubes*
(:meth:`Theory.dc_cubes`): one per negative simple cycle. Thresholds on one sensor need only
adjacent pairs (``x > T_hi AND NOT x > T_lo``): any non-monotone assignment of a threshold chain
has an adjacent violation. Cycles through sensor-vs-sensor atoms are enumerated by a bounded
search; cycles of any length are found (a set of atoms can be infeasible only through a long
cycle, so triples are not enough), and when the search bound cuts the enumeration short the
cover is still sound, only smaller (:attr:`DcCover.complete` says which).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Mapping, Sequence

from circuitc.logic.atoms import Atom, SensorAbove
from circuitc.tree.interpret import RAW_MAX

#: a literal over atom variables: (variable index, value)
Literal = tuple[int, bool]
#: a cube: variable index -> required value
Cube = dict[int, bool]

ZERO = -1  # the zero node of the constraint graph


@dataclass(frozen=True)
class DcCover:
    """Don't-care cubes over some atom variables: each cube is infeasible as a whole."""

    cubes: tuple[tuple[Literal, ...], ...]
    complete: bool


def literal_edge(atom: Atom, value: bool) -> tuple[int, int, int]:
    """Return the constraint edge ``(source, target, weight)`` of *atom* taking *value* (see the
    module docstring): ``x_target - x_source <= weight``, z the zero node."""
    if isinstance(atom, SensorAbove):
        if value:
            return (atom.col, ZERO, -(atom.threshold + 1))
        return (ZERO, atom.col, atom.threshold)
    if value:
        return (atom.col, atom.col2, -1)
    return (atom.col2, atom.col, 0)


class Theory:
    """The difference-constraint theory of a list of atoms (variable i is ``atoms[i]``)."""

    def __init__(self, atoms: Sequence[Atom]):
        self.atoms: list[Atom] = list(atoms)

    # -- single literals ------------------------------------------------------------------
    def edge(self, var: int, value: bool) -> tuple[int, int, int]:
        """Return the constraint edge ``(source, target, weight)`` of a literal (see module doc)."""
        return literal_edge(self.atoms[var], value)

    # -- exact decisions ------------------------------------------------------------------
    def _graph(self, literals: Iterable[Literal]
               ) -> tuple[list[int], list[tuple[int, int, int, Literal | None]]]:
        edges: list[tuple[int, int, int, Literal | None]] = []
        cols: set[int] = set()
        for var, value in literals:
            s, t, w = self.edge(var, value)
            edges.append((s, t, w, (var, value)))
            cols.update(c for c in (s, t) if c != ZERO)
        for c in cols:
            edges.append((ZERO, c, RAW_MAX, None))
            edges.append((c, ZERO, 0, None))
        nodes = [ZERO, *sorted(cols)]
        return nodes, edges

    def _bellman_ford(self, literals: Iterable[Literal]):
        nodes, edges = self._graph(literals)
        dist = {v: 0 for v in nodes}     # a virtual source at distance 0 from every node
        pred: dict[int, tuple] = {}
        last = None
        for _ in range(len(nodes)):
            last = None
            for s, t, w, lit in edges:
                if dist[s] + w < dist[t]:
                    dist[t] = dist[s] + w
                    pred[t] = (s, lit)
                    last = t
            if last is None:
                break
        return dist, pred, last

    def conflict(self, literals: Iterable[Literal]) -> list[Literal] | None:
        """Return the literals of a negative cycle when the combination is infeasible, else None.

        Takes literals ``(variable, value)``; a variable given both values is a conflict too.
        """
        literals = list(literals)
        seen: dict[int, bool] = {}
        for var, value in literals:
            if seen.get(var, value) != value:
                return [(var, not value), (var, value)]
            seen[var] = value
        dist, pred, last = self._bellman_ford(seen.items())
        if last is None:
            return None
        # walk back len(nodes) steps to land on the cycle, then collect it
        v = last
        for _ in range(len(dist)):
            v = pred[v][0]
        cycle: list[Literal] = []
        u = v
        while True:
            s, lit = pred[u]
            if lit is not None:
                cycle.append(lit)
            u = s
            if u == v:
                break
        return sorted(set(cycle))

    def feasible(self, literals: Iterable[Literal]) -> bool:
        """True when some integer readings 0..1023 make every literal true."""
        return self.conflict(literals) is None

    def witness(self, literals: Iterable[Literal], n_cols: int) -> list[int] | None:
        """Return raw readings (one per column, 0..1023) satisfying *literals*, or None.

        Columns the literals do not mention read 0.
        """
        literals = list(literals)
        if self.conflict(literals) is not None:
            return None
        dist, _, _ = self._bellman_ford(dict(literals).items())
        base = dist[ZERO]
        raw = [0] * n_cols
        for c, d in dist.items():
            if c != ZERO:
                raw[c] = d - base
        return raw

    # -- don't-care cubes -----------------------------------------------------------------
    def dc_cubes(self, variables: Iterable[int] | None = None, limit: int = 20000) -> DcCover:
        """Return a sound cover of the infeasible assignments of *variables* (default: all).

        Only atoms among *variables* are used, so the cubes are don't-cares of any function
        whose support lies within them. *limit* bounds the number of cubes.
        """
        vars_ = sorted(set(range(len(self.atoms)) if variables is None else variables))
        cubes: list[tuple[Literal, ...]] = []
        complete = True
        chains: dict[int, list[tuple[int, int]]] = {}
        ss: list[int] = []
        for v in vars_:
            atom = self.atoms[v]
            if isinstance(atom, SensorAbove):
                chains.setdefault(atom.col, []).append((atom.threshold, v))
            else:
                ss.append(v)
        for col in chains:
            chains[col].sort()
            chain = chains[col]
            for (_, lo), (_, hi) in zip(chain, chain[1:]):
                cubes.append(((lo, False), (hi, True)))
        if ss:
            complete = self._cycle_cubes(chains, ss, cubes, limit)
        seen = set()
        unique = []
        for c in cubes:
            key = tuple(sorted(c))
            if key not in seen:
                seen.add(key)
                unique.append(key)
        return DcCover(tuple(unique), complete)

    def _cycle_cubes(self, chains: Mapping[int, list[tuple[int, int]]], ss: list[int],
                     out: list[tuple[Literal, ...]], limit: int) -> bool:
        """Add cubes of negative cycles that use at least one sensor-vs-sensor literal.

        A cycle is a simple path of sensor-vs-sensor edges, either closed on itself or opened
        and closed through the zero node (entering its first sensor with ``x <= T`` or the upper
        bound, leaving its last with ``x > T'`` or the lower bound). For each path only the
        loosest entering threshold per leaving threshold is needed: with the chain cubes,
        tighter ones are covered. Returns False when *limit* cut the search short.
        """
        return _CycleSearch(self, chains, ss, out, limit).run()


#: a search state of :class:`_CycleSearch`: (node, path weight, path, literals on it)
_PathState = tuple[int, int, list[int], list[Literal]]


class _CycleSearch:
    """The bounded enumeration of negative cycles behind :meth:`Theory._cycle_cubes`."""

    def __init__(self, theory: Theory, chains: Mapping[int, list[tuple[int, int]]], ss: list[int],
                 out: list[tuple[Literal, ...]], limit: int):
        self.chains = chains
        self.out = out
        self.limit = limit
        self.adj: dict[int, list[tuple[int, int, Literal]]] = {}
        for v in ss:
            for value in (True, False):
                s, t, w = theory.edge(v, value)
                self.adj.setdefault(s, []).append((t, w, (v, value)))
        self.cols = sorted(set(self.adj) | {t for es in self.adj.values() for t, _, _ in es})
        self.budget = limit * 20
        self.count = 0

    def enter_options(self, c: int) -> list[tuple[int, Literal | None]]:
        """Edges z -> c: x_c <= T literals, or the upper bound 1023."""
        opts: list[tuple[int, Literal | None]] = [(t, (v, False)) for t, v in self.chains.get(c, [])]
        return opts + [(RAW_MAX, None)]

    def leave_options(self, c: int) -> list[tuple[int, Literal | None]]:
        """Edges c -> z: x_c > T literals (weight -(T+1)), or the lower bound (0)."""
        opts: list[tuple[int, Literal | None]] = [(-(t + 1), (v, True)) for t, v in self.chains.get(c, [])]
        return opts + [(0, None)]

    def emit(self, lits: list[Literal]) -> bool:
        """Add one cube; False once *limit* cubes were added."""
        self.out.append(tuple(lits))
        self.count += 1
        return self.count < self.limit

    def run(self) -> bool:
        """DFS over simple paths from each sensor node; False when the budget or limit ran out."""
        for start in self.cols:
            # simple paths start -> ... (sensor nodes only), tracking used atoms
            stack: list[_PathState] = [(start, 0, [start], [])]
            while stack:
                self.budget -= 1
                if self.budget < 0:
                    return False
                node, weight, path, lits = stack.pop()
                used = {v for v, _ in lits}
                if lits and not self._close_through_zero(start, node, weight, lits, used):
                    return False
                if not self._extend(stack, start, (node, weight, path, lits), used):
                    return False
        return True

    def _best_entry(self, start: int, weight: int, lw: int, used: set[int]) -> tuple[int, Literal | None] | None:
        """The loosest entry into *start* that closes a negative cycle with this path and exit."""
        best = None
        for ew, elit in self.enter_options(start):
            if ew + weight + lw < 0 and (elit is None or elit[0] not in used):
                if best is None or ew > best[0]:
                    best = (ew, elit)
        return best

    def _close_through_zero(self, start: int, node: int, weight: int, lits: list[Literal],
                            used: set[int]) -> bool:
        """Emit the cycles z -> start ... node -> z of this path; False when *limit* was hit.

        Leaving options go from the loosest (the lower bound) to the tightest; each allows a
        looser entry, and only a change of the best entry gives a cube not covered by an
        earlier one together with the chain cubes (the Pareto frontier).
        """
        last_entry: Literal | None | str = "none"
        for lw, llit in sorted(self.leave_options(node), key=lambda o: -o[0]):
            if llit is not None and llit[0] in used:
                continue
            best = self._best_entry(start, weight, lw, used)
            if best is None or best[1] == last_entry:
                continue
            last_entry = best[1]
            extra = [x for x in (best[1], llit) if x is not None]
            if not self.emit(lits + extra):
                return False
        return True

    def _extend(self, stack: list[_PathState], start: int, state: _PathState, used: set[int]) -> bool:
        """Push the path's extensions by one edge; emit the cycles closing back on *start*."""
        node, weight, path, lits = state
        for t, w, lit in self.adj.get(node, []):
            if lit[0] in used:
                continue
            if t == start:
                if weight + w < 0 and start == min(path) and not self.emit(lits + [lit]):
                    return False
                continue
            if t in path:
                continue
            stack.append((t, weight + w, path + [t], lits + [lit]))
        return True


#: bounds of one reading: (lowest, highest) raw value
Bounds = tuple[int, int]


def reading_bounds(literals: Iterable[tuple[Atom, bool]],
                   base: Mapping[int, Bounds] | None = None) -> dict[int, Bounds] | None:
    """The tightest bounds on each reading that atom literals imply, or None when they clash.

    Takes ``(atom, value)`` pairs and optional starting bounds per column; returns
    ``{column: (lo, hi)}`` for every column they mention (``lo <= raw[column] <= hi`` whenever
    every literal holds). The literals are the difference constraints of the module docstring
    and the bounds their shortest paths to and from the zero node (Floyd-Warshall: a gate's
    literals span a handful of columns), so ``raw[a] > raw[b]`` and ``raw[b] > 500`` give
    ``raw[a] >= 502``.
    """
    base = dict(base or {})
    edges: list[tuple[int, int, int]] = []
    cols = set(base)
    for atom, value in literals:
        cols.update(atom.cols)
        edges.append(literal_edge(atom, value))
    nodes = [ZERO, *sorted(cols)]
    inf = float("inf")
    dist = {(u, v): (0 if u == v else inf) for u in nodes for v in nodes}
    for c in cols:
        lo, hi = base.get(c, (0, RAW_MAX))
        dist[ZERO, c] = min(dist[ZERO, c], hi)
        dist[c, ZERO] = min(dist[c, ZERO], -lo)
    for s, t, w in edges:
        dist[s, t] = min(dist[s, t], w)
    for k in nodes:
        for i in nodes:
            dik = dist[i, k]
            if dik == inf:
                continue
            for j in nodes:
                if dik + dist[k, j] < dist[i, j]:
                    dist[i, j] = dik + dist[k, j]
    if any(dist[v, v] < 0 for v in nodes):
        return None
    return {c: (int(-dist[c, ZERO]), int(dist[ZERO, c])) for c in sorted(cols)}
