"""A plain-Python, one-robot-at-a-time implementation of the same model as :mod:`sim.core`.

It exists for two jobs: it is the benchmark's baseline (the straightforward per-robot loop the
batched core is measured against) and the core's differential test oracle: for the same robot,
layout, start pose and seed, :class:`ReferenceRobot` and :class:`~sim.core.Batch` give the same
readings, records and trajectories, to the last bit. It shares with the core only the model's
inputs (body specs, layouts, the noise function, the IR table, the lag and sub-step formulas),
never its array code: every sensor, ray, surface and sub-step is an explicit Python loop.
"""

from __future__ import annotations

import math
from typing import Sequence, cast

import numpy as np

from sim.bodies import RobotSpec
from sim.core import DEFAULT_DT, DEFAULT_FRONT
from sim.geometry import rect_edges, segment_params
from sim.lut import IRTable, load_table
from sim.noise import NOISE_LEVEL, VIRTUAL_CHANNEL_BASE, WHEEL_CHANNELS, robot_key, uniform_scalar
from sim.physics import BOX_FRACTIONS, BUMP_DEPTH, CONTACT_ITERATIONS, lag_constants, substeps_for
from sim.kernels import FLOOR_CHANNEL_BASE
from sim.robust import OFF, RobustModel, draw, plain_variation, varied_robot
from sim.robust import reading as robust_reading
from sim.sensors import RAY_OFFSETS, analytic_response_scalar, quantize_scalar
from sim.world import Layout, start_pose

_PARALLEL = 1e-12


def _point_segment(px, py, seg):
    ax, ay, ux, uy, L = seg
    t = (px - ax) * ux + (py - ay) * uy
    t = min(max(t, 0.0), L)
    qx, qy = ax + t * ux, ay + t * uy
    ex, ey = px - qx, py - qy
    return math.sqrt(ex * ex + ey * ey), qx, qy


def _ray_segment(ox, oy, dx, dy, seg, one_sided):
    ax, ay, ux, uy, L = seg
    wx, wy = ax - ox, ay - oy
    den = dx * uy - dy * ux
    if not (den < -_PARALLEL if one_sided else abs(den) > _PARALLEL):
        return math.inf, abs(den)
    inv = 1.0 / den
    s = (wx * uy - wy * ux) * inv
    t = (wx * dy - wy * dx) * inv
    if s >= 0.0 and 0.0 <= t <= L:
        return s, abs(den)
    return math.inf, abs(den)


def _ray_circle(ox, oy, dx, dy, circle):
    cx, cy, cr = circle
    ex, ey = ox - cx, oy - cy
    b = ex * dx + ey * dy
    cc = ex * ex + ey * ey - cr * cr
    disc = b * b - cc
    root = math.sqrt(max(disc, 0.0))
    s = -b - root
    cos = root / cr if cr > 0 else 0.0
    if disc >= 0.0 and s >= 0.0:
        return s, cos
    return math.inf, cos


def _blocked(ox, oy, tx, ty, segs, circles) -> bool:
    dx, dy = tx - ox, ty - oy
    for ax, ay, ux, uy, L in segs:
        den = dx * uy - dy * ux
        if not abs(den) > _PARALLEL:
            continue
        inv = 1.0 / den
        s = ((ax - ox) * uy - (ay - oy) * ux) * inv
        t = ((ax - ox) * dy - (ay - oy) * dx) * inv
        if 0.0 < s < 1.0 and 0.0 <= t <= L:
            return True
    length2 = dx * dx + dy * dy
    for cx, cy, cr in circles:
        t = ((cx - ox) * dx + (cy - oy) * dy) / length2 if length2 > 0 else 0.0
        t = min(max(t, 0.0), 1.0)
        ex, ey = ox + t * dx - cx, oy + t * dy - cy
        if ex * ex + ey * ey < cr * cr:
            return True
    return False


def _rect_hits_segment(l1x, l1y, l2x, l2y, hx, hy) -> bool:
    if max(l1x, l2x) <= -hx or min(l1x, l2x) >= hx or max(l1y, l2y) <= -hy or min(l1y, l2y) >= hy:
        return False
    nx, ny = l1y - l2y, l2x - l1x
    return not abs(nx * l1x + ny * l1y) >= hx * abs(nx) + hy * abs(ny)


class ReferenceRobot:
    """One robot in its own world, simulated with plain Python loops (see the module docstring).

    Takes the same arguments as :class:`~sim.core.Batch` for a single robot: its RobotSpec, its
    Layout, its seed, an optional motor table [k, 2], the control period, an optional start pose
    and the front-sensor indices. Virtual IR sensors from the layout are added the same way.
    """

    def __init__(self, robot: RobotSpec, layout: Layout, seed, *, motor_table=None, dt: float = DEFAULT_DT,
                 start=None, front_sensors: Sequence[int] = DEFAULT_FRONT, ir_table=None,
                 noise: float = NOISE_LEVEL, robust: RobustModel | None = None):
        if layout.virtual_ir and not robot.virtual_sensors:
            robot = robot.with_virtual_ir(layout.virtual_ir)
        self.robust = robust if robust is not None else OFF
        if self.robust is OFF:
            self.var = plain_variation(len(robot.sensors))
        else:
            self.var = draw(self.robust, seed, len(robot.sensors))
            robot = varied_robot(robot, self.var)
        gmax = self.robust.max_wheel_gain if self.robust is not OFF else 1.0
        self.robot, self.layout, self.dt, self.noise = robot, layout, float(dt), float(noise)
        self.key = int(robot_key(seed))
        self.table = None if motor_table is None else [tuple(float(v) for v in row) for row in np.asarray(motor_table)]
        needs_lut = any(s.model == "lut" for s in robot.sensors + robot.virtual_sensors)
        self.ir_table = load_table(ir_table) if needs_lut else None
        self._set_surfaces(layout)
        box_half = 0.5 * min(layout.box[2], layout.box[3]) if layout.box is not None else None
        self.k = substeps_for(robot.max_speed * gmax, self.dt, robot.radius, box_half, self.noise)
        self.h = self.dt / self.k
        self.lag_a, self.lag_c = lag_constants(self.h, robot.motor_time_constant)
        self.x: float
        self.y: float
        self.th: float
        self.x, self.y, self.th = start if start is not None else start_pose(layout, robot.radius, seed)
        self.wl = self.wr = 0.0
        self.steps = 0
        self.front = [f for f in front_sensors if 0 <= f < len(robot.sensors)]
        self.front_n = max(len(self.front), 1)
        self.grid = layout.grid
        self.visited: set[int] = set()
        self._visit()
        self._rays = [[[(s.x, s.y, math.cos(s.direction + off * s.aperture), math.sin(s.direction + off * s.aperture), w)
                        for off, w in zip(RAY_OFFSETS, self.var.weights)] for s in group]
                      for group in (robot.sensors, robot.virtual_sensors)]
        self._seen: tuple[int, tuple[list[int], list[int]] | None] = (-1, None)

    def _set_surfaces(self, layout: Layout) -> None:
        """The layout's segments (box edges, then walls and obstacle edges), circles and box."""
        self.box_segs = [segment_params(e) for e in rect_edges(layout.box)] if layout.box is not None else []
        self.static_segs = [segment_params(e) for e in layout.static_segments()]
        # walls are seen from both sides; box and obstacle edges (closed shapes) from outside only
        self.static_one_sided = [False] * len(layout.walls) + [True] * (len(self.static_segs) - len(layout.walls))
        self.circles = list(layout.circles)
        if layout.box is not None:
            self.bx, self.by = layout.box[0], layout.box[1]
            self.box_off = [(ax - self.bx, ay - self.by) for ax, ay, _, _, _ in self.box_segs]
            self.bcos, self.bsin = math.cos(layout.box[4]), math.sin(layout.box[4])
            self.bhx, self.bhy = 0.5 * layout.box[2], 0.5 * layout.box[3]
        else:
            self.bx = self.by = 0.0
        self.box_start = (self.bx, self.by)

    # ------------------------------------------------------------------ sensing
    def _segments(self):
        return self.box_segs + self.static_segs

    def _to_body(self, px, py, c, s):
        rx, ry = px - self.x, py - self.y
        return c * rx + s * ry, c * ry - s * rx

    def _body_surfaces(self, c, s):
        """Return the segments (with one-sided flags) and circles in the body frame, where rays are fixed."""
        segs = []
        sided = [True] * len(self.box_segs) + self.static_one_sided
        for (ax, ay, ux, uy, L), one in zip(self._segments(), sided):
            bx, by = self._to_body(ax, ay, c, s)
            segs.append(((bx, by, c * ux + s * uy, c * uy - s * ux, L), one))
        circles = [self._to_body(cx, cy, c, s) + (cr,) for cx, cy, cr in self.circles]
        return segs, circles

    def _ir_value(self, sensor, rays, segs, circles) -> float:
        best = 0.0
        for ox, oy, dx, dy, weight in rays:
            dist, cos = math.inf, 0.0
            for seg, one in segs:
                d, k = _ray_segment(ox, oy, dx, dy, seg, one)
                if d < dist:
                    dist, cos = d, k
                elif d == dist and d < math.inf:
                    cos = max(cos, k)
            for circle in circles:
                d, k = _ray_circle(ox, oy, dx, dy, circle)
                if d < dist:
                    dist, cos = d, k
                elif d == dist and d < math.inf:
                    cos = max(cos, k)
            x = dist / sensor.range
            if not x < 1.0:
                continue
            # a look-up-table sensor implies the table is loaded (__init__)
            value = (cast(IRTable, self.ir_table).lookup_scalar(x, cos) if sensor.model == "lut"
                     else analytic_response_scalar(x))
            best = max(best, value * weight)
        return best

    def _light_value(self, sensor, c, s) -> float:
        sx = self.x + c * sensor.x - s * sensor.y
        sy = self.y + s * sensor.x + c * sensor.y
        cd, sd = math.cos(sensor.direction), math.sin(sensor.direction)
        sdx, sdy = c * cd - s * sd, s * cd + c * sd
        total = 0.0
        for light in self.layout.lights:
            ex, ey = light.x - sx, light.y - sy
            d2 = ex * ex + ey * ey
            d = math.sqrt(d2)
            cosb = (ex * sdx + ey * sdy) / d if d > 0 else 1.0
            contrib = light.intensity * max(cosb, 0.0) * (light.half_distance * light.half_distance) / (
                light.half_distance * light.half_distance + d2)
            if _blocked(sx, sy, light.x, light.y, self._segments(), self.circles):
                contrib = 0.0
            total += contrib
        return min(total, 1.0)

    def observe(self) -> tuple[list[int], list[int]]:
        """Return ``(readings, virtual readings)``: raw 0 ... 1023 ints of this step (read once per step)."""
        step, seen = self._seen
        if step == self.steps and seen is not None:
            return seen
        c, s = math.cos(self.th), math.sin(self.th)
        segs, circles = self._body_surfaces(c, s)
        out = []
        for group, rays, base in ((self.robot.sensors, self._rays[0], 0),
                                  (self.robot.virtual_sensors, self._rays[1], VIRTUAL_CHANNEL_BASE)):
            raw = []
            for j, (sensor, sensor_rays) in enumerate(zip(group, rays)):
                floor = 0.0
                if sensor.kind == "ir":
                    value = self._ir_value(sensor, sensor_rays, segs, circles)
                    if base == 0:  # a real sensor: its reading under the trial's variation
                        value = robust_reading(self.var, j, value)
                        floor = self.var.floor
                else:
                    value = self._light_value(sensor, c, s)
                if floor != 0.0:
                    value = value + floor * uniform_scalar(self.key, self.steps, FLOOR_CHANNEL_BASE + base + j)
                    noise = uniform_scalar(self.key, self.steps, base + j)
                else:
                    noise = uniform_scalar(self.key, self.steps, base + j) if value != 0.0 else 0.0
                raw.append(quantize_scalar(value, noise, self.noise))
            out.append(raw)
        self._seen = (self.steps, (out[0], out[1]))
        return out[0], out[1]

    # ------------------------------------------------------------------ acting
    def _deepest(self, px, py):
        r = self.robot.radius
        best, nx, ny = -math.inf, 0.0, 0.0
        for seg in self._segments():
            d, qx, qy = _point_segment(px, py, seg)
            depth = r - d
            if depth > best:
                best = depth
                if d <= 0.0:
                    nx, ny = -seg[3], seg[2]
                else:
                    nx, ny = (px - qx) / d, (py - qy) / d
        for cx, cy, cr in self.circles:
            ex, ey = px - cx, py - cy
            dc = math.sqrt(ex * ex + ey * ey)
            depth = r - (dc - cr)
            if depth > best:
                best = depth
                nx, ny = (ex / dc, ey / dc) if dc > 0 else (-0.0, 0.0)
        return best, nx, ny

    def _box_push(self, px, py) -> tuple[bool, bool]:
        r = self.robot.radius
        dist, j, qx, qy = math.inf, 0, 0.0, 0.0
        for k, seg in enumerate(self.box_segs):
            d, x_, y_ = _point_segment(px, py, seg)
            if d < dist:
                dist, j, qx, qy = d, k, x_, y_
        depth = r - dist
        if not depth > 0.0:
            return False, False
        if dist <= 0.0:
            nx, ny = self.box_segs[j][3], -self.box_segs[j][2]
        else:
            nx, ny = (px - qx) / dist, (py - qy) / dist
        pdx, pdy = -nx * depth, -ny * depth
        take = 0.0
        c, s = self.bcos, self.bsin
        for frac in BOX_FRACTIONS:
            cx, cy = self.bx + frac * pdx, self.by + frac * pdy
            clear = True
            for ax, ay, ux, uy, L in self.static_segs:
                bx_, by_ = ax + ux * L, ay + uy * L
                l1x, l1y = c * (ax - cx) + s * (ay - cy), -s * (ax - cx) + c * (ay - cy)
                l2x, l2y = c * (bx_ - cx) + s * (by_ - cy), -s * (bx_ - cx) + c * (by_ - cy)
                if _rect_hits_segment(l1x, l1y, l2x, l2y, self.bhx, self.bhy):
                    clear = False
                    break
            if clear:
                for ox, oy, cr in self.circles:
                    lx, ly = c * (ox - cx) + s * (oy - cy), -s * (ox - cx) + c * (oy - cy)
                    ex, ey = max(abs(lx) - self.bhx, 0.0), max(abs(ly) - self.bhy, 0.0)
                    if ex * ex + ey * ey < cr * cr:
                        clear = False
                        break
            if clear:
                take = frac
                break
        mx, my = pdx * take, pdy * take
        if mx != 0.0 or my != 0.0:
            self.bx += mx
            self.by += my
            self.box_segs = [(self.bx + ox, self.by + oy, ux, uy, L)
                             for (ox, oy), (_, _, ux, uy, L) in zip(self.box_off, self.box_segs)]
        return True, take < 1.0

    def _contacts(self, px, py, x0, y0):
        bumped = False
        for _ in range(CONTACT_ITERATIONS):
            depth, nx, ny = self._deepest(px, py)
            if not depth > 0.0:
                return px, py, bumped
            px += nx * depth
            py += ny * depth
            bumped = bumped or depth > BUMP_DEPTH
        depth, _, _ = self._deepest(px, py)
        if depth > BUMP_DEPTH:
            return x0, y0, True
        return px, py, bumped

    def step(self, action) -> dict:
        """Apply *action* (an int table index or a (left, right) pair) for one control period; return the records."""
        raw, virtual = self.observe()
        robot = self.robot
        if isinstance(action, (int, np.integer)):
            index = int(action)
            left, right = cast(list, self.table)[index]  # an index needs a motor table
        else:
            index = -1
            left, right = (min(max(float(v), -1.0), 1.0) for v in action)
        wmax = robot.max_wheel_speed
        gain_l, gain_r = self.var.wheel_gain
        tl = left * wmax * gain_l * (1.0 + self.noise * uniform_scalar(self.key, self.steps, WHEEL_CHANNELS[0]))
        tr = right * wmax * gain_r * (1.0 + self.noise * uniform_scalar(self.key, self.steps, WHEEL_CHANNELS[1]))
        th0, bx0, by0 = self.th, self.bx, self.by
        sum_l = sum_r = 0.0
        bump = touched = False
        h, a, cm = self.h, self.lag_a, self.lag_c
        R, B = robot.wheel_radius, robot.wheel_base
        for _ in range(self.k):
            gl, gr = self.wl - tl, self.wr - tr
            self.wl, self.wr = tl + gl * a, tr + gr * a
            ml, mr = tl + gl * cm, tr + gr * cm
            sum_l += ml * h
            sum_r += mr * h
            v = 0.5 * R * (ml + mr)
            om = R * (mr - ml) / B
            turn = om * h
            half = 0.5 * turn
            chord = v * h * (math.sin(half) / half if half != 0.0 else 1.0)
            mid = self.th + half
            x0, y0 = self.x, self.y
            px, py = x0 + chord * math.cos(mid), y0 + chord * math.sin(mid)
            self.th += turn
            if self.box_segs and self.layout.box is not None:
                pushed, held = self._box_push(px, py)
                touched = touched or pushed
                bump = bump or held
            px, py, bumped = self._contacts(px, py, x0, y0)
            bump = bump or bumped
            self.x, self.y = px, py
        self.steps += 1
        self._visit()
        dt = self.dt
        mean_l, mean_r = sum_l / dt, sum_r / dt
        ir = [v for v, s in zip(raw, robot.sensors) if s.kind == "ir"]
        max_turn = 2.0 * robot.max_speed / B
        cth, sth = math.cos(th0), math.sin(th0)
        has_box = self.layout.box is not None
        dbx, dby = self.bx - self.box_start[0], self.by - self.box_start[1]
        return {
            "max_ir": max(ir, default=0) / 1023.0,
            "max_virtual_ir": max(virtual, default=0) / 1023.0,
            "front": sum(raw[f] for f in self.front) / self.front_n / 1023.0,
            "v": min(max(0.5 * (mean_l + mean_r) / wmax, -1.0), 1.0),
            "w": min(max(abs(self.th - th0) / (dt * max_turn), 0.0), 1.0),
            "wheel_diff": min(max(abs(mean_l - mean_r) / (2.0 * wmax), 0.0), 1.0),
            "bump": bump,
            "box_contact": touched,
            "box_dist": math.sqrt(dbx * dbx + dby * dby) if has_box else 0.0,
            "box_push": ((self.bx - bx0) * cth + (self.by - by0) * sth) if has_box else 0.0,
            "coverage": len(self.visited) / self.grid.count if self.grid is not None else 0.0,
            "command": (left, right),
            "index": index,
            "readings": raw,
        }

    def _visit(self):
        g = self.layout.grid
        if g is None:
            return
        i = math.floor((self.x - g.x) / (g.width / g.nx))
        j = math.floor((self.y - g.y) / (g.height / g.ny))
        if 0 <= i < g.nx and 0 <= j < g.ny:
            self.visited.add(j * g.nx + i)

    def pose(self) -> tuple[float, float, float]:
        """Return (x, y, heading; a heading outside [-pi, pi] is wrapped into it)."""
        th = self.th if abs(self.th) <= math.pi else (self.th + math.pi) % (2.0 * math.pi) - math.pi
        return self.x, self.y, th
