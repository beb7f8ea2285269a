"""A small reduced ordered BDD package over integer node ids, for exact local reasoning.

Node 0 is false, node 1 true; every other node is ``(var, lo, hi)`` with ``var`` its level
(lower levels nearer the root). Operations are memoised per manager. The manager refuses to
grow past ``limit`` nodes (:class:`BddOverflow`), so callers can fall back to other methods
when a function's BDD blows up.

Recursion in :meth:`Bdd.and_`, :meth:`Bdd.isop` and friends descends one level per call, so
its depth is bounded by the number of variables; managers are made with at most
:data:`MAX_VARS` variables.

:meth:`Bdd.isop` is Minato-Morreale's irredundant sum-of-products of an interval
``lower <= f <= upper``: it produces cubes straight from the BDD, never a truth table.
"""

from __future__ import annotations

from typing import Iterable, Sequence

#: most variables a manager takes (bounds the recursion depth of the operations)
MAX_VARS = 250


class BddOverflow(Exception):
    """A BDD grew past its manager's node limit."""


class Bdd:
    """A BDD manager over ``nvars`` variables (see the module docstring)."""

    def __init__(self, nvars: int, limit: int = 200_000):
        if nvars > MAX_VARS:
            raise BddOverflow(f"{nvars} variables (at most {MAX_VARS})")
        self.nvars = nvars
        self.limit = limit
        self.var = [nvars, nvars]
        self.lo = [0, 1]
        self.hi = [0, 1]
        self._unique: dict[tuple[int, int, int], int] = {}
        self._and: dict[tuple[int, int], int] = {}
        self._or: dict[tuple[int, int], int] = {}
        self._not: dict[int, int] = {0: 1, 1: 0}
        self._isop: dict[tuple[int, int], tuple[list[tuple[int, ...]], int]] = {}

    def mk(self, v: int, lo: int, hi: int) -> int:
        """Return the node ``v ? hi : lo`` (reduced and shared)."""
        if lo == hi:
            return lo
        key = (v, lo, hi)
        node = self._unique.get(key)
        if node is None:
            node = len(self.var)
            if node >= self.limit:
                raise BddOverflow(f"more than {self.limit} BDD nodes")
            self.var.append(v)
            self.lo.append(lo)
            self.hi.append(hi)
            self._unique[key] = node
        return node

    def ithvar(self, v: int) -> int:
        """The function of variable *v*."""
        return self.mk(v, 0, 1)

    def literal(self, v: int, value: bool) -> int:
        """The function ``v == value``."""
        return self.mk(v, 0, 1) if value else self.mk(v, 1, 0)

    def _cof(self, f: int, v: int) -> tuple[int, int]:
        if self.var[f] == v:
            return self.lo[f], self.hi[f]
        return f, f

    def not_(self, f: int) -> int:
        """Complement."""
        r = self._not.get(f)
        if r is None:
            r = self.mk(self.var[f], self.not_(self.lo[f]), self.not_(self.hi[f]))
            self._not[f] = r
            self._not[r] = f
        return r

    def and_(self, f: int, g: int) -> int:
        """Conjunction."""
        if f == 0 or g == 0:
            return 0
        if f == 1:
            return g
        if g == 1 or f == g:
            return f
        if f > g:
            f, g = g, f
        key = (f, g)
        r = self._and.get(key)
        if r is None:
            var, lo, hi = self.var, self.lo, self.hi
            vf, vg = var[f], var[g]
            if vf == vg:
                r = self.mk(vf, self.and_(lo[f], lo[g]), self.and_(hi[f], hi[g]))
            elif vf < vg:
                r = self.mk(vf, self.and_(lo[f], g), self.and_(hi[f], g))
            else:
                r = self.mk(vg, self.and_(f, lo[g]), self.and_(f, hi[g]))
            self._and[key] = r
        return r

    def or_(self, f: int, g: int) -> int:
        """Disjunction."""
        if f == 1 or g == 1:
            return 1
        if f == 0:
            return g
        if g == 0 or f == g:
            return f
        if f > g:
            f, g = g, f
        key = (f, g)
        r = self._or.get(key)
        if r is None:
            var, lo, hi = self.var, self.lo, self.hi
            vf, vg = var[f], var[g]
            if vf == vg:
                r = self.mk(vf, self.or_(lo[f], lo[g]), self.or_(hi[f], hi[g]))
            elif vf < vg:
                r = self.mk(vf, self.or_(lo[f], g), self.or_(hi[f], g))
            else:
                r = self.mk(vg, self.or_(f, lo[g]), self.or_(f, hi[g]))
            self._or[key] = r
        return r

    def xor(self, f: int, g: int) -> int:
        """Exclusive or."""
        return self.or_(self.and_(f, self.not_(g)), self.and_(self.not_(f), g))

    def and_many(self, fs: Iterable[int]) -> int:
        """Conjunction of several functions."""
        r = 1
        for f in fs:
            r = self.and_(r, f)
            if r == 0:
                break
        return r

    def cube(self, literals: Iterable[tuple[int, bool]]) -> int:
        """The conjunction of literals ``(var, value)``."""
        r = 1
        for v, value in sorted(literals, reverse=True):
            r = self.and_(r, self.literal(v, value))
        return r

    def exists(self, f: int, variables: set[int] | frozenset[int]) -> int:
        """Existential quantification of *variables* out of *f*."""
        memo: dict[int, int] = {}
        bottom = max(variables, default=-1)

        def rec(g: int) -> int:
            if g < 2 or self.var[g] > bottom:
                return g
            r = memo.get(g)
            if r is None:
                lo, hi = rec(self.lo[g]), rec(self.hi[g])
                r = self.or_(lo, hi) if self.var[g] in variables else self.mk(self.var[g], lo, hi)
                memo[g] = r
            return r

        return rec(f)

    def forall(self, f: int, variables: set[int] | frozenset[int]) -> int:
        """Universal quantification of *variables* out of *f*."""
        return self.not_(self.exists(self.not_(f), variables))

    def import_from(self, other: "Bdd", f: int, memo: dict[int, int] | None = None) -> int:
        """Copy node *f* of manager *other* (same variables) into this manager; return it."""
        memo = {} if memo is None else memo
        memo.setdefault(0, 0)
        memo.setdefault(1, 1)
        stack = [f]
        while stack:
            n = stack[-1]
            if n in memo:
                stack.pop()
                continue
            lo, hi = other.lo[n], other.hi[n]
            if lo not in memo:
                stack.append(lo)
                continue
            if hi not in memo:
                stack.append(hi)
                continue
            memo[n] = self.mk(other.var[n], memo[lo], memo[hi])
            stack.pop()
        return memo[f]

    def support(self, f: int) -> set[int]:
        """Variables *f* depends on."""
        seen, out, stack = set(), set(), [f]
        while stack:
            n = stack.pop()
            if n < 2 or n in seen:
                continue
            seen.add(n)
            out.add(self.var[n])
            stack.append(self.lo[n])
            stack.append(self.hi[n])
        return out

    def size(self, roots: Sequence[int]) -> int:
        """Number of internal nodes reachable from *roots*."""
        seen, stack = set(), list(roots)
        while stack:
            n = stack.pop()
            if n < 2 or n in seen:
                continue
            seen.add(n)
            stack.append(self.lo[n])
            stack.append(self.hi[n])
        return len(seen)

    def isop(self, lower: int, upper: int, max_cubes: int | None = None) -> tuple[list[tuple[int, ...]], int]:
        """Irredundant SOP of some f with lower <= f <= upper; return ``(cubes, bdd of f)``.

        A cube is a tuple of literals ``2 * var + negated``. Raises :class:`BddOverflow` when
        more than *max_cubes* cubes would result.
        """
        cubes, f = self._isop_rec(lower, upper, max_cubes)
        return cubes, f

    def _isop_rec(self, L: int, U: int, max_cubes: int | None):
        if L == 0:
            return [], 0
        if U == 1:
            return [()], 1
        key = (L, U)
        hit = self._isop.get(key)
        if hit is not None:
            return hit
        v = min(self.var[L], self.var[U])
        L0, L1 = self._cof(L, v)
        U0, U1 = self._cof(U, v)
        c0, f0 = self._isop_rec(self.and_(L0, self.not_(U1)), U0, max_cubes)
        c1, f1 = self._isop_rec(self.and_(L1, self.not_(U0)), U1, max_cubes)
        Lr = self.or_(self.and_(L0, self.not_(f0)), self.and_(L1, self.not_(f1)))
        cr, fr = self._isop_rec(Lr, self.and_(U0, U1), max_cubes)
        f = self.or_(self.or_(self.and_(self.literal(v, False), f0), self.and_(self.literal(v, True), f1)), fr)
        neg, pos = 2 * v + 1, 2 * v
        cubes = [(neg,) + c for c in c0] + [(pos,) + c for c in c1] + cr
        if max_cubes is not None and len(cubes) > max_cubes:
            raise BddOverflow(f"more than {max_cubes} cubes")
        self._isop[key] = (cubes, f)
        return cubes, f
