"""Multi-level factoring of sums of products.

A sum of products is a list of cubes; a cube is a frozenset of literals ``2 * var + negated``.
:func:`factor` returns a factored form (an :data:`Expr`) with few literals, searching over
algebraic divisions of the cover by its most frequent literals and by its best kernels
(Brayton's factoring, with a bounded look at several candidate divisors and memoisation):
``F = D * Q + R`` is tried for each divisor D, with Q and R factored in turn, and the form
with the fewest literals wins. A factored form with n literals needs n - 1 two-input gates.

:func:`build` writes a factored form into an AIG.
"""

from __future__ import annotations

from typing import Iterable, Sequence, Union

Cube = frozenset
#: ("const", bool) | ("lit", literal) | ("and", (Expr, ...)) | ("or", (Expr, ...))
Expr = tuple

#: how many divisor candidates of each kind are tried at every level
LITERAL_CANDIDATES = 3
KERNEL_CANDIDATES = 4
#: covers larger than this are factored by literals only (kernels get expensive)
KERNEL_MAX_CUBES = 40
#: divisions tried per call of :func:`factor`; past it, the rest is factored greedily by the
#: most frequent literal (quick factoring), which bounds the time on large covers
DIVISION_BUDGET = 1500


def literals(expr: Expr) -> int:
    """Number of literal leaves of a factored form (constants count 0)."""
    count = 0
    stack = [expr]
    while stack:
        e = stack.pop()
        if e[0] == "lit":
            count += 1
        elif e[0] in ("and", "or"):
            stack.extend(e[1])
    return count


def sop_literals(cubes: Iterable[Cube]) -> int:
    """Number of literals in a sum of products."""
    return sum(len(c) for c in cubes)


def _minimal(cubes: Iterable[Cube]) -> frozenset:
    """Drop cubes containing another cube (single-cube containment)."""
    cs = sorted(set(cubes), key=len)
    kept: list[Cube] = []
    for c in cs:
        if not any(k <= c for k in kept):
            kept.append(c)
    return frozenset(kept)


def _and(parts: Sequence[Expr]) -> Expr:
    flat: list[Expr] = []
    for p in parts:
        if p == ("const", True):
            continue
        if p == ("const", False):
            return ("const", False)
        flat.extend(p[1] if p[0] == "and" else (p,))
    if not flat:
        return ("const", True)
    return flat[0] if len(flat) == 1 else ("and", tuple(flat))


def _or(parts: Sequence[Expr]) -> Expr:
    flat: list[Expr] = []
    for p in parts:
        if p == ("const", False):
            continue
        if p == ("const", True):
            return ("const", True)
        flat.extend(p[1] if p[0] == "or" else (p,))
    if not flat:
        return ("const", False)
    return flat[0] if len(flat) == 1 else ("or", tuple(flat))


def _cube_expr(cube: Cube) -> Expr:
    return _and([("lit", l) for l in sorted(cube)])


def _divide(F: frozenset, D: frozenset) -> tuple[frozenset, frozenset]:
    """Algebraic (weak) division F = D * Q + R; return (Q, R)."""
    Q: frozenset | None = None
    for d in D:
        q = frozenset(c - d for c in F if d <= c)
        Q = q if Q is None else Q & q
        if not Q:
            return frozenset(), F
    if Q is None:   # no divisor cubes: nothing divides out
        return frozenset(), F
    product = {q | d for q in Q for d in D}
    R = frozenset(c for c in F if c not in product)
    return Q, R


def kernels(F: frozenset, limit: int = 50) -> list[frozenset]:
    """Up to *limit* kernels of F (cube-free quotients by a cube), found depth-first."""
    out: list[frozenset] = []
    seen: set[frozenset] = set()
    lits = sorted({l for c in F for l in c})
    stack: list[tuple[frozenset, int]] = [(F, 0)]
    while stack and len(out) < limit:
        G, start = stack.pop()
        for i in range(start, len(lits)):
            l = lits[i]
            having = [c for c in G if l in c]
            if len(having) < 2:
                continue
            common = frozenset.intersection(*having)
            if any(lits.index(x) < i for x in common if x != l):
                continue
            K = frozenset(c - common for c in having)
            if K not in seen:
                seen.add(K)
                out.append(K)
                stack.append((K, i + 1))
    return out


def factor(cubes: Iterable[Iterable[int]]) -> Expr:
    """Return a factored form of the sum of *cubes* with few literals (see module docstring)."""
    F = _minimal(frozenset(c) for c in cubes)
    memo: dict = {"budget": DIVISION_BUDGET}
    return _factor(F, memo)[1]


def _quick(F: frozenset) -> tuple[int, Expr]:
    """Quick factoring: common cube, then division by the most frequent literal, iteratively
    on the remainder (so a long cover costs no deep recursion)."""
    terms: list[Expr] = []
    cost = 0
    while F:
        if frozenset() in F:
            return 0, ("const", True)
        if len(F) == 1:
            (c,) = F
            terms.append(_cube_expr(c))
            cost += len(c)
            break
        common = frozenset.intersection(*F)
        if common:
            n, e = _quick(_minimal(c - common for c in F))
            terms.append(_and([_cube_expr(common), e]))
            cost += n + len(common)
            break
        counts: dict[int, int] = {}
        for c in F:
            for l in c:
                counts[l] = counts.get(l, 0) + 1
        lit, n = max(counts.items(), key=lambda kv: (kv[1], -kv[0]))
        if n < 2:
            terms.extend(_cube_expr(c) for c in sorted(F, key=sorted))
            cost += sop_literals(F)
            break
        q = _minimal(c - {lit} for c in F if lit in c)
        nq, eq = _quick(q)
        terms.append(_and([("lit", lit), eq]))
        cost += nq + 1
        F = frozenset(c for c in F if lit not in c)
    return cost, _or(terms)


def _factor(F: frozenset, memo: dict) -> tuple[int, Expr]:
    hit = memo.get(F)
    if hit is not None:
        return hit
    if not F:
        result = (0, ("const", False))
    elif frozenset() in F:
        result = (0, ("const", True))
    elif len(F) == 1:
        (c,) = F
        result = (len(c), _cube_expr(c))
    else:
        common = frozenset.intersection(*F)
        if common:
            rest = _minimal(c - common for c in F)
            n, e = _factor(rest, memo)
            result = (n + len(common), _and([_cube_expr(common), e]))
        else:
            result = _best_division(F, memo)
    memo[F] = result
    return result


def _best_division(F: frozenset, memo: dict) -> tuple[int, Expr]:
    memo["budget"] -= 1
    if memo["budget"] < 0:
        return _quick(F)
    best = (sop_literals(F), _or([_cube_expr(c) for c in sorted(F, key=sorted)]))
    counts: dict[int, int] = {}
    for c in F:
        for l in c:
            counts[l] = counts.get(l, 0) + 1
    ranked = sorted((n, -l) for l, n in counts.items() if n >= 2)[::-1]
    if not ranked:
        return best
    divisors: list[frozenset] = []
    for _, negl in ranked[:LITERAL_CANDIDATES]:
        divisors.append(frozenset([frozenset([-negl])]))
    if len(F) <= KERNEL_MAX_CUBES:
        ks = [k for k in kernels(F) if k != F and len(k) >= 2]
        # rank kernels by the literals a division would save, roughly
        def value(k):
            q, r = _divide(F, k)
            return (len(q) - 1) * sop_literals(k) + (len(k) - 1) * sop_literals(q) if q else -1
        ks.sort(key=value, reverse=True)
        divisors.extend(ks[:KERNEL_CANDIDATES])
    for D in divisors:
        Q, R = _divide(F, D)
        if not Q or (len(D) == 1 and len(Q) == 1 and not R):
            continue
        nq, eq = _factor(_minimal(Q), memo)
        nd, ed = _factor(D, memo)
        nr, er = _factor(_minimal(R), memo) if R else (0, ("const", False))
        cost = nq + nd + nr
        if cost < best[0]:
            best = (cost, _or([_and([ed, eq]), er]))
    return best


def build(aig, expr: Expr, lit_of: Union[Sequence[int], dict]) -> int:
    """Write *expr* into *aig*; *lit_of* maps a variable to its AIG literal. Return the literal."""
    stack: list[tuple[Expr, bool]] = [(expr, False)]
    values: list[int] = []
    while stack:
        e, done = stack.pop()
        kind = e[0]
        if kind == "const":
            values.append(1 if e[1] else 0)
        elif kind == "lit":
            values.append(lit_of[e[1] >> 1] ^ (e[1] & 1))
        elif not done:
            stack.append((e, True))
            stack.extend((c, False) for c in reversed(e[1]))
        else:
            n = len(e[1])
            kids = values[-n:]
            del values[-n:]
            values.append(aig.and_many(kids) if kind == "and" else aig.or_many(kids))
    return values[0]
