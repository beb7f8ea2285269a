"""Grids for the broad phase: which static surfaces of a world lie near each square of it.

The broad phase (:func:`sim.kernels.broadphase`) lists, every few steps, the surfaces within a
robot's broad reach. Testing every wall of a large world costs each robot time in proportion to
the walls (256 walls: 820-1500 ns a robot on an AMD EPYC, every 4 steps). Instead, each layout of
a batch gets a grid of square cells, and each cell the rows of the static surfaces (walls,
obstacle edges, circles; not the box, which moves) that can lie within the reach of a point in
the cell. The broad phase then tests only the rows of the robot's cell, with the same test in
the same row order, so its lists are exactly what testing every row gives.

A cell's list holds every surface within ``R = reach + half the cell's diagonal`` of the cell's
centre (by the triangle inequality, every surface within *reach* of a point in the cell), with
a slack far above rounding error. The grid covers the surfaces' bounding box grown by the reach
(and the slack), so that no surface lies within reach of a point off it: there, and for a NaN
position, the robot tests one more cell of the layout, an empty one.

A layout of fewer than :data:`GRID_MIN_SURFACES` static surfaces gets no grid (0 x 0 cells, and
the empty one): the broad phase tests its rows one by one, as it does for a reach that is not a
positive number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: layouts with fewer static surfaces (segments and circles) than this get no grid. Measured on
#: an AMD EPYC, one broad-phase call a robot: 16 walls 46 ns by testing every row, 27 ns by the
#: grid; 64 walls 171 against 35 ns; the obstacle arena's 15 surfaces the same either way, while
#: its rollout ran about 2 % slower with the grid's code path
GRID_MIN_SURFACES = 24
#: a layout's grid holds at most max(64, this many times its static surfaces) cells: finer
#: cells would list fewer rows each, but the lists' memory grows with the cells
CELLS_PER_SURFACE = 4
#: cells are at least this fraction of the layout's largest broad reach wide
MIN_CELL_OF_REACH = 0.5
_SLACK = 1e-6  # relative slack of the radii: an extra row costs one test, a missing one a wrong list


@dataclass(frozen=True)
class BroadGrids:
    """The grids of a batch's layouts, flattened for the compiled broad phase.

    ``grid_of[i]`` is robot i's layout grid g; ``frame[g]`` its ``(x0, y0, cell)`` (the corner
    and the cell's width) and ``shape[g]`` its ``(nx, ny)``; its cells are
    ``cell_base[g] ... cell_base[g] + nx * ny - 1`` (cell ``(cx, cy)`` at ``cy * nx + cx``), and
    cell ``cell_base[g] + nx * ny`` is the off-grid cell (see the module's text). Cell c's
    segment rows are ``seg_rows[seg_start[c] ... seg_start[c + 1] - 1]`` (ascending), its
    circles the same in ``circ_start`` and ``circ_rows``.
    """

    grid_of: np.ndarray
    frame: np.ndarray
    shape: np.ndarray
    cell_base: np.ndarray
    seg_start: np.ndarray
    seg_rows: np.ndarray
    circ_start: np.ndarray
    circ_rows: np.ndarray


def _pairs(box_lo: np.ndarray, box_hi: np.ndarray, x0: float, y0: float, cell: float, nx: int,
           ny: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (item, cell) pair of the cells that items' boxes [k, 2] (corners *box_lo*,
    *box_hi*) overlap on the grid: item indices, the cells' columns and rows."""
    ix0 = np.clip(np.floor((box_lo[:, 0] - x0) / cell), 0, nx - 1).astype(np.int64)
    ix1 = np.clip(np.floor((box_hi[:, 0] - x0) / cell), 0, nx - 1).astype(np.int64)
    iy0 = np.clip(np.floor((box_lo[:, 1] - y0) / cell), 0, ny - 1).astype(np.int64)
    iy1 = np.clip(np.floor((box_hi[:, 1] - y0) / cell), 0, ny - 1).astype(np.int64)
    wide = ix1 - ix0 + 1
    count = wide * (iy1 - iy0 + 1)
    item = np.repeat(np.arange(len(count)), count)
    local = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return item, ix0[item] + local % wide[item], iy0[item] + local // wide[item]


def _cell_lists(item: np.ndarray, cell_id: np.ndarray, near: np.ndarray, rows: np.ndarray,
                cells: int) -> tuple[np.ndarray, np.ndarray]:
    """The count of each of *cells* cells and their rows, cell after cell, ascending in each:
    of the (item, cell) pairs that are *near*, item i being row ``rows[i]``."""
    item, cell_id = item[near], cell_id[near]
    order = np.lexsort((item, cell_id))
    return np.bincount(cell_id, minlength=cells), rows[item[order]]


def layout_grid(seg: np.ndarray, seg_rows: np.ndarray, circ: np.ndarray, reach: float):
    """Return the grid of one layout: its frame ``(x0, y0, cell)``, ``(nx, ny)``, and for its
    segments and for its circles the pair (count per cell, the cells' ascending rows one cell
    after another), cells row-major, then the off-grid cell.

    *seg* [S, 5+] and *circ* [C, 3] are the layout's rows, *seg_rows* the static segment rows
    to grid, *reach* the largest broad reach of its robots. A layout of fewer than
    :data:`GRID_MIN_SURFACES` static surfaces, with an unusable reach, or too large for float
    arithmetic over its area, gets no grid: 0 x 0 cells and the (empty) off-grid cell.
    """
    seg_rows = np.asarray(seg_rows, dtype=np.int64)
    empty = (np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64))
    no_grid = ((0.0, 0.0, 1.0), (0, 0), empty, empty)
    surfaces = len(seg_rows) + len(circ)
    if surfaces < max(1, GRID_MIN_SURFACES) or not (math.isfinite(reach) and reach > 0.0):
        return no_grid
    static = seg[seg_rows, :5]
    circ_rows = np.arange(len(circ), dtype=np.int64)
    with np.errstate(over="ignore", invalid="ignore"):  # too large for a grid: no grid, below
        a, b = static[:, :2], static[:, :2] + static[:, 2:4] * static[:, 4:5]  # each segment's ends
        lo = np.concatenate([a, b, circ[:, :2] - circ[:, 2:3]]).min(axis=0)
        hi = np.concatenate([a, b, circ[:, :2] + circ[:, 2:3]]).max(axis=0)
        grow = reach * (1.0 + _SLACK) + _SLACK * (abs(lo).max() + abs(hi).max() + 1.0)
        lo, hi = lo - grow, hi + grow
        width, height = float(hi[0] - lo[0]), float(hi[1] - lo[1])
    if not (np.all(np.isfinite(lo) & np.isfinite(hi)) and math.isfinite(width * height)):
        return no_grid
    max_cells = max(64, CELLS_PER_SURFACE * surfaces)
    cell = max(MIN_CELL_OF_REACH * reach, math.sqrt(width * height / max_cells))
    while math.ceil(width / cell) * math.ceil(height / cell) > max_cells:  # a long, thin layout
        cell *= 1.25
    nx, ny = max(1, math.ceil(width / cell)), max(1, math.ceil(height / cell))
    x0, y0 = float(lo[0]), float(lo[1])
    radius = (reach + cell * math.sqrt(0.5)) * (1.0 + _SLACK) + _SLACK * (abs(lo).max() + abs(hi).max())
    # each surface is tested against the cells its bounding box grown by the radius overlaps
    # (no other cell's centre can be within the radius): memory and time go with the pairs
    item, ix, iy = _pairs(np.minimum(a, b) - radius, np.maximum(a, b) + radius, x0, y0, cell, nx, ny)
    px, py = x0 + (ix + 0.5) * cell, y0 + (iy + 0.5) * cell
    ax, ay, ux, uy, L = (static[item, k] for k in range(5))
    t = np.clip((px - ax) * ux + (py - ay) * uy, 0.0, L)
    near = np.hypot(px - (ax + t * ux), py - (ay + t * uy)) <= radius
    seg_lists = _cell_lists(item, iy * nx + ix, near, seg_rows, nx * ny + 1)
    r = circ[:, 2:3]
    item, ix, iy = _pairs(circ[:, :2] - r - radius, circ[:, :2] + r + radius, x0, y0, cell, nx, ny)
    px, py = x0 + (ix + 0.5) * cell, y0 + (iy + 0.5) * cell
    near = np.hypot(px - circ[item, 0], py - circ[item, 1]) - circ[item, 2] <= radius
    circ_lists = _cell_lists(item, iy * nx + ix, near, circ_rows, nx * ny + 1)
    # (the last cell, off the grid, is in no pair: empty)
    return (x0, y0, float(cell)), (nx, ny), seg_lists, circ_lists


def build_grids(seg: np.ndarray, seg_hi: np.ndarray, circ: np.ndarray, n_circ: np.ndarray, groups,
                reach: np.ndarray, nbox: int) -> BroadGrids:
    """Return the :class:`BroadGrids` of a batch: one grid per layout group.

    *seg* [n, S, 6], *seg_hi* [n], *circ* [n, C, 3] and *n_circ* [n] are the batch's packed
    surfaces (:func:`sim.core.segment_arrays`, :func:`sim.core.circle_arrays`; rows
    ``nbox ... seg_hi[i] - 1`` static), *groups* its ``(layout, robot indices)`` pairs, and
    *reach* [n] each robot's broad reach.
    """
    grid_of = np.zeros(len(seg_hi), dtype=np.int64)
    frame, shape, base = [], [], [0]
    seg_parts: list[tuple[np.ndarray, np.ndarray]] = []
    circ_parts: list[tuple[np.ndarray, np.ndarray]] = []
    for g, (_, idx) in enumerate(groups):
        i = int(idx[0])
        f, s, seg_lists, circ_lists = layout_grid(seg[i], np.arange(nbox, seg_hi[i]), circ[i, :n_circ[i]],
                                                  float(np.max(reach[idx])))
        grid_of[idx] = g
        frame.append(f)
        shape.append(s)
        base.append(base[-1] + len(seg_lists[0]))
        seg_parts.append(seg_lists)
        circ_parts.append(circ_lists)

    def flat(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
        start = np.zeros(base[-1] + 1, dtype=np.int64)
        np.cumsum(np.concatenate([counts for counts, _ in parts]), out=start[1:])
        rows = np.concatenate([r for _, r in parts]).astype(np.int64)
        return start, rows if rows.size else np.zeros(1, dtype=np.int64)

    seg_start, seg_rows = flat(seg_parts)
    circ_start, circ_rows = flat(circ_parts)
    return BroadGrids(grid_of, np.asarray(frame, dtype=np.float64).reshape(-1, 3),
                      np.asarray(shape, dtype=np.int64).reshape(-1, 2), np.asarray(base[:-1], dtype=np.int64),
                      seg_start, seg_rows, circ_start, circ_rows)
