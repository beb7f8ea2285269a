"""The solid of a part as voxels, from its real triangles: what the overlap test measures.

The part's triangles are sampled densely and every voxel they touch is *surface*; the voxels
that cannot be reached from outside the bounding box through non-surface voxels are
*interior*. Surface plus interior is the part's solid. A hole that runs through a part (a pin
hole, an axle hole, the inside of a tyre) is reached from outside, so it is not solid: a pin in
a hole does not overlap the beam. A mesh with a gap wider than a voxel leaks, which only makes
its solid thinner (the test then under-reports, never over-reports).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from circuitc.lego.library import part_geometry

#: voxel edge (LDU); 2 LDU = 0.8 mm
VOXEL_LDU = 2.0


@dataclass(frozen=True)
class Solid:
    """A voxel grid in the part's frame: origin (corner of voxel 0,0,0), edge and two masks."""

    origin: np.ndarray
    edge: float
    solid: np.ndarray      # bool [nx, ny, nz]: surface or interior
    core: np.ndarray       # bool: solid voxels whose six neighbours are solid too (one voxel in)

    def lookup(self, pts: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """Return, for points *pts* (n x 3, part frame), whether each falls in a True voxel of *mask*."""
        idx = np.floor((pts - self.origin) / self.edge).astype(np.int64)
        shape = np.array(mask.shape)
        ok = np.all((idx >= 0) & (idx < shape), axis=1)
        out = np.zeros(len(pts), dtype=bool)
        i = idx[ok]
        out[ok] = mask[i[:, 0], i[:, 1], i[:, 2]]
        return out

    def centres(self, mask: np.ndarray) -> np.ndarray:
        """Return the centres (part frame) of the True voxels of *mask*."""
        return np.argwhere(mask) * self.edge + self.origin + self.edge / 2


def _sample_triangles(tris: np.ndarray, step: float) -> np.ndarray:
    """Return points covering every triangle no further apart than *step*."""
    if not len(tris):
        return np.zeros((0, 3))
    edges = np.stack([np.linalg.norm(tris[:, 1] - tris[:, 0], axis=1), np.linalg.norm(tris[:, 2] - tris[:, 1], axis=1),
                      np.linalg.norm(tris[:, 0] - tris[:, 2], axis=1)], axis=1)
    n = np.maximum(1, np.ceil(edges.max(axis=1) / step)).astype(int)
    out = [tris.reshape(-1, 3)]
    for k in np.unique(n):
        group = tris[n == k]
        a, b = np.meshgrid(np.arange(k + 1), np.arange(k + 1), indexing="ij")
        keep = a + b <= k
        u = (a[keep] / k)[:, None]
        v = (b[keep] / k)[:, None]
        w = 1 - u - v
        pts = (group[:, None, 0] * w + group[:, None, 1] * u + group[:, None, 2] * v)
        out.append(pts.reshape(-1, 3))
    return np.concatenate(out)


def _shift_or(mask: np.ndarray) -> np.ndarray:
    """Return *mask* grown by one voxel along each of the six axis directions."""
    grown = mask.copy()
    grown[1:] |= mask[:-1]
    grown[:-1] |= mask[1:]
    grown[:, 1:] |= mask[:, :-1]
    grown[:, :-1] |= mask[:, 1:]
    grown[:, :, 1:] |= mask[:, :, :-1]
    grown[:, :, :-1] |= mask[:, :, 1:]
    return grown


def _shift_and(mask: np.ndarray) -> np.ndarray:
    """Return the voxels of *mask* whose six neighbours are all in *mask* (one voxel eroded)."""
    core = mask.copy()
    core[1:] &= mask[:-1]
    core[:-1] &= mask[1:]
    core[:, 1:] &= mask[:, :-1]
    core[:, :-1] &= mask[:, 1:]
    core[:, :, 1:] &= mask[:, :, :-1]
    core[:, :, :-1] &= mask[:, :, 1:]
    core[[0, -1]] = False
    core[:, [0, -1]] = False
    core[:, :, [0, -1]] = False
    return core


@functools.cache
def part_solid(lib: str, name: str, edge: float = VOXEL_LDU) -> Solid:
    """Return the voxel solid of part *name* (cached): surface voxels plus enclosed voxels."""
    geo = part_geometry(lib, name)
    tris = geo.triangles
    if not len(tris):
        return Solid(np.zeros(3), edge, np.zeros((1, 1, 1), bool), np.zeros((1, 1, 1), bool))
    lo, hi = geo.bbox
    origin = lo - edge            # one empty voxel of margin all round
    shape = np.ceil((hi - origin) / edge).astype(int) + 2
    surface = np.zeros(shape, dtype=bool)
    pts = _sample_triangles(tris, edge / 2)
    idx = np.clip(np.floor((pts - origin) / edge).astype(np.int64), 0, shape - 1)
    surface[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    outside = np.zeros(shape, dtype=bool)
    outside[[0, -1]] = True
    outside[:, [0, -1]] = True
    outside[:, :, [0, -1]] = True
    outside &= ~surface
    free = ~surface
    while True:
        grown = _shift_or(outside) & free
        if grown.sum() == outside.sum():
            break
        outside = grown
    solid = ~outside
    return Solid(origin, edge, solid, _shift_and(solid))
