"""Worlds: arenas read from a config (a plain dict, or TOML), and their per-trial layouts.

A :class:`WorldSpec` is a checked config. :meth:`WorldSpec.layout` turns it into the concrete
:class:`Layout` of one trial (random obstacles drawn from that trial's seed), and
:func:`start_pose` draws a start pose that overlaps nothing. Lengths are in metres, angles in
the config in degrees. The config keys are listed in ``docs/simulator.md``; a wrong key or value
raises :class:`~sim.errors.SimConfigError` naming its key path.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable, Mapping, cast

from sim import geometry as geo
from sim.errors import SimConfigError
from sim.noise import substream
from sim.builtin_worlds import BUILTIN_WORLDS

#: the largest arena side and wall coordinate, m
MAX_EXTENT = 1000.0
TOP_KEYS = ("name", "arena", "walls", "obstacles", "box", "grid", "lights", "start", "random_obstacles", "virtual_ir")


@dataclass(frozen=True)
class Light:
    """A point light: position (m), intensity (a head-on reading at distance 0 is intensity*1023, capped),
    and half_distance (m): head-on, the reading halves at that distance."""

    x: float
    y: float
    intensity: float = 1.0
    half_distance: float = 0.1


@dataclass(frozen=True)
class Grid:
    """Exploration grid: origin (x, y), size (width, height) in m, and cells (nx, ny)."""

    x: float
    y: float
    width: float
    height: float
    nx: int
    ny: int

    @property
    def count(self) -> int:
        """Return the number of squares."""
        return self.nx * self.ny


@dataclass(frozen=True)
class StartSpec:
    """Where robots start: a region (x0, y0, x1, y1), a heading (None = random, else rad),
    a clearance (m) from everything, and optionally a ring (rmin, rmax) around the box centre."""

    region: tuple[float, float, float, float]
    heading: float | None = None
    clearance: float = 0.005
    around_box: tuple[float, float] | None = None


@dataclass(frozen=True)
class RandomObstacles:
    """A randomised obstacle layout ("changed environment"), drawn per trial from its seed
    (or from ``seed`` when given, so every trial shares one layout)."""

    count: tuple[int, int]
    shapes: tuple[str, ...]
    radius: tuple[float, float]
    size: tuple[float, float]
    region: tuple[float, float, float, float]
    clearance: float = 0.0
    seed: int | None = None


@dataclass(frozen=True)
class Layout:
    """The concrete geometry of one trial: walls (segments), circles, static rectangles, the box
    (a rectangle or None), lights, the grid (or None), the drawing bounds and the start spec."""

    walls: tuple[tuple[float, float, float, float], ...]
    circles: tuple[tuple[float, float, float], ...]
    rects: tuple[tuple[float, float, float, float, float], ...]
    box: tuple[float, float, float, float, float] | None
    lights: tuple[Light, ...]
    grid: Grid | None
    bounds: tuple[float, float, float, float]
    start: StartSpec
    virtual_ir: int = 0

    def static_segments(self) -> list[tuple[float, float, float, float]]:
        """Return the walls followed by the edges of every static rectangle."""
        out = list(self.walls)
        for rect in self.rects:
            out.extend(geo.rect_edges(rect))
        return out


@dataclass(frozen=True)
class WorldSpec:
    """A checked world config; build one with :func:`load_world` or :func:`parse_world`.

    ``base`` is the fixed geometry; ``random_obstacles`` (or None) what each trial adds to it.
    """

    name: str
    base: Layout
    random_obstacles: RandomObstacles | None = None
    config: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    def layout(self, seed=None) -> Layout:
        """Return the layout of the trial with robot seed *seed* (random obstacles drawn from it)."""
        ro = self.random_obstacles
        if ro is None:
            return self.base
        if ro.seed is not None:
            rng = substream(ro.seed, 1)
        elif seed is not None:
            rng = substream(seed, 1)
        else:
            raise ValueError("this world has random obstacles: its layout needs a seed")
        circles, rects = list(self.base.circles), list(self.base.rects)
        _draw_obstacles(ro, rng, self.base.walls, circles, rects, self.base.box)
        return replace(self.base, circles=tuple(circles), rects=tuple(rects))


# ----------------------------------------------------------------------------- checking values

def _number(value, where: str, *, lo: float | None = None, hi: float | None = None, positive: bool = False) -> float:
    if value is None:
        raise SimConfigError(where, "is missing")
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SimConfigError(where, f"must be a number, got {value!r}")
    value = float(value)
    if positive and not value > 0:
        raise SimConfigError(where, f"must be > 0, got {value}")
    if lo is not None and value < lo:
        raise SimConfigError(where, f"must be >= {lo}, got {value}")
    if hi is not None and value > hi:
        raise SimConfigError(where, f"must be <= {hi}, got {value}")
    return value


def _vector(value, n: int, where: str, **bounds) -> tuple[float, ...]:
    if value is None:
        raise SimConfigError(where, "is missing")
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise SimConfigError(where, f"must be a list of {n} numbers, got {value!r}")
    return tuple(_number(v, f"{where}[{i}]", **bounds) for i, v in enumerate(value))


def _interval(value, where: str, **bounds) -> tuple[float, float]:
    lo, hi = _vector(value, 2, where, **bounds)
    if lo > hi:
        raise SimConfigError(where, f"the lower end {lo} exceeds the upper end {hi}")
    return lo, hi


def _table(value, where: str, allowed: tuple[str, ...]) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SimConfigError(where, f"must be a table, got {type(value).__name__}")
    for key in value:
        if key not in allowed:
            raise SimConfigError(f"{where}.{key}" if where else str(key),
                                 f"unknown key; expected one of {', '.join(allowed)}")
    return value


def _list(value, where: str) -> list:
    if not isinstance(value, (list, tuple)):
        raise SimConfigError(where, f"must be a list, got {type(value).__name__}")
    return list(value)


def _rect(item: Mapping, where: str) -> tuple[float, float, float, float, float]:
    cx, cy = _vector(item.get("center"), 2, f"{where}.center")
    w, h = _vector(item.get("size"), 2, f"{where}.size", positive=True)
    angle = math.radians(_number(item.get("angle", 0.0), f"{where}.angle"))
    return cx, cy, w, h, angle


# ----------------------------------------------------------------------------- parsing

def parse_world(config: Mapping[str, Any], where: str = "") -> WorldSpec:
    """Check a world config (a dict, e.g. from TOML) and return its :class:`WorldSpec`.

    *where* prefixes every key path in errors (e.g. the file name). Raises SimConfigError.
    """
    def at(key: str) -> str:
        return f"{where}: {key}" if where else key

    cfg = _table(config, where, TOP_KEYS)
    name = cfg.get("name", "custom")
    if not isinstance(name, str):
        raise SimConfigError(at("name"), "must be a string")
    walls, bounds = _parse_walls(cfg, at)
    circles, rects, extents = _parse_obstacles(cfg, at)
    around = _walls_box(walls)
    for i, corners in enumerate(extents):
        _check_reaches_in(around, corners, at(f"obstacles[{i}].center"))
    box = _parse_box(cfg, at, walls, circles, rects)
    if box is not None:
        _check_reaches_in(around, [(box[0], box[1])], at("box.center"))
    lights = _parse_lights(cfg, at)
    grid = _parse_grid(cfg["grid"], at, bounds) if "grid" in cfg else None
    start = _parse_start(cfg.get("start", {}), at("start"), bounds, box)
    random_obstacles = None
    if "random_obstacles" in cfg:
        random_obstacles = _parse_random(cfg["random_obstacles"], at("random_obstacles"), bounds)
    virtual_ir = cfg.get("virtual_ir", 0)
    if isinstance(virtual_ir, bool) or not isinstance(virtual_ir, int) or not 0 <= virtual_ir <= 64:
        raise SimConfigError(at("virtual_ir"), f"must be a whole number from 0 to 64, got {virtual_ir!r}")
    base = Layout(tuple(walls), tuple(circles), tuple(rects), box, tuple(lights), grid, bounds, start, virtual_ir)
    return WorldSpec(name, base, random_obstacles, dict(cfg))


def _parse_walls(cfg: Mapping[str, Any], at: Callable[[str], str]
                 ) -> tuple[list[tuple[float, float, float, float]], tuple[float, float, float, float]]:
    """The wall segments (the arena's four, then ``walls``) and the bounds (x0, y0, x1, y1) they span."""
    walls: list[tuple[float, float, float, float]] = []
    bounds = None
    if "arena" in cfg:
        w, h = _vector(cfg["arena"], 2, at("arena"), positive=True, hi=MAX_EXTENT)
        walls += [(0.0, 0.0, w, 0.0), (w, 0.0, w, h), (w, h, 0.0, h), (0.0, h, 0.0, 0.0)]
        bounds = (0.0, 0.0, w, h)
    for i, seg in enumerate(_list(cfg.get("walls", []), at("walls"))):
        x1, y1, x2, y2 = _vector(seg, 4, at(f"walls[{i}]"), lo=-MAX_EXTENT, hi=MAX_EXTENT)
        if x1 == x2 and y1 == y2:
            raise SimConfigError(at(f"walls[{i}]"), "a wall needs two distinct end points")
        walls.append((x1, y1, x2, y2))
    if not walls:
        raise SimConfigError(at("arena"), "a world needs an arena = [width, height] or at least one wall")
    if bounds is None:
        xs = [v for s in walls for v in (s[0], s[2])]
        ys = [v for s in walls for v in (s[1], s[3])]
        bounds = (min(xs), min(ys), max(xs), max(ys))
    return walls, bounds


def _walls_box(walls: list[tuple[float, float, float, float]]) -> tuple[float, float, float, float]:
    """The bounding box (x0, y0, x1, y1) of every wall, the arena's and ``walls``."""
    xs = [v for w in walls for v in (w[0], w[2])]
    ys = [v for w in walls for v in (w[1], w[3])]
    return min(xs), min(ys), max(xs), max(ys)


def _check_reaches_in(box, points: list[tuple[float, float]], where: str) -> None:
    """Refuse a shape (given by points spanning it) that lies wholly outside the walls' box: a
    box or an obstacle no robot inside can ever meet."""
    x0, y0, x1, y1 = box
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    if max(xs) < x0 or min(xs) > x1 or max(ys) < y0 or min(ys) > y1:
        cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
        raise SimConfigError(where, f"({cx:g}, {cy:g}) lies outside the world's walls "
                                    f"(x {x0:g} .. {x1:g}, y {y0:g} .. {y1:g} m)")


def _parse_obstacles(cfg: Mapping[str, Any], at: Callable[[str], str]
                     ) -> tuple[list[tuple[float, float, float]], list[tuple[float, float, float, float, float]],
                                list[list[tuple[float, float]]]]:
    """The fixed ``obstacles``: circles (cx, cy, r), rectangles (cx, cy, w, h, angle) and, per
    obstacle in the file's order, points whose bounding box is the obstacle's."""
    circles: list[tuple[float, float, float]] = []
    rects: list[tuple[float, float, float, float, float]] = []
    extents: list[list[tuple[float, float]]] = []
    for i, item in enumerate(_list(cfg.get("obstacles", []), at("obstacles"))):
        key = at(f"obstacles[{i}]")
        shape = item.get("shape") if isinstance(item, Mapping) else None
        if shape == "circle":
            _table(item, key, ("shape", "center", "radius"))
            cx, cy = _vector(item.get("center"), 2, f"{key}.center")
            r = _number(item.get("radius"), f"{key}.radius", positive=True)
            circles.append((cx, cy, r))
            extents.append([(cx - r, cy - r), (cx + r, cy + r)])
        elif shape == "rect":
            _table(item, key, ("shape", "center", "size", "angle"))
            rects.append(_rect(item, key))
            extents.append([(float(x), float(y)) for x, y in geo.rect_corners(rects[-1])])
        else:
            _table(item, key, ("shape", "center", "radius", "size", "angle"))
            raise SimConfigError(f"{key}.shape", f"must be \"circle\" or \"rect\", got {shape!r}")
    return circles, rects, extents


def _parse_box(cfg: Mapping[str, Any], at: Callable[[str], str], walls: list, circles: list, rects: list):
    """The pushable ``box`` (cx, cy, w, h, angle), None without one; it must not overlap anything."""
    if "box" not in cfg:
        return None
    item = _table(cfg["box"], at("box"), ("center", "size", "angle"))
    box = _rect(item, at("box"))
    segs = walls + [e for r in rects for e in geo.rect_edges(r)]
    if geo.rect_overlaps(box, segs, circles, rects):
        raise SimConfigError(at("box"), "the box overlaps a wall or an obstacle")
    return box


def _parse_lights(cfg: Mapping[str, Any], at: Callable[[str], str]) -> list[Light]:
    """The ``lights`` (position, intensity, half distance)."""
    lights = []
    for i, item in enumerate(_list(cfg.get("lights", []), at("lights"))):
        key = at(f"lights[{i}]")
        _table(item, key, ("position", "intensity", "half_distance"))
        x, y = _vector(item.get("position"), 2, f"{key}.position")
        lights.append(Light(x, y, _number(item.get("intensity", 1.0), f"{key}.intensity", lo=0.0),
                            _number(item.get("half_distance", 0.1), f"{key}.half_distance", positive=True)))
    return lights


def _parse_grid(value, at: Callable[[str], str], bounds) -> Grid:
    """The exploration ``grid`` (default: the walls' bounds) with its [nx, ny] cells."""
    item = _table(value, at("grid"), ("origin", "size", "cells"))
    gx, gy = _vector(item.get("origin", [bounds[0], bounds[1]]), 2, at("grid.origin"))
    gw, gh = _vector(item.get("size", [bounds[2] - bounds[0], bounds[3] - bounds[1]]), 2, at("grid.size"), positive=True)
    cells = item.get("cells")
    if (not isinstance(cells, (list, tuple)) or len(cells) != 2
            or not all(isinstance(c, int) and not isinstance(c, bool) and 1 <= c <= 10000 for c in cells)):
        raise SimConfigError(at("grid.cells"), f"must be two whole numbers [nx, ny] from 1 to 10000, got {cells!r}")
    return Grid(gx, gy, gw, gh, int(cells[0]), int(cells[1]))


def _parse_start(item, where: str, bounds, box) -> StartSpec:
    item = _table(item, where, ("region", "heading", "clearance", "around_box"))
    region = _vector(item.get("region", list(bounds)), 4, f"{where}.region")
    if region[0] >= region[2] or region[1] >= region[3]:
        raise SimConfigError(f"{where}.region", "must be [x0, y0, x1, y1] with x0 < x1 and y0 < y1")
    if region[0] < bounds[0] or region[1] < bounds[1] or region[2] > bounds[2] or region[3] > bounds[3]:
        raise SimConfigError(f"{where}.region", f"{list(region)} reaches outside the world's walls "
                                                f"{[round(b, 6) for b in bounds]}")
    heading = item.get("heading", "random")
    if heading == "random":
        heading = None
    else:
        heading = math.radians(_number(heading, f"{where}.heading"))
    clearance = _number(item.get("clearance", 0.005), f"{where}.clearance", lo=0.0)
    around = None
    if "around_box" in item:
        if box is None:
            raise SimConfigError(f"{where}.around_box", "this world has no box")
        around = _interval(item["around_box"], f"{where}.around_box", lo=0.0)
    return StartSpec(cast(tuple[float, float, float, float], region), heading, clearance, around)


def _parse_random(item, where: str, bounds) -> RandomObstacles:
    item = _table(item, where, ("count", "shapes", "radius", "size", "region", "clearance", "seed"))
    count = item.get("count", [3, 6])
    if isinstance(count, int) and not isinstance(count, bool):
        count = [count, count]
    if (not isinstance(count, (list, tuple)) or len(count) != 2
            or not all(isinstance(c, int) and not isinstance(c, bool) and 0 <= c <= 1000 for c in count)
            or count[0] > count[1]):
        raise SimConfigError(f"{where}.count", f"must be a whole number or [min, max] from 0 to 1000, got {count!r}")
    shapes = item.get("shapes", ["circle", "rect"])
    if not isinstance(shapes, (list, tuple)) or not shapes or any(s not in ("circle", "rect") for s in shapes):
        raise SimConfigError(f"{where}.shapes", f"must be a non-empty list of \"circle\" and \"rect\", got {shapes!r}")
    radius = _interval(item.get("radius", [0.02, 0.05]), f"{where}.radius", positive=True)
    size = _interval(item.get("size", [0.03, 0.1]), f"{where}.size", positive=True)
    region = _vector(item.get("region", list(bounds)), 4, f"{where}.region")
    if region[0] >= region[2] or region[1] >= region[3]:
        raise SimConfigError(f"{where}.region", "must be [x0, y0, x1, y1] with x0 < x1 and y0 < y1")
    clearance = _number(item.get("clearance", 0.0), f"{where}.clearance", lo=0.0)
    seed = item.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise SimConfigError(f"{where}.seed", f"must be a whole number >= 0, got {seed!r}")
    return RandomObstacles((int(count[0]), int(count[1])), tuple(shapes), radius, size,
                           cast(tuple[float, float, float, float], region), clearance, seed)


def _draw_obstacles(ro: RandomObstacles, rng, walls, circles: list, rects: list, box) -> None:
    """Append randomly placed obstacles to *circles* / *rects*; skip one that finds no free place."""
    target = int(rng.integers(ro.count[0], ro.count[1] + 1))
    x0, y0, x1, y1 = ro.region
    for _ in range(target):
        shape = ro.shapes[int(rng.integers(len(ro.shapes)))]
        for _attempt in range(200):
            if shape == "circle":
                r = float(rng.uniform(*ro.radius))
                cand = (float(rng.uniform(x0 + r, x1 - r)) if x1 - x0 > 2 * r else 0.5 * (x0 + x1),
                        float(rng.uniform(y0 + r, y1 - r)) if y1 - y0 > 2 * r else 0.5 * (y0 + y1), r)
                grown = (cand[0], cand[1], r + ro.clearance)
                segs = list(walls) + [e for q in rects for e in geo.rect_edges(q)]
                ok = not geo.circle_overlaps(grown, segs, circles, rects)
                ok = ok and (box is None or not geo.circle_rect_overlap(grown, box))
                if ok:
                    circles.append(cand)
                    break
            else:
                w, h = float(rng.uniform(*ro.size)), float(rng.uniform(*ro.size))
                half = 0.5 * math.hypot(w, h)
                rect = (float(rng.uniform(x0 + half, x1 - half)) if x1 - x0 > 2 * half else 0.5 * (x0 + x1),
                        float(rng.uniform(y0 + half, y1 - half)) if y1 - y0 > 2 * half else 0.5 * (y0 + y1),
                        w, h, float(rng.uniform(0.0, math.pi)))
                grown_rect = (rect[0], rect[1], w + 2 * ro.clearance, h + 2 * ro.clearance, rect[4])
                others = rects + ([box] if box is not None else [])
                if not geo.rect_overlaps(grown_rect, walls, circles, others):
                    rects.append(rect)
                    break


# ----------------------------------------------------------------------------- start poses

def start_pose(layout: Layout, radius: float, seed, *, tries: int = 10000) -> tuple[float, float, float]:
    """Return a start pose (x, y, heading) for a robot of *radius* (m) that overlaps nothing.

    The pose is drawn from the start-pose stream of *seed* (see :mod:`sim.noise`), inside the
    start region, at least ``start.clearance`` from every wall, obstacle and the box. Raises
    SimConfigError("start", ...) when no free pose turns up.
    """
    rng = substream(seed, 2)
    st = layout.start
    grown = radius + st.clearance
    segs = layout.static_segments()
    x0, y0, x1, y1 = st.region
    for _ in range(tries):
        if st.around_box is not None:
            assert layout.box is not None  # parse_world refuses around_box without a box
            d = float(rng.uniform(*st.around_box))
            a = float(rng.uniform(-math.pi, math.pi))
            x, y = layout.box[0] + d * math.cos(a), layout.box[1] + d * math.sin(a)
        else:
            x, y = float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1))
        heading = float(rng.uniform(-math.pi, math.pi)) if st.heading is None else st.heading
        if st.around_box is None and not (x0 + radius <= x <= x1 - radius and y0 + radius <= y <= y1 - radius):
            continue
        if pose_is_free(layout, x, y, grown, segs):
            return x, y, heading
    raise SimConfigError("start", f"found no free start pose for a robot of radius {radius:.3f} m in {tries} tries; "
                                  "enlarge the start region or remove obstacles")


def pose_is_inside(layout: Layout, x: float, y: float, radius: float) -> bool:
    """Return True when a disc of *radius* at (x, y) lies within the bounding box of *layout*'s walls (a world
    without walls holds every pose)."""
    if not layout.walls:
        return True
    x0, y0, x1, y1 = walls_box(layout)
    return x0 + radius <= x <= x1 - radius and y0 + radius <= y <= y1 - radius


def walls_box(layout: Layout) -> tuple[float, float, float, float]:
    """Return the bounding box (x0, y0, x1, y1) of *layout*'s walls (which it must have)."""
    return _walls_box(list(layout.walls))


def pose_is_free(layout: Layout, x: float, y: float, radius: float, segments=None) -> bool:
    """Return True when a disc of *radius* at (x, y) overlaps no wall, obstacle or box and lies
    inside no obstacle."""
    segs = layout.static_segments() if segments is None else segments
    if geo.circle_overlaps((x, y, radius), segs, layout.circles, layout.rects):
        return False
    if layout.box is not None and geo.circle_rect_overlap((x, y, radius), layout.box):
        return False
    return True


# ----------------------------------------------------------------------------- loading

def load_world(source) -> WorldSpec:
    """Return the WorldSpec for *source*: a WorldSpec, a config dict, a built-in world name, or a TOML path.

    Raises SimConfigError for an unknown name, a missing or unreadable file, or a bad config.
    """
    if isinstance(source, WorldSpec):
        return source
    if isinstance(source, Mapping):
        return parse_world(source)
    if isinstance(source, Path) or (isinstance(source, str) and (source.endswith(".toml") or "/" in source)):
        path = Path(source)
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise SimConfigError(str(path), "no such world file") from None
        except OSError as err:
            raise SimConfigError(str(path), f"cannot read the world file: {err.strerror}") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
            raise SimConfigError(str(path), f"not valid TOML: {err}") from None
        return parse_world(data, str(path))
    if isinstance(source, str):
        if source in BUILTIN_WORLDS:
            return parse_world(BUILTIN_WORLDS[source], f"world {source}")
        raise SimConfigError("world", f"unknown world {source!r}; built-in worlds: {', '.join(BUILTIN_WORLDS)}")
    raise SimConfigError("world", f"expected a world name, a TOML path or a config table, got {type(source).__name__}")
