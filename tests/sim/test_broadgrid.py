"""The broad phase's grids: the lists from the robot's cell are exactly the lists of testing
every row, on the grid and off it, for segments, circles and the moving box."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import sim.bench
from sim import kernels
from sim.broadgrid import GRID_MIN_SURFACES, build_grids, layout_grid
from sim.core import Batch
from sim.bodies import khepera

NBOX = 4


def packed(rng: np.random.Generator, walls: int, circles: int, n: int):
    """*n* robots in one layout of *walls* random segments and *circles* random circles, in
    [-1, 1]^2, behind NBOX box rows (robots of even index have the box)."""
    a = rng.uniform(-1.0, 1.0, (NBOX + walls, 2))
    angle = rng.uniform(0.0, 2.0 * math.pi, NBOX + walls)
    length = rng.uniform(0.0, 0.8, NBOX + walls)
    rows = np.c_[a, np.cos(angle), np.sin(angle), length, rng.integers(0, 2, NBOX + walls)]
    seg = np.repeat(rows[None], n, axis=0)
    seg_lo = np.where(np.arange(n) % 2 == 0, 0, NBOX).astype(np.int64)
    seg_hi = np.full(n, NBOX + walls, dtype=np.int64)
    circ = np.repeat(np.c_[rng.uniform(-1.0, 1.0, (max(1, circles), 2)), rng.uniform(0.0, 0.2, max(1, circles))][None],
                     n, axis=0)
    n_circ = np.full(n, circles, dtype=np.int64)
    return seg, seg_lo, seg_hi, circ, n_circ


def lists(x, y, seg, seg_lo, seg_hi, circ, n_circ, reach, grids):
    n = len(x)
    out = [np.zeros((n, seg.shape[1]), np.int64), np.zeros(n, np.int64), np.zeros((n, circ.shape[1]), np.int64),
           np.zeros(n, np.int64)]
    kernels.broadphase(0, n, x, y, seg, seg_lo, seg_hi, circ, n_circ, reach, NBOX, grids.grid_of, grids.frame,
                       grids.shape, grids.cell_base, grids.seg_start, grids.seg_rows, grids.circ_start,
                       grids.circ_rows, *out)
    cand_seg, n_seg, cand_circ, n_c = out
    return [tuple(cand_seg[i, :n_seg[i]]) for i in range(n)], [tuple(cand_circ[i, :n_c[i]]) for i in range(n)]


def every_row(x, y, seg, seg_lo, seg_hi, circ, n_circ, reach):
    """The lists by the kernel's own test on every row, in row order (a grid of no cells)."""
    n = len(x)
    grids = build_grids(seg, seg_hi, circ, n_circ, [(None, np.arange(n))], np.full(n, math.inf), NBOX)
    assert grids.shape.tolist() == [[0, 0]]
    return lists(x, y, seg, seg_lo, seg_hi, circ, n_circ, reach, grids)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), walls=st.integers(GRID_MIN_SURFACES, 80), circles=st.integers(0, 8),
       reach=st.floats(0.01, 1.5), spread=st.floats(0.5, 3.0))
def test_grid_lists_equal_testing_every_row(seed, walls, circles, reach, spread):
    rng = np.random.default_rng(seed)
    n = 64
    seg, seg_lo, seg_hi, circ, n_circ = packed(rng, walls, circles, n)
    x, y = rng.uniform(-spread, spread, n), rng.uniform(-spread, spread, n)
    x[:2] = (math.nan, math.inf)  # off any grid
    r = rng.uniform(0.3, 1.0, n) * reach
    grids = build_grids(seg, seg_hi, circ, n_circ, [(None, np.arange(n))], r, NBOX)
    assert grids.shape[0, 0] > 0
    got = lists(x, y, seg, seg_lo, seg_hi, circ, n_circ, r, grids)
    assert got == every_row(x, y, seg, seg_lo, seg_hi, circ, n_circ, r)


def test_a_grid_lists_fewer_rows_than_the_layout_holds():
    world = sim.bench.polygon_world(256)
    b = Batch(khepera(), world, range(4))
    G = b._grids
    nx, ny = G.shape[0]
    sizes = np.diff(G.seg_start)[:nx * ny]
    assert nx * ny > 1 and sizes.max() < 256 / 4  # a cell holds under a quarter of the walls
    assert np.diff(G.seg_start)[nx * ny] == 0  # off the grid every wall is beyond the reach
    # the centre of the arena (the polygon's, at (0.4, 0.4)) is 0.4 m from every wall, farther
    # than the reach: its cell lists none
    cx, cy = ((0.4 - G.frame[0, 0]) // G.frame[0, 2], (0.4 - G.frame[0, 1]) // G.frame[0, 2])
    assert sizes[int(cy) * nx + int(cx)] == 0


@pytest.mark.parametrize("reach", [math.inf, math.nan, 0.0, -1.0])
def test_no_grid_for_an_unusable_reach(reach):
    seg = np.tile([0.0, 0.0, 1.0, 0.0, 1.0, 0.0], (GRID_MIN_SURFACES, 1))
    frame, shape, (counts, rows), _ = layout_grid(seg, np.arange(GRID_MIN_SURFACES), np.zeros((0, 3)), reach)
    assert shape == (0, 0) and counts.tolist() == [0] and rows.size == 0


def test_no_grid_for_a_small_layout():
    seg = np.tile([0.0, 0.0, 1.0, 0.0, 1.0, 0.0], (GRID_MIN_SURFACES, 1))
    circ = np.zeros((0, 3))
    assert layout_grid(seg[1:], np.arange(GRID_MIN_SURFACES - 1), circ, 0.1)[1] == (0, 0)
    assert layout_grid(seg, np.arange(GRID_MIN_SURFACES), circ, 0.1)[1] != (0, 0)


def test_no_grid_for_a_layout_too_large_for_its_area():
    rng = np.random.default_rng(4)
    seg, seg_lo, seg_hi, circ, n_circ = packed(rng, GRID_MIN_SURFACES, 0, 8)
    seg[:, -2, :2] = (1e200, -1e200)  # one far wall: the area overflows
    seg[:, -1, :2] = (1.7e308, 0.0)  # and one whose end point does
    x, y = seg[:, NBOX, 0] + 0.01, seg[:, NBOX, 1]  # beside a wall
    r = np.full(8, 0.2)
    grids = build_grids(seg, seg_hi, circ, n_circ, [(None, np.arange(8))], r, NBOX)
    assert grids.shape.tolist() == [[0, 0]]
    got = lists(x, y, seg, seg_lo, seg_hi, circ, n_circ, r, grids)
    assert got == every_row(x, y, seg, seg_lo, seg_hi, circ, n_circ, r)
    assert all(NBOX in rows for rows in got[0])
