"""Two-level minimization with espresso, fed on-set and don't-care cubes directly.

:func:`espresso_cover` calls pyeda's low-level ``espresso(ninputs, noutputs, cover, intype)``
with an F-type on-set cover and a D-type don't-care cover (``intype = FTYPE | DTYPE``); the
off-set is what is in neither. No truth table is ever built: the on-set comes as cubes (from
:meth:`~circuitc.logic.bdd.Bdd.isop` or from a tree), the don't-cares are the theory's
infeasible cubes (:meth:`~circuitc.logic.theory.Theory.dc_cubes`).

Cubes here are tuples of literals ``2 * var + negated`` over variables ``0 .. n-1``.
"""

from __future__ import annotations

from typing import Sequence

from pyeda.boolalg.espresso import DTYPE, FTYPE, espresso, set_config

# the settings pyeda's own espresso_exprs uses
_CONFIG = dict(single_expand=False, remove_essential=True, force_irredundant=True,
               unwrap_onset=True, recompute_onset=False, use_super_gasp=False)


def _pcn(cube: Sequence[int], index: dict[int, int], n: int) -> tuple[int, ...]:
    row = [3] * n
    for lit in cube:
        pos = index[lit >> 1]
        bit = 1 if lit & 1 else 2
        if row[pos] != 3 and row[pos] != bit:
            raise ValueError("cube holds a variable in both polarities")
        row[pos] = bit
    return tuple(row)


def espresso_cover(onsets: Sequence[Sequence[Sequence[int]]], dc: Sequence[Sequence[int]] = ()
                   ) -> list[list[tuple[int, ...]]]:
    """Minimize several functions together; return a list of cubes per function.

    Takes, per output, its on-set cubes, and don't-care cubes shared by all outputs. Returns
    per output the cubes of a minimized cover (cubes shared between outputs appear in each).
    """
    variables = _variables(onsets, dc)
    k = len(onsets)
    if not variables:
        return [[()] if any(len(c) == 0 for c in cubes) else [] for cubes in onsets]
    cover, dcout = _cover_rows(onsets, dc, variables)
    if not any(out != dcout for _, out in cover):
        return [[] for _ in range(k)]
    set_config(**_CONFIG)
    result = espresso(len(variables), k, cover, intype=FTYPE | DTYPE)
    return _output_cubes(result, variables, k)


def _variables(onsets: Sequence[Sequence[Sequence[int]]], dc: Sequence[Sequence[int]]) -> list[int]:
    """The variables any cube mentions, ascending."""
    used = {lit >> 1 for cubes in onsets for c in cubes for lit in c}
    used.update(lit >> 1 for c in dc for lit in c)
    return sorted(used)


#: one row of an espresso cover: the inputs' positional cube notation and the outputs' part
_Row = tuple[tuple[int, ...], tuple[int, ...]]


def _cover_rows(onsets: Sequence[Sequence[Sequence[int]]], dc: Sequence[Sequence[int]],
                variables: list[int]) -> tuple[set[_Row], tuple[int, ...]]:
    """The F-type rows of every output's on-set and the D-type rows of the don't-cares (output
    part all 2); return them and that don't-care output part."""
    index = {v: i for i, v in enumerate(variables)}
    n, k = len(variables), len(onsets)
    cover: set[_Row] = set()
    for o, cubes in enumerate(onsets):
        out = tuple(1 if j == o else 0 for j in range(k))
        for c in cubes:
            cover.add((_pcn(c, index, n), out))
    dcout = tuple([2] * k)
    for c in dc:
        cover.add((_pcn(c, index, n), dcout))
    return cover, dcout


def _output_cubes(result: set[_Row], variables: list[int], k: int) -> list[list[tuple[int, ...]]]:
    """Espresso's rows as literal cubes, listed under each output they belong to."""
    outs: list[list[tuple[int, ...]]] = [[] for _ in range(k)]
    for row, out in sorted(result):
        cube = tuple(2 * variables[i] + (1 if b == 1 else 0) for i, b in enumerate(row) if b != 3)
        for o in range(k):
            if out[o] == 1:
                outs[o].append(cube)
    return outs
