"""The build checker: is an LDraw model a robot that can be built, measured from real geometry.

For each placed part the checker loads the part from the LDraw library (recursively), takes its
connection points from the primitives it uses (see :mod:`circuitc.lego.library`) and its solid
from its triangles (see :mod:`circuitc.lego.solid`), and reports:

* **connections** -- two parts are joined where a male connector of one meets a female one of
  the other: a pin in a pin hole, an axle in an axle hole or a round hole (an axle turns in it),
  coaxial within ``AXIS_TOL_LDU`` and ``ANGLE_TOL_DEG`` and overlapping along the axis by at
  least ``MIN_ENGAGE_LDU``; a stud under the bottom face of another part, on its stud grid, within
  ``STUD_TOL_LDU``; a tyre on a rim, coaxial. The model must be one connected assembly;
* **overlaps** -- the volume where the two parts' solids, each shrunk by one voxel (0.8 mm), still
  meet (so surfaces that touch, or a pin pressed in its hole, count nothing; a tyre is stretched over
  its rim, so that pair is left out); a pair over ``OVERLAP_TOL_MM3`` is reported;
* **gears** -- two Technic gears (title ``Technic Gear NN Tooth ...``) whose outlines meet, on parallel
  axles in one plane, must mesh: their axles ``(teeth1 + teeth2) * PITCH_LDU_PER_TOOTH`` apart (the
  pitch radii's sum: 8 and 24 teeth two studs apart) within ``MESH_TOL_LDU``;
* **ground** -- the floor is the lowest point of the model; the parts within ``GROUND_TOL_MM`` of it
  must be exactly the two drive tyres and the castors/skids (3- or 4-point contact), and the brick's
  centre must lie over the support polygon;
* **placements** -- a part placed as its mirror image (a matrix of determinant -1) is a problem
  unless the part is its own mirror image in one of its x, y or z planes (an axle, a pin); a
  scaled or sheared matrix is refused when the model is read (:mod:`circuitc.lego.model`);
* **measures** -- footprint (length and width of the top view), body size (the diameter of the
  disc about the turning centre that holds every vertex), wheel base (between the drive tyres'
  centres), each sensor's bearing (from the turning centre to its face) and facing direction.

Parts carry their role in a ``0 // circuitc role KIND key=value`` comment before their line:
``tyre side=left|right``, ``castor``, ``brick``, ``sensor name=IR0.19 bearing=68.4``,
``loose reason=...``. The robot's frame in LDraw: it faces -Z, -Y is up, its left is +X.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np

from circuitc.lego.library import Connector, part_geometry
from circuitc.lego.model import PlacedPart
from circuitc.lego.solid import part_solid

LDU_MM = 0.4
#: connectors coaxial within this distance (LDU) and angle
AXIS_TOL_LDU = 1.0
ANGLE_TOL_DEG = 2.0
#: a pin or axle must reach this far into a hole (LDU)
MIN_ENGAGE_LDU = 1.0
#: a stud's base within this of another part's bottom face and stud grid (LDU)
STUD_TOL_LDU = 1.0
#: overlap volume (one voxel deep or more) reported above this (mm^3)
OVERLAP_TOL_MM3 = 20.0
#: a Technic gear's pitch radius per tooth (LDU): 8 + 24 teeth mesh 2 studs (40 LDU) apart
PITCH_LDU_PER_TOOTH = 1.25
#: meshing gears' axles within this of the pitch radii's sum (LDU)
MESH_TOL_LDU = 1.0
#: parts whose lowest point is within this of the floor touch it (mm)
GROUND_TOL_MM = 0.8
#: the most the robot may pitch to rest on its castor (degrees)
TILT_TOL_DEG = 3.0
#: a sensor's measured bearing and facing must be within this of its stated bearing (degrees)
BEARING_TOL_DEG = 5.0

MALE_FEMALE = {("pin", "pinhole"), ("axle", "axlehole"), ("axle", "pinhole")}


@dataclass(frozen=True)
class SensorMeasure:
    """One sensor as measured: name, stated bearing, bearing of its face, facing direction (deg)."""

    name: str
    stated_deg: float
    bearing_deg: float
    facing_deg: float
    x_mm: float
    y_mm: float

    @property
    def bearing_error(self) -> float:
        """Return the face bearing minus the stated bearing, wrapped to [-180, 180)."""
        return _wrap(self.bearing_deg - self.stated_deg)

    @property
    def facing_error(self) -> float:
        """Return the facing direction minus the stated bearing, wrapped to [-180, 180)."""
        return _wrap(self.facing_deg - self.stated_deg)


@dataclass
class CheckReport:
    """Everything the checker found: problems (empty when the model passes) and measures."""

    parts: int
    components: list[list[int]]
    connections: list[tuple[int, int, str]]
    overlaps: list[tuple[int, int, float]]
    ground_parts: list[int]
    tilt_deg: float
    ground_problems: list[str]
    footprint_mm: tuple[float, float]
    body_size_mm: float
    wheel_base_mm: float
    wheel_radius_mm: float
    sensors: list[SensorMeasure]
    names: list[str]
    problems: list[str] = field(default_factory=list)
    meshes: list[tuple[int, int, float]] = field(default_factory=list)   # (driver, driven, teeth ratio)

    @property
    def ok(self) -> bool:
        """True when the model has no problem."""
        return not self.problems

    def summary(self) -> str:
        """Return the report as lines of text (problems first, then measures)."""
        lines = [f"problem: {p}" for p in self.problems]
        lines.append(f"{self.parts} parts, {len(self.connections)} connections, {len(self.components)} connected "
                     f"assembl{'y' if len(self.components) == 1 else 'ies'}, {len(self.overlaps)} overlaps over "
                     f"{OVERLAP_TOL_MM3:g} mm3")
        for i, j, ratio in self.meshes:
            lines.append(f"gears mesh: {self.names[i]} and {self.names[j]} ({ratio:g}:1)")
        lines.append(f"ground contact: {len(self.ground_parts)} points ("
                     + ", ".join(self.names[i] for i in self.ground_parts) + f"), pitched {self.tilt_deg:+.2f} deg")
        lines.append(f"footprint {self.footprint_mm[0]:.1f} x {self.footprint_mm[1]:.1f} mm, body size "
                     f"{self.body_size_mm:.1f} mm, wheel base {self.wheel_base_mm:.1f} mm, wheel radius "
                     f"{self.wheel_radius_mm:.1f} mm")
        for s in self.sensors:
            lines.append(f"sensor {s.name}: stated {s.stated_deg:.1f} deg, face at {s.bearing_deg:.1f} deg "
                         f"({s.bearing_error:+.1f}), facing {s.facing_deg:.1f} deg ({s.facing_error:+.1f})")
        return "\n".join(lines)


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def _world_connectors(lib: str, p: PlacedPart) -> list[Connector]:
    """Return the part's connectors in world coordinates, coaxial pieces of one kind merged."""
    geo = part_geometry(lib, p.file)
    m, t = p.transform[:3, :3], p.transform[:3, 3]
    raw = []
    for c in geo.connectors:
        o = m @ np.array(c.origin) + t
        a = m @ np.array(c.axis)
        n = float(np.linalg.norm(a))
        if n < 1e-9:
            continue
        a = a / n
        raw.append((c.kind, o + a * c.lo * n, o + a * c.hi * n, a, c.radius))
    merged: list[list] = []
    for kind, p0, p1, a, r in raw:
        if kind == "stud":
            merged.append([kind, p0, p1, a, r])
            continue
        for mgd in merged:
            if mgd[0] != kind or abs(abs(float(mgd[3] @ a)) - 1) > 1e-4:
                continue
            d = p0 - mgd[1]
            off = d - (d @ mgd[3]) * mgd[3]
            if np.linalg.norm(off) > 0.5:
                continue
            ts = [0.0, float((mgd[2] - mgd[1]) @ mgd[3]), float((p0 - mgd[1]) @ mgd[3]),
                  float((p1 - mgd[1]) @ mgd[3])]
            lo_t, hi_t = min(ts), max(ts)
            base = mgd[1]
            mgd[1], mgd[2] = base + lo_t * mgd[3], base + hi_t * mgd[3]
            mgd[4] = max(mgd[4], r)
            break
        else:
            merged.append([kind, p0, p1, a, r])
    out = []
    for kind, p0, p1, a, r in merged:
        if float((p1 - p0) @ a) < 0:
            p0, p1 = p1, p0
        out.append(Connector(kind, tuple(p0), tuple(a), 0.0, float((p1 - p0) @ a), r, kind))
    return out


def _axial_match(male: Connector, female: Connector) -> bool:
    a, b = np.array(male.axis), np.array(female.axis)
    if abs(float(a @ b)) < math.cos(math.radians(ANGLE_TOL_DEG)):
        return False
    oa, ob = np.array(male.origin), np.array(female.origin)
    d = ob - oa
    if np.linalg.norm(d - (d @ a) * a) > AXIS_TOL_LDU:
        return False
    t0, t1 = float(d @ a), float(d @ a) + female.hi * float(a @ b)
    lo, hi = max(0.0, min(t0, t1)), min(male.hi, max(t0, t1))
    return hi - lo >= MIN_ENGAGE_LDU


def _stud_fits(lib: str, stud: Connector, other: PlacedPart) -> bool:
    """True when *stud* (world) sits under the bottom face of *other*, on its stud grid."""
    geo = part_geometry(lib, other.file)
    inv = np.linalg.inv(other.transform)
    base = np.array(stud.origin) + np.array(stud.axis) * stud.hi     # the stud runs from its top down to its base
    p = inv[:3, :3] @ base + inv[:3, 3]
    axis = inv[:3, :3] @ np.array(stud.axis)
    if axis[1] < math.cos(math.radians(ANGLE_TOL_DEG)) * np.linalg.norm(axis):
        return False                          # the stud must point up into the part (its +Y down)
    lo, hi = geo.bbox
    if abs(p[1] - hi[1]) > STUD_TOL_LDU:
        return False
    if not (lo[0] + 4 <= p[0] <= hi[0] - 4 and lo[2] + 4 <= p[2] <= hi[2] - 4):
        return False
    studs = [np.array(c.origin) for c in geo.connectors if c.kind == "stud"]
    if not studs:
        return True
    ref = studs[0]
    for k in (0, 2):
        r = (p[k] - ref[k]) % 20.0
        if min(r, 20.0 - r) > STUD_TOL_LDU:
            return False
    return True


def world_bbox(lib: str, p: PlacedPart) -> tuple[np.ndarray, np.ndarray]:
    geo = part_geometry(lib, p.file)
    lo, hi = geo.bbox
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    w = corners @ p.transform[:3, :3].T + p.transform[:3, 3]
    return w.min(axis=0), w.max(axis=0)


def _is_tyre(lib: str, p: PlacedPart) -> bool:
    return part_geometry(lib, p.file).title.lower().startswith("tyre")


def _is_rim(lib: str, p: PlacedPart) -> bool:
    return part_geometry(lib, p.file).title.lower().startswith("wheel")


def _tyre_on_rim(tyre: PlacedPart, rim: PlacedPart) -> bool:
    """True when the tyre and the rim turn about one axis (their local Z) with centres within a width."""
    a, b = tyre.transform[:3, 2], rim.transform[:3, 2]
    if abs(float(a @ b)) < math.cos(math.radians(ANGLE_TOL_DEG)):
        return False
    d = rim.transform[:3, 3] - tyre.transform[:3, 3]
    return bool(np.linalg.norm(d - (d @ a) * a) <= AXIS_TOL_LDU) and abs(float(d @ a)) <= 20.0


def find_connections(lib: str, parts: list[PlacedPart]) -> list[tuple[int, int, str]]:
    """Return ``(i, j, kind)`` for every pair of parts joined through their connection points."""
    conns = [_world_connectors(lib, p) for p in parts]
    boxes = [world_bbox(lib, p) for p in parts]
    out = []
    for i, j in combinations(range(len(parts)), 2):
        (lo1, hi1), (lo2, hi2) = boxes[i], boxes[j]
        if np.any(lo1 > hi2 + 2) or np.any(lo2 > hi1 + 2):
            continue
        kind = _plugged_kind(lib, conns[i], parts[j], conns[j]) or _plugged_kind(lib, conns[j], parts[i], conns[i])
        if kind is None:
            for t, r in ((i, j), (j, i)):
                if _is_tyre(lib, parts[t]) and _is_rim(lib, parts[r]) and _tyre_on_rim(parts[t], parts[r]):
                    kind = "tyre on rim"
        if kind:
            out.append((i, j, kind))
    return out


def _plugged_kind(lib: str, males: list[Connector], other: PlacedPart, females: list[Connector]) -> str | None:
    """Return how a connector of *males* plugs into part *other* (its connectors *females*), else None.

    A stud is tried against the other part's solid; a pin or axle against its holes.
    """
    for m in males:
        if m.kind == "stud":
            if _stud_fits(lib, m, other):
                return "stud"
            continue
        for f in females:
            if (m.kind, f.kind) in MALE_FEMALE and _axial_match(m, f):
                return f"{m.kind} in {f.kind}"
    return None


def components(n: int, edges: list[tuple[int, int, str]]) -> list[list[int]]:
    """Return the connected groups of parts 0..n-1 joined by *edges*, largest first."""
    parent = list(range(n))

    def root(k: int) -> int:
        while parent[k] != k:
            parent[k] = parent[parent[k]]
            k = parent[k]
        return k

    for i, j, _ in edges:
        parent[root(i)] = root(j)
    groups: dict[int, list[int]] = {}
    for k in range(n):
        groups.setdefault(root(k), []).append(k)
    return sorted(groups.values(), key=lambda g: (-len(g), g[0]))


def find_overlaps(lib: str, parts: list[PlacedPart]) -> list[tuple[int, int, float]]:
    """Return ``(i, j, mm3)`` for pairs whose solids share more than ``OVERLAP_TOL_MM3``, deeper than a voxel."""
    boxes = [world_bbox(lib, p) for p in parts]
    out = []
    for i, j in combinations(range(len(parts)), 2):
        (lo1, hi1), (lo2, hi2) = boxes[i], boxes[j]
        if np.any(lo1 >= hi2) or np.any(lo2 >= hi1):
            continue
        a, b = (i, j) if _core_count(lib, parts[i].file) <= _core_count(lib, parts[j].file) else (j, i)
        vol = _inside(lib, parts[a], parts[b])
        if vol > OVERLAP_TOL_MM3:
            out.append((i, j, vol))
    return out


def gear_teeth(lib: str, file: str) -> int | None:
    """Return the teeth of a Technic spur or double-bevel gear (from its LDraw title), else None.

    Crown, single bevel and timing gears mesh otherwise and are left out.
    """
    m = re.match(r"Technic Gear\s+(\d+) Tooth(?! Crown| Bevel| Timing)", part_geometry(lib, file).title)
    return int(m.group(1)) if m else None


def find_gear_meshes(lib: str, parts: list[PlacedPart]) -> tuple[list[tuple[int, int, float]],
                                                                 list[tuple[int, int, str]]]:
    """Return (meshing pairs as (i, j, teeth_j / teeth_i), pairs that clash as (i, j, why)) among *parts*' gears.

    A gear turns about its own Z axis through its origin. Two gears whose outlines meet, on
    parallel axes and in one plane, mesh when their axles are the pitch radii's sum apart within
    ``MESH_TOL_LDU``; otherwise their teeth clash or miss, a problem.
    """
    gears = [(k, t) for k, p in enumerate(parts) if (t := gear_teeth(lib, p.file))]
    meshes: list[tuple[int, int, float]] = []
    problems: list[tuple[int, int, str]] = []
    for (i, ti), (j, tj) in combinations(gears, 2):
        a, b = parts[i].transform, parts[j].transform
        axis = a[:3, 2] / np.linalg.norm(a[:3, 2])
        if abs(float(axis @ b[:3, 2]) / np.linalg.norm(b[:3, 2])) < math.cos(math.radians(ANGLE_TOL_DEG)):
            continue                                   # crossed axles: not a spur pair
        d = b[:3, 3] - a[:3, 3]
        if abs(float(d @ axis)) > 10.0:
            continue                                   # not in one plane
        apart = float(np.linalg.norm(d - (d @ axis) * axis))
        reach = float(part_geometry(lib, parts[i].file).bbox[1][0] + part_geometry(lib, parts[j].file).bbox[1][0])
        if apart > reach:
            continue                                   # their outlines do not meet
        need = (ti + tj) * PITCH_LDU_PER_TOOTH
        if abs(apart - need) <= MESH_TOL_LDU:
            meshes.append((i, j, tj / ti))
        else:
            problems.append((i, j, f"{ti} and {tj} teeth with axles {apart * LDU_MM:.1f} mm apart, their pitch radii "
                                   f"need {need * LDU_MM:.1f} mm (tolerance {MESH_TOL_LDU * LDU_MM:g} mm)"))
    return meshes, problems


@functools.cache
def _core_centres(lib: str, name: str) -> np.ndarray:
    s = part_solid(lib, name)
    return s.centres(s.core)


def _core_count(lib: str, name: str) -> int:
    return len(_core_centres(lib, name))


def _inside(lib: str, a: PlacedPart, b: PlacedPart) -> float:
    """Return the volume (mm^3) of *a*'s core that lies in the core of *b*'s solid."""
    sa, sb = part_solid(lib, a.file), part_solid(lib, b.file)
    pts = _core_centres(lib, a.file)
    rel = np.linalg.inv(b.transform) @ a.transform
    local = pts @ rel[:3, :3].T + rel[:3, 3]
    hits = int(sb.lookup(local, sb.core).sum())
    return hits * (sa.edge * LDU_MM) ** 3


def _lowest_point(lib: str, p: PlacedPart) -> float:
    """Return the part's largest world Y (its lowest point, LDraw's -Y being up)."""
    tris = part_geometry(lib, p.file).triangles.reshape(-1, 3)
    return float((tris @ p.transform[1, :3] + p.transform[1, 3]).max())


def _points_xz(lib: str, p: PlacedPart) -> np.ndarray:
    tris = part_geometry(lib, p.file).triangles.reshape(-1, 3)
    return tris @ p.transform[[0, 2], :3].T + p.transform[[0, 2], 3]


def _centre(lib: str, p: PlacedPart) -> np.ndarray:
    lo, hi = world_bbox(lib, p)
    return (lo + hi) / 2


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points) -> list[tuple[float, float]]:
    """Return the convex hull of 2D *points*, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted({(round(float(p[0]), 6), round(float(p[1]), 6)) for p in points})
    if len(pts) < 3:
        return pts
    cross = _cross
    lower: list = []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0:
            lower.pop()
        lower.append(q)
    upper: list = []
    for q in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0:
            upper.pop()
        upper.append(q)
    return lower[:-1] + upper[:-1]


def _inside_polygon(pt: np.ndarray, poly: list[np.ndarray]) -> bool:
    """True when *pt* (2D) is inside the convex hull of *poly*."""
    hull = convex_hull(poly)
    if len(hull) < 3:
        return False
    return all(_cross(hull[k], hull[(k + 1) % len(hull)], (pt[0], pt[1])) > 0 for k in range(len(hull)))


def _pitched_y(pts: np.ndarray, pivot: np.ndarray, phi: float) -> np.ndarray:
    """Return world Y of *pts* after pitching by *phi* (rad) about the X-parallel axis through *pivot*."""
    c, s = math.cos(phi), math.sin(phi)
    return pivot[1] + (pts[:, 1] - pivot[1]) * c - (pts[:, 2] - pivot[2]) * s


def _first_root(f, limit_deg: float = 30.0, step_deg: float = 0.25) -> float | None:
    """Return the root of *f* (a function of an angle in rad) nearest 0 within +-limit, else None."""
    if f(0.0) == 0.0:
        return 0.0
    steps = int(limit_deg / step_deg)
    for k in range(steps):
        for sign in (1, -1):
            a, b = sign * math.radians(k * step_deg), sign * math.radians((k + 1) * step_deg)
            if f(a) * f(b) <= 0:
                for _ in range(40):
                    m = (a + b) / 2
                    if f(a) * f(m) <= 0:
                        b = m
                    else:
                        a = m
                return (a + b) / 2
    return None


def _rest(lib, parts, solid, tyres, castors, bricks, names):
    """Pitch the model about the tyres' axle until a castor touches their floor.

    Returns (pitch in degrees, the contact parts, problems). The floor is the tyres' lowest
    line; a castor reaching below it pitches the robot up, one above it pitches it down.
    """
    msgs: list[str] = []
    c1, c2 = _centre(lib, parts[tyres[0]]), _centre(lib, parts[tyres[1]])
    pivot = (c1 + c2) / 2
    floor = max(_lowest_point(lib, parts[k]) for k in tyres)
    if abs(_lowest_point(lib, parts[tyres[0]]) - _lowest_point(lib, parts[tyres[1]])) > GROUND_TOL_MM / LDU_MM:
        msgs.append("the two drive tyres do not reach one floor")
    verts = {k: part_geometry(lib, parts[k].file).triangles.reshape(-1, 3) @ parts[k].transform[:3, :3].T
             + parts[k].transform[:3, 3] for k in solid}
    best = None
    for k in castors:
        pts = verts[k]
        def gap(phi, pts=pts):
            return float(_pitched_y(pts, pivot, phi).max()) - floor
        phi = _first_root(gap)
        if phi is None:
            msgs.append(f"castor {names[k]} never meets the tyres' floor")
            continue
        if best is None or abs(phi) < abs(best[0]):
            best = (phi, k)
    if best is None:
        return 0.0, [], msgs
    phi, castor = best
    offset = (_lowest_point(lib, parts[castor]) - floor) * LDU_MM
    if abs(math.degrees(phi)) > TILT_TOL_DEG:
        msgs.append(f"castor {names[castor]} reaches {offset:+.1f} mm past the tyres' floor: the robot would pitch "
                    f"{math.degrees(phi):+.1f} deg to rest on it (tolerance {TILT_TOL_DEG:g} deg)")
    contacts = list(tyres)
    for k in solid:
        if k in tyres:
            continue
        low = float(_pitched_y(verts[k], pivot, phi).max())
        if floor - low <= GROUND_TOL_MM / LDU_MM:
            contacts.append(k)
            if k not in castors:
                msgs.append(f"{names[k]} touches the floor (only the tyres and the castor may)")
    if bricks:
        c = _centre(lib, parts[bricks[0]])
        feet = []
        for k in contacts:
            y = _pitched_y(verts[k], pivot, phi)
            feet.extend(verts[k][y >= floor - GROUND_TOL_MM / LDU_MM][:, [0, 2]])
        if not _inside_polygon(np.array([c[0], c[2]]), feet):
            msgs.append("the brick's centre is not over the support polygon: the robot tips over")
    return math.degrees(phi), contacts, msgs


def sensor_face_local(lib: str, file: str, facing_local) -> np.ndarray:
    """Return the centre of a sensor's face in its own frame: its extreme 1.6 mm along *facing_local*."""
    pts = part_geometry(lib, file).triangles.reshape(-1, 3)
    along = pts @ np.asarray(facing_local, dtype=float)
    return pts[along >= along.max() - 4.0].mean(axis=0)


def pair_overlap_mm3(lib: str, a: PlacedPart, b: PlacedPart) -> float:
    """Return the overlap volume (mm^3) of two placed parts as :func:`find_overlaps` measures it."""
    (lo1, hi1), (lo2, hi2) = world_bbox(lib, a), world_bbox(lib, b)
    if np.any(lo1 >= hi2) or np.any(lo2 >= hi1):
        return 0.0
    if _core_count(lib, a.file) > _core_count(lib, b.file):
        a, b = b, a
    return _inside(lib, a, b)


def overlap_against(lib: str, a: PlacedPart, others: list[PlacedPart], boxes: list, tol: float) -> bool:
    """True when placed part *a* overlaps any of *others* (world boxes *boxes*) by more than *tol* mm^3."""
    lo, hi = world_bbox(lib, a)
    for q, (qlo, qhi) in zip(others, boxes):
        if np.any(lo >= qhi) or np.any(qlo >= hi):
            continue
        x, y = (a, q) if _core_count(lib, a.file) <= _core_count(lib, q.file) else (q, a)
        if _inside(lib, x, y) > tol:
            return True
    return False


def _sensor_face(lib: str, p: PlacedPart, facing_local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return (centre of the sensor's face, facing unit vector), world coordinates."""
    face = sensor_face_local(lib, p.file, facing_local)
    world = p.transform[:3, :3] @ face + p.transform[:3, 3]
    facing = p.transform[:3, :3] @ facing_local
    return world, facing / np.linalg.norm(facing)


def check_model(lib: str, parts: list[PlacedPart], facings: dict[str, tuple[float, float, float]]) -> CheckReport:
    """Check the placed *parts* against the library *lib*; return the :class:`CheckReport`.

    *facings* maps a sensor part file to the direction its sensing face looks, in the part's frame.
    """
    names = [f"{p.file} (line {p.line}{', ' + p.role if p.role else ''})" for p in parts]
    solid = [k for k, p in enumerate(parts) if p.role != "loose"]
    edges, groups, overlaps, meshes, problems = _check_joints(lib, parts, solid, names)
    tyres, tilt, contacts, ground_problems = _check_ground(lib, parts, solid, names)
    problems += [f"ground: {g}" for g in ground_problems]
    footprint, body, turn, wheel_base, wheel_radius, side_problems = _measure_body(lib, parts, solid, tyres, names)
    problems += side_problems
    sensors, sensor_problems = _measure_sensors(lib, parts, solid, facings, turn, names)
    problems += sensor_problems
    problems += [f"mirrored: {names[k]}: placed as its mirror image, which is no real part"
                 for k, p in enumerate(parts) if np.linalg.det(p.transform[:3, :3]) < 0
                 and not mirror_symmetric(lib, p.file)]
    return CheckReport(len(parts), groups, edges, overlaps, contacts, tilt, ground_problems, footprint, body,
                       wheel_base, wheel_radius, sensors, names, problems, meshes)


@functools.cache
def mirror_symmetric(lib: str, file: str) -> bool:
    """True when part *file*'s triangles' corners, mirrored in one of its own x, y or z planes, are the same points
    (to 0.1 LDU): then a mirrored placement of it is a turned one of the real part."""
    pts = part_geometry(lib, file).triangles.reshape(-1, 3)
    here = {tuple(v) for v in np.round(pts, 1)}
    for axis in range(3):
        flipped = pts.copy()
        flipped[:, axis] *= -1
        if {tuple(v) for v in np.round(flipped, 1)} == here:
            return True
    return False


def _check_joints(lib: str, parts: list[PlacedPart], solid: list[int], names: list[str]) -> tuple[
        list[tuple[int, int, str]], list[list[int]], list[tuple[int, int, float]], list[tuple[int, int, float]], list[str]]:
    """Return the connections, connected groups, overlaps and gear meshes of the *solid* parts, and their problems.

    Indices are into *parts*; a tyre pressed on its rim does not count as an overlap.
    """
    edges = find_connections(lib, [parts[k] for k in solid])
    edges = [(solid[i], solid[j], kind) for i, j, kind in edges]
    groups = components(len(parts), edges)
    groups = [g for g in groups if parts[g[0]].role != "loose"]
    pressed = {(i, j) for i, j, kind in edges if kind == "tyre on rim"}
    overlaps = [(solid[i], solid[j], v) for i, j, v in find_overlaps(lib, [parts[k] for k in solid])
                if (solid[i], solid[j]) not in pressed]
    problems: list[str] = []
    if len(groups) > 1:
        for g in groups[1:]:
            problems.append("not connected to the rest: " + ", ".join(names[k] for k in g))
    for i, j, v in overlaps:
        problems.append(f"overlap {v:.0f} mm3: {names[i]} and {names[j]}")
    meshes, mesh_problems = find_gear_meshes(lib, [parts[k] for k in solid])
    meshes = [(solid[i], solid[j], r) for i, j, r in meshes]
    problems += [f"gears do not mesh: {names[solid[i]]} and {names[solid[j]]}: {why}" for i, j, why in mesh_problems]
    return edges, groups, overlaps, meshes, problems


def _check_ground(lib: str, parts: list[PlacedPart], solid: list[int],
                  names: list[str]) -> tuple[list[int], float, list[int], list[str]]:
    """Return (the drive tyres, pitch in degrees, the parts on the floor, ground problems).

    The tyres roll about their axle, so the robot pitches about it until a castor touches.
    """
    ground_problems: list[str] = []
    tyres = [k for k in solid if parts[k].role == "tyre"]
    castors = [k for k in solid if parts[k].role == "castor"]
    bricks = [k for k in solid if parts[k].role == "brick"]
    contacts: list[int] = []
    tilt = 0.0
    if len(tyres) != 2:
        ground_problems.append(f"the model marks {len(tyres)} drive tyres, not 2")
    elif not castors:
        ground_problems.append("no castor or skid")
    else:
        tilt, contacts, msgs = _rest(lib, parts, solid, tyres, castors, bricks, names)
        ground_problems += msgs
    return tyres, tilt, contacts, ground_problems


def _measure_body(lib: str, parts: list[PlacedPart], solid: list[int], tyres: list[int],
                  names: list[str]) -> tuple[tuple[float, float], float, np.ndarray, float, float, list[str]]:
    """Return ((length, width), body size, turning centre, wheel base, wheel radius, mirrored-tyre problems).

    Lengths in mm, in the body frame (x ahead = -Z, y left = +X); the turning centre in LDU,
    world coordinates, midway between the two tyres (the origin without two).
    """
    problems: list[str] = []
    allxz = np.concatenate([_points_xz(lib, parts[k]) for k in solid]) if solid else np.zeros((1, 2))
    length = float(allxz[:, 1].max() - allxz[:, 1].min()) * LDU_MM
    width = float(allxz[:, 0].max() - allxz[:, 0].min()) * LDU_MM
    if len(tyres) == 2:
        c1, c2 = _centre(lib, parts[tyres[0]]), _centre(lib, parts[tyres[1]])
        turn = (c1 + c2) / 2
        wheel_base = float(np.linalg.norm((c1 - c2)[[0, 2]])) * LDU_MM
        lo, hi = world_bbox(lib, parts[tyres[0]])
        wheel_radius = float(hi[1] - lo[1]) / 2 * LDU_MM
        for k in tyres:
            side = "left" if _centre(lib, parts[k])[0] > turn[0] else "right"
            stated = parts[k].attr("side")
            if stated and stated != side:
                problems.append(f"mirrored: the {stated} tyre {names[k]} is on the robot's {side} "
                                f"(the robot faces -Z, its left is +X)")
    else:
        turn = np.zeros(3)
        wheel_base = wheel_radius = 0.0
    rel = allxz - np.array([turn[0], turn[2]])
    body = 2 * float(np.sqrt((rel ** 2).sum(axis=1)).max()) * LDU_MM
    return (length, width), body, turn, wheel_base, wheel_radius, problems


def _measure_sensors(lib: str, parts: list[PlacedPart], solid: list[int], facings: dict[str, tuple[float, float, float]],
                     turn: np.ndarray, names: list[str]) -> tuple[list[SensorMeasure], list[str]]:
    """Return each sensor's measured bearing and facing about the turning centre *turn*, and their problems."""
    sensors = []
    problems: list[str] = []
    for k in solid:
        p = parts[k]
        if p.role != "sensor":
            continue
        facing_local = facings.get(p.file)
        if facing_local is None:
            problems.append(f"sensor {names[k]}: its facing direction is not known")
            continue
        face, facing = _sensor_face(lib, p, np.array(facing_local, dtype=float))
        bx, by = -(face[2] - turn[2]) * LDU_MM, (face[0] - turn[0]) * LDU_MM
        fx, fy = -facing[2], facing[0]
        stated = float(p.attr("bearing", "nan"))
        s = SensorMeasure(p.attr("name", p.file), stated, math.degrees(math.atan2(by, bx)) % 360,
                          math.degrees(math.atan2(fy, fx)) % 360, bx, by)
        sensors.append(s)
        if abs(facing[1]) > math.sin(math.radians(BEARING_TOL_DEG)):
            problems.append(f"sensor {s.name}: faces {math.degrees(math.asin(-facing[1])):+.0f} deg off the horizontal")
        if not math.isfinite(stated):
            problems.append(f"sensor {s.name}: no stated bearing")
        elif abs(s.bearing_error) > BEARING_TOL_DEG or abs(s.facing_error) > BEARING_TOL_DEG:
            problems.append(f"sensor {s.name}: stated bearing {stated:.1f} deg, its face is at {s.bearing_deg:.1f} deg "
                            f"and faces {s.facing_deg:.1f} deg (tolerance {BEARING_TOL_DEG:g} deg)")
    return sensors, problems
