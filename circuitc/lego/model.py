"""Reading an LDraw model (``.ldr`` or multi-part ``.mpd``) into placed parts.

Each type-1 line that names a library part becomes a :class:`PlacedPart` with its world
transform (LDU), colour, the build step it is added in (``0 STEP`` counts steps) and the role
given to it by a ``0 // circuitc role ...`` comment line just before it. A type-1 line that
names a submodel of the same MPD file (``0 FILE name`` ... ``0 NOFILE``) places every part of
that submodel, its transform composed with the submodel's.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import numpy as np

from circuitc.errors import CircuitcError
from circuitc.lego.library import Ref, normal_name

#: the comment that marks a part's role: ``0 // circuitc role KIND [key=value ...]``
ROLE_PREFIX = "0 // circuitc role "
#: submodels may nest this deep (a robot's model nests two or three)
MAX_NESTING = 64
#: no coordinate of a part lies farther than this from the model's origin, in LDU (400 m)
MAX_COORDINATE = 1e6


@dataclass(frozen=True)
class PlacedPart:
    """A library part in the model: file, colour, 4x4 world transform, step, role and line."""

    file: str
    colour: int
    transform: np.ndarray = field(compare=False, repr=False)
    step: int
    role: str = ""
    attrs: tuple[tuple[str, str], ...] = ()
    line: int = 0

    def attr(self, key: str, default: str = "") -> str:
        """Return the role attribute *key* (``bearing=41.3`` gives ``"41.3"``), else *default*."""
        return dict(self.attrs).get(key, default)


@dataclass(frozen=True)
class _Section:
    name: str
    lines: list[tuple[int, str]]


def _sections(text: str) -> list[_Section]:
    """Split an MPD text into its ``0 FILE`` sections (one unnamed section for a plain .ldr)."""
    sections: list[_Section] = []
    current: _Section | None = None
    for number, raw in enumerate(text.splitlines(), 1):
        fields = raw.split()
        if len(fields) >= 3 and fields[0] == "0" and fields[1] == "FILE":
            current = _Section(normal_name(" ".join(fields[2:])), [])
            sections.append(current)
            continue
        if len(fields) >= 2 and fields[0] == "0" and fields[1] == "NOFILE":
            current = None
            continue
        if current is None:
            if sections and sections[0].name:
                continue   # text between NOFILE and the next FILE
            current = _Section("", [])
            sections.append(current)
        current.lines.append((number, raw))
    return sections


def _parse_role(raw: str) -> tuple[str, tuple[tuple[str, str], ...]]:
    words = raw[len(ROLE_PREFIX):].split()
    role = words[0] if words else ""
    attrs = tuple((k, v) for k, _, v in (w.partition("=") for w in words[1:]) if v)
    return role, attrs


#: how far a placement's matrix may be from a rotation: models round their matrices (0.707107)
ROTATION_TOL = 1e-3


def _check_rotation(m: np.ndarray, where: str, raw: str) -> None:
    """Raise CircuitcError at *where* unless *m* is orthonormal within :data:`ROTATION_TOL`: a real brick can be
    turned, but not squashed or stretched. A mirror (determinant -1) is left to the checker, which knows whether
    the part's mirror image is the part itself."""
    det = float(np.linalg.det(m))
    if abs(det) < 1e-9:
        raise CircuitcError(where, f"a singular matrix (the part squashed flat) in {raw.strip()[:60]!r}")
    if np.abs(m.T @ m - np.eye(3)).max() > ROTATION_TOL:
        raise CircuitcError(where, f"a scaled or sheared matrix (no real part is placed so) in {raw.strip()[:60]!r}")


def parse_model(text: str, where: str = "model.ldr") -> list[PlacedPart]:
    """Return every library part of the model *text* placed in world coordinates.

    Raises :class:`CircuitcError` naming *where* and the line for a malformed type-1 line (a
    coordinate beyond :data:`MAX_COORDINATE`, a matrix that is not a rotation), a submodel that refers to
    itself, or submodels nested more than :data:`MAX_NESTING` deep.
    """
    sections = _sections(text)
    if not sections:
        return []
    by_name = {s.name: s for s in sections if s.name}
    out: list[PlacedPart] = []
    step = [0]

    def place(section: _Section, world: np.ndarray, stack: tuple[str, ...], inherited_role) -> None:
        role: tuple[str, tuple] | None = None
        for number, raw in section.lines:
            fields = raw.split()
            if not fields:
                continue
            if fields[0] == "0":
                if raw.strip().startswith(ROLE_PREFIX.strip()):
                    role = _parse_role(raw.strip())
                elif len(fields) >= 2 and fields[1] == "STEP" and not stack[1:]:
                    step[0] += 1
                continue
            if fields[0] != "1":
                continue
            try:
                vals = [float(v) for v in fields[2:14]]
                colour = int(fields[1])
                name = " ".join(fields[14:])
                if len(vals) != 12 or not name or not all(np.isfinite(vals)):
                    raise ValueError
            except (ValueError, IndexError):
                raise CircuitcError(f"{where}:{number}", f"malformed type-1 line {raw.strip()[:60]!r}") from None
            if max(abs(v) for v in vals[:3]) > MAX_COORDINATE:
                raise CircuitcError(f"{where}:{number}", f"a coordinate beyond {MAX_COORDINATE:g} LDU (400 m) in "
                                    f"{raw.strip()[:60]!r}")
            _check_rotation(np.array(vals[3:]).reshape(3, 3), f"{where}:{number}", raw)
            t = world @ Ref(colour, tuple(vals[:3]), tuple(vals[3:]), name).transform()  # type: ignore[arg-type]
            key = normal_name(name)
            this_role = role or inherited_role
            if key in by_name:
                if key in stack:
                    raise CircuitcError(f"{where}:{number}", f"submodel {name!r} places itself")
                if len(stack) > MAX_NESTING:
                    raise CircuitcError(f"{where}:{number}", f"submodels nested more than {MAX_NESTING} deep")
                place(by_name[key], t, stack + (key,), this_role)
            else:
                r, attrs = this_role or ("", ())
                out.append(PlacedPart(key, colour, t, step[0], r, attrs, number))
            role = None

    place(sections[0], np.eye(4), (sections[0].name,), None)
    return out


def read_model(path: str | os.PathLike) -> list[PlacedPart]:
    """Read the model file *path*; raise a one-line error when it cannot be read."""
    try:
        with open(path, encoding="utf-8-sig", errors="replace") as handle:  # a byte-order mark is no field
            text = handle.read()
    except OSError as err:
        raise CircuitcError(str(path), f"cannot read the model: {err.strerror}") from None
    return parse_model(text, str(path))
