"""The compiled logic as readable expressions and as sympy Boolean expressions.

Atoms become sympy symbols named by their readable form (``IR2 > 531``), state bits ``q0``,
``q1``, ...; :func:`netlist_exprs` gives one sympy expression per output, :func:`latex_outputs`
their LaTeX (atoms typeset as comparisons), :func:`expression_strings` a plain infix form
(``(IR2 > 531) & ~(IR3 > 100)``) used in reports and the ``simplify`` command. The two text
forms are printed iteratively from the netlist, so any depth prints.

:func:`cross_check` compares espresso with sympy on small functions: for every output with at
most :data:`CROSS_CHECK_MAX_VARS` variables, sympy's ``simplify_logic(form="dnf")`` with the
theory's don't-cares (an expression: the OR of the infeasible cubes) and espresso's cover
(on-set cubes and the same don't-care cubes) must agree on every feasible point, and espresso
may use at most :data:`LITERAL_MARGIN` more literals than sympy. Sympy builds the prime
implicants (Quine-McCluskey) and picks a cover from them; espresso is a heuristic too, so the
margin is the slack allowed to it. Measured on 692 outputs of random small trees: espresso
never used more literals than sympy, and fewer in 5.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Callable

import sympy
from sympy.logic.boolalg import And, Not, Or, false, simplify_logic, true

from circuitc.logic.atoms import StateInput, lower
from circuitc.logic.netlist import GateInfo, GateKind, expression_strings  # noqa: F401  (re-exported)
from circuitc.logic.bdd import Bdd
from circuitc.logic.minimize import espresso_cover
from circuitc.logic.passes import aig_bdds
from circuitc.logic.theory import DcCover, Theory
from circuitc.tree.interpret import sensor_layout

#: cross-check only functions of at most this many variables (atoms and state bits)
CROSS_CHECK_MAX_VARS = 8
#: espresso may use this many more literals than sympy's exact DNF (heuristic slack)
LITERAL_MARGIN = 2


def _symbol(key, layout) -> sympy.Symbol:
    if isinstance(key, StateInput):
        return sympy.Symbol(f"q{key.slot}")
    return sympy.Symbol(key.label(layout))


def netlist_exprs(net) -> list:
    """One sympy Boolean expression per PROG output of a netlist, over atom and state symbols."""
    val: dict[int, object] = {}
    exprs: dict[GateKind, Callable[[GateInfo], object]] = {
        GateKind.DELAY: lambda g: sympy.Symbol(f"q{g.slot}"),
        GateKind.CONST: lambda g: true if g.value else false,
        GateKind.CMP: lambda g: sympy.Symbol(g.cmp_atom.label(net.layout)),
        GateKind.NOT: lambda g: Not(val[g.fanins[0]]),
        GateKind.AND: lambda g: And(*(val[f] for f in g.fanins)),
        GateKind.OR: lambda g: Or(*(val[f] for f in g.fanins)),
    }
    for g in net.topological():
        val[g.id] = exprs[g.kind](g)
    return [val[o] for o in net.outputs]


def latex_outputs(net) -> list[str]:
    """LaTeX of each output's expression (atoms typeset as comparisons).

    Written by the netlist's own iterative printer rather than ``sympy.latex``, so that a
    circuit of any depth prints (sympy's printer recurses).
    """
    return expression_strings(net, latex=True)


@dataclass(frozen=True)
class CrossCheck:
    """One output's comparison of espresso with sympy."""

    output: int
    variables: int
    espresso_literals: int
    sympy_literals: int
    agree: bool

    @property
    def within_margin(self) -> bool:
        """True when espresso uses at most LITERAL_MARGIN more literals than sympy."""
        return self.espresso_literals <= self.sympy_literals + LITERAL_MARGIN


def _dnf_literals(expr) -> int:
    if expr in (true, false):
        return 0
    terms = expr.args if isinstance(expr, Or) else (expr,)
    return sum(len(t.args) if isinstance(t, And) else 1 for t in terms)


def cross_check(tree, layout=None) -> list[CrossCheck]:
    """Compare espresso and sympy on each small output of *tree* (module docstring).

    Returns one :class:`CrossCheck` per output whose support has at most
    :data:`CROSS_CHECK_MAX_VARS` variables (others are skipped).
    """
    layout = layout or sensor_layout(tree)
    aig, n_out, _ = lower(tree, layout)
    keys = [aig.keys[n] for n in aig.inputs]
    atoms = [k for k in keys if not isinstance(k, StateInput)]
    theory = Theory(atoms)
    syms = [_symbol(k, layout) for k in keys]
    sup = aig.supports()
    bdd = Bdd(len(keys))
    node_bdd = aig_bdds(aig, bdd)
    results = []
    for o, lit in enumerate(aig.outputs[:n_out]):
        variables = [i for i in range(len(keys)) if sup[lit >> 1] >> i & 1]
        if len(variables) > CROSS_CHECK_MAX_VARS:
            continue
        f = node_bdd[lit >> 1]
        assert f is not None   # a small cone always fits the BDD
        f = bdd.not_(f) if lit & 1 else f
        cover = theory.dc_cubes([v for v in variables if v < len(atoms)])
        esp = _espresso_cubes(bdd, f, cover)
        expr = _aig_expr(aig, lit, syms)
        dontcare = Or(*(And(*(syms[v] if val else Not(syms[v]) for v, val in cube)) for cube in cover.cubes)) \
            if cover.cubes else None
        sym = simplify_logic(expr, form="dnf", force=True, dontcare=dontcare)
        agree = _agree(theory, len(atoms), variables, syms, esp, sym, expr)
        results.append(CrossCheck(o, len(variables), sum(len(c) for c in esp), _dnf_literals(sym), agree))
    return results


def _espresso_cubes(bdd: Bdd, f: int, cover: DcCover) -> list[tuple[int, ...]]:
    """Espresso's cover of *f* outside the infeasible cubes of *cover* (given as don't-cares)."""
    dc_lits = [tuple(2 * v + (0 if val else 1) for v, val in cube) for cube in cover.cubes]
    care = 1
    for c in cover.cubes:
        care = bdd.and_(care, bdd.not_(bdd.cube(c)))
    on, _ = bdd.isop(bdd.and_(f, care), bdd.or_(f, bdd.not_(care)))
    if not on:
        return []
    if () in on:
        return [()]
    return espresso_cover([[tuple(c) for c in on]], dc_lits)[0]


def _agree(theory: Theory, n_atoms: int, variables: list[int], syms: list, esp: list[tuple[int, ...]],
           sym, expr) -> bool:
    """True when espresso's cubes, sympy's DNF and the original expression agree on every
    feasible assignment of *variables*."""
    for point in product((False, True), repeat=len(variables)):
        assign = dict(zip(variables, point))
        if not theory.feasible([(v, b) for v, b in assign.items() if v < n_atoms]):
            continue
        ref = _eval_cubes(esp, assign)
        got = bool(sym.subs({syms[v]: b for v, b in assign.items()}))
        want = bool(expr.subs({syms[v]: b for v, b in assign.items()}))
        if not (ref == got == want):
            return False
    return True


def _eval_cubes(cubes, assign: dict[int, bool]) -> bool:
    return any(all(assign.get(l >> 1, False) == (not (l & 1)) for l in c) for c in cubes)


def _aig_expr(aig, lit: int, syms: list):
    pos = aig.input_index()
    val: dict[int, object] = {0: false}
    mark = aig.reachable([lit])
    for n in range(1, aig.size):
        if not mark[n]:
            continue
        if aig.is_and(n):
            a, b = aig.f0[n], aig.f1[n]
            va = Not(val[a >> 1]) if a & 1 else val[a >> 1]
            vb = Not(val[b >> 1]) if b & 1 else val[b >> 1]
            val[n] = And(va, vb)
        else:
            val[n] = syms[pos[n]]
    e = val[lit >> 1]
    return Not(e) if lit & 1 else e
