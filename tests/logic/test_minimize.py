"""The BDD package, ISOP, espresso on cube covers, factoring, and the AIG."""

import itertools
import random

import pytest

from circuitc.logic.aig import Aig
from circuitc.logic.bdd import Bdd, BddOverflow
from circuitc.logic.factor import build, factor, literals
from circuitc.logic.minimize import espresso_cover


def random_function(rng, n):
    return [rng.random() < 0.5 for _ in range(1 << n)]


def tt_bdd(bdd, n, table):
    f = 0
    for m, v in enumerate(table):
        if v:
            f = bdd.or_(f, bdd.cube([(i, bool(m >> i & 1)) for i in range(n)]))
    return f


def bdd_eval(bdd, f, point):
    while f > 1:
        f = bdd.hi[f] if point[bdd.var[f]] else bdd.lo[f]
    return f == 1


def cubes_eval(cubes, point):
    return any(all(point[l >> 1] == (not l & 1) for l in c) for c in cubes)


@pytest.mark.parametrize("seed", range(10))
def test_bdd_ops_and_isop(seed):
    rng = random.Random(seed)
    n = 5
    bdd = Bdd(n)
    f, g = random_function(rng, n), random_function(rng, n)
    F, G = tt_bdd(bdd, n, f), tt_bdd(bdd, n, g)
    lower = bdd.and_(F, G)
    upper = bdd.or_(F, G)
    cubes, h = bdd.isop(lower, upper)
    ex = bdd.exists(F, {1, 3})
    fa = bdd.forall(F, {1, 3})
    for m in range(1 << n):
        p = [bool(m >> i & 1) for i in range(n)]
        assert bdd_eval(bdd, F, p) == f[m]
        assert bdd_eval(bdd, bdd.not_(F), p) == (not f[m])
        assert bdd_eval(bdd, bdd.xor(F, G), p) == (f[m] != g[m])
        assert (f[m] and g[m]) <= cubes_eval(cubes, p) <= (f[m] or g[m])
        assert bdd_eval(bdd, h, p) == cubes_eval(cubes, p)
        alts = [[*p[:1], a, p[2], b, *p[4:]] for a in (False, True) for b in (False, True)]
        assert bdd_eval(bdd, ex, p) == any(f[sum(v << i for i, v in enumerate(q))] for q in alts)
        assert bdd_eval(bdd, fa, p) == all(f[sum(v << i for i, v in enumerate(q))] for q in alts)


def test_bdd_limit():
    bdd = Bdd(20, limit=50)
    with pytest.raises(BddOverflow):
        f = 0
        for i in range(0, 20, 2):
            f = bdd.or_(f, bdd.and_(bdd.ithvar(i), bdd.ithvar(i + 1)))


@pytest.mark.parametrize("seed", range(10))
def test_espresso_with_dont_cares_and_factoring(seed):
    rng = random.Random(seed)
    n = 6
    on = [rng.random() < 0.4 for _ in range(1 << n)]
    dc = [rng.random() < 0.2 for _ in range(1 << n)]

    def minterm(m: int) -> tuple[int, ...]:
        return tuple(2 * i + (0 if m >> i & 1 else 1) for i in range(n))

    onsets = [[minterm(m) for m in range(1 << n) if on[m] and not dc[m]]]
    dcs = [minterm(m) for m in range(1 << n) if dc[m]]
    (cover,) = espresso_cover(onsets, dcs)
    expr = factor(cover)
    aig = Aig()
    lits = [aig.add_input(i) for i in range(n)]
    aig.outputs = [build(aig, expr, lits)]
    assert literals(expr) <= sum(map(len, cover))
    for m in range(1 << n):
        p = [bool(m >> i & 1) for i in range(n)]
        if dc[m]:
            continue
        assert cubes_eval(cover, p) == on[m]
        assert aig.evaluate(p)[0] == on[m]


def test_factoring_finds_products_of_sums():
    # (a + b)(c + d)(e + f) expanded: 8 cubes, 24 literals; factored: 6 literals
    a, b, c, d, e, f = (2 * i for i in range(6))
    cubes = [frozenset(x) for x in itertools.product((a, b), (c, d), (e, f))]
    assert literals(factor(cubes)) == 6


def test_multi_output_espresso_shares_cubes():
    a, b, c = 0, 2, 4
    covers = espresso_cover([[(a, b), (c,)], [(a, b)]], [])
    assert sorted(covers[0]) == sorted([(a, b), (c,)]) and covers[1] == [(a, b)]


def test_aig_hashing_and_folding():
    aig = Aig()
    x, y = aig.add_input("x"), aig.add_input("y")
    assert aig.and_(x, y) == aig.and_(y, x)
    assert aig.and_(x, x ^ 1) == 0 and aig.and_(x, 1) == x and aig.and_(x, x) == x
    aig.outputs = [aig.or_(x, y), aig.mux(x, y, y ^ 1)]
    # x|y = ~(~x & ~y) and the mux's (~x & ~y) are one node
    assert aig.num_ands() == 3
    for p in itertools.product([False, True], repeat=2):
        assert aig.evaluate(p) == [p[0] or p[1], p[1] if p[0] else not p[1]]
    assert aig.cleanup().num_ands() == 3
