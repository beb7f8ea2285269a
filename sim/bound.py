"""The hardware bound of a rollout: its ray tests alone, replayed by a bare compiled loop.

:func:`dump_ray_tests` steps a batch under a table policy, exactly as the compiled rollout
would (observe, policy, step: the same trajectory to the last bit), and writes down, for every
robot-step, what the IR sensing had to test: each ray's origin and direction in the world
frame, and the surfaces it cast them at (:func:`cast_at`: of the surfaces the broad phase gave
that robot, those within its reach and not a closed shape's edge seen from behind; segments and
circles, copied out as they stood). :func:`replay` then runs only those ray tests, every ray of
a robot-step against every one of its surfaces, keeping each ray's nearest hit and its incidence
cosine, in a loop laid out for the machine (flat arrays, one robot-step after another, the
surface outer and the rays inner, branch-free). Its time per robot-step, with the data in
cache as the rollout's are (a chunk of :data:`CHUNK` robot-steps replayed more than once: the
passes after the first), is what the rollout could at best cost if sensing were all there
is; :mod:`sim.bench` reports the rollout's time as a multiple of it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from sim import kernels
from sim.core import Batch
from sim.policy import TablePolicy

_PARALLEL = 1e-12  # as in sim.kernels: |den| at or below this, the ray runs parallel
_SIDE = 1.0 + 1e-6  # as in sim.kernels: the back-face slack, in body radii


@dataclass(frozen=True)
class RayDump:
    """The ray tests of a rollout, robot-step after robot-step (step-major, then robot order).

    ``rays`` [4, R] holds the rows ox, oy, dx, dy (a ray per column, world frame, unit direction,
    laid out for the loop: each row contiguous); robot-step k owns
    rays ``ray_start[k] ... ray_start[k + 1] - 1``, segments ``seg[seg_start[k] ...]`` (rows
    ``(ax, ay, ux, uy, L)``) and circles ``circ[circ_start[k] ...]`` (rows ``(cx, cy, r)``).
    """

    rays: np.ndarray
    ray_start: np.ndarray
    seg: np.ndarray
    seg_start: np.ndarray
    circ: np.ndarray
    circ_start: np.ndarray

    @property
    def robot_steps(self) -> int:
        """How many robot-steps the dump holds."""
        return len(self.ray_start) - 1

    @property
    def tests(self) -> int:
        """Return the number of ray tests: per robot-step, its rays times its surfaces."""
        rays = np.diff(self.ray_start)
        return int((rays * (np.diff(self.seg_start) + np.diff(self.circ_start))).sum())


def _policy_step(batch: Batch, policy: TablePolicy, index: np.ndarray, value: np.ndarray) -> None:
    P = policy
    kernels.table_indices(0, batch.n, batch.observe(), P.pair_start, P.unit, P.bit, P.state, P.n_atoms, P.lcol,
                          P.lval, P.rcol, P.rval, P.shift, P.offset, P.table, P.block_start, P.block_nodes,
                          P.block_delays, P.block_root, P.block_bit, P.node_kind, P.node_a, P.node_b, P.node_orf,
                          P.node_inv, P.node_lcol, P.node_lval, P.node_rcol, P.node_rval, P.node_slot, P.delay_src,
                          P.gate_state, value, index)


def cast_at(batch: Batch) -> tuple[np.ndarray, np.ndarray]:
    """Return the masks ``[n, candidates]`` of the broad phase's segments and circles that
    :func:`sim.kernels.sense_ir` casts its rays at in the batch's present state: those whose
    distance from the robot's centre is at most its reach and, for a closed shape's edge, that
    do not lie more than a body radius behind it (the same arithmetic, so the same choice)."""
    px, py = batch.x[:, None], batch.y[:, None]
    lim, r = batch.reach[:, None], batch.radius[:, None]
    seg = np.take_along_axis(batch._seg, batch._cand_seg[:, :, None], axis=1)
    ax, ay, ux, uy, L, one = (seg[:, :, c] for c in range(6))
    t = np.minimum(np.maximum((px - ax) * ux + (py - ay) * uy, 0.0), L)
    ex = px - (ax + t * ux)
    ey = py - (ay + t * uy)
    facing = (one == 0.0) | ((px - ax) * uy - (py - ay) * ux >= -r * _SIDE)
    listed = np.arange(batch._cand_seg.shape[1])[None, :] < batch._n_cand_seg[:, None]
    seg_mask = listed & (np.sqrt(ex * ex + ey * ey) <= lim) & facing
    circ = np.take_along_axis(batch._circ, batch._cand_circ[:, :, None], axis=1)
    ex = px - circ[:, :, 0]
    ey = py - circ[:, :, 1]
    listed = np.arange(batch._cand_circ.shape[1])[None, :] < batch._n_cand_circ[:, None]
    circ_mask = listed & (np.sqrt(ex * ex + ey * ey) - circ[:, :, 2] <= lim)
    return seg_mask, circ_mask


def dump_ray_tests(batch: Batch, policy: TablePolicy, steps: int) -> RayDump:
    """Step *batch* *steps* control steps under *policy* (as :meth:`Batch.rollout_tables` does)
    and return the :class:`RayDump` of every robot-step's IR ray tests."""
    n = batch.n
    K = batch.ir_rays.shape[2]
    mi = batch.ir_rays.shape[1]
    lane_q = np.tile(np.arange(mi), K)  # lane t * mi + q belongs to sensor q
    ray_mask = lane_q[None, :] < batch.n_ir[:, None]
    rays, segs, circs = [], [], []
    n_rays, n_segs, n_circs = [], [], []
    index = np.zeros(n, np.int64)
    assert policy.node_kind is not None  # a gate policy
    value = np.zeros(len(policy.node_kind), np.int64)
    for _ in range(steps):
        _policy_step(batch, policy, index, value)  # observe() runs the broad phase when due
        c = np.cos(batch.th)[:, None]
        s = np.sin(batch.th)[:, None]
        mx = batch._mount_x[:, lane_q]
        my = batch._mount_y[:, lane_q]
        ox = batch.x[:, None] + c * mx - s * my
        oy = batch.y[:, None] + s * mx + c * my
        dx = c * batch._ray_x - s * batch._ray_y
        dy = s * batch._ray_x + c * batch._ray_y
        rays.append(np.stack([ox[ray_mask], oy[ray_mask], dx[ray_mask], dy[ray_mask]]))
        n_rays.append(ray_mask.sum(axis=1))
        seg_mask, circ_mask = cast_at(batch)
        rows = np.take_along_axis(batch._seg[:, :, :5], batch._cand_seg[:, :, None], axis=1)
        segs.append(rows[seg_mask])
        n_segs.append(seg_mask.sum(axis=1))
        rows = np.take_along_axis(batch._circ[:, :, :3], batch._cand_circ[:, :, None], axis=1)
        circs.append(rows[circ_mask])
        n_circs.append(circ_mask.sum(axis=1))
        batch.step(index.copy())

    def starts(counts):
        return np.concatenate([[0], np.cumsum(np.concatenate(counts))]).astype(np.int64)

    return RayDump(np.ascontiguousarray(np.concatenate(rays, axis=1)), starts(n_rays),
                   np.ascontiguousarray(np.concatenate(segs).reshape(-1, 5)), starts(n_segs),
                   np.ascontiguousarray(np.concatenate(circs).reshape(-1, 3)), starts(n_circs))


#: robot-steps of a piece of :func:`split`: their rays, surfaces and results (about 1.2 kB a
#: robot-step here) stay in a 256 kB share of the core's level-2 cache between passes
CHUNK = 200


@njit(cache=True, nogil=True, error_model="numpy")
def _replay(rays, ray_start, seg, seg_start, circ, circ_start, best_d, best_c, passes):
    most = 0
    for k in range(ray_start.size - 1):
        most = max(most, ray_start[k + 1] - ray_start[k])
    # a robot-step's rays copied into scratch of the loop's own (no aliasing: it vectorises)
    ox, oy, dx, dy = np.empty(most), np.empty(most), np.empty(most), np.empty(most)
    bd, bc = np.empty(most), np.empty(most)
    tests = 0
    for p in range(passes):
        for k in range(ray_start.size - 1):
            r0 = ray_start[k]
            nr = ray_start[k + 1] - r0
            for r in range(nr):
                ox[r] = rays[0, r0 + r]
                oy[r] = rays[1, r0 + r]
                dx[r] = rays[2, r0 + r]
                dy[r] = rays[3, r0 + r]
                bd[r] = math.inf
                bc[r] = 0.0
            for j in range(seg_start[k], seg_start[k + 1]):
                ax, ay, ux, uy, L = seg[j, 0], seg[j, 1], seg[j, 2], seg[j, 3], seg[j, 4]
                for r in range(nr):
                    den = dx[r] * uy - dy[r] * ux
                    inv = 1.0 / den
                    wx = ax - ox[r]
                    wy = ay - oy[r]
                    sd = (wx * uy - wy * ux) * inv
                    td = (wx * dy[r] - wy * dx[r]) * inv
                    cs = abs(den)
                    hit = (cs > _PARALLEL) & (sd >= 0.0) & (td >= 0.0) & (td <= L) & (sd < bd[r])
                    bc[r] = cs if hit else bc[r]
                    bd[r] = sd if hit else bd[r]
            for j in range(circ_start[k], circ_start[k + 1]):
                cx, cy, cr = circ[j, 0], circ[j, 1], circ[j, 2]
                cr2 = cr * cr
                for r in range(nr):
                    ex = ox[r] - cx
                    ey = oy[r] - cy
                    b = ex * dx[r] + ey * dy[r]
                    disc = b * b - (ex * ex + ey * ey - cr2)
                    root = math.sqrt(max(disc, 0.0))
                    sd = -b - root
                    hit = (disc >= 0.0) & (sd >= 0.0) & (sd < bd[r])
                    bc[r] = root / cr if hit else bc[r]
                    bd[r] = sd if hit else bd[r]
            for r in range(nr):
                best_d[r0 + r] = bd[r]
                best_c[r0 + r] = bc[r]
            if p == 0:
                tests += nr * (seg_start[k + 1] - seg_start[k] + circ_start[k + 1] - circ_start[k])
    return tests


def replay(dump: RayDump, best_d: np.ndarray | None = None, best_c: np.ndarray | None = None,
           passes: int = 1) -> int:
    """Run every ray test of *dump* in the bare compiled loop; return how many it ran (in one pass).

    The dump is gone through *passes* times over (on a piece of :func:`split`, every pass after
    the first finds its data in cache). Each ray's nearest hit distance (inf for none) and
    incidence cosine go into *best_d* and *best_c* ([R] each; fresh arrays when not given)."""
    R = dump.rays.shape[1]
    best_d = np.empty(R) if best_d is None else best_d
    best_c = np.empty(R) if best_c is None else best_c
    return int(_replay(dump.rays, dump.ray_start, dump.seg, dump.seg_start, dump.circ, dump.circ_start,
                       best_d, best_c, passes))


def split(dump: RayDump, size: int = CHUNK) -> list[RayDump]:
    """Return *dump* cut into dumps of *size* robot-steps (the last one shorter), each with its
    own contiguous arrays: the pieces :func:`warm_time` replays."""
    parts = []
    for a in range(0, dump.robot_steps, size):
        b = min(a + size, dump.robot_steps)
        rs, ss, cs = dump.ray_start[a:b + 1], dump.seg_start[a:b + 1], dump.circ_start[a:b + 1]
        parts.append(RayDump(np.ascontiguousarray(dump.rays[:, rs[0]:rs[-1]]), rs - rs[0],
                             np.ascontiguousarray(dump.seg[ss[0]:ss[-1]]), ss - ss[0],
                             np.ascontiguousarray(dump.circ[cs[0]:cs[-1]]), cs - cs[0]))
    return parts


def warm_time(parts: list[RayDump], passes: int = 4) -> float:
    """Return the seconds of one pass over all of *parts* (:func:`split`) with each part's data
    in cache: each part replayed once untimed, then *passes* times in one timed call, less the
    time of the same call on no robot-steps (the call itself), the sum divided by *passes*."""
    empty = RayDump(np.empty((4, 0)), np.zeros(1, np.int64), np.empty((0, 5)), np.zeros(1, np.int64),
                    np.empty((0, 3)), np.zeros(1, np.int64))
    call = math.inf
    for _ in range(20):
        t = time.perf_counter()
        replay(empty, passes=passes)
        call = min(call, time.perf_counter() - t)
    total = 0.0
    for part in parts:
        best_d, best_c = np.empty(part.rays.shape[1]), np.empty(part.rays.shape[1])
        replay(part, best_d, best_c)
        t = time.perf_counter()
        replay(part, best_d, best_c, passes=passes)
        total += time.perf_counter() - t
    net = total - call * len(parts)
    return (net if net > 0 else total) / passes  # (a smoke run's few tests: the call kept in)
