"""One robot, fast: a whole control step in one compiled call.

:class:`sim.core.Batch` runs a step as a handful of compiled stages, each called from Python
with dozens of arrays; for one robot the calls, not the physics, take most of the time. A
:class:`SingleRobot` moves every array the stages need (the Batch's state and geometry, the
model constants, a few scalars) into one byte buffer, points the Batch's attributes at views of
it, and runs each step as one call of :func:`step_one`: the motor command, the motors and
contacts, the records, and the next step's readings, by the same stages in the same order as
``Batch.observe()`` and ``Batch.step()``, so the two give the same bits.

The Batch stays usable for reading (``poses()``, ``boxes()``, ``visited``, ...): its arrays are
the buffer's views. Stepping it directly afterwards is not supported.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import carray, types
from numba.core import cgutils
from numba.extending import intrinsic

from sim import kernels, physics
from sim.core import _BOX_FRACTIONS, _WHEEL_CHANNELS, BROADPHASE_EVERY, Batch

_jit = kernels._jit
_inline = kernels._inline

# the buffer's slots: (name, dtype, ndim). A name starting with "_" is a Batch attribute; the
# ones below marked "own" are made here.
_SLOTS = (
    ("x", "f", 1), ("y", "f", 1), ("th", "f", 1), ("wl", "f", 1), ("wr", "f", 1),
    ("_seg", "f", 3), ("_seg_lo", "i", 1), ("_seg_hi", "i", 1), ("_circ", "f", 3), ("_n_circ", "i", 1),
    ("_broad_reach", "f", 1), ("_cand_seg", "i", 2), ("_n_cand_seg", "i", 1), ("_cand_circ", "i", 2),
    ("_n_cand_circ", "i", 1), ("radius", "f", 1), ("reach", "f", 1), ("n_ir", "i", 1), ("ir_mount", "f", 3),
    ("ir_rays", "f", 4), ("ir_lut", "b", 2), ("ir_weights", "f", 2), ("_near", "b", 1), ("_resp", "f", 2),
    ("lut", "f", 1), ("bounds", "f", 1), ("_mount_x", "f", 2), ("_mount_y", "f", 2), ("_mount_r2", "f", 2),
    ("_ray_x", "f", 2), ("_ray_y", "f", 2), ("ir_slot", "i", 2), ("_values", "f", 2), ("_light_on", "b", 1),
    ("n_light", "i", 1), ("light_body", "f", 3), ("light_slot", "i", 2), ("lights", "f", 3), ("n_lights", "i", 1),
    ("keys", "u", 1), ("channels", "i", 1), ("_obs", "o", 2), ("_virtual", "o", 2), ("table", "f", 3),
    ("table_len", "i", 1), ("cmd", "f", 2), ("index", "i", 1), ("wheel_channels", "i", 1),
    ("max_wheel_speed", "f", 1), ("substeps", "i", 1), ("h", "f", 1), ("lag_end", "f", 1), ("lag_mean", "f", 1),
    ("wheel_radius", "f", 1), ("wheel_base", "f", 1), ("has_box", "b", 1), ("bcx", "f", 1), ("bcy", "f", 1),
    ("bcos", "f", 1), ("bsin", "f", 1), ("bhx", "f", 1), ("bhy", "f", 1), ("_box_off", "f", 3),
    ("fractions", "f", 1), ("_motion", "f", 2), ("flags", "b", 2), ("is_ir", "b", 2), ("n_virtual", "i", 1),
    ("front_idx", "i", 2), ("front_count", "i", 1), ("max_turn", "f", 1), ("box_start", "f", 2), ("grid", "f", 2),
    ("grid_n", "i", 2), ("visited", "b", 2), ("_n_visited", "i", 1), ("rec", "f", 2),
    ("ctl", "i", 1),   # own: steps, broad phase due at, step of the readings held
    ("ipar", "i", 1),  # own: LUT rows, LUT columns, box edges, contact iterations, any light
    ("fpar", "f", 1),  # own: (unused), LUT angle scale, noise level, bump depth, dt
    ("_near_margin", "f", 1), ("floor", "f", 2), ("wheel_gain", "f", 2),
    # own: the broad phase's grid (sim.broadgrid.BroadGrids, in its order)
    ("grid_of", "i", 1), ("grid_frame", "f", 2), ("grid_shape", "i", 2), ("cell_base", "i", 1),
    ("seg_start", "i", 1), ("seg_rows", "i", 1), ("circ_start", "i", 1), ("circ_rows", "i", 1),
)
_DTYPES = {"f": np.float64, "i": np.int64, "b": np.bool_, "u": np.uint64, "o": np.int32}
_K = {name: k for k, (name, _, _) in enumerate(_SLOTS)}
# slot numbers as module constants: numba folds them into the compiled code
(X, Y, TH, WL, WR, SEG, SEG_LO, SEG_HI, CIRC, N_CIRC, BROAD_REACH, CAND_SEG, N_CAND_SEG, CAND_CIRC, N_CAND_CIRC,
 RADIUS, REACH, N_IR, IR_MOUNT, IR_RAYS, IR_LUT, WEIGHTS, NEAR, RESP, LUT, BOUNDS, MOUNT_X, MOUNT_Y, MOUNT_R2,
 RAY_X, RAY_Y, IR_SLOT, VALUES, LIGHT_ON, N_LIGHT, LIGHT_BODY, LIGHT_SLOT, LIGHTS, N_LIGHTS, KEYS, CHANNELS, OBS,
 VIRTUAL, TABLE, TABLE_LEN, CMD, INDEX, WHEEL_CHANNELS, MAX_WHEEL_SPEED, SUBSTEPS, H, LAG_END, LAG_MEAN,
 WHEEL_RADIUS, WHEEL_BASE, HAS_BOX, BCX, BCY, BCOS, BSIN, BHX, BHY, BOX_OFF, FRACTIONS, MOTION, FLAGS, IS_IR,
 N_VIRTUAL, FRONT_IDX, FRONT_COUNT, MAX_TURN, BOX_START, GRID, GRID_N, VISITED, N_VISITED, REC, CTL, IPAR,
 FPAR, NEAR_MARGIN, FLOOR, WHEEL_GAIN, GRID_OF, GRID_FRAME, GRID_SHAPE, CELL_BASE, SEG_START, SEG_ROWS, CIRC_START,
 CIRC_ROWS) = range(len(_SLOTS))

#: what :func:`step_one` returns: done, an index outside the motor table, a non-finite command
OK, BAD_INDEX, NOT_FINITE = 0, -1, -2
#: the *index* argument of :func:`step_one` that asks only for the current readings
OBSERVE_ONLY = -3
#: the *index* argument that says the action is the wheel commands *left*, *right*
WHEELS = -1


# ----------------------------------------------------------------------------- views of the buffer
# Row k of the slot table is (byte offset, size, shape...). A slot's array is made from the
# buffer's address (numba.carray: no reference count, no reshape checks), a few nanoseconds
# each; the buffer outlives every call, as the SingleRobot that owns it does.
if TYPE_CHECKING:  # how compiled code calls it (mypy cannot see through numba's intrinsic)
    def _address(addr: int) -> Any:
        """The integer *addr* as a void pointer."""
else:
    @intrinsic
    def _address(typingctx, addr):
        """The integer *addr* as a void pointer."""
        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], cgutils.voidptr_t)
        return types.voidptr(types.intp), codegen


@_inline
def _f1(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 1],), np.float64)


@_inline
def _f2(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 2], lay[k, 3]), np.float64)


@_inline
def _f3(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 2], lay[k, 3], lay[k, 4]), np.float64)


@_inline
def _f4(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 2], lay[k, 3], lay[k, 4], lay[k, 5]), np.float64)


@_inline
def _i1(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 1],), np.int64)


@_inline
def _i2(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 2], lay[k, 3]), np.int64)


@_inline
def _b1(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 1],), np.bool_)


@_inline
def _b2(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 2], lay[k, 3]), np.bool_)


@_inline
def _u1(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 1],), np.uint64)


@_inline
def _o2(base, lay, k):
    return carray(_address(base + lay[k, 0]), (lay[k, 2], lay[k, 3]), np.int32)


# ----------------------------------------------------------------------------- the step
@_jit
def _observe(A, lay, step, ctl, ipar, fpar, x, y, th, seg, seg_lo, seg_hi, circ, n_circ, broad_reach, cand_seg,
             n_cand_seg, cand_circ, n_cand_circ, radius, reach, near_margin, n_ir, ir_mount, ir_rays, ir_lut, weights, near, resp,
             lut, bounds, mount_x, mount_y, mount_r2, ray_x, ray_y, ir_slot, values, light_on, n_light, light_body,
             light_slot, lights, n_lights, keys, channels, floor, obs, virtual):
    """Read the sensors at *step* (the broad phase first when it is due), as Batch.observe does."""
    if step >= ctl[1]:
        kernels.broadphase(0, 1, x, y, seg, seg_lo, seg_hi, circ, n_circ, broad_reach, ipar[2], _i1(A, lay, GRID_OF),
                           _f2(A, lay, GRID_FRAME), _i2(A, lay, GRID_SHAPE), _i1(A, lay, CELL_BASE),
                           _i1(A, lay, SEG_START), _i1(A, lay, SEG_ROWS), _i1(A, lay, CIRC_START),
                           _i1(A, lay, CIRC_ROWS), cand_seg, n_cand_seg, cand_circ, n_cand_circ)
        ctl[1] = step + BROADPHASE_EVERY
    kernels.sense_ir(0, 1, x, y, th, seg, cand_seg, n_cand_seg, circ, cand_circ, n_cand_circ, radius, reach,
                     near_margin, n_ir, ir_mount, ir_rays, ir_lut, weights, near, resp, lut, ipar[0], ipar[1], fpar[1],
                     bounds, mount_x, mount_y, mount_r2, ray_x, ray_y)
    kernels.ir_values(0, 1, resp, n_ir, ir_slot, ir_mount, values)
    if ipar[4] != 0:
        kernels.light_readings(0, 1, x, y, th, light_on, n_light, light_body, light_slot, lights, n_lights, seg,
                               seg_lo, seg_hi, circ, n_circ, values)
    kernels.readings(0, 1, values, keys, step, channels, fpar[2], floor, obs, virtual)
    ctl[2] = step


@_jit
def step_one(buf, lay, left, right, index):
    """Run one control step of the robot packed in *buf* (slot table *lay*): *index* >= 0 a
    motor-table index, :data:`WHEELS` the wheel commands *left*, *right* (saturated to [-1, 1]),
    :data:`OBSERVE_ONLY` just the current readings. Leaves the step's records in the ``rec``,
    ``flags`` and ``index`` slots and the next step's readings in ``_obs``; returns :data:`OK`,
    :data:`BAD_INDEX` or :data:`NOT_FINITE` (nothing moved then)."""
    A = buf.ctypes.data
    ctl, ipar, fpar = _i1(A, lay, CTL), _i1(A, lay, IPAR), _f1(A, lay, FPAR)
    x, y, th, wl, wr = _f1(A, lay, X), _f1(A, lay, Y), _f1(A, lay, TH), _f1(A, lay, WL), _f1(A, lay, WR)
    seg, seg_lo, seg_hi = _f3(A, lay, SEG), _i1(A, lay, SEG_LO), _i1(A, lay, SEG_HI)
    circ, n_circ, broad_reach = _f3(A, lay, CIRC), _i1(A, lay, N_CIRC), _f1(A, lay, BROAD_REACH)
    cand_seg, n_cand_seg = _i2(A, lay, CAND_SEG), _i1(A, lay, N_CAND_SEG)
    cand_circ, n_cand_circ = _i2(A, lay, CAND_CIRC), _i1(A, lay, N_CAND_CIRC)
    radius, reach, near_margin, n_ir = _f1(A, lay, RADIUS), _f1(A, lay, REACH), _f1(A, lay, NEAR_MARGIN), _i1(A, lay, N_IR)
    ir_mount, ir_rays, ir_lut = _f3(A, lay, IR_MOUNT), _f4(A, lay, IR_RAYS), _b2(A, lay, IR_LUT)
    weights, near, resp = _f2(A, lay, WEIGHTS), _b1(A, lay, NEAR), _f2(A, lay, RESP)
    lut, bounds = _f1(A, lay, LUT), _f1(A, lay, BOUNDS)
    mount_x, mount_y, mount_r2 = _f2(A, lay, MOUNT_X), _f2(A, lay, MOUNT_Y), _f2(A, lay, MOUNT_R2)
    ray_x, ray_y, ir_slot, values = _f2(A, lay, RAY_X), _f2(A, lay, RAY_Y), _i2(A, lay, IR_SLOT), _f2(A, lay, VALUES)
    light_on, n_light, light_body = _b1(A, lay, LIGHT_ON), _i1(A, lay, N_LIGHT), _f3(A, lay, LIGHT_BODY)
    light_slot, lights, n_lights = _i2(A, lay, LIGHT_SLOT), _f3(A, lay, LIGHTS), _i1(A, lay, N_LIGHTS)
    keys, channels, obs, virtual = _u1(A, lay, KEYS), _i1(A, lay, CHANNELS), _o2(A, lay, OBS), _o2(A, lay, VIRTUAL)
    floor = _f2(A, lay, FLOOR)
    step = ctl[0]
    if ctl[2] != step:
        _observe(A, lay, step, ctl, ipar, fpar, x, y, th, seg, seg_lo, seg_hi, circ, n_circ, broad_reach, cand_seg,
                 n_cand_seg, cand_circ, n_cand_circ, radius, reach, near_margin, n_ir, ir_mount, ir_rays, ir_lut,
                 weights, near, resp, lut, bounds, mount_x, mount_y, mount_r2, ray_x, ray_y, ir_slot, values,
                 light_on, n_light, light_body, light_slot, lights, n_lights, keys, channels, floor, obs, virtual)
    if index == OBSERVE_ONLY:
        return OK
    cmd, idx = _f2(A, lay, CMD), _i1(A, lay, INDEX)
    if index >= 0:
        idx[0] = index
        if kernels.table_commands(0, 1, idx, _f3(A, lay, TABLE), _i1(A, lay, TABLE_LEN), cmd) >= 0:
            return BAD_INDEX
    else:
        if not (math.isfinite(left) and math.isfinite(right)):
            return NOT_FINITE
        idx[0] = -1
        cmd[0, 0] = min(max(left, -1.0), 1.0)
        cmd[0, 1] = min(max(right, -1.0), 1.0)
    motion, flags = _f2(A, lay, MOTION), _b2(A, lay, FLAGS)
    max_wheel_speed, has_box = _f1(A, lay, MAX_WHEEL_SPEED), _b1(A, lay, HAS_BOX)
    bcx, bcy = _f1(A, lay, BCX), _f1(A, lay, BCY)
    kernels.move(0, 1, cmd, keys, step, _i1(A, lay, WHEEL_CHANNELS), fpar[2], max_wheel_speed, _f2(A, lay, WHEEL_GAIN),
                 _i1(A, lay, SUBSTEPS),
                 _f1(A, lay, H), _f1(A, lay, LAG_END), _f1(A, lay, LAG_MEAN), _f1(A, lay, WHEEL_RADIUS),
                 _f1(A, lay, WHEEL_BASE), radius, x, y, th, wl, wr, near, seg, cand_seg, n_cand_seg, circ, cand_circ,
                 n_cand_circ, has_box, ipar[2], seg_hi, n_circ, bcx, bcy, _f1(A, lay, BCOS), _f1(A, lay, BSIN),
                 _f1(A, lay, BHX), _f1(A, lay, BHY), _f3(A, lay, BOX_OFF), _f1(A, lay, FRACTIONS), ipar[3], fpar[3],
                 motion, flags[0], flags[1])
    kernels.records(0, 1, obs, virtual, _b2(A, lay, IS_IR), _i1(A, lay, N_VIRTUAL), _i2(A, lay, FRONT_IDX),
                    _i1(A, lay, FRONT_COUNT), motion, fpar[4], max_wheel_speed, _f1(A, lay, MAX_TURN), th, bcx, bcy,
                    _f2(A, lay, BOX_START), has_box, x, y, _f2(A, lay, GRID), _i2(A, lay, GRID_N),
                    _b2(A, lay, VISITED), _i1(A, lay, N_VISITED), _f2(A, lay, REC))
    ctl[0] = step + 1
    _observe(A, lay, step + 1, ctl, ipar, fpar, x, y, th, seg, seg_lo, seg_hi, circ, n_circ, broad_reach, cand_seg,
             n_cand_seg, cand_circ, n_cand_circ, radius, reach, near_margin, n_ir, ir_mount, ir_rays, ir_lut,
             weights, near, resp, lut, bounds, mount_x, mount_y, mount_r2, ray_x, ray_y, ir_slot, values,
             light_on, n_light, light_body, light_slot, lights, n_lights, keys, channels, floor, obs, virtual)
    return OK


# ----------------------------------------------------------------------------- the Python side
class SingleRobot:
    """A :class:`~sim.core.Batch` of one robot, stepped by one compiled call per step.

    Build it from a fresh Batch of n = 1 (``SingleRobot(Batch(robot, world, [seed], ...))``).
    :meth:`step_wheels` and :meth:`step_index` take one step and return the readings the next
    step starts from (a view, overwritten by the next step: copy it to keep it);
    :meth:`records` returns the last step's records as :meth:`Batch.step` does.
    """

    def __init__(self, batch: Batch):
        if not isinstance(batch, Batch) or batch.n != 1:
            raise ValueError("a SingleRobot is made from a Batch of one robot")
        self.batch = batch
        b = batch
        lut, nd, na, scale, bounds = b._lut_arguments()
        table = b.table if b.table is not None else np.zeros((1, 1, 2))
        table_len = b.table_len if b.table is not None else np.zeros(1, dtype=np.int64)
        obs_now = b._obs_step == b.steps
        own = {
            "lut": lut, "bounds": bounds, "table": table, "table_len": table_len,
            "cmd": np.zeros((1, 2)), "index": np.full(1, -1, dtype=np.int64), "wheel_channels": _WHEEL_CHANNELS,
            "fractions": _BOX_FRACTIONS, "flags": np.zeros((2, 1), dtype=bool),
            "rec": np.zeros((len(kernels.RECORD_ROWS), 1)),
            "_obs": b._obs if obs_now else np.zeros((1, b.m), dtype=np.int32),
            "_virtual": b._virtual if obs_now else np.zeros((1, b.mv), dtype=np.int32),
            "ctl": np.array([b.steps, b._broadphase_until, b.steps if obs_now else -1], dtype=np.int64),
            "ipar": np.array([nd, na, b.nbox, physics.CONTACT_ITERATIONS, int(b._any_light)], dtype=np.int64),
            "fpar": np.array([0.0, scale, b.noise, physics.BUMP_DEPTH, b.dt]),
        }
        G = b._grids
        own.update(grid_of=G.grid_of, grid_frame=G.frame, grid_shape=G.shape, cell_base=G.cell_base,
                   seg_start=G.seg_start, seg_rows=G.seg_rows, circ_start=G.circ_start, circ_rows=G.circ_rows)
        arrays = []
        for name, code, ndim in _SLOTS:
            a = own[name] if name in own else getattr(b, name)
            a = np.ascontiguousarray(a, dtype=_DTYPES[code])
            if a.ndim != ndim:
                raise AssertionError(f"slot {name}: expected {ndim} dimensions, got {a.shape}")
            arrays.append(a)
        offsets, total = [], 0
        for a in arrays:
            offsets.append(total)
            total += -(-a.nbytes // 8) * 8  # every slot starts 8-byte aligned (the buffer is 16)
        self._buf = np.zeros(max(total, 8), dtype=np.uint8)
        self._lay = np.zeros((len(_SLOTS), 6), dtype=np.int64)
        views = {}
        for k, ((name, _, ndim), a, off) in enumerate(zip(_SLOTS, arrays, offsets)):
            self._lay[k, :2] = (off, a.size)
            self._lay[k, 2:2 + ndim] = a.shape
            view = self._buf[off:off + a.nbytes].view(a.dtype).reshape(a.shape)
            view[...] = a
            views[name] = view
            if name not in own or name in ("_obs", "_virtual", "table", "table_len"):
                if name in ("table", "table_len") and b.table is None:
                    continue
                setattr(b, name, view)  # the Batch reads (and its readers see) the buffer itself
        self._views = views
        self._obs = views["_obs"][0]
        self._ctl = views["ctl"]
        step_one(self._buf, self._lay, 0.0, 0.0, OBSERVE_ONLY)

    @property
    def steps(self) -> int:
        """Steps taken so far."""
        return int(self._ctl[0])

    def observation(self) -> np.ndarray:
        """Return the current raw readings [m] (int32; a view, overwritten by the next step)."""
        return self._obs

    def step_wheels(self, left: float, right: float) -> np.ndarray:
        """Step with normalized wheel commands (saturated to [-1, 1]); return the next readings (a view)."""
        if step_one(self._buf, self._lay, left, right, WHEELS) != OK:
            raise ValueError("wheel commands must be finite")
        return self._obs

    def step_index(self, index: int) -> np.ndarray:
        """Step with motor-table row *index*; return the next readings (a view)."""
        if index < 0 or step_one(self._buf, self._lay, 0.0, 0.0, index) != OK:
            raise ValueError(f"motor-table index {index} out of range for the robot's table")
        return self._obs

    def step(self, action) -> np.ndarray:
        """Step with *action*: an int (a motor-table index) or a (left, right) pair; return the next readings."""
        if isinstance(action, (int, np.integer)):
            return self.step_index(int(action))
        a = np.asarray(action, dtype=np.float64).reshape(2)
        return self.step_wheels(float(a[0]), float(a[1]))

    def pose(self) -> np.ndarray:
        """Return the pose (x, y, heading) [3], the heading wrapped as :meth:`Batch.poses` wraps it."""
        v = self._views
        x, y, th = v["x"][0], v["y"][0], v["th"][0]
        if not abs(th) <= np.pi:
            th = np.remainder(th + np.pi, 2.0 * np.pi) - np.pi
        return np.array([x, y, th])

    def record_values(self) -> dict[str, float]:
        """Return the last step's records as Python numbers: the float rows of
        :data:`sim.kernels.RECORD_ROWS` and ``bump``, ``box_contact`` (bools)."""
        v = self._views
        out = dict(zip(kernels.RECORD_ROWS, v["rec"][:, 0].tolist()))
        out["bump"], out["box_contact"] = v["flags"][:, 0].tolist()
        return out

    def records(self) -> dict[str, np.ndarray]:
        """Return the last step's records (arrays [1]) as :meth:`sim.core.Batch.step` names them."""
        v = self._views
        out = {name: v["rec"][k].copy() for k, name in enumerate(kernels.RECORD_ROWS)}
        out.update(bump=v["flags"][0].copy(), box_contact=v["flags"][1].copy(), command=v["cmd"].copy(),
                   index=v["index"].copy())
        return out
