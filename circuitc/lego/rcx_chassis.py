"""The RCX chassis, designed from the studs and holes of its parts (LDU; -Y up, facing -Z, left +X).

The RCX kit is studded: the RCX 2.0 (``76454c02.dat``), the 9V Technic mini-motor (``71427.dat``)
and the light sensor (``72634.dat``) join by studs. The design, every number a stud or hole of
the LDraw parts:

* the RCX is the base, its bottom at ``y = 96``, its top studs at ``y = 0``;
* the two mini-motors stand under it, studs up in its bottom, turned crosswise so each output
  axle points out to its side; a wheel sits straight on that axle (direct drive). The motors
  stand ``MOTOR_X`` either side of the middle: three stud positions, 8 mm apart, set the wheel
  base;
* a Technic brick 1 x 8 under the RCX's last stud row (one more below it for larger wheels)
  carries the ball castor behind it on two long pins, on the hole row that brings the ball
  nearest the tyres' floor;
* on top of the RCX a frame of Technic bricks: two 1 x 16 across its rear stud rows, a 1 x 14
  along each side on their ends, and a 1 x 16 across the front on the side bricks' front studs;
* each sensor stands on a Technic brick 1 x 1 on one free stud of the frame, its own stud in the
  sensor's bottom: the pair turns about that stud to face the sensor's bearing.
"""

from __future__ import annotations

import math

import numpy as np

from circuitc.lego.chassis import (
    BLACK,
    BLUE,
    CASTOR_BALL_Y,
    CASTOR_ROWS,
    CASTOR_TURN,
    DARK_BLUISH_GREY,
    LIGHT_BLUISH_GREY,
    PIN_ALONG_Z,
    YELLOW,
    Piece,
    WheelParts,
    bearing_error,
    face_bearing,
    piece_transform,
    rot_y,
)
from circuitc.lego.check import OVERLAP_TOL_MM3, overlap_against, sensor_face_local, world_bbox
from circuitc.lego.library import part_geometry
from circuitc.lego.model import PlacedPart

RCX = "76454c02.dat"
MINI_MOTOR = "71427.dat"
#: the RCX's bottom face (its antistuds), and its top (its studs' base)
RCX_BOTTOM_Y = 96.0
#: the mini-motor's output axle in its own frame: (0, 42, -40), running out along -Z for 20 LDU
MOTOR_AXLE_Y, MOTOR_AXLE_FRONT = 42.0, 40.0
#: the motor's hub stands MOTOR_X from the middle: its top studs (at x = MOTOR_X - 10, - 30) stay
#: under the RCX (x up to 70) for 40, 60 or 80
MOTOR_X_CHOICES = (40.0, 60.0, 80.0)
#: the wheel axle line: the motors' studs at z -50 .. 10 in the RCX's rows; the RCX's centre stays
#: behind the axle, over the feet
AXLE_Z = -20.0
#: the castor's Technic brick 1 x 8 under the RCX's last stud row, its holes 10 LDU below its top
CASTOR_BRICK = "3702.dat"
CASTOR_BRICK_Z = 110.0
BRICK_HEIGHT = 24.0
HOLE_BELOW_TOP = 10.0
#: the top frame: (file, x, top y, z, along Z?)
FRAME_BRICKS = (
    ("3703.dat", 0.0, -24.0, 70.0, False),      # across, on the RCX's stud row z = 70
    ("3703.dat", 0.0, -24.0, 110.0, False),     # across, on its last row
    ("32018.dat", 150.0, -48.0, -20.0, True),   # left side, on the two bars' ends, studs z -150 .. 110
    ("32018.dat", -150.0, -48.0, -20.0, True),
    ("3703.dat", 0.0, -72.0, -150.0, False),    # across the front, on the side bricks' front studs
)
SENSOR_BASE = "6541.dat"
#: a Technic brick 1 x 1 is 24 LDU tall; the light sensor's bottom is 32 LDU below its origin
SENSOR_BASE_H = 24.0


def castor_choice(radius: float) -> tuple[int, float, float]:
    """Return (Technic bricks under the RCX, castor hole row, ball's gap to the floor in LDU) for a tyre *radius*.

    The floor is ``RCX_BOTTOM_Y + MOTOR_AXLE_Y + radius``; the castor hangs on the lowest brick's holes.
    """
    floor = RCX_BOTTOM_Y + MOTOR_AXLE_Y + radius
    choices = []
    for bricks in (1, 2):
        hole_y = RCX_BOTTOM_Y + BRICK_HEIGHT * (bricks - 1) + HOLE_BELOW_TOP
        for row in CASTOR_ROWS:
            choices.append((bricks, row, floor - (hole_y - row + CASTOR_BALL_Y)))
    return min(choices, key=lambda c: (abs(c[2]), c[0], c[1]))


def rcx_chassis(wheel: WheelParts, motor_x: float, brick: str = RCX, motor: str = MINI_MOTOR) -> list[Piece]:
    """Return the RCX chassis: the RCX, the motors under it, wheels on their axles, the castor, the top frame."""
    eye = np.eye(3)
    out = [Piece(brick, LIGHT_BLUISH_GREY, (0.0, 0.0, 0.0), eye, "brick", "brick", comment="programmable brick")]
    for side, name in ((1, "left"), (-1, "right")):
        out.append(Piece(motor, LIGHT_BLUISH_GREY, (side * motor_x, RCX_BOTTOM_Y, AXLE_Z), rot_y(-90 * side), "motors",
                         "motor", {"side": name}, f"{name} motor, output axle out to the {name}"))
    inner = motor_x + MOTOR_AXLE_FRONT
    axle_y = RCX_BOTTOM_Y + MOTOR_AXLE_Y
    for side, name in ((1, "left"), (-1, "right")):
        x0 = inner - wheel.z_lo
        turn = rot_y(90 * side)
        pos = (side * x0, axle_y, AXLE_Z)
        if wheel.tyre:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, pos, turn, "wheels", comment=f"{name} rim, on the motor's axle"))
            out.append(Piece(wheel.tyre, BLACK, pos, turn, "wheels", "tyre", {"side": name}))
        else:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, pos, turn, "wheels", "tyre", {"side": name},
                             comment=f"{name} wheel, on the motor's axle"))
    bricks, row, _ = castor_choice(wheel.radius)
    for k in range(bricks):
        out.append(Piece(CASTOR_BRICK, YELLOW, (0.0, RCX_BOTTOM_Y + BRICK_HEIGHT * k, CASTOR_BRICK_Z), eye, "castor",
                         comment="Technic brick under the RCX's last stud row, for the castor"))
    hole_y = RCX_BOTTOM_Y + BRICK_HEIGHT * (bricks - 1) + HOLE_BELOW_TOP
    for x in (40.0, -40.0):
        out.append(Piece("6558.dat", BLUE, (x, hole_y, CASTOR_BRICK_Z + 20), PIN_ALONG_Z, "castor"))
    out.append(Piece("39370c01.dat", LIGHT_BLUISH_GREY, (0.0, hole_y - row, CASTOR_BRICK_Z + 40), CASTOR_TURN,
                     "castor", "castor", comment=f"ball castor on its hole row y={row:g}"))
    for file, x, top, z, along_z in FRAME_BRICKS:
        out.append(Piece(file, YELLOW, (x, top, z), rot_y(90) if along_z else eye, "frame",
                         comment="Technic brick of the sensor frame"))
    return out


def wheel_base_ldu(wheel: WheelParts, motor_x: float) -> float:
    """Return the wheel base (LDU, between the tyres' centres) the chassis builds with the motors at *motor_x*.

    The wheel's own origin (its tyre's centre) sits ``-z_lo`` outside the motor's front face.
    """
    return 2 * (motor_x + MOTOR_AXLE_FRONT - wheel.z_lo)


def free_studs(lib: str, pieces: list[Piece]) -> list[tuple[float, float, float]]:
    """Return the frame's and the RCX's studs (world base points) that nothing sits on."""
    frame = [p for p in pieces if p.step == "frame" or p.role == "brick"]
    boxes = [world_bbox(lib, PlacedPart(p.file, p.colour, piece_transform(p), 0)) for p in frame]
    out = []
    for p in frame:
        t = piece_transform(p)
        for c in part_geometry(lib, p.file).connectors:
            if c.kind != "stud":
                continue
            base = t[:3, :3] @ np.array(c.origin) + t[:3, 3]
            covered = any(np.all(lo[[0, 2]] < base[[0, 2]]) and np.all(base[[0, 2]] < hi[[0, 2]])
                          and lo[1] - 1 <= base[1] - 4 <= hi[1] for q, (lo, hi) in zip(frame, boxes) if q is not p)
            if not covered:
                out.append((float(base[0]), float(base[1]), float(base[2])))
    return out


def sensor_turn_rcx(theta: float) -> np.ndarray:
    """Return the rotation about the vertical that turns the light sensor's face (its own +X) to bearing *theta* (rad)."""
    return rot_y(90.0 - math.degrees(theta))


def mount_rcx_sensors(lib: str, chassis: list[Piece], sensors: list[tuple[str, float, str, tuple]],
                      colour: int = 0, tries: int = 200) -> tuple[list[Piece], list[float]]:
    """Stand each sensor on a Technic brick 1 x 1 on a free frame stud, turned to its bearing.

    *sensors* holds (name, bearing in rad, part file, facing in the part's frame). For each sensor
    every free stud and every stud position of the sensor's bottom is tried, nearest bearing
    first (seen from the turning centre, the middle of the wheel axle), until one whose solids meet
    nothing already placed. Returns (pieces, built bearings, NaN where none fits).
    """
    placed = [PlacedPart(p.file, p.colour, piece_transform(p), 0) for p in chassis]
    boxes = [world_bbox(lib, q) for q in placed]
    studs = free_studs(lib, chassis)
    used: set[tuple[float, float, float]] = set()
    out: list[Piece] = []
    built = []
    for name, theta, file, facing in sensors:
        geo = part_geometry(lib, file)
        bottom = float(geo.bbox[1][1])
        pivots = [np.array(c.origin) for c in geo.connectors if c.kind == "stud"]
        face_local = sensor_face_local(lib, file, facing)
        r = sensor_turn_rcx(theta)
        cands = []
        for s in studs:
            if s in used:
                continue
            for pv in pivots:
                origin = np.array([s[0], s[1] - SENSOR_BASE_H - bottom, s[2]]) - r @ np.array([pv[0], 0.0, pv[2]])
                face = origin + r @ face_local
                got = face_bearing(face, AXLE_Z)
                err = bearing_error(got, theta)
                cands.append((round(err, 4), -float(np.hypot(face[0], face[2] - AXLE_Z)), s, origin, got))
        cands.sort(key=lambda c: (c[0], c[1]))
        for _err, _, s, origin, got in cands[:tries]:
            base_t = np.eye(4)
            base_t[:3, :3], base_t[:3, 3] = r, (s[0], s[1] - SENSOR_BASE_H, s[2])
            t = np.eye(4)
            t[:3, :3], t[:3, 3] = r, origin
            base, cand = PlacedPart(SENSOR_BASE, BLACK, base_t, 0), PlacedPart(file, colour, t, 0)
            if overlap_against(lib, base, placed, boxes, OVERLAP_TOL_MM3) or \
                    overlap_against(lib, cand, placed, boxes, OVERLAP_TOL_MM3):
                continue
            used.add(s)
            placed += [base, cand]
            boxes += [world_bbox(lib, base), world_bbox(lib, cand)]
            built.append(got)
            out.append(Piece(SENSOR_BASE, DARK_BLUISH_GREY, (s[0], s[1] - SENSOR_BASE_H, s[2]), r, "sensors",
                             comment=f"{name}: Technic brick 1 x 1 on the frame stud at x={s[0]:g} z={s[2]:g}"))
            out.append(Piece(file, colour, (float(origin[0]), float(origin[1]), float(origin[2])), r, "sensors", "sensor",
                             {"name": name.replace(" ", ""), "bearing": f"{math.degrees(theta):.2f}"},
                             f"{name}: on the brick's stud, turned to face {math.degrees(theta):.1f} deg"))
            break
        else:
            built.append(float("nan"))
    return out, built
