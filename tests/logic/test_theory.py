"""The difference-constraint theory: exact over integer readings 0..1023."""

import itertools
import random

import numpy as np
import pytest

from circuitc.logic.atoms import SensorAbove as A, SensorAboveSensor as S
from circuitc.logic.theory import Theory

# Readings are compressed without changing which atom combinations occur: thresholds sit near
# both ends, and with n sensors, n distinct values beyond every threshold suffice for the
# sensor-vs-sensor atoms (any order of readings maps into them, equalities kept).
LOW, HIGH = list(range(0, 9)), list(range(1014, 1023))
VALUES = list(range(0, 9 + 5)) + list(range(1014 - 4, 1024))


def realizable(atoms, ncol):
    grid = np.array(list(itertools.product(VALUES, repeat=ncol)))
    cols = [grid[:, a.col] > (a.threshold if isinstance(a, A) else grid[:, a.col2]) for a in atoms]
    return set(map(tuple, np.stack(cols, 1).tolist()))


def random_atoms(rng, ncol, k):
    out = set()
    while len(out) < k:
        if rng.random() < 0.5:
            a, b = rng.sample(range(ncol), 2)
            out.add(S(a, b))
        else:
            out.add(A(rng.randrange(ncol), rng.choice(LOW + HIGH)))
    return sorted(out, key=lambda a: a.sort_key)


@pytest.mark.parametrize("seed", range(6))
def test_exact_feasibility_witnesses_and_dc_cover(seed):
    rng = random.Random(seed)
    for _ in range(25):
        ncol = rng.choice([2, 3])
        atoms = random_atoms(rng, ncol, rng.randint(2, 6))
        th = Theory(atoms)
        real = realizable(atoms, ncol)
        dc = th.dc_cubes()
        assert dc.complete
        for assign in itertools.product([False, True], repeat=len(atoms)):
            lits = list(enumerate(assign))
            feasible = th.feasible(lits)
            assert feasible == (assign in real), (atoms, assign)
            if feasible:
                w = th.witness(lits, ncol)
                assert all(0 <= v <= 1023 for v in w)
                assert all(a.holds(w) == v for a, v in zip(atoms, assign))
            else:
                cyc = th.conflict(lits)
                assert cyc and set(cyc) <= set(lits) and not th.feasible(cyc)
            in_dc = any(all(assign[v] == val for v, val in cube) for cube in dc.cubes)
            assert in_dc == (not feasible), (atoms, assign, dc.cubes)


def test_long_cycles_are_found():
    # a > b > c > d > e and e >= a: infeasible only as a whole (a cycle of five literals);
    # no three of these atoms are contradictory on their own
    atoms = [S(0, 1), S(1, 2), S(2, 3), S(3, 4), S(0, 4)]
    th = Theory(atoms)
    lits = [(0, True), (1, True), (2, True), (3, True), (4, False)]
    assert not th.feasible(lits)
    for three in itertools.combinations(lits, 3):
        assert th.feasible(three)
    assert tuple(sorted(lits)) in {tuple(sorted(c)) for c in th.dc_cubes().cubes}


def test_mixed_facts():
    # s1 > 0.5 and s4 <= 0.5 imply s1 > s4
    th = Theory([A(1, 511), A(4, 511), S(1, 4)])
    assert not th.feasible([(0, True), (1, False), (2, False)])
    assert th.feasible([(0, True), (1, False), (2, True)])
    # bounds: nothing exceeds 1023, nothing is below 0
    th = Theory([S(0, 1), A(1, 1022)])
    assert not th.feasible([(0, True), (1, True)])
    th = Theory([S(0, 1), A(0, 0)])
    assert not th.feasible([(0, True), (1, False)])


def test_one_sensor_chain_cover_is_adjacent_pairs():
    th = Theory([A(0, 10), A(0, 20), A(0, 30)])
    assert set(th.dc_cubes().cubes) == {((0, False), (1, True)), ((1, False), (2, True))}


def test_dc_cubes_restricted_to_variables():
    th = Theory([A(0, 10), S(0, 1), A(1, 20)])
    cover = th.dc_cubes([0, 2])
    assert all(v in (0, 2) for cube in cover.cubes for v, _ in cube)
    assert cover.cubes == ()   # thresholds on different sensors alone never conflict


def test_reading_bounds_exact_over_two_sensors():
    """reading_bounds gives the lowest and highest reading every literal set allows (None
    when none), checked against all 1024 x 1024 readings."""
    from circuitc.logic.theory import reading_bounds

    x = np.arange(1024)
    grid = np.stack(np.meshgrid(x, x, indexing="ij"), -1).reshape(-1, 2)
    rng = random.Random(3)
    for _ in range(60):
        lits = []
        for _ in range(rng.randint(1, 4)):
            atom = S(0, 1) if rng.random() < 0.3 else A(rng.randint(0, 1), rng.choice([0, 5, 300, 301, 700, 1022]))
            lits.append((atom, rng.random() < 0.5))
        ok = np.ones(len(grid), dtype=bool)
        for atom, value in lits:
            holds = grid[:, atom.col] > (atom.threshold if isinstance(atom, A) else grid[:, atom.col2])
            ok &= holds == value
        got = reading_bounds(lits)
        if not ok.any():
            assert got is None, lits
            continue
        for c, (lo, hi) in got.items():
            assert (lo, hi) == (grid[ok, c].min(), grid[ok, c].max()), (lits, c)


def test_reading_bounds_through_sensor_comparisons():
    from circuitc.logic.theory import reading_bounds

    # raw0 > raw1 > raw2 > 500, raw0 <= 503
    got = reading_bounds([(S(0, 1), True), (S(1, 2), True), (A(2, 500), True), (A(0, 503), False)])
    assert got == {0: (503, 503), 1: (502, 502), 2: (501, 501)}
    assert reading_bounds([(A(0, 500), True)], {0: (0, 400)}) is None
    assert reading_bounds([], {3: (5, 9)}) == {3: (5, 9)}
