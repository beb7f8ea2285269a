"""An LDraw model of a build: chassis, wheels, drive, brick and sensors as type-1 lines.

LDraw facts used (catalog source "ldraw-units"): 1 LDU = 0.4 mm, a stud is 20 LDU, a brick
24 LDU, a plate 8 LDU; -Y is up. A type-1 line reads ``1 <colour> x y z a b c d e f g h i
<file>``: the part's position (LDU) and the rows of its rotation matrix.

The robot's body frame (x ahead, y left, z up, mm) maps to LDraw as X = y, Y = -z, Z = -x, so
the robot faces -Z and its left is +X. Part orientations follow the library's conventions as far as they are known
here (axles along X, wheels and gears turning about Z, beams lying along Z with vertical holes);
the model shows where every part goes, not a step-by-step assembly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from circuitc.lego.catalog import LDU_MM, STUD_MM, Catalog, load_catalog
from circuitc.lego.snap import BEAM_MM, SENSOR_LEVEL_MM, WHEEL_GAP_MM, BuildPlan

Matrix = tuple[float, float, float, float, float, float, float, float, float]

IDENTITY: Matrix = (1, 0, 0, 0, 1, 0, 0, 0, 1)
#: turn about the vertical by +90 degrees: a part's Z axis onto X (wheels and gears onto the axle line)
Y90: Matrix = (0, 0, 1, 0, 1, 0, -1, 0, 0)
#: turn about Z by +90 degrees: a beam's vertical holes onto X (a beam standing on edge)
Z90: Matrix = (0, -1, 0, 1, 0, 0, 0, 0, 1)

#: LDraw colour codes
BLACK, LIGHT_BLUISH_GREY, DARK_BLUISH_GREY, WHITE, MAIN = 0, 71, 72, 15, 16


@dataclass(frozen=True)
class Placement:
    """One part in the model: LDraw file, colour, position in the body frame (mm), rotation."""

    file: str
    colour: int
    x: float
    y: float
    z: float
    matrix: Matrix = IDENTITY
    comment: str = ""


def yaw(theta: float) -> Matrix:
    """Return the LDraw rotation that turns a part facing -Z to face bearing *theta* (rad, CCW)."""
    c, s = math.cos(theta), math.sin(theta)
    return (c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)


def _num(v: float) -> str:
    v = 0.0 if abs(v) < 1e-9 else v
    text = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def type1_line(p: Placement) -> str:
    """Return the LDraw type-1 line of *p* (position converted from mm to LDU)."""
    X, Y, Z = p.y / LDU_MM, -p.z / LDU_MM, -p.x / LDU_MM
    fields = [_num(X), _num(Y), _num(Z)] + [_num(m) for m in p.matrix]
    return f"1 {p.colour} {' '.join(fields)} {p.file}"


def placements(plan: BuildPlan, catalog: Catalog | None = None) -> list[Placement]:
    """Return every part of *plan* placed in the body frame."""
    catalog = catalog or load_catalog()
    hw = catalog.hardware
    out: list[Placement] = []
    axle_z = plan.wheel.diameter_mm / 2
    half_base = plan.wheel_base_studs * STUD_MM / 2
    beam_y = plan.side_beam_y
    half_len = plan.chassis_length_mm / 2 - STUD_MM / 2   # centre of the end holes
    for side, name in ((1, "left"), (-1, "right")):
        w = plan.wheel
        if w.assembly:
            out.append(Placement(w.assembly, MAIN, 0, side * half_base, axle_z, Y90, f"{name} wheel"))
        else:
            out.append(Placement(w.rim.file, LIGHT_BLUISH_GREY, 0, side * half_base, axle_z, Y90, f"{name} wheel rim"))
            out.append(Placement(w.tyre.file, BLACK, 0, side * half_base, axle_z, Y90, f"{name} tyre"))
        out.append(Placement(catalog.beam_at_least(plan.chassis_holes).file, LIGHT_BLUISH_GREY, 0, side * beam_y, axle_z,
                             Z90, f"{name} side beam"))
        wheel_axle = catalog.axle_at_least(plan.wheel_axle_studs)[1]
        axle_centre = side * (half_base - plan.wheel_axle_studs * STUD_MM / 2 + plan.wheel.width_mm / 2)
        out.append(Placement(wheel_axle.file, DARK_BLUISH_GREY, 0, axle_centre, axle_z, IDENTITY, f"{name} wheel axle"))
        out.append(Placement(hw["half_bush"].file, LIGHT_BLUISH_GREY, 0,
                             side * (half_base - plan.wheel.width_mm / 2 - WHEEL_GAP_MM / 2), axle_z, Y90))
        motor_box = plan.motor_boxes()[0 if side == 1 else 1]
        motor_z = plan.motor_axle_height_mm()
        out.append(Placement(plan.drive.motor.part.file, MAIN, motor_box.x, motor_box.y, motor_z, IDENTITY,
                             f"{name} motor"))
        if plan.drive.gears:
            g = plan.drive.gears
            gy = side * (beam_y - BEAM_MM)
            out.append(Placement(g.driven.part.file, LIGHT_BLUISH_GREY, 0, gy, axle_z, Y90, f"{name} wheel gear"))
            out.append(Placement(g.driver.part.file, LIGHT_BLUISH_GREY, 0, gy, motor_z, Y90, f"{name} motor gear"))
            lift = catalog.beam_at_least(g.distance_studs + 1)
            out.append(Placement(lift.file, LIGHT_BLUISH_GREY, STUD_MM, side * beam_y,
                                 axle_z + g.distance_studs * STUD_MM / 2, (0, -1, 0, 0, 0, -1, 1, 0, 0),
                                 f"{name} beam holding the motor axle"))
    for end in (1, -1):
        out.append(Placement(catalog.axle_at_least(plan.cross_axle_studs)[1].file, DARK_BLUISH_GREY, end * half_len, 0,
                             axle_z, IDENTITY, "cross axle"))
        for side in (1, -1):
            out.append(Placement(hw["bush"].file, LIGHT_BLUISH_GREY, end * half_len, side * (beam_y + BEAM_MM / 2 + 2),
                                 axle_z, Y90))
        out.append(Placement(hw["castor"].file, LIGHT_BLUISH_GREY, end * (plan.chassis_length_mm / 2 - 1.5 * STUD_MM), 0,
                             9.5, IDENTITY if end == 1 else yaw(math.pi), "ball castor"))
    deck = max(plan.wheel.diameter_mm, plan.motor_axle_height_mm() + plan.drive.motor.outline_mm[2] / 2) + 3.2
    brick_h = plan.kit.brick.outline_mm[2]
    out.append(Placement(plan.kit.brick.part.file, MAIN, 0, 0, deck + brick_h, IDENTITY, "programmable brick"))
    for m in plan.sensors:
        out.append(Placement(m.part.part.file, MAIN, m.mount_x, m.mount_y, deck + brick_h + m.level * SENSOR_LEVEL_MM,
                             yaw(m.direction), f"{m.terminal.name} on port {m.port}"))
    return out


def ldraw_model(plan: BuildPlan, title: str = "circuitc build", catalog: Catalog | None = None) -> str:
    """Return the LDraw model (``model.ldr``) of *plan*: a header, then one type-1 line a part."""
    catalog = catalog or load_catalog()
    lines = [
        f"0 {title}",
        "0 Name: model.ldr",
        "0 Author: circuitc build-sheet",
        f"0 // {plan.kit.name}; wheel base {plan.wheel_base_studs} studs, wheel {plan.wheel.lego_size or plan.wheel.id}",
        "0 // Parts from the LDraw parts library, licensed CC BY 4.0 by LDraw.org",
        "0 // Units: LDU (1 LDU = 0.4 mm); the robot faces -Z; -Y is up",
    ]
    for p in placements(plan, catalog):
        if p.comment:
            lines.append(f"0 // {p.comment}")
        lines.append(type1_line(p))
    if plan.multiplexers:
        mux = plan.kit.multiplexer
        assert mux is not None, "a plan with multiplexers comes from a kit that has one"
        lines.append(f"0 // plus {plan.multiplexers} x {mux.name}: not in the LDraw library, not drawn")
    lines.append("0")
    return "\n".join(lines) + "\n"


def parse_type1(line: str) -> tuple[int, tuple[float, ...], Matrix, str]:
    """Parse a type-1 line; return (colour, position, matrix, file). Raises ValueError if malformed."""
    fields = line.split()
    if len(fields) != 15 or fields[0] != "1":
        raise ValueError(f"a type-1 line has 15 fields starting with 1: {line!r}")
    colour = int(fields[1])
    numbers = tuple(float(f) for f in fields[2:14])
    if not all(math.isfinite(v) for v in numbers):
        raise ValueError(f"non-finite number in {line!r}")
    if not fields[14].lower().endswith((".dat", ".ldr")):
        raise ValueError(f"the part file must end in .dat: {line!r}")
    return colour, numbers[:3], numbers[3:], fields[14]  # type: ignore[return-value]
