"""The LDraw parts library: find it, read its files, and flatten a part into real geometry.

A part file holds type-1 lines (a sub-file placed by a position and a 3x3 matrix) and type-3/4
lines (triangles and quads, in LDU). :func:`part_geometry` follows the type-1 lines recursively
and returns every triangle of the part in the part's own frame, plus every *connection
primitive* it uses (``stud*.dat``, ``peghole.dat``, ``connhole.dat``, ``axlehole.dat``,
``axle.dat``, ``confric.dat`` ...) with the transform that places it: that is where the part's
studs, pin holes, axles and axle holes are. Files are read once and cached.

The library is a folder laid out as LDraw's (``parts/``, ``parts/s/``, ``p/``, ``p/48/``,
``p/8/``): ``--ldraw DIR``, else ``LDRAWDIR``, else the subset shipped beside the project in
``shared/data/ldraw`` when there is one.
"""

from __future__ import annotations

import functools
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from circuitc.errors import CircuitcError

#: library sub-folders searched for a file name, in LDraw's order
SEARCH_DIRS = ("parts", "p", "models", "parts/s", "p/48", "p/8", "")


def default_library() -> Path | None:
    """Return the LDraw library named by ``LDRAWDIR`` or shipped beside the project, else None; raise a one-line
    error naming ``LDRAWDIR`` when it names a folder that is no library."""
    env = os.environ.get("LDRAWDIR")
    if env:
        if not (Path(env) / "parts").is_dir() or not (Path(env) / "p").is_dir():
            raise CircuitcError("LDRAWDIR", f"{env} is not an LDraw library (it needs parts/ and p/ folders)")
        return Path(env)
    here = Path(__file__).resolve()
    for up in here.parents:
        cand = up / "shared" / "data" / "ldraw"
        if (cand / "parts").is_dir():
            return cand
    return None


def resolve_library(path: str | os.PathLike | None) -> Path:
    """Return the library folder *path* (or the default one), checked; raise a one-line error."""
    lib = Path(path) if path else default_library()
    if lib is None:
        raise CircuitcError("--ldraw", "no LDraw parts library: give --ldraw DIR or set LDRAWDIR")
    if not (lib / "parts").is_dir() or not (lib / "p").is_dir():
        raise CircuitcError(str(lib), "is not an LDraw library (it needs parts/ and p/ folders)")
    return lib.resolve()


@functools.lru_cache(maxsize=8)
def _index(lib: str) -> dict[str, Path]:
    """Map every lower-cased library name (``s\\xyz.dat`` style, forward slashes) to its file."""
    out: dict[str, Path] = {}
    root = Path(lib)
    for sub in SEARCH_DIRS:
        folder = root / sub if sub else root
        if not folder.is_dir():
            continue
        prefix = ""
        if sub in ("parts/s",):
            prefix = "s/"
        elif sub in ("p/48",):
            prefix = "48/"
        elif sub in ("p/8",):
            prefix = "8/"
        for entry in os.scandir(folder):
            if entry.is_file() and entry.name.lower().endswith((".dat", ".ldr", ".mpd")):
                out.setdefault(prefix + entry.name.lower(), Path(entry.path))
    return out


def normal_name(name: str) -> str:
    """Return *name* as the library indexes it: lower case, forward slashes."""
    return name.strip().replace("\\", "/").lower()


@dataclass(frozen=True)
class Ref:
    """A type-1 line: colour, position (LDU), 3x3 matrix (rows) and the file it places."""

    colour: int
    pos: tuple[float, float, float]
    matrix: tuple[float, ...]
    name: str

    def transform(self) -> np.ndarray:
        """Return the 4x4 transform that maps the sub-file's frame into the parent's."""
        t = np.eye(4)
        t[:3, :3] = np.array(self.matrix, dtype=float).reshape(3, 3)
        t[:3, 3] = self.pos
        return t


@dataclass(frozen=True)
class LDrawFile:
    """One parsed file: title, its type-1 references, its own triangles (n x 3 x 3, LDU)."""

    name: str
    title: str
    refs: tuple[Ref, ...]
    triangles: np.ndarray


def parse_lines(text: str, where: str) -> tuple[str, list[Ref], np.ndarray]:
    """Parse the lines of one LDraw file; return (title, references, triangles).

    Raises :class:`CircuitcError` naming *where* and the line for a malformed line.
    """
    title = ""
    refs: list[Ref] = []
    tris: list[list[float]] = []
    for number, raw in enumerate(text.splitlines(), 1):
        fields = raw.split()
        if not fields:
            continue
        kind = fields[0]
        try:
            if kind == "0":
                if not title and len(fields) > 1 and not fields[1].startswith(("!", "//")) \
                        and fields[1] not in ("Name:", "Author:", "BFC", "STEP", "FILE", "NOFILE"):
                    title = raw.strip()[1:].strip()
            elif kind == "1":
                vals = [float(v) for v in fields[2:14]]
                name = " ".join(fields[14:])
                if len(vals) != 12 or not name:
                    raise ValueError
                refs.append(Ref(int(fields[1]), tuple(vals[:3]), tuple(vals[3:]), name))  # type: ignore[arg-type]
            elif kind == "3":
                v = [float(x) for x in fields[2:11]]
                if len(v) != 9:
                    raise ValueError
                tris.append(v)
            elif kind == "4":
                v = [float(x) for x in fields[2:14]]
                if len(v) != 12:
                    raise ValueError
                tris.append(v[0:9])
                tris.append(v[0:3] + v[6:12])
        except (ValueError, IndexError):
            raise CircuitcError(f"{where}:{number}", f"malformed LDraw line {raw.strip()[:60]!r}") from None
    arr = np.array(tris, dtype=float).reshape(-1, 3, 3) if tris else np.zeros((0, 3, 3))
    return title, refs, arr


@functools.cache
def load_file(lib: str, name: str) -> LDrawFile:
    """Return the parsed library file *name* (cached); raise a one-line error if it is missing."""
    key = normal_name(name)
    path = _index(lib).get(key)
    if path is None and "/" in key:
        path = _index(lib).get(key.split("/")[-1])
    if path is None:
        raise CircuitcError(name, f"not in the LDraw library {lib}")
    text = path.read_text(encoding="utf-8-sig", errors="replace")
    title, refs, tris = parse_lines(text, str(path))
    return LDrawFile(key, title, tuple(refs), tris)


# ---- connection primitives ---------------------------------------------------------------------

#: (regular expression on the primitive's file name, connection kind); first match wins
CONNECTION_PATTERNS = (
    (r"^stud(|2|2a|6|6a|10|15|17a|22a|a|-logo\d?)\.dat$", "stud"),
    (r"^(confric\d*|connect\d*|connectslit\d)\.dat$", "pin"),
    (r"^(axle|axleend|axl2end|axl5end)\.dat$", "axle"),
    (r"^(peghole\d*|connhole|connhol\d|npeghol\d*|beamhole|beamhol2|bushloc\d?|bushlock)\.dat$", "pinhole"),
    (r"^(axlehole|axlehol\d|axleho10|axl\dhole|axl\dhol\d|axl\dho10|axlesph\w*)\.dat$", "axlehole"),
)


def connection_kind(name: str) -> str | None:
    """Return the connection kind a primitive file stands for (``stud``, ``pin``, ...) or None."""
    base = normal_name(name).split("/")[-1]
    for pattern, kind in CONNECTION_PATTERNS:
        if re.match(pattern, base):
            return kind
    return None


@dataclass(frozen=True)
class Connector:
    """A connection point in a part's frame: kind, origin, unit axis and extent along it (LDU).

    The segment ``origin + t * axis`` for ``t`` in ``[lo, hi]`` is where the stud, pin, axle or
    hole runs; ``radius`` is its radial size.
    """

    kind: str
    origin: tuple[float, float, float]
    axis: tuple[float, float, float]
    lo: float
    hi: float
    radius: float
    primitive: str


@dataclass(frozen=True)
class PartGeometry:
    """A part flattened: all its triangles and connectors in its own frame, and its title."""

    name: str
    title: str
    triangles: np.ndarray
    connectors: tuple[Connector, ...]

    @functools.cached_property
    def bbox(self) -> tuple[np.ndarray, np.ndarray]:
        """Return (lower, upper) corners of the part's bounding box in its frame (LDU)."""
        pts = self.triangles.reshape(-1, 3)
        return pts.min(axis=0), pts.max(axis=0)


def _apply(t: np.ndarray, tris: np.ndarray) -> np.ndarray:
    return tris @ t[:3, :3].T + t[:3, 3]


@functools.cache
def _flat(lib: str, name: str) -> tuple[np.ndarray, tuple[tuple[str, np.ndarray, np.ndarray], ...]]:
    """Return (triangles, connection primitives as (kind, 4x4 transform, own triangles)) of *name*."""
    f = load_file(lib, name)
    parts = [f.triangles]
    conns: list[tuple[str, np.ndarray, np.ndarray]] = []
    for ref in f.refs:
        t = ref.transform()
        sub_tris, sub_conns = _flat(lib, ref.name)
        parts.append(_apply(t, sub_tris) if len(sub_tris) else sub_tris)
        kind = connection_kind(ref.name)
        if kind:
            conns.append((kind, t, sub_tris))   # the outermost primitive names the connection
        else:
            conns.extend((k, t @ ct, ctris) for k, ct, ctris in sub_conns)
    tris = np.concatenate(parts) if len(parts) > 1 else parts[0]
    return tris, tuple(conns)


def as_xyz(v: np.ndarray) -> tuple[float, float, float]:
    """Return the first three entries of the vector *v* as a tuple of Python floats."""
    return float(v[0]), float(v[1]), float(v[2])


def _connector(kind: str, t: np.ndarray, tris: np.ndarray, primitive: str) -> Connector | None:
    """Return the connector of one placed primitive: its local Y axis carried into the part."""
    m = t[:3, :3]
    axis = m[:, 1]
    length = float(np.linalg.norm(axis))
    if length < 1e-9:
        return None
    pts = tris.reshape(-1, 3)
    if len(pts):
        ys = pts[:, 1] * length
        lo, hi = float(ys.min()), float(ys.max())
        sx, sz = float(np.linalg.norm(m[:, 0])), float(np.linalg.norm(m[:, 2]))
        radius = float(np.sqrt((pts[:, 0] * sx) ** 2 + (pts[:, 2] * sz) ** 2).max())
    else:
        lo = hi = 0.0
        radius = 0.0
    unit = axis / length
    return Connector(kind, as_xyz(t[:3, 3]), as_xyz(unit), lo, hi, radius,
                     primitive)


@functools.cache
def part_geometry(lib: str, name: str) -> PartGeometry:
    """Return the flattened geometry of part *name* from library folder *lib* (cached)."""
    f = load_file(lib, name)
    tris, conns = _flat(lib, name)
    connectors = []
    for kind, t, ctris in conns:
        c = _connector(kind, t, ctris, kind)
        if c is not None:
            connectors.append(c)
    return PartGeometry(normal_name(name), f.title, tris, tuple(connectors))
