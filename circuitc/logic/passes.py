"""Optimisation passes over the atom-level AIG; each returns a new AIG.

The passes, in the order :func:`optimize` runs them:

``strash``
    structural hashing and constant folding (what lowering already does), then cleanup.
``absorb_implied``
    each AND, expanded through its AND fanins, loses the atom leaves another leaf implies
    under the theory (``s > 0.9 AND s > 0.5`` is ``s > 0.9``; ``OR`` likewise, as an AND of
    complements), and is false when two leaves clash; kept when smaller. Run again on the
    best candidate at the end. Cheap and free of the BDD limits below, so wide ANDs and ORs of
    many thresholds shrink before the BDD passes see them.
care sets (:class:`CareSets`)
    per output, the BDD of every atom combination some reading produces over the atoms of its
    cone: the complement of the theory's don't-care cubes (state and cut inputs are free).
``dc_resynthesis``
    each output is resynthesised top-down over its AND/OR structure. At a node with function
    f and care set c (the theory's care set, narrowed by the node's context: inside
    ``AND(a, b)`` the child a only matters where b is true), two forms compete:

    * flat: an irredundant SOP of some g with ``f & c <= g <= f | ~c`` (Minato-Morreale ISOP
      from the BDD, for f and for ``~f``), improved by espresso (on-set cubes plus the exact
      don't-care cubes over the cover's atoms) when small, then factored
      (:mod:`circuitc.logic.factor`);
    * structural: the node's AND supergate kept, each child resynthesised under the care set
      ``c & (the other children)``, using the already-resynthesised version of the earlier
      children, which keeps the whole exact on c.

    The form with fewer two-input gates wins.
by parts (:func:`resynthesize`)
    when a node's BDD passes ``flat_bdd`` nodes it becomes a cut point, a free input of the
    part above it; each part and each cut definition is resynthesised on its own and the parts
    are composed back (:func:`cut_points`, :func:`partition`, :func:`compose`). So a deep tree
    whose flat form explodes keeps a multi-level form, and BDDs stay small. An output that
    still outgrows its manager is retried with smaller parts.
``multi_output_flat``
    for circuits with several outputs over few atoms, one multi-output espresso run over all
    outputs together (shared cubes), factored per output: a candidate for the whole circuit.
``share_ands``
    AND supergates rebuilt by greedy common-pair extraction, across outputs too.
``best``
    the candidate with the fewest AND nodes, never worse than the strashed input, after
    ``absorb_implied`` once more.

Everything is exact on the care set: the result agrees with the input on every atom
combination some sensor reading produces, for every state.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Generator, Sequence

from circuitc.logic.aig import Aig
from circuitc.logic.atoms import SensorAbove, SensorAboveSensor
from circuitc.logic.bdd import MAX_VARS, Bdd, BddOverflow
from circuitc.logic.factor import Expr, build, factor, literals
from circuitc.logic.minimize import espresso_cover
from circuitc.logic.theory import Theory
from circuitc.logic.trampoline import drive


@dataclass(frozen=True)
class Options:
    """Limits of the optimiser; the defaults keep a depth-13 tree with 80 atoms within seconds."""

    bdd_nodes: int = 200_000          # per manager
    care_nodes: int = 5_000           # the care set stops taking cubes past this BDD size
    flat_cubes: int = 120             # largest ISOP cover tried as a flat form
    flat_bdd: int = 2_000             # flat forms are tried for functions with smaller BDDs
    context_bdd: int = 4_000          # a child's context is dropped when its care BDD gets larger
    espresso_vars: int = 20           # espresso runs on covers over at most this many atoms
    espresso_cubes: int = 80          # ... with at most this many on-set cubes
    dc_cube_limit: int = 5_000        # theory don't-care cubes enumerated per output
    multi_output_vars: int = 24       # the multi-output candidate: at most this many atoms
    multi_output_cubes: int = 150     # ... and this many cubes in all
    use_theory: bool = True           # False: plain Boolean optimisation (for comparisons)


@dataclass
class PassLog:
    """What the passes did: (pass name, AND nodes after it) in order, and notes."""

    steps: list[tuple[str, int]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class CutInput:
    """A cut point of :func:`partition`: the value of an inner node, a free input of a part."""

    index: int


def theory_of(aig: Aig) -> Theory:
    """Return the theory over the AIG's atom inputs (variable i = AIG input i; state and cut
    inputs must come after every atom)."""
    atoms = []
    for n in aig.inputs:
        key = aig.keys[n]
        if not isinstance(key, (SensorAbove, SensorAboveSensor)):
            break   # the state and cut inputs come after every atom
        atoms.append(key)
    return Theory(atoms)


# -- BDD helpers ----------------------------------------------------------------------------
def aig_bdds(aig: Aig, bdd: Bdd, roots: Sequence[int] | None = None) -> list[int | None]:
    """BDD per node of *aig* in the cones of *roots* (default: the outputs); input i is BDD
    variable i. None for nodes past the manager's limit (and for nodes outside the cones)."""
    val: list[int | None] = [None] * aig.size
    val[0] = 0
    for i, n in enumerate(aig.inputs):
        val[n] = bdd.ithvar(i)
    mark = aig.reachable(roots)
    for n in range(aig.size):
        if mark[n] and aig.is_and(n):
            a, b = aig.f0[n], aig.f1[n]
            va, vb = val[a >> 1], val[b >> 1]
            if va is None or vb is None:
                continue
            try:
                if a & 1:
                    va = bdd.not_(va)
                if b & 1:
                    vb = bdd.not_(vb)
                val[n] = bdd.and_(va, vb)
            except BddOverflow:
                val[n] = None
    return val


class CareSets:
    """The theory's care set over a set of atom variables, as BDDs, computed once per set.

    The care set is the complement of the union of the theory's don't-care cubes lying within
    the variables. Cubes are conjoined shortest first (one-sensor chains, then ever longer
    cycles); once the BDD would pass ``options.care_nodes`` the remaining cubes are left out,
    which only shrinks the don't-care set (:meth:`get` then reports it incomplete). The sets
    live in a manager of their own and are copied into the caller's.
    """

    def __init__(self, theory: Theory, options: Options):
        self.theory = theory
        self.options = options
        self.bdd = Bdd(len(theory.atoms), limit=max(options.bdd_nodes, 4 * options.care_nodes))
        self.cache: dict[frozenset, tuple[int, bool]] = {}

    def get(self, variables: set[int], target: Bdd) -> tuple[int, bool]:
        """Return ``(care, complete)`` for *variables*, as a node of the manager *target*."""
        if not self.options.use_theory:
            return 1, True
        atoms = frozenset(v for v in variables if v < len(self.theory.atoms))
        hit = self.cache.get(atoms)
        if hit is None:
            hit = self._build(atoms)
            self.cache[atoms] = hit
        care, complete = hit
        return (care if target is self.bdd else target.import_from(self.bdd, care)), complete

    def _build(self, atoms: frozenset) -> tuple[int, bool]:
        bdd = self.bdd
        cover = self.theory.dc_cubes(atoms, limit=self.options.dc_cube_limit)
        complete = cover.complete
        care = checked = 1
        cubes = sorted(cover.cubes, key=len)
        for k, cube in enumerate(cubes):
            try:
                care = bdd.and_(care, bdd.not_(bdd.cube(cube)))
            except BddOverflow:
                return checked, False
            if k % 16 == 15 or k == len(cubes) - 1:   # sizes are costly to take: every 16 cubes
                if bdd.size([care]) > self.options.care_nodes:
                    return checked, False
                checked = care
        return checked, complete


def negate_expr(expr: Expr) -> Expr:
    """The complement of a factored form, by De Morgan (literals negated), iteratively."""
    stack: list[tuple[Expr, bool]] = [(expr, False)]
    out: list[Expr] = []
    while stack:
        e, done = stack.pop()
        kind = e[0]
        if kind == "const":
            out.append(("const", not e[1]))
        elif kind == "lit":
            out.append(("lit", e[1] ^ 1))
        elif not done:
            stack.append((e, True))
            stack.extend((c, False) for c in reversed(e[1]))
        else:
            n = len(e[1])
            kids = tuple(out[-n:])
            del out[-n:]
            out.append(("or" if kind == "and" else "and", kids))
    return out[0]


def expr_cost(expr: Expr) -> int:
    """Two-input gates of a factored form without sharing: literals - 1 (0 for a literal)."""
    return max(0, literals(expr) - 1)


# -- the resynthesis ------------------------------------------------------------------------
#: a resynthesised form: (gate cost, factored form, its BDD or None when it had no room)
Candidate = tuple[int, Expr, int | None]
#: the generator of :meth:`_Resynth.run`: yields requests (literal, care), receives and
#: returns candidates
Resynthesis = Generator[tuple[int, int], Candidate, Candidate]


class _Resynth:
    """Top-down don't-care resynthesis (see ``dc_resynthesis`` in the module docstring)."""

    def __init__(self, aig: Aig, bdd: Bdd, node_bdd: list[int | None], options: Options):
        self.aig = aig
        self.bdd = bdd
        self.node_bdd = node_bdd
        self.options = options
        self.memo: dict[tuple[int, int], Candidate] = {}
        self.pos = aig.input_index()
        self._sizes: dict[int, int] = {}

    def lit_bdd(self, lit: int) -> int | None:
        """The BDD of an AIG literal (None when its node had no room)."""
        f = self.node_bdd[lit >> 1]
        if f is None:
            return None
        return self.bdd.not_(f) if lit & 1 else f

    def supergate(self, node: int) -> list[int]:
        """Fanin literals of the AND supergate rooted at *node* (non-complemented AND fanins expanded)."""
        leaves: list[int] = []
        stack = [self.aig.f1[node], self.aig.f0[node]]
        while stack:
            l = stack.pop()
            if not (l & 1) and self.aig.is_and(l >> 1):
                stack.append(self.aig.f1[l >> 1])
                stack.append(self.aig.f0[l >> 1])
            else:
                leaves.append(l)
        return leaves

    def size(self, f: int) -> int:
        """BDD size of *f*, cached."""
        n = self._sizes.get(f)
        if n is None:
            n = self._sizes[f] = self.bdd.size([f])
        return n

    def flat(self, f: int, care: int, bound: int | None = None) -> tuple[int, Expr, int] | None:
        """The best flat form of f on *care* (from f or from ~f) costing less than *bound*,
        or None past the limits.

        A factored form reads each atom of its cover at least once, so a cover over k atoms
        costs at least k - 1 gates: covers that cannot beat *bound* are not factored.
        """
        bdd, opts = self.bdd, self.options
        best = None
        notcare = bdd.not_(care)
        for neg in (False, True):
            g = bdd.not_(f) if neg else f
            gbdd: int | None
            try:
                cubes, gbdd = bdd.isop(bdd.and_(g, care), bdd.or_(g, notcare), max_cubes=opts.flat_cubes)
            except BddOverflow:
                continue
            cubes = [tuple(c) for c in cubes]
            limit = bound if best is None else min(best[0], bound if bound is not None else best[0])
            if limit is not None and len({l >> 1 for c in cubes for l in c}) - 1 >= limit:
                continue
            if 1 < len(cubes) <= opts.espresso_cubes:
                better = self.espresso(cubes, notcare)
                if better is not None and sum(map(len, better)) < sum(map(len, cubes)):
                    cubes, gbdd = better, None
            expr = factor(cubes)
            if gbdd is None:
                gbdd = self.expr_bdd(expr)
            if neg:
                expr = negate_expr(expr)
                gbdd = bdd.not_(gbdd)
            cand = (expr_cost(expr), expr, gbdd)
            if best is None or cand[0] < best[0]:
                best = cand
        return best

    def espresso(self, cubes: list[tuple[int, ...]], notcare: int) -> list[tuple[int, ...]] | None:
        """Espresso on a cover with the don't-cares over the cover's own atoms, or None.

        The don't-care set handed over is exact for functions of those atoms: the points all
        of whose extensions lie outside the care set (a universal quantification).
        """
        sup = {l >> 1 for c in cubes for l in c}
        if len(sup) > self.options.espresso_vars:
            return None
        bdd = self.bdd
        others = set(range(bdd.nvars)) - sup
        try:
            dcs = bdd.forall(notcare, others) if others else notcare
            dc, _ = bdd.isop(dcs, dcs, max_cubes=4 * self.options.espresso_cubes)
        except BddOverflow:
            return None
        return [tuple(c) for c in espresso_cover([cubes], [tuple(c) for c in dc])[0]]

    def expr_bdd(self, expr: Expr) -> int:
        """The BDD of a factored form."""
        bdd = self.bdd
        stack: list[tuple[Expr, bool]] = [(expr, False)]
        out: list[int] = []
        while stack:
            e, done = stack.pop()
            kind = e[0]
            if kind == "const":
                out.append(1 if e[1] else 0)
            elif kind == "lit":
                out.append(bdd.literal(e[1] >> 1, not (e[1] & 1)))
            elif not done:
                stack.append((e, True))
                stack.extend((c, False) for c in reversed(e[1]))
            else:
                n = len(e[1])
                kids = out[-n:]
                del out[-n:]
                acc = 1 if kind == "and" else 0
                for k in kids:
                    acc = bdd.and_(acc, k) if kind == "and" else bdd.or_(acc, k)
                out.append(acc)
        return out[0]

    def original_expr(self, lit: int) -> Expr:
        """The AIG cone of *lit* as a factored form (a tree; no optimisation)."""
        aig = self.aig
        stack: list[tuple[int, bool]] = [(lit, False)]
        out: list[Expr] = []
        while stack:
            l, done = stack.pop()
            n = l >> 1
            if n == 0:
                out.append(("const", bool(l & 1)))
            elif not aig.is_and(n):
                out.append(("lit", 2 * self.pos[n] + (l & 1)))
            elif not done:
                stack.append((l, True))
                stack.append((aig.f1[n], False))
                stack.append((aig.f0[n], False))
            else:
                b, a = out.pop(), out.pop()
                e = ("and", (a, b))
                out.append(negate_expr(e) if l & 1 else e)
        return out[0]

    def run(self, lit: int, care: int) -> Resynthesis:
        """Generator form of the resynthesis of literal *lit* under *care* (see :func:`~circuitc.logic.trampoline.drive`).

        Yields ``(literal, care)`` requests for children and receives their results; returns
        ``(cost, expr, bdd)``.
        """
        f = self.lit_bdd(lit)
        if f is None:
            expr = self.original_expr(lit)
            return (expr_cost(expr), expr, None)
        key = (f, care)
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        result = yield from self._resynth(lit, f, care)
        self.memo[key] = result
        return result

    def _resynth(self, lit: int, f: int, care: int) -> Generator[tuple[int, int], Candidate, Candidate]:
        """The best form of *lit* (BDD *f*) under *care*: a constant or literal when the care set
        allows, else the cheaper of the structural and the flat form (the cone as it is when
        neither fits the limits)."""
        bdd = self.bdd
        node = lit >> 1
        if bdd.and_(f, care) == 0:
            return (0, ("const", False), 0)
        if bdd.and_(bdd.not_(f), care) == 0:
            return (0, ("const", True), 1)
        if not self.aig.is_and(node):
            return (0, ("lit", 2 * self.pos[node] + (lit & 1)), f)
        structural = yield from self._structural(lit, care)
        bound = structural[0] if structural is not None else None
        best: Candidate | None = self.flat(f, care, bound) if self.size(f) <= self.options.flat_bdd else None
        if structural is not None and (best is None or structural[0] <= best[0]):
            best = structural
        if best is None:
            expr = self.original_expr(lit)
            best = (expr_cost(expr), expr, f)
        return best

    def _structural(self, lit: int, care: int) -> Generator[tuple[int, int], Candidate, Candidate | None]:
        """The AND supergate of *lit* with each child resynthesised under the care set narrowed
        by its siblings, or None when a child's BDD had no room."""
        bdd = self.bdd
        kids = self.supergate(lit >> 1)
        kid_f = [self.lit_bdd(k) for k in kids]
        current: list[int] = [k for k in kid_f if k is not None]
        if len(current) != len(kid_f):
            return None
        # the smallest children first: the large ones then see the most context
        order = sorted(range(len(kids)), key=lambda i: self.size(current[i]))
        parts: list[Expr] = []
        for i in order:
            others = 1
            for j in range(len(kids)):
                if j != i:
                    others = bdd.and_(others, current[j])
            narrowed = bdd.and_(care, others)
            if narrowed != care and self.size(narrowed) > self.options.context_bdd:
                narrowed = care   # a larger care set is always safe, just less free
            sub = yield (kids[i], narrowed)
            assert sub[2] is not None   # a child of a node with a BDD has one too
            current[i] = sub[2]
            parts.append(sub[1])
        cost, expr, g = self._and_of_parts(parts, current)
        if lit & 1:
            return (cost, negate_expr(expr), bdd.not_(g))
        return (cost, expr, g)

    def _and_of_parts(self, parts: list[Expr], bdds: list[int]) -> tuple[int, Expr, int]:
        """The AND of resynthesised children (forms *parts*, BDDs *bdds*): constant parts
        folded; its cost, form and BDD."""
        if any(p == ("const", False) for p in parts):
            return 0, ("const", False), 0
        g = self.bdd.and_many(bdds)
        parts = [p for p in parts if p != ("const", True)]
        cost = sum(expr_cost(p) for p in parts) + max(0, len(parts) - 1)
        expr: Expr = ("and", tuple(parts)) if len(parts) > 1 else (parts[0] if parts else ("const", True))
        return cost, expr, g



def dc_resynthesis(aig: Aig, theory: Theory, options: Options = Options(), log: PassLog | None = None,
                   cares: CareSets | None = None, report: bool = False):
    """Resynthesise every output under the theory's care set (see the module docstring).

    Each output gets the care set over the atoms of its own cone, so a multi-output circuit
    never pays for the theory of atoms an output does not read. Returns the new AIG, or with
    *report* ``(aig, number of outputs that kept their structure for lack of BDD room)``.
    """
    if len(aig.inputs) > MAX_VARS:
        if log:
            log.notes.append(f"dc_resynthesis skipped: {len(aig.inputs)} inputs (at most {MAX_VARS})")
        return (aig, 0) if report else aig
    failed = 0
    cares = cares or CareSets(theory, options)
    sup = aig.supports()
    new, m = aig.fresh_like()
    lit_of = [new.inputs[i] << 1 for i in range(len(aig.inputs))]
    outs = []
    for lit in aig.outputs:
        # a fresh manager per output: what one output's search leaves behind is dropped
        bdd = Bdd(len(aig.inputs), limit=options.bdd_nodes)
        node_bdd = aig_bdds(aig, bdd, roots=[lit])
        rs = _Resynth(aig, bdd, node_bdd, options)
        variables = {i for i in range(len(aig.inputs)) if sup[lit >> 1] >> i & 1}
        try:
            care, complete = cares.get(variables, bdd)
            if not complete and log:
                log.notes.append("theory don't-care cover truncated for an output (sound, less reduction)")
            _, expr, _ = drive(rs.run, lit, care)
        except BddOverflow:
            expr = rs.original_expr(lit)
            failed += 1
            if log:
                log.notes.append("BDD limit reached; an output kept its structure")
        outs.append(build(new, expr, lit_of))
    new.outputs = outs
    return (new.cleanup(), failed) if report else new.cleanup()


def multi_output_flat(aig: Aig, theory: Theory, options: Options = Options(),
                      cares: CareSets | None = None) -> Aig | None:
    """One multi-output espresso run over all outputs; None when a cover passes the limits."""
    if len(aig.outputs) < 2:
        return None
    sup = aig.supports()
    union = 0
    for lit in aig.outputs:
        union |= sup[lit >> 1]
    variables = {i for i in range(len(aig.inputs)) if union >> i & 1}
    if len(variables) > options.multi_output_vars:
        return None
    bdd = Bdd(len(aig.inputs), limit=options.bdd_nodes)
    try:
        cares = cares or CareSets(theory, options)
        care, _ = cares.get(variables, bdd)
        node_bdd = aig_bdds(aig, bdd)
        notcare = bdd.not_(care)
        onsets = []
        total = 0
        for lit in aig.outputs:
            f = node_bdd[lit >> 1]
            if f is None:
                return None
            if lit & 1:
                f = bdd.not_(f)
            cubes, _ = bdd.isop(bdd.and_(f, care), bdd.or_(f, notcare), max_cubes=options.multi_output_cubes)
            total += len(cubes)
            if total > options.multi_output_cubes:
                return None
            onsets.append([tuple(c) for c in cubes])
        others = set(range(bdd.nvars)) - variables
        dcs = bdd.forall(notcare, others) if others else notcare
        dc, _ = bdd.isop(dcs, dcs, max_cubes=4 * options.multi_output_cubes)
    except BddOverflow:
        return None
    covers = espresso_cover(onsets, [tuple(c) for c in dc])
    new, _ = aig.fresh_like()
    lit_of = [new.inputs[i] << 1 for i in range(len(aig.inputs))]
    new.outputs = [build(new, factor(c), lit_of) for c in covers]
    return new.cleanup()


#: supergates with more atom leaves than this are left as they are by absorb_implied
ABSORB_MAX_LEAVES = 400


def absorb_implied(aig: Aig, theory: Theory) -> Aig:
    """Drop from each AND supergate the atom leaves another leaf implies under the theory.

    In ``a AND b`` with ``a => b`` for every sensor reading (``s > 0.9`` implies ``s > 0.5``;
    as literals, ``NOT s > 0.5`` implies ``NOT s > 0.9``, which thins ORs the same way), b
    adds nothing; a supergate holding two leaves no reading makes true together is false. Each
    pair is decided exactly (:meth:`Theory.feasible`). Cheap next to the BDD passes and
    independent of their size limits, so wide supergates of evolved trees (hundreds of
    thresholds on a few sensors) shrink before those passes see them. Returns a new AIG,
    equal to *aig* wherever the theory holds.
    """
    n_atoms = len(theory.atoms)
    var_of = {node: i for i, node in enumerate(aig.inputs[:n_atoms])}
    roots, leaves = aig.supergates()
    new, m = aig.fresh_like()

    def lit_of(lit: int) -> int:
        return m[lit >> 1] ^ (lit & 1)

    for r in roots:
        kept = _implied_dropped(theory, var_of, _conjuncts(aig, r) or list(leaves[r]))
        m[r] = 0 if kept is None else new.and_many(lit_of(lit) for lit in kept)
    new.outputs = [lit_of(lit) for lit in aig.outputs]
    return new.cleanup()


def _implied_dropped(theory: Theory, var_of: dict[int, int], kept: list[int]) -> list[int] | None:
    """The leaves of one supergate without those another atom leaf implies, or None when two
    atom leaves are never true together (the supergate is false)."""
    atom_leaves = [(i, lit) for i, lit in enumerate(kept) if (lit >> 1) in var_of]
    if not 1 < len(atom_leaves) <= ABSORB_MAX_LEAVES:
        return kept
    lits = {i: (var_of[lit >> 1], not (lit & 1)) for i, lit in atom_leaves}
    drop: set[int] = set()
    cols = {i: _columns(theory.atoms[lits[i][0]]) for i, _ in atom_leaves}
    for i, _ in atom_leaves:
        if i in drop:
            continue
        for j, _ in atom_leaves:
            if j == i or j in drop or not cols[i] & cols[j]:
                continue  # atoms on disjoint sensors never decide one another
            together, implies = _pair(theory, lits[i], lits[j])
            if not together:
                return None
            if implies:  # a implies b: b adds nothing
                drop.add(j)
    return [lit for i, lit in enumerate(kept) if i not in drop]


def share_ands(aig: Aig) -> Aig:
    """Rebuild the AND supergates so that literal pairs common to several are built once.

    Greedy common-pair extraction: the pair of leaves found together in the most supergates
    becomes one AND node, repeatedly; what is left of each supergate is combined lowest level
    first. Never adds AND nodes (a supergate of k leaves still costs k - 1, minus the pairs it
    shares), and folds supergates holding a literal and its complement to false.
    """
    roots, leaves = aig.supergates()
    groups = _supergate_symbols(roots, leaves)
    pairs = _extract_pairs(groups)
    new, m = aig.fresh_like()
    level: dict[int, int] = {}
    symbols = _PairLiterals(new, m, pairs)
    for r in roots:
        lits = [symbols.literal(x) for x in sorted(groups[r])]
        m[r] = _combine_by_level(new, level, lits)
    new.outputs = [symbols.old_literal(l) for l in aig.outputs]
    return new.cleanup()


#: a symbol of :func:`share_ands`: ("c", constant literal), ("l", old literal) or ("p", pair id)
_Symbol = tuple[str, int]


def _supergate_symbols(roots: Sequence[int], leaves: dict[int, list[int]]) -> dict[int, set[_Symbol]]:
    """Each supergate's leaves as symbols; one holding a literal and its complement (or the
    constant 0) becomes the constant 0, an empty one the constant 1."""
    groups: dict[int, set[_Symbol]] = {}
    for r in roots:
        lits = set(leaves[r])
        if any(l ^ 1 in lits for l in lits) or 0 in lits:
            groups[r] = {("c", 0)}
            continue
        lits.discard(1)
        groups[r] = {("l", l) for l in lits} if lits else {("c", 1)}
    return groups


def _pair_counts(groups: dict[int, set[_Symbol]]) -> dict[tuple[_Symbol, _Symbol], int]:
    """How many groups hold each pair of symbols."""
    count: dict[tuple[_Symbol, _Symbol], int] = {}
    for g in groups.values():
        items = sorted(g)
        if len(items) < 2:
            continue
        for i in range(len(items)):
            for j in range(i + 1, len(items)):
                key = (items[i], items[j])
                count[key] = count.get(key, 0) + 1
    return count


def _extract_pairs(groups: dict[int, set[_Symbol]]) -> list[tuple[_Symbol, _Symbol]]:
    """Greedily replace the pair found in the most groups (two at least) by a new pair symbol,
    in place; return the pairs, pair k standing for symbol ("p", k)."""
    pairs: list[tuple[_Symbol, _Symbol]] = []
    while True:
        count = _pair_counts(groups)
        if not count:
            break
        key, best = max(count.items(), key=lambda kv: (kv[1], kv[0]))
        if best < 2:
            break
        sym = ("p", len(pairs))
        pairs.append(key)
        a, b = key
        for g in groups.values():
            if a in g and b in g:
                g.discard(a)
                g.discard(b)
                g.add(sym)
    return pairs


class _PairLiterals:
    """Literals of :func:`share_ands` symbols in the new AIG, each pair's AND built once."""

    def __init__(self, new: Aig, m: list[int], pairs: list[tuple[_Symbol, _Symbol]]):
        self.new = new
        self.m = m
        self.pairs = pairs
        self.pair_lit: dict[int, int] = {}

    def old_literal(self, l: int) -> int:
        """The new AIG's literal of an old literal."""
        return self.m[l >> 1] ^ (l & 1)

    def literal(self, sym: _Symbol) -> int:
        """The literal of *sym*, building the ANDs of a pair (and of the pairs within it)."""
        kind = sym[0]
        if kind == "c":
            return sym[1]
        if kind == "l":
            return self.old_literal(sym[1])
        k = sym[1]
        if k not in self.pair_lit:
            self._build_pair(k)
        return self.pair_lit[k]

    def _build_pair(self, k: int) -> None:
        pair_lit = self.pair_lit
        stack = [k]
        while stack:
            top = stack[-1]
            if top in pair_lit:
                stack.pop()
                continue
            a, b = self.pairs[top]
            pending = [x[1] for x in (a, b) if x[0] == "p" and x[1] not in pair_lit]
            if pending:
                stack.extend(pending)
                continue
            la = self.old_literal(a[1]) if a[0] == "l" else pair_lit[a[1]]
            lb = self.old_literal(b[1]) if b[0] == "l" else pair_lit[b[1]]
            pair_lit[top] = self.new.and_(la, lb)
            stack.pop()


def _combine_by_level(new: Aig, level: dict[int, int], lits: list[int]) -> int:
    """The AND of *lits*, always joining the two lowest-level literals first (1 when empty)."""
    lev = [(_lit_level(new, level, l), l) for l in lits]
    while len(lev) > 1:
        lev.sort()
        (_, a), (_, b) = lev[0], lev[1]
        c = new.and_(a, b)
        lev = lev[2:] + [(_lit_level(new, level, c), c)]
    return lev[0][1] if lev else 1


def _lit_level(aig: Aig, level: dict[int, int], lit: int) -> int:
    n = lit >> 1
    if not aig.is_and(n):
        return 0
    hit = level.get(n)
    if hit is None:
        stack = [n]
        while stack:
            t = stack[-1]
            if t in level:
                stack.pop()
                continue
            kids = [k >> 1 for k in (aig.f0[t], aig.f1[t]) if aig.is_and(k >> 1) and (k >> 1) not in level]
            if kids:
                stack.extend(kids)
                continue
            level[t] = 1 + max(level.get(aig.f0[t] >> 1, 0), level.get(aig.f1[t] >> 1, 0))
            stack.pop()
        hit = level[n]
    return hit


def cut_points(aig: Aig, limit: int, nodes: int) -> list[int] | None:
    """AND nodes to cut so that every part's BDDs stay under *limit* nodes, topologically.

    Walks the AIG building BDDs; a node whose BDD passes *limit* becomes a cut point: above it
    the node is a fresh variable. Returns None when no cut is needed; raises
    :class:`BddOverflow` when even the parts outgrow a manager of *nodes* nodes.
    """
    mark = aig.reachable()
    n_cuts = sum(1 for n in range(aig.size) if mark[n] and aig.is_and(n))
    if len(aig.inputs) + n_cuts > MAX_VARS:
        n_cuts = MAX_VARS - len(aig.inputs)
    bdd = Bdd(len(aig.inputs) + max(n_cuts, 0), limit=nodes)
    val: list[int] = [0] * aig.size
    for i, n in enumerate(aig.inputs):
        val[n] = bdd.ithvar(i)
    cuts: list[int] = []
    for n in range(aig.size):
        if not (mark[n] and aig.is_and(n)):
            continue
        a, b = aig.f0[n], aig.f1[n]
        va = bdd.not_(val[a >> 1]) if a & 1 else val[a >> 1]
        vb = bdd.not_(val[b >> 1]) if b & 1 else val[b >> 1]
        f = bdd.and_(va, vb)
        if bdd.size([f]) > limit:
            if len(aig.inputs) + len(cuts) >= bdd.nvars:
                raise BddOverflow("too many cut points")
            f = bdd.ithvar(len(aig.inputs) + len(cuts))
            cuts.append(n)
        val[n] = f
    return cuts or None


def partition(aig: Aig, cuts: Sequence[int]) -> Aig:
    """The AIG with each cut node replaced by a :class:`CutInput`, whose definition (over the
    atoms, state and lower cut inputs) becomes an extra output after the original ones."""
    new, m = aig.fresh_like()
    cut_index = {n: k for k, n in enumerate(cuts)}
    cut_lit = [new.add_input(CutInput(k)) for k in range(len(cuts))]
    defs = []
    mark = aig.reachable()
    for n in range(aig.size):
        if mark[n] and aig.is_and(n):
            a, b = aig.f0[n], aig.f1[n]
            lit = new.and_(m[a >> 1] ^ (a & 1), m[b >> 1] ^ (b & 1))
            if n in cut_index:
                defs.append(lit)
                lit = cut_lit[cut_index[n]]
            m[n] = lit
    new.outputs = [m[l >> 1] ^ (l & 1) for l in aig.outputs] + defs
    return new


def compose(parts: Aig, n_outputs: int, template: Aig) -> Aig:
    """Undo :func:`partition`: substitute every cut definition for its cut input."""
    new, _ = template.fresh_like()
    m = [-1] * parts.size
    m[0] = 0
    pos = 0
    cut_nodes: list[int] = []
    for n in parts.inputs:
        key = parts.keys[n]
        if isinstance(key, CutInput):
            cut_nodes.append(n)
        else:
            m[n] = new.inputs[pos] << 1
            pos += 1
    defs = parts.outputs[n_outputs:]
    for node, lit in zip(cut_nodes, defs):   # a definition only reads lower cuts
        (m[node],) = parts.copy_into(new, m, [lit])
    new.outputs = parts.copy_into(new, m, parts.outputs[:n_outputs])
    return new.cleanup()


def resynthesize(aig: Aig, theory: Theory, options: Options, log: PassLog, cares: "CareSets") -> Aig:
    """:func:`dc_resynthesis`, by parts when a function's BDD would explode.

    Nodes whose BDD passes ``options.flat_bdd`` nodes are cut (:func:`cut_points`); every
    part, the cut definitions included, is resynthesised on its own with the cut values as
    free inputs, and the parts are composed back. When an output still outgrows its BDD
    manager, the whole is tried again with parts a quarter the size (twice at most); the
    best result is kept.
    """
    best = aig
    flat = options.flat_bdd
    for _attempt in range(3):
        opts = replace(options, flat_bdd=flat, context_bdd=min(options.context_bdd, 2 * flat))
        try:
            cuts = cut_points(aig, opts.flat_bdd, opts.bdd_nodes)
        except BddOverflow:
            log.notes.append("too many parts for the BDD manager; resynthesis skipped")
            return best
        if cuts:
            log.notes.append(f"resynthesis by parts: {len(cuts)} cut points")
            parts = partition(aig, cuts)
            done, failed = dc_resynthesis(parts, theory, opts, log, cares, report=True)
            result = compose(done, len(aig.outputs), aig)
        else:
            result, failed = dc_resynthesis(aig, theory, opts, log, cares, report=True)
        if result.num_ands() < best.num_ands():
            best = result
        if not failed:
            break
        flat = max(50, flat // 4)
    return best


def optimize(aig: Aig, options: Options = Options(), log: PassLog | None = None) -> Aig:
    """Run the passes (module docstring) on an atom-level AIG; return the best AIG found."""
    log = log if log is not None else PassLog()
    theory = theory_of(aig)
    start = aig.cleanup()
    log.steps.append(("strash", start.num_ands()))
    candidates = [start]
    absorbed = absorb_implied(start, theory)
    log.steps.append(("absorb_implied", absorbed.num_ands()))
    if absorbed.num_ands() < start.num_ands():
        candidates.append(absorbed)
        start = absorbed
    if len(start.inputs) > MAX_VARS:
        log.notes.append(f"{len(start.inputs)} atom and state inputs (BDD passes take at most {MAX_VARS}): "
                         "structural hashing and AND sharing only")
        best = _absorbed(min([start, share_ands(start)], key=lambda a: (a.num_ands(), a.depth())), theory, log)
        log.steps.append(("best", best.num_ands()))
        return best
    cares = CareSets(theory, options)
    resyn = resynthesize(start, theory, options, log, cares)
    log.steps.append(("dc_resynthesis", resyn.num_ands()))
    candidates.append(resyn)
    again = resynthesize(resyn, theory, options, log, cares)
    log.steps.append(("dc_resynthesis", again.num_ands()))
    candidates.append(again)
    flat = multi_output_flat(start, theory, options, cares)
    if flat is not None:
        log.steps.append(("multi_output_flat", flat.num_ands()))
        candidates.append(flat)
    shared = [share_ands(c) for c in candidates]
    candidates += shared
    best = _absorbed(min(candidates, key=lambda a: (a.num_ands(), a.depth())), theory, log)
    log.steps.append(("best", best.num_ands()))
    return best


def _columns(atom) -> frozenset:
    return frozenset((atom.col,)) if isinstance(atom, SensorAbove) else frozenset((atom.col, atom.col2))


def _pair(theory: Theory, a: tuple[int, bool], b: tuple[int, bool]) -> tuple[bool, bool]:
    """``(a and b can hold together, a implies b)`` for two atom literals, exactly."""
    x, y = theory.atoms[a[0]], theory.atoms[b[0]]
    if isinstance(x, SensorAbove) and isinstance(y, SensorAbove):
        # one sensor s, thresholds 0 <= T < 1023: s > T1 and s <= T2 clash iff T1 >= T2
        t1, t2 = x.threshold, y.threshold
        if a[1] and b[1]:
            return True, t1 >= t2
        if not a[1] and not b[1]:
            return True, t1 <= t2
        if a[1]:
            return t1 < t2, False
        return t2 < t1, False
    return theory.feasible([a, b]), not theory.feasible([a, (b[0], not b[1])])


def _conjuncts(aig: Aig, root: int, limit: int = ABSORB_MAX_LEAVES) -> list[int] | None:
    """The distinct leaves of AND node *root* expanded through every non-complemented AND
    fanin, shared or not (so a wide AND built from shared pieces is seen whole); None past
    *limit* leaves."""
    seen: set[int] = set()
    out: list[int] = []
    stack = [aig.f1[root], aig.f0[root]]
    while stack:
        lit = stack.pop()
        if lit in seen:
            continue
        seen.add(lit)
        if not (lit & 1) and aig.is_and(lit >> 1):
            stack.append(aig.f1[lit >> 1])
            stack.append(aig.f0[lit >> 1])
        else:
            out.append(lit)
            if len(out) > limit:
                return None
    return out


def _absorbed(aig: Aig, theory: Theory, log: PassLog) -> Aig:
    """*aig* after :func:`absorb_implied` (its supergates are widest now), if that is smaller."""
    absorbed = absorb_implied(aig, theory)
    if absorbed.num_ands() < aig.num_ands():
        log.steps.append(("absorb_implied", absorbed.num_ands()))
        return absorbed
    return aig
