"""The batched core: n robots, each in its own copy of its world, advanced together.

:class:`Batch` packs the robots' bodies, sensors and worlds into padded, robot-major arrays (a
robot with fewer sensors or walls than another gets inert padding that is never looked at), then
:meth:`Batch.observe` reads every sensor and :meth:`Batch.step` applies one control period of
wheel commands. The work is done by the compiled loops of :mod:`sim.kernels`, one robot at a
time over its own rows, and all noise is a function of (robot, step, channel) (:mod:`sim.noise`),
so a robot's trajectory is the same alone, in any batch and in any batch order.

Commands are normalized wheel speeds in [-1, 1] (times the body's top wheel speed; values outside
are saturated) or, with a motor table, an integer index into its rows of (left, right) commands.
"""

from __future__ import annotations

import math
from typing import Sequence, TypeVar

import numba
import numpy as np

from sim import kernels, physics
from sim.bodies import RobotSpec
from sim.broadgrid import build_grids
from sim.errors import SimConfigError
from sim.geometry import rect_edges, segment_params
from sim.lut import load_table
from sim.noise import NOISE_LEVEL, VIRTUAL_CHANNEL_BASE, WHEEL_CHANNELS, robot_key
from sim.sensors import RAY_OFFSETS, RAYS_PER_SENSOR
from sim.policy import TablePolicy
from sim.robust import OFF, RobustModel, draw, plain_variation, varied_robot
from sim.world import Layout, WorldSpec, load_world, start_pose

#: the control period, seconds (our choice: the Khepera's usual 100 ms sensing/motor cycle)
DEFAULT_DT = 0.1
#: default front sensors for the "front" record: the Khepera's IR2 and IR3
DEFAULT_FRONT = (2, 3)
#: the broad phase (which surfaces may be near which robot) is refreshed every this many steps,
#: with its margins grown by the farthest a robot can move meanwhile, so it never misses a surface
BROADPHASE_EVERY = 4
#: robots a tile of the compiled rollout, at most: a tile runs all its steps before the next
#: starts, so that its robots' arrays stay in the core's cache from step to step
ROLLOUT_TILE = 256

_FAR = 1.0e6  # where inert padding geometry lives
_EPS = 1e-9
_INERT = (_FAR, _FAR, 1.0, 0.0, 0.0, 0.0)  # a padding segment: far away, of length 0
_CULL = (1.0 + 1e-9) ** 2  # squared-distance culling margin of IR sensors, far above rounding error
_WHEEL_CHANNELS = np.asarray(WHEEL_CHANNELS, dtype=np.int64)
_BOX_FRACTIONS = np.asarray(physics.BOX_FRACTIONS)
_NO_TABLE = np.zeros(4)
_NO_BOUNDS = np.zeros(1)
_NO_TERMS = (0, np.zeros(3, dtype=np.int64), np.zeros(3), np.zeros(3, dtype=bool))  # rollout_tables sums nothing


_T = TypeVar("_T")


def _groups(items: Sequence[_T]) -> list[tuple[_T, np.ndarray]]:
    """Return ``(item, indices)`` for each distinct object in *items* (by identity), in order of
    first appearance: batches share bodies, layouts and tables, so each is packed once."""
    at: dict[int, tuple[_T, list[int]]] = {}
    for i, item in enumerate(items):
        entry = at.get(id(item))
        if entry is None:
            entry = at[id(item)] = (item, [])
        entry[1].append(i)
    return [(item, np.array(idx, dtype=np.intp)) for item, idx in at.values()]


def rollout_tiles(n: int, threads: int, tile: int | None = None) -> np.ndarray:
    """Return the bounds [k + 1] of the compiled rollout's tiles of *n* robots for *threads*
    threads: k tiles of at most *tile* robots (default :data:`ROLLOUT_TILE`; sizes differing
    by at most one), k a multiple of the threads used, so that each thread gets as many tiles
    as the others; where that would take more tiles than robots (tiles of one robot), n tiles.

    Robots do not interact, so the tiling changes no robot's result, only how long it takes:
    stepping all n robots at once streams their arrays from memory at every step once they
    outgrow the cache (at n = 10 000 the rollout took 2.5 times as long a robot-step as at
    n = 1 000 before it ran in tiles)."""
    size = ROLLOUT_TILE if tile is None else tile
    used = max(1, min(threads, n))
    k = min(n, used * -(-n // (used * size)))
    return np.linspace(0, n, k + 1).astype(np.int64)


def segment_arrays(layouts: Sequence[Layout], groups=None):
    """Return the per-robot segments ``(seg, lo, hi)``: ``seg`` [n, S, 6] holds rows
    ``(ax, ay, ux, uy, L, one_sided)``: four box edges (present when any robot has a box; inert
    for a robot without one), then the walls, then the obstacle edges, then inert padding. Robot
    i's own rows are ``lo[i] ... hi[i] - 1``. Box and obstacle edges (counter-clockwise) are
    one-sided (1.0), walls two-sided (0.0). *groups*: :func:`_groups` of *layouts*, if known."""
    groups = groups if groups is not None else _groups(layouts)
    nbox = 4 if any(lay.box is not None for lay, _ in groups) else 0
    packed = []  # (layout, its robots, its rows)
    for lay, idx in groups:
        box = [segment_params(e) + (1.0,) for e in rect_edges(lay.box)] if lay.box is not None else [_INERT] * nbox
        static = [segment_params(e) for e in lay.static_segments()]
        one = [0.0] * len(lay.walls) + [1.0] * (4 * len(lay.rects))
        packed.append((lay, idx, box + [p + (o,) for p, o in zip(static, one)]))
    S = max(1, max(len(rows) for _, _, rows in packed))
    seg = np.empty((len(layouts), S, 6))
    seg[:] = _INERT
    lo = np.zeros(len(layouts), dtype=np.int64)
    hi = np.zeros(len(layouts), dtype=np.int64)
    for lay, idx, rows in packed:
        if rows:
            seg[idx, :len(rows)] = rows
        lo[idx] = 0 if lay.box is not None else nbox
        hi[idx] = len(rows)
    return seg, lo, hi


def circle_arrays(layouts: Sequence[Layout], groups=None):
    """Return the per-robot circles ``(circ, count)``: ``circ`` [n, C, 3] rows ``(cx, cy, cr)``
    with inert padding (at least one row), and each robot's own count. *groups*: :func:`_groups`
    of *layouts*, if known."""
    groups = groups if groups is not None else _groups(layouts)
    C = max(1, max(len(lay.circles) for lay, _ in groups))
    circ = np.empty((len(layouts), C, 3))
    circ[:] = (_FAR, _FAR, 0.0)
    count = np.zeros(len(layouts), dtype=np.int64)
    for lay, idx in groups:
        if lay.circles:
            circ[idx, :len(lay.circles)] = lay.circles
        count[idx] = len(lay.circles)
    return circ, count


def _check_settings(n: int, dt, noise) -> None:
    """Raise for an empty batch, a control period *dt* that is not a positive number of
    seconds, or a *noise* level outside [0, 1)."""
    if n == 0:
        raise ValueError("a batch needs at least one robot (one seed per robot)")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise SimConfigError("dt", f"the control period must be a positive number of seconds, got {dt!r}")
    if not (isinstance(noise, (int, float)) and 0.0 <= noise < 1.0):
        raise SimConfigError("noise", f"the noise level must be a number in [0, 1), got {noise!r}")


def _robot_list(robots, n: int) -> list[RobotSpec]:
    """*robots* (one RobotSpec for all, or n of them) as a list of n."""
    robots = [robots] * n if isinstance(robots, RobotSpec) else list(robots)
    if len(robots) != n or not all(isinstance(r, RobotSpec) for r in robots):
        raise ValueError(f"expected one RobotSpec or {n} of them (one per seed)")
    return robots


def _layouts_of(worlds, seeds: list) -> list[Layout]:
    """Each robot's layout: *worlds* (one for all, or one per seed) drawn with the robot's seed;
    a world given once is loaded once."""
    n = len(seeds)
    if isinstance(worlds, (str, dict, WorldSpec, Layout)) or hasattr(worlds, "keys") or hasattr(worlds, "__fspath__"):
        worlds = [worlds] * n
    worlds = list(worlds)
    if len(worlds) != n:
        raise ValueError(f"expected one world or {n} of them (one per seed)")
    specs: dict[int, WorldSpec] = {}
    layouts = []
    for w, seed in zip(worlds, seeds):
        if isinstance(w, Layout):
            layouts.append(w)
            continue
        key = id(w)
        if key not in specs:
            specs[key] = load_world(w)
        layouts.append(specs[key].layout(seed))
    return layouts


def _motor_tables(table, n: int) -> list[np.ndarray]:
    """*table* (one [k, 2] table, an [n, k, 2] array, or a sequence of n tables) as n arrays."""
    per_robot = isinstance(table, (list, tuple)) and table and np.ndim(table[0]) == 2
    arr = None if per_robot else np.asarray(table, dtype=np.float64)
    tables = [np.asarray(t, dtype=np.float64) for t in table] if arr is None else None
    if arr is not None and arr.ndim == 2:
        tables = [arr] * n
    elif arr is not None and arr.ndim == 3:
        tables = list(arr)
    if tables is None or len(tables) != n:
        raise SimConfigError("motor_table", f"must be one [k, 2] table or {n} of them (one per robot)")
    return tables


class Batch:
    """n robots in n independent worlds, stepped together.

    *robots*: one RobotSpec for all, or a sequence of n. *worlds*: one world (a built-in name, a
    TOML path, a config dict, a WorldSpec or a Layout) for all, or a sequence of n. *seeds*: n
    robot seeds (ints >= 0 or SeedSequences; see :mod:`sim.noise`) fixing each robot's noise,
    random obstacle layout and start pose. *motor_table*: None, a [k, 2] array of normalized
    (left, right) commands shared by all, or a sequence of n such tables (their lengths may
    differ). *dt*: the control period (s). *start_poses*: optional [n, 3] (x, y, heading) to use
    instead of drawn ones. *front_sensors*: indices (into each robot's sensors) averaged into the
    ``front`` record; indices a robot lacks are skipped. *ir_table*: path of an IR look-up table
    (default: the shipped Khepera table). *noise*: the relative amplitude of the uniform noise on
    every reading and wheel speed (default 0.05, i.e. +-5 %; 0 turns it off, for diagnostics).
    *robust*: a :class:`sim.robust.RobustModel` (noise floor and per-trial variation of the sensor
    and motor models, drawn from each robot's seed), or None for the plain model.
    """

    #: the readings of step ``_obs_step`` (set by :meth:`observe`)
    _obs: np.ndarray
    _virtual: np.ndarray

    def __init__(self, robots, worlds, seeds, *, motor_table=None, dt: float = DEFAULT_DT,
                 start_poses=None, front_sensors: Sequence[int] = DEFAULT_FRONT, ir_table=None,
                 noise: float = NOISE_LEVEL, robust: RobustModel | None = None):
        seeds = list(seeds)
        n = len(seeds)
        _check_settings(n, dt, noise)
        self.n, self.dt, self.seeds, self.noise = n, float(dt), seeds, float(noise)
        robots = _robot_list(robots, n)
        layouts = _layouts_of(worlds, seeds)
        robots = [r.with_virtual_ir(lay.virtual_ir) if lay.virtual_ir and not r.virtual_sensors else r
                  for r, lay in zip(robots, layouts)]
        self.robust = robust if robust is not None else OFF
        robots, self.variations = _vary(robots, seeds, self.robust)
        self.robots, self.layouts = robots, layouts
        self._pack_bodies()
        self._pack_sensors(front_sensors)
        self._pack_world()
        uses_table = any(s.model == "lut" for r in robots for s in r.sensors + r.virtual_sensors)
        self._table = load_table(ir_table) if uses_table else None
        self._pack_motor_table(motor_table)
        poses = self._start_poses(start_poses)
        self.keys = np.empty(n, dtype=np.uint64)
        for seed, idx in _groups(seeds):  # robots of one trial share its seed object
            self.keys[idx] = robot_key(seed)
        self.x, self.y, self.th = poses[:, 0].copy(), poses[:, 1].copy(), poses[:, 2].copy()
        self._init_state()

    def _start_poses(self, start_poses) -> np.ndarray:
        """The [n, 3] start poses: *start_poses* checked, else each robot's drawn from its seed."""
        n = self.n
        if start_poses is None:
            drawn = [start_pose(lay, r.radius, seed) for lay, r, seed in zip(self.layouts, self.robots, self.seeds)]
            return np.asarray(drawn, dtype=np.float64).reshape(n, 3)
        poses = np.asarray(start_poses, dtype=np.float64)
        if poses.shape != (n, 3) or not np.all(np.isfinite(poses)):
            raise ValueError(f"start_poses must be a finite [{n}, 3] array of (x, y, heading)")
        return np.asarray(poses, dtype=np.float64).reshape(n, 3)

    def _init_state(self) -> None:
        """The wheel speeds, box start, step count, broad-phase lists and visited cells at step 0."""
        n = self.n
        self.wl = np.zeros(n)
        self.wr = np.zeros(n)
        self.box_start = np.stack([self.bcx, self.bcy], axis=1).copy()
        self.steps = 0
        self._broadphase_until = 0
        self._cand_seg = np.zeros((n, self._seg.shape[1]), dtype=np.int64)
        self._n_cand_seg = np.zeros(n, dtype=np.int64)
        self._cand_circ = np.zeros((n, self._circ.shape[1]), dtype=np.int64)
        self._n_cand_circ = np.zeros(n, dtype=np.int64)
        self._near = np.zeros(n, dtype=bool)
        self._values = np.zeros((n, self.m + self.mv))  # readings before noise
        self._resp = np.zeros((n, self._n_ir_cols))
        self._motion = np.zeros((5, n))
        self.visited = np.zeros((n, max(1, int(self.grid_n.prod(axis=1).max()))), dtype=bool)
        self._n_visited = np.zeros(n, dtype=np.int64)
        kernels.visit(self.x, self.y, self.grid, self.grid_n, self.visited, self._n_visited)
        self._obs_step = -1

    # ------------------------------------------------------------------ packing
    def _pack_bodies(self):
        dt = self.dt
        rs = self.robots
        self.radius = np.array([r.radius for r in rs])
        self.wheel_radius = np.array([r.wheel_radius for r in rs])
        self.wheel_base = np.array([r.wheel_base for r in rs])
        self.max_wheel_speed = np.array([r.max_wheel_speed for r in rs])
        self.max_speed = self.wheel_radius * self.max_wheel_speed
        self.max_turn = 2.0 * self.max_speed / self.wheel_base
        self.wheel_gain = np.array([v.wheel_gain for v in self.variations], dtype=np.float64).reshape(self.n, 2)
        gmax = self.robust.max_wheel_gain if self.robust is not OFF else 1.0
        # sub-steps and motor lag per distinct (body, box size): batches share both
        box_half = [0.5 * min(lay.box[2], lay.box[3]) if lay.box is not None else None for lay in self.layouts]
        per_kind: dict[tuple[int, float | None], tuple[int, float, float]] = {}
        k, lag_end, lag_mean = [], [], []
        for r, bh in zip(rs, box_half):
            key = (id(r), bh)
            if key not in per_kind:
                ki = physics.substeps_for(r.max_speed * gmax, dt, r.radius, bh, self.noise)
                per_kind[key] = (ki, *physics.lag_constants(dt / ki, r.motor_time_constant))
            ki, a, c = per_kind[key]
            k.append(ki)
            lag_end.append(a)
            lag_mean.append(c)
        self.substeps = np.array(k, dtype=np.int64)
        self.h = dt / self.substeps
        self.lag_end = np.array(lag_end)
        self.lag_mean = np.array(lag_mean)
        # a body moves at most D = (1 + noise) * max_speed * dt per step, plus push-outs no larger
        self.step_reach = (1.0 + self.noise) * self.max_speed * gmax * dt
        # within this of a surface at the start of a step, a body may touch it during the step
        self._near_margin = 2.0 * self.step_reach + _EPS

    def _pack_sensors(self, front_sensors):
        rs = self.robots
        n = self.n
        groups = _groups(rs)
        self.m = max(len(r.sensors) for r, _ in groups)
        self.mv = max(len(r.virtual_sensors) for r, _ in groups)
        m, mv = self.m, self.mv
        K = RAYS_PER_SENSOR
        # per body: its IR sensors (real ones, then virtual ones, with their reading slots) and lights
        irs = [[(j, s) for j, s in enumerate(r.sensors) if s.kind == "ir"]
               + [(m + j, s) for j, s in enumerate(r.virtual_sensors) if s.kind == "ir"] for r, _ in groups]
        lights = [[(j, s) for j, s in enumerate(r.sensors) if s.kind == "light"] for r, _ in groups]
        mi = max(1, max(len(v) for v in irs))
        ml = max(1, max(len(v) for v in lights))
        self._n_ir_cols = mi
        self.is_ir = np.zeros((n, m), dtype=bool)
        self.n_virtual = np.zeros(n, dtype=np.int64)
        self.n_ir = np.zeros(n, dtype=np.int64)
        self.ir_slot = np.zeros((n, mi), dtype=np.int64)
        # (mx, my, squared culling range, range) of each IR sensor, body frame; its rays' directions
        # then the reading's (gain, offset, curve) (sim.robust; 1, 0, 1 for virtual sensors)
        self.ir_mount = np.zeros((n, mi, 7))
        self.ir_mount[:, :, 3] = 1.0
        self.ir_mount[:, :, 4] = 1.0
        self.ir_mount[:, :, 6] = 1.0
        self.ir_weights = np.array([v.weights for v in self.variations], dtype=np.float64).reshape(n, K)
        self.floor = np.zeros((n, m + mv))
        self.ir_rays = np.zeros((n, mi, K, 2))
        self.ir_lut = np.zeros((n, mi), dtype=bool)
        self.reach = np.zeros(n)
        self.n_light = np.zeros(n, dtype=np.int64)
        self.light_slot = np.zeros((n, ml), dtype=np.int64)
        self.light_body = np.zeros((n, ml, 4))  # (x, y, cos, sin) of each light sensor's mount and axis
        front = [int(f) for f in front_sensors]
        self.front_idx = np.zeros((n, max(1, len(front))), dtype=np.int64)
        self.front_count = np.zeros(n, dtype=np.int64)
        for (r, idx), ir, light in zip(groups, irs, lights):
            self._pack_body_sensors(r, idx, ir, light, front)
        self._pack_sensor_variations()
        # the same mounts and rays, laid out for sense_ir's vectorised segment loop
        self._mount_x = np.ascontiguousarray(self.ir_mount[:, :, 0])
        self._mount_y = np.ascontiguousarray(self.ir_mount[:, :, 1])
        self._mount_r2 = np.ascontiguousarray(self.ir_mount[:, :, 2])
        self._ray_x = np.ascontiguousarray(self.ir_rays[:, :, :, 0].transpose(0, 2, 1).reshape(n, K * mi))
        self._ray_y = np.ascontiguousarray(self.ir_rays[:, :, :, 1].transpose(0, 2, 1).reshape(n, K * mi))
        self.has_light_sensor = self.n_light > 0
        self.channels = np.r_[np.arange(m), VIRTUAL_CHANNEL_BASE + np.arange(mv)].astype(np.int64)

    def _pack_body_sensors(self, r: RobotSpec, idx, ir: list, light: list, front: list[int]) -> None:
        """Fill the sensor arrays of the robots *idx* that share body *r* (*ir*, *light*: its
        (reading slot, sensor) pairs; *front*: the sensors averaged into the ``front`` record)."""
        self.is_ir[idx, :len(r.sensors)] = [s.kind == "ir" for s in r.sensors]
        self.n_virtual[idx] = len(r.virtual_sensors)
        self.n_ir[idx] = len(ir)
        if ir:
            self.ir_slot[idx, :len(ir)] = [slot for slot, _ in ir]
            self.ir_mount[idx, :len(ir), :4] = [(s.x, s.y, s.range * s.range * _CULL, s.range) for _, s in ir]
            self.ir_rays[idx, :len(ir)] = [[(math.cos(s.direction + off * s.aperture),
                                             math.sin(s.direction + off * s.aperture))
                                            for off in RAY_OFFSETS] for _, s in ir]
            self.ir_lut[idx, :len(ir)] = [s.model == "lut" for _, s in ir]
        self.reach[idx] = max((math.hypot(s.x, s.y) + s.range for _, s in ir), default=0.0) + _EPS
        self.n_light[idx] = len(light)
        if light:
            self.light_slot[idx, :len(light)] = [slot for slot, _ in light]
            self.light_body[idx, :len(light)] = [(s.x, s.y, math.cos(s.direction), math.sin(s.direction)) for _, s in light]
        valid = [f for f in front if 0 <= f < len(r.sensors)]
        self.front_idx[idx, :len(valid)] = valid
        self.front_count[idx] = len(valid)

    def _pack_sensor_variations(self) -> None:
        """Each robot's drawn IR gain, offset and curve (sim.robust) and its noise floor."""
        for i, (r, v) in enumerate(zip(self.robots, self.variations)):
            q = 0
            for j, s in enumerate(r.sensors):
                if s.kind == "ir":
                    self.ir_mount[i, q, 4:7] = (v.gain[j], v.offset[j], v.curve)
                    self.floor[i, j] = v.floor
                    q += 1

    def _pack_world(self):
        lays = self.layouts
        n = self.n
        groups = _groups(lays)  # a batch's robots share a few layouts (one per trial): pack each once
        self._seg, self._seg_lo, self._seg_hi = segment_arrays(lays, groups)
        self._circ, self._n_circ = circle_arrays(lays, groups)
        self.has_box = np.zeros(n, dtype=bool)
        self.bcx, self.bcy = np.full(n, _FAR), np.full(n, _FAR)
        self.bhx, self.bhy = np.zeros(n), np.zeros(n)
        self.bcos, self.bsin = np.ones(n), np.zeros(n)  # no box: angle 0
        L = max(1, max(len(lay.lights) for lay, _ in groups))
        self.n_lights = np.zeros(n, dtype=np.int64)
        self.lights = np.zeros((n, L, 4))  # (x, y, intensity, half distance)
        self.lit = np.zeros(n, dtype=bool)
        self.has_grid = np.zeros(n, dtype=bool)
        self.grid = np.zeros((n, 4))
        self.grid[:, 2:] = 1.0  # (x, y, cell width, cell height); no grid: (0, 0, 1, 1)
        self.grid_n = np.zeros((n, 2), dtype=np.int64)
        for lay, idx in groups:
            box = lay.box
            if box is not None:
                self.has_box[idx] = True
                self.bcx[idx], self.bcy[idx] = box[0], box[1]
                self.bhx[idx], self.bhy[idx] = 0.5 * box[2], 0.5 * box[3]
                self.bcos[idx], self.bsin[idx] = math.cos(box[4]), math.sin(box[4])
            self.n_lights[idx] = len(lay.lights)
            for j, li in enumerate(lay.lights):
                self.lights[idx, j] = (li.x, li.y, li.intensity, li.half_distance)
            self.lit[idx] = any(li.intensity > 0 for li in lay.lights)
            g = lay.grid
            if g is not None:
                self.has_grid[idx] = True
                self.grid[idx] = (g.x, g.y, g.width / g.nx, g.height / g.ny)
                self.grid_n[idx] = (g.nx, g.ny)
        self.nbox = 4 if self.has_box.any() else 0  # box edges are the first rows of the segment arrays
        # box edge start points relative to the box centre (fixed: the box does not rotate)
        self._box_off = np.zeros((self.n, max(1, self.nbox), 2))
        self._box_off[:, :self.nbox, 0] = self._seg[:, :self.nbox, 0] - self.bcx[:, None]
        self._box_off[:, :self.nbox, 1] = self._seg[:, :self.nbox, 1] - self.bcy[:, None]
        self._light_on = self.lit & self.has_light_sensor  # robots whose light sensors see a light
        self._any_light = bool(self._light_on.any())
        self.grid_cells = self.grid_n.prod(axis=1)
        # the broad phase keeps what lies within sensing or touching reach for BROADPHASE_EVERY steps
        # (margins: 2 D a step, the body's own motion plus push-outs no larger)
        self._broad_reach = (np.maximum(self.reach, self.radius + 2.0 * self.step_reach)
                             + 2.0 * BROADPHASE_EVERY * self.step_reach + _EPS)
        self._grids = build_grids(self._seg, self._seg_hi, self._circ, self._n_circ, groups, self._broad_reach,
                                  self.nbox)

    def _pack_motor_table(self, table):
        self.table = None
        if table is None:
            return
        groups = _groups(_motor_tables(table, self.n))
        for t, idx in groups:
            where = f"motor_table[{idx[0]}]"
            if t.ndim != 2 or t.shape[1] != 2 or t.shape[0] == 0:
                raise SimConfigError(where, f"must be a [k, 2] table of (left, right) commands, got shape {t.shape}")
            if not np.all(np.isfinite(t)) or np.abs(t).max() > 1.0:
                raise SimConfigError(where, "commands must be finite and within [-1, 1]")
        k = max(t.shape[0] for t, _ in groups)
        self.table = np.zeros((self.n, k, 2))
        self.table_len = np.zeros(self.n, dtype=np.int64)
        for t, idx in groups:
            self.table[idx, :t.shape[0]] = t
            self.table_len[idx] = t.shape[0]

    # ------------------------------------------------------------------ sensing
    def observe(self) -> np.ndarray:
        """Return the controller's raw readings [n, m] (int32, 0 ... 1023) at the current step.

        Padded columns (a robot with fewer sensors) read 0. Reading twice in a step gives the same
        values (the noise is a function of the step).
        """
        if self._obs_step == self.steps:
            return self._obs
        if self.steps >= self._broadphase_until:
            self._broadphase()
        values = self._values
        table, nd, na, scale, bounds = self._lut_arguments()
        kernels.sense_ir(0, self.n, self.x, self.y, self.th, self._seg, self._cand_seg, self._n_cand_seg, self._circ,
                         self._cand_circ, self._n_cand_circ, self.radius, self.reach, self._near_margin, self.n_ir,
                         self.ir_mount, self.ir_rays, self.ir_lut, self.ir_weights, self._near, self._resp, table, nd, na,
                         scale, bounds, self._mount_x, self._mount_y, self._mount_r2, self._ray_x, self._ray_y)
        kernels.ir_values(0, self.n, self._resp, self.n_ir, self.ir_slot, self.ir_mount, values)
        if self._any_light:
            kernels.light_readings(0, self.n, self.x, self.y, self.th, self._light_on, self.n_light, self.light_body,
                                   self.light_slot, self.lights, self.n_lights, self._seg, self._seg_lo, self._seg_hi,
                                   self._circ, self._n_circ, values)
        obs = np.empty((self.n, self.m), dtype=np.int32)
        virtual = np.empty((self.n, self.mv), dtype=np.int32)
        kernels.readings(0, self.n, values, self.keys, self.steps, self.channels, self.noise, self.floor, obs, virtual)
        self._obs, self._virtual = obs, virtual
        self._obs_step = self.steps
        return obs

    def _lut_arguments(self):
        """The IR table as the compiled sensor loop takes it: (flat values, rows, columns,
        angle scale, cell bounds); a stand-in when no sensor uses a table."""
        t = self._table
        if t is None:
            return _NO_TABLE, 2, 2, 1.0, _NO_BOUNDS
        return t.flat, t.values.shape[0], t.values.shape[1], t.angle_scale, t.cell_bounds

    def _broadphase(self):
        """Find, for the next BROADPHASE_EVERY steps, the surfaces each robot may sense or touch.

        Margins grow by the farthest a robot can move in that time (2 D a step: its own motion
        plus push-outs no larger), so the lists hold every surface that can matter.
        """
        G = self._grids
        kernels.broadphase(0, self.n, self.x, self.y, self._seg, self._seg_lo, self._seg_hi, self._circ, self._n_circ,
                           self._broad_reach, self.nbox, G.grid_of, G.frame, G.shape, G.cell_base, G.seg_start,
                           G.seg_rows, G.circ_start, G.circ_rows, self._cand_seg, self._n_cand_seg, self._cand_circ,
                           self._n_cand_circ)
        self._broadphase_until = self.steps + BROADPHASE_EVERY

    def virtual_readings(self) -> np.ndarray:
        """Return the virtual sensors' raw readings [n, mv] at the current step (fitness only)."""
        self.observe()
        return self._virtual

    # ------------------------------------------------------------------ acting
    def commands_for(self, action) -> tuple[np.ndarray, np.ndarray]:
        """Return ``(commands [n, 2], index [n])`` for an action: wheel commands [n, 2] or table indices [n].

        Indices are -1 when the action gave wheel commands directly.
        """
        a = np.asarray(action)
        if a.shape == (self.n,) and np.issubdtype(a.dtype, np.integer):
            if self.table is None:
                raise ValueError("the policy returned motor-table indices but the batch has no motor table")
            idx = a.astype(np.int64)
            cmd = np.empty((self.n, 2))
            i = kernels.table_commands(0, self.n, idx, self.table, self.table_len, cmd)
            if i >= 0:
                raise ValueError(f"motor-table index {idx[i]} out of range for robot {i}'s table of {self.table_len[i]} commands")
            return cmd, idx
        if a.shape != (self.n, 2):
            raise ValueError(f"a policy must return wheel commands [{self.n}, 2] or integer table indices [{self.n}], "
                             f"got shape {a.shape}")
        cmd = a.astype(np.float64)
        if not np.all(np.isfinite(cmd)):
            raise ValueError("wheel commands must be finite")
        return np.clip(cmd, -1.0, 1.0), np.full(self.n, -1, dtype=np.int64)

    def step(self, action) -> dict[str, np.ndarray]:
        """Apply *action* for one control period and return this step's records, arrays [n]:

        ``max_ir``, ``max_virtual_ir``, ``front`` (normalized readings at the start of the step),
        ``v`` (mean forward speed / max forward speed, in [-1, 1]), ``w`` (|turn| / max turn,
        in [0, 1]), ``wheel_diff`` (|mean wL - mean wR| / (2 max wheel speed), in [0, 1]),
        ``bump`` and ``box_contact`` (bool), ``box_dist`` (box distance from its start, m),
        ``box_push`` (box motion along the robot's heading this step, m), ``coverage`` (fraction
        of grid squares visited so far), plus ``command`` [n, 2] and ``index`` [n].
        """
        self.observe()
        cmd, idx = self.commands_for(action)
        n = self.n
        flags = np.empty((2, n), dtype=bool)
        kernels.move(0, self.n, cmd, self.keys, self.steps, _WHEEL_CHANNELS, self.noise, self.max_wheel_speed,
                     self.wheel_gain, self.substeps, self.h, self.lag_end, self.lag_mean, self.wheel_radius,
                     self.wheel_base, self.radius, self.x, self.y, self.th, self.wl, self.wr, self._near, self._seg,
                     self._cand_seg, self._n_cand_seg,
                     self._circ, self._cand_circ, self._n_cand_circ, self.has_box, self.nbox, self._seg_hi,
                     self._n_circ, self.bcx, self.bcy, self.bcos, self.bsin, self.bhx, self.bhy, self._box_off,
                     _BOX_FRACTIONS, physics.CONTACT_ITERATIONS, physics.BUMP_DEPTH, self._motion, flags[0], flags[1])
        self.steps += 1
        out = np.empty((len(kernels.RECORD_ROWS), n))
        kernels.records(0, self.n, self._obs, self._virtual, self.is_ir, self.n_virtual, self.front_idx, self.front_count,
                        self._motion, self.dt, self.max_wheel_speed, self.max_turn, self.th, self.bcx, self.bcy,
                        self.box_start, self.has_box, self.x, self.y, self.grid, self.grid_n, self.visited,
                        self._n_visited, out)
        records = dict(zip(kernels.RECORD_ROWS, out))
        records.update(bump=flags[0], box_contact=flags[1], command=cmd, index=idx)
        return records

    def rollout_tables(self, policy: TablePolicy, steps: int) -> dict[str, np.ndarray]:
        """Run *steps* control steps under a table policy (:mod:`sim.policy`), all in one compiled
        call; return the records of every step, arrays [steps, n]: the rows of :meth:`step`'s
        records (``max_ir`` ... ``coverage``), ``bump``, ``box_contact`` and ``index``.

        The same as calling :meth:`observe`, the policy and :meth:`step` *steps* times, to the
        last bit (robots run in parallel threads, each on its own rows). Raises ValueError where
        a policy's index falls outside a robot's motor table (the batch is then unusable).
        """
        steps = int(steps)
        n = self.n
        rec = np.empty((steps, len(kernels.RECORD_ROWS), n))
        bump = np.zeros((steps, n), dtype=bool)
        touched = np.zeros((steps, n), dtype=bool)
        index = np.zeros((steps, n), dtype=np.int64)
        self._rollout(policy, steps, rec, bump, touched, index, _NO_TERMS, np.zeros((0, 3)))
        out: dict[str, np.ndarray] = {name: rec[:, k] for k, name in enumerate(kernels.RECORD_ROWS)}
        out.update(bump=bump, box_contact=touched, index=index)
        return out

    def rollout_sums(self, policy: TablePolicy, steps: int, terms: Sequence[tuple[str, float, bool]] = (),
                     start: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
        """Run *steps* control steps under a table policy, like :meth:`rollout_tables`, but keep
        running sums instead of every step's records; return arrays [n]:

        * ``term``: the sum over steps of ``w0 * x0 + w1 * x1 + ...`` for *terms* ``(record row,
          weight w, complement)``, x the row's value (``1 - value`` where complement), added left
          to right (a task's summed fitness term);
        * ``v``: the sum of the ``v`` record; ``bump``: the steps in contact;
        * ``coverage`` and ``index``: the last step's.

        The sums start from *start* (``term``, ``v``, ``bump``; default 0) and add the steps in
        order, so they are, to the last bit, those of adding :meth:`rollout_tables`' records
        step after step. Nothing of a step outlives it: no [steps, n] array is made. *steps*
        must be at least 1.
        """
        steps = int(steps)
        if steps < 1:
            raise ValueError(f"rollout_sums needs at least one step, got {steps}")
        n = self.n
        names = kernels.RECORD_ROWS
        if len(terms) > 3:
            raise ValueError("at most three terms")
        for name, _, _ in terms:
            if name not in names:
                raise ValueError(f"no record row {name!r}")
        pad = 3 - len(terms)  # the compiled loop takes three slots and the count
        packed = (len(terms), np.array([names.index(t[0]) for t in terms] + [0] * pad, dtype=np.int64),
                  np.array([float(t[1]) for t in terms] + [0.0] * pad),
                  np.array([bool(t[2]) for t in terms] + [False] * pad))
        sums = np.zeros((n, 3))
        for j, key in enumerate(("term", "v", "bump")):
            if start is not None and key in start:
                sums[:, j] = np.asarray(start[key], dtype=np.float64)
        rec = np.zeros((1, len(names), n))
        bump = np.zeros((1, n), dtype=bool)
        index = np.zeros((1, n), dtype=np.int64)
        self._rollout(policy, steps, rec, bump, np.zeros((1, n), dtype=bool), index, packed, sums)
        return {"term": sums[:, 0].copy(), "v": sums[:, 1].copy(), "bump": sums[:, 2].copy(),
                "coverage": rec[0, names.index("coverage")].copy(), "index": index[0].copy()}

    def _rollout(self, policy: TablePolicy, steps: int, rec, bump, touched, index, terms, sums) -> None:
        """Run the compiled rollout into *rec*, *bump*, *touched* and *index*; *terms* (count,
        rows, weights, complements) and *sums* as :func:`sim.kernels.rollout_tables` takes them."""
        if not isinstance(policy, TablePolicy) or policy.n != self.n:
            raise ValueError(f"expected a TablePolicy for {self.n} robots")
        if self.table is None:
            raise ValueError("a table policy needs the batch's motor table")
        n = self.n
        tiles = rollout_tiles(n, numba.get_num_threads())
        bad = np.full(len(tiles) - 1, -1, dtype=np.int64)
        cmd = np.empty((n, 2))
        n_terms, term_row, term_weight, term_complement = terms
        v_row = kernels.RECORD_ROWS.index("v")
        if self._obs_step != self.steps:
            self._obs = np.empty((n, self.m), dtype=np.int32)
            self._virtual = np.empty((n, self.mv), dtype=np.int32)
        lut, nd, na, scale, bounds = self._lut_arguments()
        P = policy
        G = self._grids
        kernels.rollout_tables(
            tiles, steps, self.steps, self._broadphase_until, BROADPHASE_EVERY, self._any_light,
            self.x, self.y, self.th, self.wl, self.wr, self._seg, self._seg_lo, self._seg_hi, self._circ,
            self._n_circ, self._broad_reach, G.grid_of, G.frame, G.shape, G.cell_base, G.seg_start, G.seg_rows,
            G.circ_start, G.circ_rows, self._cand_seg, self._n_cand_seg, self._cand_circ, self._n_cand_circ,
            self.radius, self.reach, self._near_margin, self.n_ir, self.ir_mount, self.ir_rays, self.ir_lut,
            self.ir_weights, self._near, self._resp, lut, nd, na, scale, bounds, self._mount_x, self._mount_y, self._mount_r2,
            self._ray_x, self._ray_y, self.ir_slot, self._values, self._light_on, self.n_light, self.light_body,
            self.light_slot, self.lights, self.n_lights, self.keys, self.channels, self.noise, self.floor, self._obs,
            self._virtual, P.pair_start, P.unit, P.bit, P.state, P.n_atoms, P.lcol, P.lval, P.rcol, P.rval,
            P.shift, P.offset, P.table, P.block_start, P.block_nodes, P.block_delays, P.block_root, P.block_bit,
            P.node_kind, P.node_a, P.node_b, P.node_orf, P.node_inv, P.node_lcol, P.node_lval, P.node_rcol,
            P.node_rval, P.node_slot, P.delay_src, P.gate_state, self.table, self.table_len, cmd, _WHEEL_CHANNELS,
            self.max_wheel_speed, self.wheel_gain,
            self.substeps, self.h, self.lag_end, self.lag_mean, self.wheel_radius, self.wheel_base, self.has_box,
            self.nbox, self.bcx, self.bcy, self.bcos, self.bsin, self.bhx, self.bhy, self._box_off, _BOX_FRACTIONS,
            physics.CONTACT_ITERATIONS, physics.BUMP_DEPTH, self._motion, self.is_ir, self.n_virtual,
            self.front_idx, self.front_count, self.dt, self.max_turn, self.box_start, self.grid, self.grid_n,
            self.visited, self._n_visited, rec, bump, touched, index, bad, n_terms, term_row, term_weight,
            term_complement, v_row, sums)
        if (bad >= 0).any():
            i = int(bad[bad >= 0][0])
            raise ValueError(f"motor-table index out of range for robot {i}'s table of {self.table_len[i]} commands")
        for st in range(self.steps, self.steps + steps):
            if st >= self._broadphase_until:
                self._broadphase_until = st + BROADPHASE_EVERY
        self.steps += steps
        self._obs_step = -1

    # ------------------------------------------------------------------ state
    def poses(self) -> np.ndarray:
        """Return the current poses [n, 3] (x, y, heading; a heading outside [-pi, pi] is wrapped into it)."""
        th = np.where(np.abs(self.th) <= np.pi, self.th, np.remainder(self.th + np.pi, 2.0 * np.pi) - np.pi)
        return np.stack([self.x, self.y, th], axis=1)

    def boxes(self) -> np.ndarray:
        """Return the current box centres [n, 2] (far away for robots whose world has no box)."""
        return np.stack([self.bcx, self.bcy], axis=1)


def _vary(robots, seeds, model: RobustModel):
    """Return the robots with each trial's variation applied, and the variations; robots of one body
    and one seed object share their varied body (so batches still pack each once)."""
    if model is OFF:
        return robots, [plain_variation(len(r.sensors)) for r in robots]
    cache: dict[tuple[int, int], tuple] = {}
    out, variations = [], []
    for r, seed in zip(robots, seeds):
        key = (id(r), id(seed))
        if key not in cache:
            v = draw(model, seed, len(r.sensors))
            cache[key] = (varied_robot(r, v), v)
        out.append(cache[key][0])
        variations.append(cache[key][1])
    return out, variations
