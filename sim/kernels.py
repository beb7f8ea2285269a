"""Compiled stages of the batched core: numba loops over robots, float64, IEEE arithmetic.

Every stage of a control step that touches geometry runs here, one robot after another, each
robot reading and writing only its own row of the batch's robot-major arrays (``[n, ...]``): the
broad phase, the IR rays and their responses, the light sensors, noise and quantisation, motors,
kinematics, contacts, box pushing and the step records. So a robot's result never depends on
what else is in the batch, and the loops are written to do the model's arithmetic in the same
order as the per-robot reference loop (:mod:`sim.reference`), which they match to the last bit.

Compiled with ``cache=True`` and without ``fastmath``: no reassociation, no fused multiply-adds,
so a sum or a product is the same double whether numpy, Python or this module computes it.
``math.sin``, ``math.cos`` and ``math.acos`` here call the C library, as Python's ``math``
does (the reference loop uses it), so every machine with the same C library gets the same
bits, whatever SIMD code its numpy picked.

Every stage loops over a range of robots ``lo ... hi - 1``: :class:`sim.core.Batch` calls each
once per control step for all robots, and :func:`rollout_tables` runs whole trials of table
policies (:mod:`sim.policy`) by calling the same stages, step after step, on tiles of
robots shared out among the threads.

Geometry conventions: segments are ``(ax, ay, ux, uy, L, one_sided)`` rows (start point, unit
direction, length, and 1.0 for an edge of a closed counter-clockwise shape, seen from outside
only); circles ``(cx, cy, cr)``. This module imports nothing from :mod:`sim`: model constants
(ray weights, contact iterations, bump depth, box fractions) come in as arguments.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

_jit = njit(cache=True, nogil=True)
# helpers called once per robot and step with many array arguments: inlined where they are
# used (a call would pass every array's fields one by one)
_inline = njit(cache=True, nogil=True, inline="always")

_PARALLEL = 1e-12  # |den| at or below this: a ray runs parallel to a segment
_SIDE = 1.0 + 1e-6  # back-face slack, in body radii
_INF = math.inf
#: additive-noise (noise floor) channels: channel c of a reading draws its floor noise on this + c
FLOOR_CHANNEL_BASE = 3000
_CLEAR = 1.0 + 1e-9  # squared-distance slack of the contact loop's quick rejection

# splitmix64 (see sim.noise)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_CHANNEL_STRIDE = np.uint64(1 << 16)
_UNIT2 = 2.0 * 2.0 ** -53

# rows of the motion output array of move()
SUM_L, SUM_R, TH0, BX0, BY0 = range(5)
#: rows of the float records written by records(), in this order
RECORD_ROWS = ("max_ir", "max_virtual_ir", "front", "v", "w", "wheel_diff", "box_dist", "box_push", "coverage")


# ----------------------------------------------------------------------------- scalar helpers

@_jit
def fmax(a, b):
    """Return the larger of two floats, numpy's ``maximum`` for non-NaN values (a on ties)."""
    return a if a >= b else b


@_jit
def fmin(a, b):
    """Return the smaller of two floats, numpy's ``minimum`` for non-NaN values (a on ties)."""
    return a if a <= b else b


@_jit
def point_segment(px, py, ax, ay, ux, uy, L):
    """Return ``(d, qx, qy)``: distance from a point to a segment and the closest point on it."""
    t = (px - ax) * ux + (py - ay) * uy
    t = fmin(fmax(t, 0.0), L)
    qx = ax + t * ux
    qy = ay + t * uy
    ex = px - qx
    ey = py - qy
    return math.sqrt(ex * ex + ey * ey), qx, qy


@_jit
def point_segment_sq(px, py, ax, ay, ux, uy, L):
    """Return the squared distance from a point to a segment."""
    t = (px - ax) * ux + (py - ay) * uy
    t = fmin(fmax(t, 0.0), L)
    ex = (px - ax) - t * ux
    ey = (py - ay) - t * uy
    return ex * ex + ey * ey


@_jit
def analytic_ir(x):
    """Return the analytic IR response ``(4 / (1 + x)**2 - 1) / 3`` at normalised distance x."""
    g = 1.0 + fmin(x, 1.0)
    g = g * g
    return (4.0 / g - 1.0) * (1.0 / 3.0)


@_jit
def lut_ir(values, nd, na, x, angle, angle_scale):
    """Return the bilinear look-up of a flattened [nd, na] IR table at normalised distance x and
    incidence *angle* (rad, the arccos of the incidence cosine); *angle_scale* turns an angle into
    a column position ((na - 1) / (pi / 2))."""
    fd = fmin(fmax(x, 0.0), 1.0) * (nd - 1)
    fa = angle * angle_scale
    i = min(int(fd), nd - 2)
    j = min(int(fa), na - 2)
    u = fd - i
    w = fa - j
    at = i * na + j
    a = values[at]
    top = a + (values[at + 1] - a) * w
    at += na
    a = values[at]
    bottom = a + (values[at + 1] - a) * w
    return top + (bottom - top) * u


@_jit
def splitmix64(x):
    """Return the splitmix64 finaliser of a uint64 (wrapping arithmetic)."""
    z = x + _GOLDEN
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    return z ^ (z >> _S31)


@_jit
def noise(key, step, channel):
    """Return the noise in [-1, 1) of robot *key* (uint64) on *channel* at control *step*:
    ``splitmix64(key + splitmix64(step * 2**16 + channel))`` mapped to a double."""
    return keyed_noise(key, channel_hash(step, channel))


@_jit
def channel_hash(step, channel):
    """Return the inner hash ``splitmix64(step * 2**16 + channel)`` of :func:`noise`, the same
    for every robot (worked out once per step and channel by the loops over robots)."""
    return splitmix64(np.uint64(step) * _CHANNEL_STRIDE + np.uint64(channel))


@_jit
def keyed_noise(key, inner):
    """Return :func:`noise` of robot *key* from the step's and channel's :func:`channel_hash`."""
    h = splitmix64(inner + key)
    return np.float64(h >> _S11) * _UNIT2 - 1.0


@_jit
def quantize(value, u, level):
    """Return the 10-bit reading of a normalised *value* under noise *u*:
    ``floor(1023 * value * (1 + level * u) + 0.5)`` clipped to 0 ... 1023."""
    v = (1.0 + u * level) * value * 1023.0 + 0.5
    v = np.floor(v)
    return np.int32(fmin(fmax(v, 0.0), 1023.0))


# ----------------------------------------------------------------------------- array helpers

@_jit
def noise_table(keys, step, channels, out):
    """Fill *out* [len(channels), len(keys)] with :func:`noise` of every key on every channel."""
    for c in range(channels.size):
        for i in range(keys.size):
            out[c, i] = noise(keys[i], step, channels[c])


@_jit
def noise_pairs(keys, step, channels, out):
    """Fill *out* with :func:`noise` of keys[i] on channels[i] (flat arrays of one size)."""
    for i in range(keys.size):
        out[i] = noise(keys[i], step, channels[i])


@_jit
def analytic_ir_array(x, out):
    """Fill *out* with :func:`analytic_ir` of every element of the flat array *x*."""
    for i in range(x.size):
        out[i] = analytic_ir(x[i])


@_jit
def lut_ir_array(values, nd, na, x, cos_incidence, angle_scale, out):
    """Fill *out* with :func:`lut_ir` at each (x, arccos of the incidence cosine clipped to
    [0, 1]) pair of the flat arrays."""
    for i in range(x.size):
        out[i] = lut_ir(values, nd, na, x[i], math.acos(fmin(fmax(cos_incidence[i], 0.0), 1.0)), angle_scale)


# ----------------------------------------------------------------------------- broad phase

@_jit
def broadphase(lo, hi, x, y, seg, seg_lo, seg_hi, circ, n_circ, reach, nbox, grid_of, grid_frame, grid_shape,
               cell_base, seg_start, seg_rows, circ_start, circ_rows, cand_seg, n_cand_seg, cand_circ, n_cand_circ):
    """List, per robot, the segments and circles whose distance from its centre is at most
    reach[i], in their row order: ``cand_seg[i, :n_cand_seg[i]]`` and the same for circles.

    Robot i's segments are rows ``seg_lo[i] ... seg_hi[i] - 1`` of ``seg[i]``: the box's
    (``seg_lo[i] ... nbox - 1``, moving) and the static ones; its circles rows
    ``0 ... n_circ[i] - 1`` of ``circ[i]``. Where its layout has a grid
    (:class:`sim.broadgrid.BroadGrids`: *grid_of*, *grid_frame*, ... *circ_rows*), static rows
    are tested only where the grid lists them for the cell under the robot (off the grid, its
    layout's off-grid cell); every row the grid leaves out lies beyond the reach, so the lists
    are those of testing every row. That holds for a ``reach[i]`` no larger than the reach the
    grid was built for (:func:`sim.broadgrid.build_grids`), with ``seg_lo[i]`` 0 (a robot with
    the box) or *nbox* (without) and the static rows from *nbox* on.
    """
    for i in range(lo, hi):
        px, py, lim = x[i], y[i], reach[i]
        g = grid_of[i]
        nx, ny = grid_shape[g, 0], grid_shape[g, 1]
        k = 0
        if nx == 0:  # a layout without a grid: every row, in order
            for j in range(seg_lo[i], seg_hi[i]):
                k = _list_segment(i, j, k, px, py, lim, seg, cand_seg)
            n_cand_seg[i] = k
            k = 0
            for j in range(n_circ[i]):
                k = _list_circle(i, j, k, px, py, lim, circ, cand_circ)
            n_cand_circ[i] = k
            continue
        fx = (px - grid_frame[g, 0]) / grid_frame[g, 2]
        fy = (py - grid_frame[g, 1]) / grid_frame[g, 2]
        cell = cell_base[g] + nx * ny  # off the grid
        if fx >= 0.0 and fx < nx and fy >= 0.0 and fy < ny:
            cell = cell_base[g] + int(fy) * nx + int(fx)
        for j in range(seg_lo[i], nbox):  # the box's rows first, then the cell's (all above nbox)
            k = _list_segment(i, j, k, px, py, lim, seg, cand_seg)
        for p in range(seg_start[cell], seg_start[cell + 1]):
            k = _list_segment(i, seg_rows[p], k, px, py, lim, seg, cand_seg)
        n_cand_seg[i] = k
        k = 0
        for p in range(circ_start[cell], circ_start[cell + 1]):
            k = _list_circle(i, circ_rows[p], k, px, py, lim, circ, cand_circ)
        n_cand_circ[i] = k


@_inline
def _list_segment(i, j, k, px, py, lim, seg, cand_seg):
    """Write segment row j at ``cand_seg[i, k]``; return k + 1 when it lies within *lim* of
    (px, py), else k (the row is written always and kept so: no branch on the distance)."""
    d = point_segment(px, py, seg[i, j, 0], seg[i, j, 1], seg[i, j, 2], seg[i, j, 3], seg[i, j, 4])[0]
    cand_seg[i, k] = j
    return k + (d <= lim)


@_inline
def _list_circle(i, j, k, px, py, lim, circ, cand_circ):
    """Write circle row j at ``cand_circ[i, k]``; return k + 1 when it lies within *lim*, else k."""
    ex = px - circ[i, j, 0]
    ey = py - circ[i, j, 1]
    cand_circ[i, k] = j
    return k + (math.sqrt(ex * ex + ey * ey) - circ[i, j, 2] <= lim)


# ----------------------------------------------------------------------------- IR sensing

@njit(cache=True, nogil=True, error_model="numpy")
def sense_ir(lo, hi, x, y, th, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ, radius, reach,  # noqa: C901
             near_margin, n_ir, mount, rays, is_lut, weights, near, resp, table, nd, na, angle_scale, cell_bound,
             mount_x, mount_y, mount_r2, ray_x, ray_y):
    """Cast every IR ray of robots lo ... hi - 1 and write each sensor's response into ``resp[i, q]``.

    For robot i, each candidate surface (:func:`broadphase`) within ``reach[i]`` of its centre,
    and not a closed shape's edge seen from more than a body radius behind, is moved into the
    body frame; every IR sensor q whose mount lies within range of it (``mount[i, q]`` is
    ``(mx, my, range**2 (1 + 1e-9)**2, range)``) casts its rays (``rays[i, q, t]``, unit
    directions) at it. A ray keeps its nearest hit, and on ties the largest incidence cosine.
    ``near[i]`` is set when a candidate lies within ``near_margin[i]`` of the body's surface.

    The same figures laid out for the segment loop, which runs over all rays of a robot at once
    (branch-free, so the compiler vectorises it; every ray still does the arithmetic of the
    reference loop's ray test (:func:`sim.reference._ray_segment`) in its order, and a ray of a
    sensor out of range changes nothing, as if skipped):
    ``mount_x``, ``mount_y``, ``mount_r2`` [n, mi] are the mounts' columns of *mount*, and
    ``ray_x``, ``ray_y`` [n, K * mi] the rays' directions, ray t of sensor q at ``t * mi + q``.
    The circles' loop does :func:`sim.reference._ray_circle`'s arithmetic the same way. Before
    a surface's ray loop, one loop over the sensors works out what does not depend on the ray
    (the mount's offset from the surface, the segment test's numerator of the distance, the
    circle test's ``|e|**2 - r**2``) and folds the sensor's range test into it (a length of -1,
    an infinite ``|e|**2 - r**2``: no ray of a sensor out of range can hit), so the ray loops run
    over all ``mi`` sensors, a trip count the same for every surface, with fewer operations and
    no flags. A surface within reach that no sensor is in range of goes through the ray loops
    too, all its rays missing: skipping it took a branch per surface that changes with the
    heading, which cost more than the loops it saved. In the ray loops each test that
    can miss sends the distance to infinity by a select of its own (no boolean masks to combine:
    they vectorised into packing and unpacking). Both loops write out the same nearest-hit
    update: a shared helper, even inlined, measured about 25 % slower here (the loops no longer
    vectorise as well). The responses start from each sensor's nearest hit over its rays (one
    vectorised loop), so a sensor whose rays all miss costs one test.

    A ray that sees something (x = distance / range < 1) adds ``weights[i, t]`` times its response
    to the sensor's (the largest of its rays', 0 for none): :func:`analytic_ir` at x, or for a
    look-up-table sensor (``is_lut[i, q]``) :func:`lut_ir` of the flattened [nd, na] *table* at
    x and the arccos of the incidence cosine clipped to [0, 1]. ``cell_bound[k]`` bounds every
    look-up between table rows k and k + 1 (:attr:`sim.lut.IRTable.cell_bounds`): a ray whose
    bound times its weight cannot exceed the sensor's reading so far is skipped, which leaves
    the maximum, and so the reading, exactly as it was.

    Its cyclomatic complexity (radon 55) is above the project's 20 on purpose: the segment and
    circle loops are written out inside one compiled loop nest, because a shared helper, even
    inlined, measured about 25 % slower (see above), and each select of the ray loops (a
    conditional expression, the branch-free form the vectoriser wants) counts as a branch;
    ``noqa: C901`` on the definition says so.
    """
    mi = mount.shape[1]
    K = rays.shape[2]
    best_d = np.empty(K * mi)  # ray t of sensor q at t * mi + q
    best_c = np.empty(K * mi)
    q_wx = np.empty(mi)  # per sensor, for the surface in hand
    q_wy = np.empty(mi)
    q_s = np.empty(mi)
    q_len = np.empty(mi)
    keep = np.empty(cand_seg.shape[1], np.int64)  # the robot's segments within reach
    keep_circ = np.empty(cand_circ.shape[1], np.int64)  # and its circles
    half = K // 2
    for i in range(lo, hi):
        px, py, r = x[i], y[i], radius[i]
        nq = n_ir[i]
        # the heading's cosine and sine and the rays' nearest hits are set up once the lists show
        # a surface within reach; a robot with none reads 0 on every sensor (as its rays, all
        # missing, would give)
        c = 0.0
        s = 0.0
        close = False
        lim = reach[i]
        margin = near_margin[i]
        # a surface whose distance from the centre exceeds both lim and margin + r by a relative
        # 1e-9 is neither within reach nor close: found from the squared distance, no square root
        # (the slack is far above the rounding of the square root and of d - r)
        far = fmax(lim, margin + r) * (1.0 + 1e-9) if (margin >= 0.0) & (r >= 0.0) else _INF
        far2 = far * far
        # the candidates within reach (and not an edge seen from behind), listed without a branch
        # per candidate (which changes as robots move, and no predictor learns)
        ns = 0
        for k in range(n_cand_seg[i]):
            j = cand_seg[i, k]
            ax, ay, ux, uy, L = seg[i, j, 0], seg[i, j, 1], seg[i, j, 2], seg[i, j, 3], seg[i, j, 4]
            # point_segment's distance, written out to test its square too
            tt = (px - ax) * ux + (py - ay) * uy
            tt = fmin(fmax(tt, 0.0), L)
            ex = px - (ax + tt * ux)
            ey = py - (ay + tt * uy)
            e2 = ex * ex + ey * ey
            d = math.sqrt(e2)
            inside = e2 <= far2
            close |= inside & (d - r <= margin)
            facing = (seg[i, j, 5] == 0.0) | ((px - ax) * uy - (py - ay) * ux >= -r * _SIDE)
            keep[ns] = j
            ns += inside & (d <= lim) & facing
        # the circles within reach, listed the same way
        nc = 0
        for k in range(n_cand_circ[i]):
            j = cand_circ[i, k]
            cx, cy, cr = circ[i, j, 0], circ[i, j, 1], circ[i, j, 2]
            ex = px - cx
            ey = py - cy
            e2 = ex * ex + ey * ey
            reject = (far + cr) * (1.0 + 1e-9) if cr >= 0.0 else _INF
            d = math.sqrt(e2) - cr
            inside = e2 <= reject * reject
            close |= inside & (d - r <= margin)
            keep_circ[nc] = j
            nc += inside & (d <= lim)
        seen = ns + nc > 0
        if seen:
            c = math.cos(th[i])
            s = math.sin(th[i])
            for lane in range(K * mi):
                best_d[lane] = _INF
                best_c[lane] = 0.0
        for k in range(ns):
            j = keep[k]
            ax, ay, ux, uy, L = seg[i, j, 0], seg[i, j, 1], seg[i, j, 2], seg[i, j, 3], seg[i, j, 4]
            one = seg[i, j, 5] != 0.0
            rx = ax - px
            ry = ay - py
            bax = c * rx + s * ry
            bay = c * ry - s * rx
            bux = c * ux + s * uy
            buy = c * uy - s * ux
            two = not one
            # per sensor: whether it is within range of the segment (point_segment_sq, inlined) and
            # the parts of the ray test that do not depend on the ray; a sensor out of range (or
            # past n_ir) gets the length -1, so that no ray of it can hit (td <= -1 after td >= 0)
            for q in range(mi):
                mx = mount_x[i, q]
                my = mount_y[i, q]
                tt = (mx - bax) * bux + (my - bay) * buy
                tt = fmin(fmax(tt, 0.0), L)
                ex = (mx - bax) - tt * bux
                ey = (my - bay) - tt * buy
                wx = bax - mx
                wy = bay - my
                q_wx[q] = wx
                q_wy[q] = wy
                q_s[q] = wx * buy - wy * bux
                inside = (q < nq) & (ex * ex + ey * ey <= mount_r2[i, q])
                q_len[q] = L if inside else -1.0
            # every ray at once: the ray-segment test, without branches
            for t in range(K):
                base = t * mi
                for q in range(mi):
                    lane = base + q
                    dx = ray_x[i, lane]
                    dy = ray_y[i, lane]
                    den = dx * buy - dy * bux
                    cs = abs(den)
                    inv = 1.0 / den
                    sd = q_s[q] * inv
                    td = (q_wx[q] * dy - q_wy[q] * dx) * inv
                    # a miss is at infinity: not facing (|den| <= _PARALLEL, or den >= -_PARALLEL
                    # for a one-sided edge), behind the ray, off either end or out of range
                    sd = sd if (-cs if two else den) < -_PARALLEL else _INF
                    sd = sd if sd >= 0.0 else _INF
                    sd = sd if td >= 0.0 else _INF
                    sd = sd if td <= q_len[q] else _INF
                    bd = best_d[lane]
                    bc = best_c[lane]
                    tie = cs if sd == bd else bc  # a tie at a finite distance keeps the larger cosine
                    tie = tie if sd < _INF else bc
                    best_c[lane] = cs if sd < bd else fmax(bc, tie)
                    best_d[lane] = sd if sd < bd else bd
        for k in range(nc):
            j = keep_circ[k]
            cx, cy, cr = circ[i, j, 0], circ[i, j, 1], circ[i, j, 2]
            rx = cx - px
            ry = cy - py
            bcx = c * rx + s * ry
            bcy = c * ry - s * rx
            cr2 = cr * cr
            # per sensor: whether it is within range of the circle, and the parts of the ray test
            # that do not depend on the ray; a sensor out of range (or past n_ir) gets cc = inf,
            # so that no ray of it can hit (disc = -inf)
            for q in range(mi):
                ex = mount_x[i, q] - bcx
                ey = mount_y[i, q] - bcy
                dm = fmax(math.sqrt(ex * ex + ey * ey) - cr, 0.0)
                q_wx[q] = ex
                q_wy[q] = ey
                inside = (q < nq) & (dm * dm <= mount_r2[i, q])
                q_s[q] = ex * ex + ey * ey - cr2 if inside else _INF
            # every ray at once: the ray-circle test, without branches
            for t in range(K):
                base = t * mi
                for q in range(mi):
                    lane = base + q
                    dx = ray_x[i, lane]
                    dy = ray_y[i, lane]
                    b = q_wx[q] * dx + q_wy[q] * dy
                    disc = b * b - q_s[q]
                    root = math.sqrt(fmax(disc, 0.0))
                    sd = -b - root
                    cs = root / cr
                    sd = sd if disc >= 0.0 else _INF
                    sd = sd if sd >= 0.0 else _INF
                    bd = best_d[lane]
                    bc = best_c[lane]
                    tie = cs if sd == bd else bc
                    tie = tie if sd < _INF else bc
                    best_c[lane] = cs if sd < bd else fmax(bc, tie)
                    best_d[lane] = sd if sd < bd else bd
        near[i] = close
        if not seen:
            for q in range(nq):
                resp[i, q] = 0.0
            continue
        # each sensor's nearest hit, over its rays (vectorised): most sensors see nothing
        for q in range(mi):
            m = best_d[q]
            for t in range(1, K):
                m = fmin(m, best_d[t * mi + q])
            q_s[q] = m
        for q in range(nq):
            rng = mount[i, q, 3]
            if not q_s[q] < rng:  # every ray at x >= 1
                resp[i, q] = 0.0
                continue
            lut = is_lut[i, q]
            v = 0.0
            for u in range(K):
                t = u + half  # the central ray first: it most often gives the maximum
                if t >= K:
                    t -= K  # (no integer division in this loop)
                lane = t * mi + q
                if not best_d[lane] < rng:  # x >= 1 (and no division for a miss)
                    continue
                xt = best_d[lane] / rng
                if not xt < 1.0:
                    continue
                if lut:
                    # no arccos where the cell's largest entry cannot raise v (max is exact)
                    fd = fmin(fmax(xt, 0.0), 1.0) * (nd - 1)
                    if cell_bound[min(int(fd), nd - 2)] * weights[i, t] <= v:
                        continue
                    angle = math.acos(fmin(fmax(best_c[lane], 0.0), 1.0))
                    v = fmax(v, lut_ir(table, nd, na, xt, angle, angle_scale) * weights[i, t])
                else:
                    v = fmax(v, analytic_ir(xt) * weights[i, t])
            resp[i, q] = v


@_jit
def ir_values(lo, hi, resp, n_ir, ir_slot, mount, values):
    """Write the IR readings of robots lo ... hi - 1 into their rows of *values* [n, slots]
    (zeroed first) at the sensors' slots: ``offset + gain * resp ** curve`` with a sensor's
    ``(gain, offset, curve)`` in ``mount[i, q, 4:7]`` (1, 0, 1: the response itself)."""
    for i in range(lo, hi):
        for j in range(values.shape[1]):
            values[i, j] = 0.0
        for q in range(n_ir[i]):
            r = resp[i, q]
            curve = mount[i, q, 6]
            if curve != 1.0:
                r = r ** curve
            values[i, ir_slot[i, q]] = mount[i, q, 5] + mount[i, q, 4] * r


# ----------------------------------------------------------------------------- light sensing

@_jit
def light_readings(lo, hi, x, y, th, lit, n_light, light_body, light_slot, lights, n_lights, seg, seg_lo, seg_hi,
                   circ, n_circ, values):
    """Write the light sensors' readings of the robots with ``lit[i]`` into *values* [n, slots].

    ``light_body[i, q]`` is a sensor's (x, y, cos, sin) of its mount and axis in the body frame,
    ``lights[i, l]`` a light's (x, y, intensity, half distance). A light at distance D and bearing
    beta from the sensor's axis contributes ``intensity * max(cos beta, 0) * h**2 / (h**2 + D**2)``
    unless a segment or circle crosses the line between them; the sum is capped at 1.
    """
    for i in range(lo, hi):
        if not lit[i]:
            continue
        c = math.cos(th[i])
        s = math.sin(th[i])
        for q in range(n_light[i]):
            bx, by, bc, bs = light_body[i, q, 0], light_body[i, q, 1], light_body[i, q, 2], light_body[i, q, 3]
            sx = x[i] + c * bx - s * by
            sy = y[i] + s * bx + c * by
            sdx = c * bc - s * bs
            sdy = s * bc + c * bs
            total = 0.0
            for li in range(n_lights[i]):
                lx, ly, inten, half = lights[i, li, 0], lights[i, li, 1], lights[i, li, 2], lights[i, li, 3]
                ex = lx - sx
                ey = ly - sy
                d2 = ex * ex + ey * ey
                d = math.sqrt(d2)
                cosb = (ex * sdx + ey * sdy) / d if d > 0 else 1.0
                contrib = inten * fmax(cosb, 0.0) * (half * half) / (half * half + d2)
                if _blocked(sx, sy, lx, ly, seg[i], seg_lo[i], seg_hi[i], circ[i], n_circ[i]):
                    contrib = 0.0
                total = contrib if li == 0 else total + contrib
            values[i, light_slot[i, q]] = fmin(total, 1.0)


@_jit
def _blocked(ox, oy, tx, ty, seg, lo, hi, circ, nc):
    """Return True where the open segment from (ox, oy) to (tx, ty) crosses a segment row
    lo ... hi - 1 of *seg*, or passes within a radius of one of the first *nc* circles."""
    dx = tx - ox
    dy = ty - oy
    for j in range(lo, hi):
        ax, ay, ux, uy, L = seg[j, 0], seg[j, 1], seg[j, 2], seg[j, 3], seg[j, 4]
        den = dx * uy - dy * ux
        if not abs(den) > _PARALLEL:
            continue
        inv = 1.0 / den
        wx = ax - ox
        wy = ay - oy
        sp = (wx * uy - wy * ux) * inv
        tp = (wx * dy - wy * dx) * inv
        if sp > 0.0 and sp < 1.0 and tp >= 0.0 and tp <= L:
            return True
    length2 = dx * dx + dy * dy
    for j in range(nc):
        cx, cy, cr = circ[j, 0], circ[j, 1], circ[j, 2]
        t = ((cx - ox) * dx + (cy - oy) * dy) / length2 if length2 > 0 else 0.0
        t = fmin(fmax(t, 0.0), 1.0)
        ex = ox + t * dx - cx
        ey = oy + t * dy - cy
        if ex * ex + ey * ey < cr * cr:
            return True
    return False


# ----------------------------------------------------------------------------- noise and quantisation

@_jit
def readings(lo, hi, values, keys, step, channels, level, floor, obs, virtual):
    """Quantise every robot's readings (*values* [n, m + mv], before noise) under its noise into
    *obs* [n, m] and *virtual* [n, mv] (int32). ``floor[i, j]`` is the amplitude of an additive
    uniform noise on reading j (on channel ``FLOOR_CHANNEL_BASE + channels[j]``), added before the
    multiplicative noise; a zero reading without it stays 0 (whatever its noise)."""
    m = obs.shape[1]
    inner = np.empty(channels.size, dtype=np.uint64)
    inner_floor = np.empty(channels.size, dtype=np.uint64)
    for j in range(channels.size):
        inner[j] = channel_hash(step, channels[j])
        inner_floor[j] = channel_hash(step, FLOOR_CHANNEL_BASE + channels[j])
    nc = channels.size
    # every channel's noise is drawn and quantised, in loops without a branch, which the
    # compiler vectorises (a zero reading without a floor quantises to 0 whatever its noise, so
    # the readings are those of drawing only where needed); the floor's noise only for a robot
    # with a floor
    for i in range(lo, hi):
        key = keys[i]
        any_floor = False
        for j in range(nc):
            any_floor |= floor[i, j] != 0.0
        if any_floor:
            for j in range(nc):
                a = floor[i, j]
                v = values[i, j] + a * keyed_noise(key, inner_floor[j]) if a != 0.0 else values[i, j]
                raw = quantize(v, keyed_noise(key, inner[j]), level)
                if j < m:
                    obs[i, j] = raw
                else:
                    virtual[i, j - m] = raw
        else:
            for j in range(m):
                obs[i, j] = quantize(values[i, j], keyed_noise(key, inner[j]), level)
            for j in range(m, nc):
                virtual[i, j - m] = quantize(values[i, j], keyed_noise(key, inner[j]), level)


# ----------------------------------------------------------------------------- motion and contacts

@_jit
def table_commands(lo, hi, idx, table, table_len, cmd):
    """Fill *cmd* [n, 2] with each robot's motor-table row ``table[i, idx[i]]``; return the
    first robot whose index is out of range, or -1."""
    for i in range(lo, hi):
        k = idx[i]
        if k < 0 or k >= table_len[i]:
            return i
        cmd[i, 0] = table[i, k, 0]
        cmd[i, 1] = table[i, k, 1]
    return -1


@_jit
def _deepest(i, px, py, r, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ):
    """Return ``(depth, nx, ny)``: the deepest overlap of robot i's disc at (px, py) with its
    candidate surfaces and the unit normal to push it out along (ties: the first surface).

    Surfaces clearly clear of the disc (squared distance above r**2 (1 + 1e-9)) are passed over
    without a square root: their depth is negative, so they are never the deepest overlap, and
    where nothing overlaps the callers only ask whether the depth is positive.
    """
    best, nx, ny = -_INF, 0.0, 0.0
    far = r * r * _CLEAR
    for k in range(n_cand_seg[i]):
        j = cand_seg[i, k]
        ux, uy = seg[i, j, 2], seg[i, j, 3]
        if point_segment_sq(px, py, seg[i, j, 0], seg[i, j, 1], ux, uy, seg[i, j, 4]) > far:
            continue  # clear of the disc: a negative depth, never the deepest overlap
        d, qx, qy = point_segment(px, py, seg[i, j, 0], seg[i, j, 1], ux, uy, seg[i, j, 4])
        depth = r - d
        if depth > best:
            best = depth
            if d <= 0.0:
                nx, ny = -uy, ux
            else:
                nx, ny = (px - qx) / d, (py - qy) / d
    for k in range(n_cand_circ[i]):
        j = cand_circ[i, k]
        ex = px - circ[i, j, 0]
        ey = py - circ[i, j, 1]
        reach = r + circ[i, j, 2]
        if ex * ex + ey * ey > reach * reach * _CLEAR:
            continue
        dc = math.sqrt(ex * ex + ey * ey)
        depth = r - (dc - circ[i, j, 2])
        if depth > best:
            best = depth
            if dc > 0.0:
                nx, ny = ex / dc, ey / dc
            else:
                nx, ny = -0.0, 0.0
    return best, nx, ny


@_jit
def _box_push(i, px, py, r, seg, nbox, seg_hi, circ, n_circ, bcx, bcy, bcos, bsin, bhx, bhy, fractions):
    """Return ``(dx, dy, pushed, held)``: how far robot i's box moves when its disc at (px, py)
    presses on it (the largest of *fractions* of the push that keeps the box clear of every
    static segment and circle, else 0), whether it pressed, and whether the box held back."""
    dist, jb, qx, qy = _INF, 0, 0.0, 0.0
    for k in range(nbox):
        d, x_, y_ = point_segment(px, py, seg[i, k, 0], seg[i, k, 1], seg[i, k, 2], seg[i, k, 3], seg[i, k, 4])
        if d < dist:
            dist, jb, qx, qy = d, k, x_, y_
    depth = r - dist
    if not depth > 0.0:
        return 0.0, 0.0, False, False
    if dist <= 0.0:
        nx, ny = seg[i, jb, 3], -seg[i, jb, 2]
    else:
        nx, ny = (px - qx) / dist, (py - qy) / dist
    pdx, pdy = -nx * depth, -ny * depth
    c, s, hx, hy = bcos[i], bsin[i], bhx[i], bhy[i]
    take = 0.0
    for f in fractions:
        cx = bcx[i] + f * pdx
        cy = bcy[i] + f * pdy
        clear = True
        for j in range(nbox, seg_hi[i]):
            ax, ay, ux, uy, L = seg[i, j, 0], seg[i, j, 1], seg[i, j, 2], seg[i, j, 3], seg[i, j, 4]
            bx_, by_ = ax + ux * L, ay + uy * L
            l1x, l1y = c * (ax - cx) + s * (ay - cy), -s * (ax - cx) + c * (ay - cy)
            l2x, l2y = c * (bx_ - cx) + s * (by_ - cy), -s * (bx_ - cx) + c * (by_ - cy)
            if _rect_hits_segment(l1x, l1y, l2x, l2y, hx, hy):
                clear = False
                break
        if clear:
            for j in range(n_circ[i]):
                ox, oy = circ[i, j, 0], circ[i, j, 1]
                lx, ly = c * (ox - cx) + s * (oy - cy), -s * (ox - cx) + c * (oy - cy)
                ex, ey = fmax(abs(lx) - hx, 0.0), fmax(abs(ly) - hy, 0.0)
                if ex * ex + ey * ey < circ[i, j, 2] * circ[i, j, 2]:
                    clear = False
                    break
        if clear:
            take = f
            break
    return pdx * take, pdy * take, True, take < 1.0


@_jit
def _rect_hits_segment(l1x, l1y, l2x, l2y, hx, hy):
    """Return True where a segment, in a rectangle's own frame, overlaps the filled rectangle of
    half sizes (hx, hy) centred at the origin (separating axes; touching is not overlap)."""
    if fmax(l1x, l2x) <= -hx or fmin(l1x, l2x) >= hx or fmax(l1y, l2y) <= -hy or fmin(l1y, l2y) >= hy:
        return False
    nx = l1y - l2y
    ny = l2x - l1x
    return not abs(nx * l1x + ny * l1y) >= hx * abs(nx) + hy * abs(ny)


@_jit
def move(lo, hi, cmd, keys, step, wheel_channels, level, max_wheel_speed, wheel_gain, substeps, h, lag_end, lag_mean,
         wheel_radius, wheel_base, radius, x, y, th, wl, wr, near, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ,
         has_box, nbox, seg_hi, n_circ, bcx, bcy, bcos, bsin, bhx, bhy, box_off, fractions, iterations, bump_depth,
         out, bump, touched):
    """Advance every robot by one control period under normalized wheel commands *cmd* [n, 2].

    Per robot: noisy wheel targets (times the wheel's gain ``wheel_gain[i]``), then ``substeps[i]`` sub-steps of
    length ``h[i]`` of motor lag (end and mean factors ``lag_end``, ``lag_mean``), exact-arc kinematics and, for robots
    that are ``near`` a surface, box pushing and contact resolution (up to *iterations* push-outs
    along the deepest overlap's normal, else back to the sub-step's start). Updates the state
    arrays (x, y, th, wl, wr, the box and its edges in *seg*) in place and writes the step's
    wheel-speed integrals, start heading and box position into the rows of *out* [5, n]
    (``SUM_L, SUM_R, TH0, BX0, BY0``), and the *bump* and *touched* flags.
    """
    inner_l = channel_hash(step, wheel_channels[0])
    inner_r = channel_hash(step, wheel_channels[1])
    for i in range(lo, hi):
        wmax = max_wheel_speed[i]
        key = keys[i]
        tl = cmd[i, 0] * wmax * wheel_gain[i, 0] * (1.0 + level * keyed_noise(key, inner_l))
        tr = cmd[i, 1] * wmax * wheel_gain[i, 1] * (1.0 + level * keyed_noise(key, inner_r))
        out[TH0, i] = th[i]
        out[BX0, i] = bcx[i]
        out[BY0, i] = bcy[i]
        sum_l = 0.0
        sum_r = 0.0
        hit = False
        pressed = False
        hh, a, cm = h[i], lag_end[i], lag_mean[i]
        R, B, r = wheel_radius[i], wheel_base[i], radius[i]
        gx, gy, gth = x[i], y[i], th[i]
        left, right = wl[i], wr[i]
        for _ in range(substeps[i]):
            gl = left - tl
            gr = right - tr
            left = tl + gl * a
            right = tr + gr * a
            ml = tl + gl * cm
            mr = tr + gr * cm
            sum_l += ml * hh
            sum_r += mr * hh
            v = 0.5 * R * (ml + mr)
            om = R * (mr - ml) / B
            turn = om * hh
            half = 0.5 * turn
            chord = v * hh * (math.sin(half) / half if half != 0.0 else 1.0)
            mid = gth + half
            px = gx + chord * math.cos(mid)
            py = gy + chord * math.sin(mid)
            gth = gth + turn
            if near[i]:
                if has_box[i]:
                    dx, dy, pushed, held = _box_push(i, px, py, r, seg, nbox, seg_hi, circ, n_circ, bcx, bcy,
                                                     bcos, bsin, bhx, bhy, fractions)
                    if dx != 0.0 or dy != 0.0:
                        bcx[i] += dx
                        bcy[i] += dy
                        for k in range(nbox):
                            seg[i, k, 0] = bcx[i] + box_off[i, k, 0]
                            seg[i, k, 1] = bcy[i] + box_off[i, k, 1]
                    pressed = pressed or pushed
                    hit = hit or held
                px, py, bumped = _resolve(i, px, py, gx, gy, r, seg, cand_seg, n_cand_seg, circ, cand_circ,
                                          n_cand_circ, iterations, bump_depth)
                hit = hit or bumped
            gx, gy = px, py
        x[i], y[i], th[i] = gx, gy, gth
        wl[i], wr[i] = left, right
        out[SUM_L, i] = sum_l
        out[SUM_R, i] = sum_r
        bump[i] = hit
        touched[i] = pressed


@_jit
def _resolve(i, px, py, x0, y0, r, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ, iterations, bump_depth):
    """Push robot i's disc at (px, py) out of its surfaces; return ``(px, py, bumped)``: up to
    *iterations* times along the deepest overlap's normal, and back to (x0, y0) if an overlap
    deeper than *bump_depth* is left. A push-out deeper than *bump_depth* is a bump."""
    bumped = False
    for _ in range(iterations):
        depth, nx, ny = _deepest(i, px, py, r, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ)
        if not depth > 0.0:
            return px, py, bumped
        px += nx * depth
        py += ny * depth
        bumped = bumped or depth > bump_depth
    depth = _deepest(i, px, py, r, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ)[0]
    if depth > bump_depth:
        return x0, y0, True
    return px, py, bumped


# ----------------------------------------------------------------------------- records

@_jit
def visit(x, y, grid, grid_n, visited, n_visited):
    """Mark the grid square under each robot's centre visited (see :func:`records`)."""
    for i in range(x.size):
        _visit(i, x, y, grid, grid_n, visited, n_visited)


@_inline
def _visit(i, x, y, grid, grid_n, visited, n_visited):
    nx, ny = grid_n[i, 0], grid_n[i, 1]
    if nx > 0:
        gi = int(np.floor((x[i] - grid[i, 0]) / grid[i, 2]))
        gj = int(np.floor((y[i] - grid[i, 1]) / grid[i, 3]))
        if gi >= 0 and gi < nx and gj >= 0 and gj < ny:
            cell = gj * nx + gi
            if not visited[i, cell]:
                visited[i, cell] = True
                n_visited[i] += 1


@_jit
def records(lo, hi, obs, virtual, is_ir, n_virtual, front_idx, front_count, motion, dt, max_wheel_speed, max_turn, th,
            bcx, bcy, box_start, has_box, x, y, grid, grid_n, visited, n_visited, out):
    """Mark each robot's grid square visited and write its step records into *out* [9, n]
    (rows :data:`RECORD_ROWS`).

    *obs* and *virtual* are the raw readings the step began with; ``is_ir[i, j]`` marks IR
    sensors, ``n_virtual[i]`` counts virtual ones; ``front_idx[i, :front_count[i]]`` are the
    front sensors (``front_count`` at least 1 in the divisor); *motion* is :func:`move`'s output;
    ``grid[i]`` is ``(x, y, cell width, cell height)`` and ``grid_n[i]`` ``(nx, ny)`` (0 without a
    grid), ``visited[i]`` its squares so far and ``n_visited[i]`` their count.
    """
    m = obs.shape[1]
    for i in range(lo, hi):
        _visit(i, x, y, grid, grid_n, visited, n_visited)
        top = 0
        for j in range(m):
            if is_ir[i, j] and obs[i, j] > top:
                top = obs[i, j]
        out[0, i] = top / 1023.0
        top = 0
        for j in range(n_virtual[i]):
            if virtual[i, j] > top:
                top = virtual[i, j]
        out[1, i] = top / 1023.0
        total = 0
        for k in range(front_idx.shape[1]):
            if k < front_count[i]:
                total += obs[i, front_idx[i, k]]
        out[2, i] = np.float64(total) / np.float64(max(front_count[i], 1)) / 1023.0
        vmax = max_wheel_speed[i]
        mean_l = motion[SUM_L, i] / dt
        mean_r = motion[SUM_R, i] / dt
        out[3, i] = fmin(fmax(0.5 * (mean_l + mean_r) / vmax, -1.0), 1.0)
        out[4, i] = fmin(fmax(abs(th[i] - motion[TH0, i]) / (dt * max_turn[i]), 0.0), 1.0)
        out[5, i] = fmin(fmax(abs(mean_l - mean_r) / (2.0 * vmax), 0.0), 1.0)
        if has_box[i]:
            dx = bcx[i] - box_start[i, 0]
            dy = bcy[i] - box_start[i, 1]
            out[6, i] = math.sqrt(dx * dx + dy * dy)
            th0 = motion[TH0, i]
            out[7, i] = (bcx[i] - motion[BX0, i]) * math.cos(th0) + (bcy[i] - motion[BY0, i]) * math.sin(th0)
        else:
            out[6, i] = 0.0
            out[7, i] = 0.0
        cells = grid_n[i, 0] * grid_n[i, 1]
        out[8, i] = np.float64(n_visited[i]) / np.float64(max(cells, 1))


# ----------------------------------------------------------------------------- table policies

@_inline
def table_pair(p, r, raw, unit, bit, state, n_atoms, lcol, lval, rcol, rval, shift, offset, table):
    """Step pair p of a table policy (:mod:`sim.policy`) on robot r's raw readings ``raw[r]``:
    update its delay state and return its output bit, placed at the pair's bit of the index."""
    u = unit[p]
    code = np.int64(0)
    for k in range(n_atoms[u]):
        c = lcol[u, k]
        a = np.int64(raw[r, c]) if c >= 0 else lval[u, k]
        c = rcol[u, k]
        b = np.int64(raw[r, c]) if c >= 0 else rval[u, k]
        if a > b:
            code |= np.int64(1) << k
    e = table[offset[u] + (code | (state[p] << shift[u]))]
    state[p] = e >> 1
    return (e & 1) << bit[p]


@_inline
def gate_blocks(i, raw, block_start, block_nodes, block_delays, block_root, block_bit, node_kind, node_a, node_b,
                node_orf, node_inv, node_lcol, node_lval, node_rcol, node_rval, node_slot, delay_src, gate_state,
                value):
    """Evaluate robot i's gate blocks (:mod:`sim.policy`) on its raw readings, node values in
    *value* (scratch, one per node); update their delays and return their index bits."""
    k = 0
    for blk in range(block_start[i], block_start[i + 1]):
        for j in range(block_nodes[blk, 0], block_nodes[blk, 1]):
            kind = node_kind[j]
            if kind == 0:
                c = node_lcol[j]
                a = np.int64(raw[i, c]) if c >= 0 else node_lval[j]
                c = node_rcol[j]
                b = np.int64(raw[i, c]) if c >= 0 else node_rval[j]
                value[j] = 1 if a > b else 0
            elif kind == 1:
                value[j] = 1 if node_a[j] != 0 else 0
            elif kind == 2:
                value[j] = 1 if gate_state[node_slot[j]] != 0 else 0
            else:
                p = value[node_a[j]]
                q = value[node_b[j]]
                value[j] = ((p & q) | (node_orf[j] & (p | q))) ^ node_inv[j]
        for d in range(block_delays[blk, 0], block_delays[blk, 1]):
            gate_state[d] = value[delay_src[d]]
        k |= value[block_root[blk]] << block_bit[blk]
    return k


@_jit
def table_indices(lo, hi, raw, pair_start, unit, bit, state, n_atoms, lcol, lval, rcol, rval, shift, offset, table,
                  block_start, block_nodes, block_delays, block_root, block_bit, node_kind, node_a, node_b, node_orf,
                  node_inv, node_lcol, node_lval, node_rcol, node_rval, node_slot, delay_src, gate_state, value,
                  index):
    """Write the command index of robots lo ... hi - 1 under their policies into *index*:
    the bits of their table pairs (:func:`table_pair`) and of their gate blocks
    (:func:`gate_blocks`; *value* is scratch space, one entry per node)."""
    for i in range(lo, hi):
        k = 0
        for p in range(pair_start[i], pair_start[i + 1]):
            k |= table_pair(p, i, raw, unit, bit, state, n_atoms, lcol, lval, rcol, rval, shift, offset, table)
        if block_start[i + 1] > block_start[i]:
            k |= gate_blocks(i, raw, block_start, block_nodes, block_delays, block_root, block_bit, node_kind, node_a,
                             node_b, node_orf, node_inv, node_lcol, node_lval, node_rcol, node_rval, node_slot,
                             delay_src, gate_state, value)
        index[i] = k


@_inline
def add_sums(lo, hi, rec, bump, n_terms, term_row, term_weight, term_complement, v_row, sums):
    """Add one step of robots lo ... hi - 1 to their running sums ``sums[i]``: (0) the term
    ``w0 * x0 + w1 * x1 + ...`` of *n_terms* record rows (``x = rec[term_row[j], i]``, or
    ``1 - x`` where ``term_complement[j]``), added left to right; (1) ``rec[v_row, i]``; (2) 1
    for a bump."""
    for i in range(lo, hi):
        if n_terms > 0:
            x = rec[term_row[0], i]
            t = term_weight[0] * (1.0 - x if term_complement[0] else x)
            for j in range(1, n_terms):
                x = rec[term_row[j], i]
                t = t + term_weight[j] * (1.0 - x if term_complement[j] else x)
            sums[i, 0] += t
        sums[i, 1] += rec[v_row, i]
        sums[i, 2] += 1.0 if bump[i] else 0.0


# ----------------------------------------------------------------------------- whole trials

@njit(cache=True, nogil=True, parallel=True)
def rollout_tables(tiles, steps, step0, broadphase_until, broadphase_every, any_light,
                   x, y, th, wl, wr, seg, seg_lo, seg_hi, circ, n_circ, broad_reach, grid_of, grid_frame,
                   grid_shape, cell_base, seg_start, seg_rows, circ_start, circ_rows, cand_seg, n_cand_seg,
                   cand_circ, n_cand_circ, radius, reach, near_margin, n_ir, mount, rays, is_lut, weights, near,
                   resp, lut, nd, na, angle_scale, cell_bound, mount_x, mount_y, mount_r2, ray_x, ray_y, ir_slot, values,
                   light_on, n_light, light_body, light_slot, lights, n_lights, keys, channels, level, floor, obs,
                   virtual, pair_start, unit, bit, state, n_atoms, lcol, lval, rcol, rval, shift, offset, table,
                   block_start, block_nodes, block_delays, block_root, block_bit, node_kind, node_a, node_b,
                   node_orf, node_inv, node_lcol, node_lval, node_rcol, node_rval, node_slot, delay_src, gate_state,
                   motor, motor_len, cmd, wheel_channels, max_wheel_speed, wheel_gain, substeps, h, lag_end,
                   lag_mean, wheel_radius, wheel_base, has_box, nbox, bcx, bcy, bcos, bsin, bhx, bhy, box_off, fractions,
                   iterations, bump_depth, motion, is_ir, n_virtual, front_idx, front_count, dt, max_turn, box_start,
                   grid, grid_n, visited, n_visited, rec, bump, touched, index, bad, n_terms, term_row, term_weight,
                   term_complement, v_row, sums):
    """Run *steps* control steps of every robot under its table policy, tile by tile: all steps
    of the robots ``tiles[b] ... tiles[b + 1] - 1`` (:func:`sim.core.rollout_tiles`) before
    the next tile's, the tiles shared out among the threads.

    A step of a tile is what :class:`sim.core.Batch` does with ``observe()``, the policy and
    ``step()``, by the same stages in the same order: the broad phase when the step reaches
    *broadphase_until* (then every *broadphase_every* steps), the IR rays, the lights (when
    *any_light*), noise and quantisation, the policies (:func:`table_indices`), the motor
    table, the motors and contacts, and the records. Step s (absolute step ``step0 + s``)
    writes ``rec[s]`` [9, n] (rows :data:`RECORD_ROWS`), ``bump[s]``, ``touched[s]`` and
    ``index[s]``. A tile where an index falls outside a robot's motor table stops there,
    with ``bad[b]`` = that robot (else -1).

    With *sums* [n, 3] (0 rows: no sums), the arrays hold one step (``rec`` [1, 9, n] and so
    on, each step written over the last) and every step is added to ``sums[i]`` instead
    (:func:`add_sums`): the term of *n_terms* weighted record rows, the row *v_row*, the bump.
    """
    for b in prange(tiles.size - 1):
        lo = tiles[b]
        hi = tiles[b + 1]
        value = np.zeros(node_kind.size, np.int64)
        until = broadphase_until
        bad[b] = -1
        summing = sums.shape[0] > 0
        for s in range(steps):
            st = step0 + s
            k = 0 if summing else s  # where this step's records go
            if st >= until:
                broadphase(lo, hi, x, y, seg, seg_lo, seg_hi, circ, n_circ, broad_reach, nbox, grid_of, grid_frame,
                           grid_shape, cell_base, seg_start, seg_rows, circ_start, circ_rows, cand_seg, n_cand_seg,
                           cand_circ, n_cand_circ)
                until = st + broadphase_every
            sense_ir(lo, hi, x, y, th, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ, radius, reach,
                     near_margin, n_ir, mount, rays, is_lut, weights, near, resp, lut, nd, na, angle_scale,
                     cell_bound, mount_x, mount_y, mount_r2, ray_x, ray_y)
            ir_values(lo, hi, resp, n_ir, ir_slot, mount, values)
            if any_light:
                light_readings(lo, hi, x, y, th, light_on, n_light, light_body, light_slot, lights, n_lights, seg,
                               seg_lo, seg_hi, circ, n_circ, values)
            readings(lo, hi, values, keys, st, channels, level, floor, obs, virtual)
            table_indices(lo, hi, obs, pair_start, unit, bit, state, n_atoms, lcol, lval, rcol, rval, shift, offset,
                          table, block_start, block_nodes, block_delays, block_root, block_bit, node_kind, node_a,
                          node_b, node_orf, node_inv, node_lcol, node_lval, node_rcol, node_rval, node_slot, delay_src,
                          gate_state, value, index[k])
            wrong = table_commands(lo, hi, index[k], motor, motor_len, cmd)
            if wrong >= 0:
                bad[b] = wrong
                break
            move(lo, hi, cmd, keys, st, wheel_channels, level, max_wheel_speed, wheel_gain, substeps, h, lag_end,
                 lag_mean, wheel_radius, wheel_base, radius, x, y, th, wl, wr, near, seg, cand_seg, n_cand_seg, circ, cand_circ,
                 n_cand_circ, has_box, nbox, seg_hi, n_circ, bcx, bcy, bcos, bsin, bhx, bhy, box_off, fractions,
                 iterations, bump_depth, motion, bump[k], touched[k])
            records(lo, hi, obs, virtual, is_ir, n_virtual, front_idx, front_count, motion, dt, max_wheel_speed,
                    max_turn, th, bcx, bcy, box_start, has_box, x, y, grid, grid_n, visited, n_visited, rec[k])
            if summing:
                add_sums(lo, hi, rec[0], bump[0], n_terms, term_row, term_weight, term_complement, v_row, sums)
