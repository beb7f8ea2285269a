"""The LEGO parts catalog: real parts of the RCX, NXT and EV3 kits, read from package data.

The data lives in ``circuitc/data/lego-catalog.json`` (format ``circuitc.lego-catalog/1``). Every
part is named by its LDraw file (``71427.dat``) with the LDraw title, so a build sheet can be
checked against the LDraw parts library (licensed CC BY 4.0 by LDraw.org); a LEGO catalogue
number is added where one is known. Each motor carries its no-load speed and stall torque with
the source they come from, and the inputs of its time-constant estimate.

Units: millimetres, seconds, rpm and N cm as the field names say.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from typing import Mapping

from circuitc.errors import CircuitcError
from circuitc.resources import data_path

CATALOG_FILE = "lego-catalog.json"
FORMAT = "circuitc.lego-catalog/1"

#: LEGO geometry (see the catalog's sources "ldraw-units" and "gear-pitch")
STUD_MM = 8.0
PLATE_MM = 3.2
BRICK_MM = 9.6
LDU_MM = 0.4


@dataclass(frozen=True)
class Part:
    """One LEGO part: LDraw file name, LDraw title, plain name and LEGO number (if known)."""

    file: str
    title: str
    name: str
    lego: str | None = None

    @property
    def number(self) -> str:
        """Return the part number: the LDraw file name without ``.dat``."""
        return self.file[:-4] if self.file.endswith(".dat") else self.file


@dataclass(frozen=True)
class Wheel:
    """A wheel: rim plus tyre, with LEGO's "diameter x width" size (mm) where LEGO names one."""

    id: str
    rim: Part
    tyre: Part
    assembly: str | None
    diameter_mm: float
    width_mm: float
    lego_size: str | None
    size_source: str

    @property
    def radius_cm(self) -> float:
        """Return the outer radius in cm."""
        return self.diameter_mm / 20.0


@dataclass(frozen=True)
class Gear:
    """A Technic gear: part, number of teeth, family (spur gears mesh with spur gears)."""

    part: Part
    teeth: int
    family: str

    @property
    def radius_studs(self) -> float:
        """Return the pitch radius in studs (teeth / 16)."""
        return self.teeth / 16.0


@dataclass(frozen=True)
class Motor:
    """A kit motor with the figures the snapping needs (at the output shaft, at ``voltage``)."""

    key: str
    part: Part
    no_load_rpm: float
    stall_torque_ncm: float
    voltage: float
    mass_g: float
    output_inertia_kgm2: float
    speed_source: str
    inertia_note: str
    outline_mm: tuple[float, float, float]

    @property
    def no_load_rad_s(self) -> float:
        """Return the no-load output speed in rad/s."""
        return self.no_load_rpm * 2.0 * math.pi / 60.0

    @property
    def stall_torque_nm(self) -> float:
        """Return the stall torque in N m."""
        return self.stall_torque_ncm / 100.0

    def time_constant(self, load_inertia_kgm2: float = 0.0) -> float:
        """Return the mechanical time constant (s) with *load_inertia_kgm2* at the output.

        For a DC motor with a linear torque-speed line, tau = J * w0 / T_stall.
        """
        return (self.output_inertia_kgm2 + load_inertia_kgm2) * self.no_load_rad_s / self.stall_torque_nm


@dataclass(frozen=True)
class SensorPart:
    """A kit sensor: its part, what it reads, and an approximate outline (mm)."""

    key: str
    part: Part
    reads: str
    outline_mm: tuple[float, float, float]
    facing_ldraw: tuple[float, float, float] = (0.0, 0.0, -1.0)   # its sensing face, in the part's frame


@dataclass(frozen=True)
class Multiplexer:
    """A sensor port multiplexer (a third-party part): channels on one brick port."""

    key: str
    name: str
    maker: str
    channels: int
    source: str
    note: str


@dataclass(frozen=True)
class Brick:
    """A programmable brick: part, number of sensor and motor ports, mass and outline."""

    key: str
    part: Part
    input_ports: int
    output_ports: int
    mass_g: float
    outline_mm: tuple[float, float, float]


@dataclass(frozen=True)
class Kit:
    """One kit: its brick, drive motors, the sensors for IR and LIGHT terminals, a multiplexer."""

    key: str
    name: str
    brick: Brick
    motors: tuple[Motor, ...]
    ir_sensor: SensorPart
    light_sensor: SensorPart
    multiplexer: Multiplexer | None


@dataclass(frozen=True)
class Catalog:
    """The whole catalog: parts by file name, wheels, beams, axles, gears, kits and sources."""

    parts: Mapping[str, Part]
    wheels: tuple[Wheel, ...]
    beams: Mapping[int, Part]
    axles: Mapping[int, Part]
    gears: tuple[Gear, ...]
    hardware: Mapping[str, Part]
    kits: Mapping[str, Kit]
    sources: Mapping[str, str]
    assemblies: Mapping[str, str]
    attribution: str

    def sensor_facings(self) -> dict[str, tuple[float, float, float]]:
        """Return each sensor part's file mapped to the direction its face looks, in the part's frame."""
        out = {}
        for kit in self.kits.values():
            for s in (kit.ir_sensor, kit.light_sensor):
                out[s.part.file] = s.facing_ldraw
        return out

    def kit(self, name: str) -> Kit:
        """Return the kit called *name* (``rcx``, ``nxt``, ``ev3``); raise a one-line error otherwise."""
        key = str(name).lower()
        if key not in self.kits:
            raise CircuitcError("--kit", f"unknown kit {name!r} (known: {', '.join(self.kits)})")
        return self.kits[key]

    def part(self, file: str) -> Part:
        """Return the part with LDraw file name *file*."""
        return self.parts[file]

    def beam_at_least(self, holes: int) -> Part:
        """Return the shortest straight beam with at least *holes* holes (the longest if none)."""
        fits = [n for n in sorted(self.beams) if n >= holes]
        return self.beams[fits[0] if fits else max(self.beams)]

    def axle_at_least(self, length: int) -> tuple[int, Part]:
        """Return ``(length, part)`` of the shortest axle at least *length* studs long."""
        fits = [n for n in sorted(self.axles) if n >= length]
        n = fits[0] if fits else max(self.axles)
        return n, self.axles[n]


def _tuple3(value, where: str) -> tuple[float, float, float]:
    if not (isinstance(value, list) and len(value) == 3):
        raise ValueError(f"{where}: outline_mm must be [length, width, height]")
    return tuple(float(v) for v in value)  # type: ignore[return-value]


def catalog_from_dict(data: dict) -> Catalog:
    """Build a :class:`Catalog` from the decoded JSON of the catalog file (checked as it goes)."""
    if data.get("format") != FORMAT:
        raise ValueError(f"catalog format must be {FORMAT!r}")
    parts = {f: Part(f, p["title"], p["name"], p.get("lego")) for f, p in data["parts"].items()}

    def part(f: str) -> Part:
        if f not in parts:
            raise ValueError(f"catalog names part {f!r} but does not list it under 'parts'")
        return parts[f]

    assemblies = {f: a["title"] for f, a in data.get("assemblies", {}).items()}
    wheels = []
    for w in data["wheels"]:
        if w["assembly"] is not None and w["assembly"] not in assemblies:
            raise ValueError(f"wheel {w['id']}: assembly {w['assembly']} is not listed under 'assemblies'")
        wheels.append(Wheel(w["id"], part(w["rim"]), part(w["tyre"]), w["assembly"], float(w["diameter_mm"]),
                            float(w["width_mm"]), w["lego_size"], w["size_source"]))
    wheels.sort(key=lambda w: w.diameter_mm)
    beams = {int(b["holes"]): part(b["part"]) for b in data["beams"]}
    axles = {int(a["length"]): part(a["part"]) for a in data["axles"]}
    gears = tuple(Gear(part(g["part"]), int(g["teeth"]), g["family"]) for g in data["gears"])
    hardware = {k: part(v) for k, v in data["hardware"].items()}
    motors = {k: Motor(k, part(m["part"]), float(m["no_load_rpm"]), float(m["stall_torque_ncm"]), float(m["voltage"]),
                       float(m["mass_g"]), float(m["output_inertia_kgm2"]), m["speed_source"], m["inertia_note"],
                       _tuple3(m["outline_mm"], k))
              for k, m in data["motors"].items()}
    sensors = {k: SensorPart(k, part(s["part"]), s["reads"], _tuple3(s["outline_mm"], k),
                             _tuple3(s.get("facing_ldraw", [0, 0, -1]), k))
               for k, s in data["sensors"].items()}
    muxes = {k: Multiplexer(k, m["name"], m["maker"], int(m["channels"]), m["source"], m["note"])
             for k, m in data["multiplexers"].items()}
    bricks = {k: Brick(k, part(b["part"]), int(b["input_ports"]), int(b["output_ports"]), float(b["mass_g"]),
                       _tuple3(b["outline_mm"], k))
              for k, b in data["bricks"].items()}
    kits = {}
    for k, kd in data["kits"].items():
        kits[k] = Kit(k, kd["name"], bricks[kd["brick"]], tuple(motors[m] for m in kd["motors"]),
                      sensors[kd["ir_sensor"]], sensors[kd["light_sensor"]],
                      muxes[kd["multiplexer"]] if kd["multiplexer"] else None)
    sources = dict(data["sources"])
    for m in motors.values():
        if m.speed_source not in sources:
            raise ValueError(f"motor {m.key}: unknown source {m.speed_source!r}")
    return Catalog(parts, tuple(wheels), beams, axles, gears, hardware, kits, sources, assemblies, data["attribution"])


@functools.lru_cache(maxsize=1)
def load_catalog() -> Catalog:
    """Return the catalog shipped with circuitc (read once, then cached)."""
    with open(data_path(CATALOG_FILE), encoding="utf-8") as handle:
        return catalog_from_dict(json.load(handle))
