"""A chassis designed from real connection points, in LDraw coordinates (LDU; -Y up, facing -Z, left +X).

The design, for the studless NXT and EV3 kits (a :class:`Layout` holds where each kit's motor,
brick and towers meet, measured on their parts):

* the two motors lie turned over (their bulk above the output hub), hubs on the wheel axle line
  (X axis), ``MOTOR_X`` either side of the middle, their bodies running back (+Z);
* a cross beam behind the motors, pinned into both motors' rear faces, holds them together and
  carries the ball castor behind it on two pins; the castor row is chosen so its ball comes
  nearest the tyres' floor (the robot then pitches by the rest, at most a few degrees);
* the brick lies on top, held on each side by two standing beams: each pinned by a long pin into
  a motor's side hole below and into the brick's side holes above;
* each wheel sits on an axle in its motor's hub, half bushes between hub and wheel setting the
  wheel base in whole studs;
* each sensor the brain reads stands on a friction pin in a beam pinned to the brick's bottom
  holes, turned about the pin to face its bearing.

Every number here is a hole position read from the LDraw parts (``circuitc build-check`` checks
the result against the parts' real connection points and solids).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from circuitc.lego.check import (
    OVERLAP_TOL_MM3,
    overlap_against,
    sensor_face_local,
    world_bbox,
)
from circuitc.lego.library import as_xyz
from circuitc.lego.model import PlacedPart

#: LDraw colours of the kit parts (LDConfig.ldr)
BLACK, LIGHT_BLUISH_GREY, DARK_BLUISH_GREY, WHITE, ORANGE, YELLOW, TAN, RED, BLUE = 0, 71, 72, 15, 25, 14, 19, 4, 1


def rot_x(deg: float) -> np.ndarray:
    """Return the rotation about X by *deg* degrees."""
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(deg: float) -> np.ndarray:
    """Return the rotation about Y by *deg* degrees (LDraw's vertical)."""
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(deg: float) -> np.ndarray:
    """Return the rotation about Z by *deg* degrees."""
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


#: a pin's or axle's native axis (X) turned onto Z
PIN_ALONG_Z = rot_y(90)
#: a pin's native axis (X) turned vertical
PIN_ALONG_Y = rot_z(90)
#: a beam's native frame (length Z, holes Y) stood up: length along Y, holes along X
BEAM_STANDING = np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]], dtype=float)
#: a beam lying across the robot: length along X, holes along Z
BEAM_ACROSS_HOLES_Z = np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]], dtype=float)
#: a beam lying flat across the robot: length along X, holes vertical
BEAM_FLAT_ACROSS = rot_y(90)


@dataclass
class Piece:
    """One part placed: file, colour, position (LDU), rotation, step, role and its attributes."""

    file: str
    colour: int
    pos: tuple[float, float, float]
    matrix: np.ndarray
    step: str
    role: str = ""
    attrs: dict[str, str] = field(default_factory=dict)
    comment: str = ""

    def line(self) -> str:
        """Return the LDraw type-1 line of this piece."""
        nums = list(self.pos) + [float(v) for v in np.asarray(self.matrix, dtype=float).reshape(-1)]
        return f"1 {self.colour} " + " ".join(_num(v) for v in nums) + f" {self.file}"

    def role_line(self) -> str | None:
        """Return the ``0 // circuitc role`` comment for this piece, or None."""
        if not self.role:
            return None
        extra = "".join(f" {k}={v}" for k, v in self.attrs.items())
        return f"0 // circuitc role {self.role}{extra}"


def _num(v: float) -> str:
    v = 0.0 if abs(v) < 1e-9 else float(v)
    text = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


# ---- the NXT design (positions read from 53787.dat, 53788.dat, 39370c01.dat) ----------------

#: motor hubs at X = +-MOTOR_X; a motor is 100 LDU wide, so 20 LDU stay between the two
MOTOR_X = 60.0
#: outer face of a motor's hub, where the wheel's spacers start
HUB_FACE_X = MOTOR_X + 30.0
#: the motor rear-face holes (x offsets from the hub centre) the rear cross beam is pinned into
MOTOR_REAR_HOLES_X = (0.0, 20.0)
#: standing 11-hole beams at X = +-TOWER_X, outside the motors' wide bodies
TOWER_X = 120.0
#: the rear cross beam (13 holes, along X, holes along Z) behind the motors
REAR_BEAM_Z = 220.0
#: the castor behind the rear beam, its frame turned so its holes run along Z
CASTOR_Z = 260.0
CASTOR_TURN = rot_y(90)
#: the castor's hole rows (its own y) that can meet the rear beam's holes at y = 0
CASTOR_ROWS = (-20.0, 0.0, 20.0)
#: the ball's lowest point below the castor's origin
CASTOR_BALL_Y = 70.0


@dataclass(frozen=True)
class WheelParts:
    """The parts of one wheel: a single assembly file, or a rim and a tyre placed together."""

    rim: str
    tyre: str | None
    z_lo: float        # the wheel's extent along its own axis (local Z), LDU
    z_hi: float
    radius: float      # the tyre's outer radius, LDU

    @property
    def width(self) -> float:
        """Return the wheel's width along its axle (LDU)."""
        return self.z_hi - self.z_lo


@dataclass(frozen=True)
class Layout:
    """Where one kit's motor, brick and towers meet, read from their parts (LDU, LDraw frame)."""

    motor_turn: np.ndarray      # turns the motor: bulk above the hub, body running back (+Z)
    side_hole_y: float          # height of the motor side holes the towers use (z 140 and 180)
    rear_y: float               # height of the motor rear-face holes the rear cross beam uses
    brick_origin: tuple[float, float, float]
    tower_holes: dict           # tower z -> heights of the brick side holes it is pinned into
    tower_centre_y: float       # centre of the 11-hole standing beam
    frame_dy: float             # the brick's bottom relative to the NXT's (-90): the frame moves with it


#: NXT: the motor turned over about its axle; the NXT's bottom at y = -90
NXT_LAYOUT = Layout(rot_x(180), 20.0, 0.0, (0.0, -90.0, 100.0), {140.0: (-140.0, -160.0, -180.0), 180.0: (-180.0,)},
                    -80.0, 0.0)
#: EV3: the large motor (bulk above its hub already) turned about the vertical; the EV3's bottom at y = -110
EV3_LAYOUT = Layout(rot_y(180), 0.0, -20.0, (0.0, -200.0, 100.0), {140.0: (-200.0,), 180.0: (-200.0, -180.0, -160.0)},
                    -100.0, -20.0)


def castor_row(radius: float, rear_y: float = 0.0) -> float:
    """Return the castor hole row (its own y) whose ball comes nearest a floor *radius* below the axle,
    the castor hanging on the rear cross beam at height *rear_y*."""
    return min(CASTOR_ROWS, key=lambda row: (abs(rear_y - row + CASTOR_BALL_Y - radius), row))


def wheel_centre_x(wheel: WheelParts, hub_face: float, spacers: int) -> float:
    """Return how far (LDU) each wheel's centre sits from the middle with *spacers* half bushes between a hub face
    at x = *hub_face* and the wheel: its inner face (its ``z_lo``) rests on the last bush. The wheel base is twice
    this."""
    return hub_face + 10.0 * spacers - wheel.z_lo


def spacers_for(wheel: WheelParts, hub_face: float, half_base: float) -> int:
    """Return the count of half bushes (maybe out of range) that puts each wheel's centre nearest *half_base* LDU
    from the middle, with the hub face at x = *hub_face* (the inverse of :func:`wheel_centre_x`)."""
    return round((half_base - hub_face + wheel.z_lo) / 10)


def nxt_chassis(wheel: WheelParts, spacers: int, axles: dict[int, str], motor: str = "53787.dat",
                brick: str = "53788.dat", layout: Layout = NXT_LAYOUT) -> list[Piece]:
    """Return the NXT chassis: motors, rear beam, castor, brick on its towers, wheels on their axles.

    *spacers* half bushes sit between each hub and its wheel; *axles* maps axle lengths (studs)
    to their files. Each wheel's centre is :func:`wheel_centre_x` of ``HUB_FACE_X`` from the middle.
    """
    out: list[Piece] = []
    eye = np.eye(3)
    for side, name in ((1, "left"), (-1, "right")):
        out.append(Piece(motor, DARK_BLUISH_GREY, (side * MOTOR_X, 0, 0), layout.motor_turn, "motors",
                         "motor", {"side": name}, f"{name} motor"))
    ry = layout.rear_y
    out.append(Piece("41239.dat", LIGHT_BLUISH_GREY, (0, ry, REAR_BEAM_Z), BEAM_ACROSS_HOLES_Z, "motors",
                     comment="rear cross beam holding both motors"))
    for side in (1, -1):
        for dx in MOTOR_REAR_HOLES_X:
            out.append(Piece("4459.dat", BLACK, (side * (MOTOR_X + dx), ry, REAR_BEAM_Z - 10), PIN_ALONG_Z,
                             "motors"))
    row = castor_row(wheel.radius, ry)
    for x in (40.0, -40.0):
        out.append(Piece("6558.dat", BLUE, (x, ry, REAR_BEAM_Z + 20), PIN_ALONG_Z, "castor"))
    out.append(Piece("39370c01.dat", LIGHT_BLUISH_GREY, (0, ry - row, CASTOR_Z), CASTOR_TURN, "castor", "castor",
                     comment=f"ball castor on its hole row y={row:g}"))
    # wheels
    inner = HUB_FACE_X + 10.0 * spacers
    n = int((inner + wheel.width - 40.0) // 20)
    n = max(k for k in axles if k <= n) if any(k <= n for k in axles) else min(axles)
    for side, name in ((1, "left"), (-1, "right")):
        start = 40.0
        out.append(Piece(axles[n], DARK_BLUISH_GREY, (side * (start + 10 * n), 0, 0), eye, "wheels",
                         comment=f"{name} wheel axle, {n} studs, in the motor hub"))
        for i in range(spacers):
            out.append(Piece("4265a.dat", LIGHT_BLUISH_GREY, (side * (HUB_FACE_X + 5 + 10 * i), 0, 0),
                             rot_y(90 * side), "wheels"))
        x0 = wheel_centre_x(wheel, HUB_FACE_X, spacers)
        turn = rot_y(90 * side)
        if wheel.tyre:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, (side * x0, 0, 0), turn, "wheels", comment=f"{name} rim"))
            out.append(Piece(wheel.tyre, BLACK, (side * x0, 0, 0), turn, "wheels", "tyre", {"side": name}))
        else:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, (side * x0, 0, 0), turn, "wheels", "tyre", {"side": name},
                             comment=f"{name} wheel"))
    # brick on its towers
    out.append(Piece(brick, LIGHT_BLUISH_GREY, layout.brick_origin, eye, "brick", "brick",
                     comment="programmable brick"))
    for side in (1, -1):
        for z, brick_holes in layout.tower_holes.items():
            out.append(Piece("32525.dat", LIGHT_BLUISH_GREY, (side * TOWER_X, layout.tower_centre_y, z), BEAM_STANDING,
                             "towers",
                             comment="standing beam: motor below, brick above"))
            out.append(Piece("6558.dat", BLUE, (side * 100.0, layout.side_hole_y, z), eye, "towers"))
            for y in brick_holes:
                out.append(Piece("6558.dat", BLUE, (side * 100.0, y, z), eye, "towers"))
    return out


# ---- the sensor frame and the sensors on it ------------------------------------------------

#: the sensor frame, flat beams (holes vertical) round the brick: a 15-beam across under each end of the
#: brick (pinned into its bottom holes), a 15-beam along each side on top of their ends, a 13-beam on
#: top of that reaching back, a 15-beam across at the front and one at the back
FRAME_BARS_Z = (-20.0, 220.0)
FRAME_SIDE_X = 140.0
#: the brick's bottom holes the bars are pinned into (x), at the bars' z
FRAME_PINS_X = (40.0, -40.0)
#: (file, x, y of centre, z of centre, along X?, first hole z or x, holes, y top)
FRAME_BEAMS = (
    ("32278.dat", 0.0, -80.0, -20.0, True),     # under the brick's front holes
    ("32278.dat", 0.0, -80.0, 220.0, True),     # under the brick's rear holes
    ("32278.dat", 140.0, -100.0, 80.0, False),  # left side, z -60 .. 220
    ("32278.dat", -140.0, -100.0, 80.0, False),
    ("41239.dat", 140.0, -120.0, 140.0, False),  # left side, upper, z 20 .. 260
    ("41239.dat", -140.0, -120.0, 140.0, False),
    ("32278.dat", 0.0, -80.0, -60.0, True),     # front, under the sides' front ends
    ("32278.dat", 0.0, -100.0, 260.0, True),    # back, under the upper sides' rear ends
)
#: the frame's own pins: (x, y, z) of each vertical friction pin
FRAME_PIN_AT = tuple([(x, -90.0, z) for z in FRAME_BARS_Z for x in FRAME_PINS_X]
                     + [(sx, -90.0, z) for sx in (140.0, -140.0) for z in (-20.0, 220.0, -60.0)]
                     + [(sx, -110.0, z) for sx in (140.0, -140.0) for z in (40.0, 200.0, 260.0)])


def piece_transform(p: Piece) -> np.ndarray:
    """Return the 4x4 transform of piece *p*."""
    t = np.eye(4)
    t[:3, :3] = np.asarray(p.matrix, dtype=float)
    t[:3, 3] = p.pos
    return t


def sensor_frame(dy: float = 0.0) -> tuple[list[Piece], list[tuple[float, float, float, float]]]:
    """Return the frame's pieces and its free holes as (x, z, beam top y, beam bottom y).

    *dy* moves the whole frame up or down with the brick's bottom (0 for the NXT's at y = -90).
    """
    pieces: list[Piece] = []
    holes = []
    taken = {(x, z) for x, _, z in FRAME_PIN_AT}
    for file, x, y, z, across in FRAME_BEAMS:
        y += dy
        n = 15 if file == "32278.dat" else 13
        pieces.append(Piece(file, LIGHT_BLUISH_GREY, (x, y, z), BEAM_FLAT_ACROSS if across else np.eye(3), "frame",
                            comment="flat beam of the sensor frame"))
        for k in range(n):
            off = 20.0 * (k - (n - 1) / 2)
            hx, hz = (x + off, z) if across else (x, z + off)
            if (hx, hz) in taken:
                continue
            holes.append((hx, hz, y - 10, y + 10))
    for x, y, z in FRAME_PIN_AT:
        pieces.append(Piece("4459.dat", BLACK, (x, y + dy, z), PIN_ALONG_Y, "frame"))
    return pieces, holes


#: the pin holes (their z in the part's frame, running along its X) that a sensor can turn on
SENSOR_PIN_HOLES_Z = {"55969.dat": (20.0, 0.0, -20.0), "95654.dat": (20.0, -20.0), "95650.dat": (20.0, -20.0)}


def sensor_turn(theta: float, roll: int) -> np.ndarray:
    """Return the rotation that makes a sensor face bearing *theta* (rad) with its pin holes vertical.

    The sensor's face looks along its own -Z; its pin holes run along its own X, turned onto +Y
    (roll 1) or -Y (roll -1). Bearing 0 is ahead (-Z), counter-clockwise toward the left (+X).
    """
    d = np.array([math.sin(theta), 0.0, -math.cos(theta)])
    x_img = np.array([0.0, float(roll), 0.0])
    z_img = -d
    y_img = np.cross(z_img, x_img)
    return np.column_stack([x_img, y_img, z_img])


def face_bearing(face: np.ndarray, centre_z: float = 0.0) -> float:
    """Return the bearing (rad, [0, 2 pi)) of an LDraw point seen from the turning centre, on the
    model's Z axis at *centre_z* (the origin by default)."""
    return math.atan2(face[0], -(face[2] - centre_z)) % (2 * math.pi)


def bearing_error(built: float, theta: float) -> float:
    """Return how far (rad, [0, pi]) bearing *built* lies from bearing *theta*; inf where *built*
    is NaN (no place found)."""
    if math.isnan(built):
        return math.inf
    return abs((built - theta + math.pi) % (2 * math.pi) - math.pi)


def mount_sensors(lib: str, chassis: list[Piece], sensors: list[tuple[str, float, str, tuple]],
                  colour: int = WHITE, dy: float = 0.0) -> tuple[list[Piece], list[float]]:
    """Mount every sensor (see :func:`mount_in_order`), trying a second order when one lands off its bearing.

    The sensors that landed furthest off are mounted first in the second try; the order whose
    worst bearing error is smaller is kept. Only when no order puts every sensor within 4 deg are
    raised mounts tried as well (see :func:`mount_in_order`). Returns (pieces, built bearings in the
    given order).
    """
    best = None
    for raised in (False, True):
        order = list(range(len(sensors)))
        for _ in range(3):
            pieces, built = mount_in_order(lib, chassis, [sensors[k] for k in order], colour=colour, dy=dy,
                                           raised=raised)
            errors = [bearing_error(b, sensors[k][1]) for k, b in zip(order, built)]
            by_input = [0.0] * len(sensors)
            for k, b in zip(order, built):
                by_input[k] = b
            if best is None or max(errors, default=0) < best[0]:
                best = (max(errors, default=0), pieces, by_input)
            if best[0] <= math.radians(4.0):
                break
            order = sorted(order, key=lambda k: -errors[order.index(k)])
        assert best is not None
        if best[0] <= math.radians(4.0):
            break
    assert best is not None
    return best[1], best[2]


#: a raised mount: on the frame's long pin a pin joiner and a second long pin (one stage), the sensor's tab
#: 60 LDU above an ordinary mount's, so its body clears a sensor mounted above the frame beside it; two
#: stages lift it 120 LDU. (file, y of its centre above the beam's top) of each stage's parts
RAISE_STAGE = (("62462.dat", -40.0), ("6558.dat", -70.0))
RAISE_STAGES = (1, 2, 3)


#: a place this near its bearing (rad) is good: one with fewer raising stages is preferred to a nearer one
GOOD_RAD = math.radians(4.0)


def _stages(level: str) -> int:
    return int(level.split()[1][:-1]) if level.startswith("raised") else 0


def raised_parts(stages: int) -> list[tuple[str, float]]:
    """Return (file, y above the beam's top) of the parts of a mount raised by *stages* stages."""
    return [(f, y - 60.0 * k) for k in range(stages) for f, y in RAISE_STAGE]


def _mount_places(holes, used: set[tuple[float, float, float]], hole_z, face_local: np.ndarray, theta: float,
                  raised: bool) -> list[tuple]:
    """Return every way to hang a sensor facing *theta* from a free frame hole, best first.

    Each is (bearing error, -reach, hole x, hole z, pin y, origin, rotation, level, hole top):
    nearest bearing first; among the places within 4 deg, the fewest raising stages first.
    """
    cands = []
    for hx, hz, top, bottom in holes:
        # a long pin: one end in the beam, the sensor's tab on the other, 20 LDU off the beam, so the
        # sensor's body (20 LDU wider than its tab each way) just clears the beam
        levels = [("above", top - 10, top - 30), ("below", bottom + 10, bottom + 30)]
        if raised:
            levels += [(f"raised {k}x above", top - 10, top - 30 - 60.0 * k) for k in RAISE_STAGES]
        for level, pin_y, tab_y in levels:
            if (hx, hz, top) in used:
                continue
            for hzl in hole_z:
                for roll in (1, -1):
                    r = sensor_turn(theta, roll)
                    origin = np.array([hx, tab_y, hz]) - r @ np.array([0.0, 0.0, hzl])
                    face = origin + r @ face_local
                    err = bearing_error(face_bearing(face), theta)
                    cands.append((err, -float(np.hypot(face[0], face[2])), hx, hz, pin_y, origin, r, level, top))
    cands.sort(key=lambda c: (c[0] > GOOD_RAD, _stages(c[7]) if c[0] <= GOOD_RAD else 0, round(c[0], 4), c[1]))
    return cands


def _first_clear_place(lib: str, cands: list[tuple], file: str, colour: int, placed: list[PlacedPart],
                       boxes: list) -> tuple | None:
    """Return the first of *cands* whose sensor, long pin and risers meet none of *placed*, else None.

    The result is (bearing error, hole x, hole z, pin y, origin, rotation, level, the sensor part,
    its pins, hole top).
    """
    for err, _, hx, hz, pin_y, origin, r, level, top in cands:
        t = np.eye(4)
        t[:3, :3], t[:3, 3] = r, origin
        cand = PlacedPart(file, colour, t, 0)
        pin_t = np.eye(4)
        pin_t[:3, :3], pin_t[:3, 3] = PIN_ALONG_Y, (hx, pin_y, hz)
        pin = PlacedPart("6558.dat", BLUE, pin_t, 0)
        riser = []
        if level.startswith("raised"):
            for rfile, ry in raised_parts(_stages(level)):
                rt = np.eye(4)
                rt[:3, :3], rt[:3, 3] = PIN_ALONG_Y, (hx, top + ry, hz)
                riser.append(PlacedPart(rfile, BLUE if rfile == "6558.dat" else LIGHT_BLUISH_GREY, rt, 0))
        if any(overlap_against(lib, q, placed, boxes, OVERLAP_TOL_MM3) for q in [cand, pin] + riser):
            continue
        return (err, hx, hz, pin_y, origin, r, level, cand, [pin] + riser, top)
    return None


def mount_in_order(lib: str, chassis: list[Piece], sensors: list[tuple[str, float, str, tuple]],
                   colour: int = WHITE, tries: int = 150, dy: float = 0.0,
                   raised: bool = False) -> tuple[list[Piece], list[float]]:
    """Hang each sensor on a long pin in the frame, turned to its bearing; return (pieces, built bearings).

    *sensors* holds (name, bearing in rad, part file, facing in the part's frame). For each sensor
    every free frame hole, level (above or below the beam), pin hole of the sensor and roll is
    tried, nearest bearing first, until one whose solid meets no part already placed. With
    *raised*, raised levels are tried too: a pin joiner and a second long pin on the frame's pin
    (:data:`RAISE_STAGE`, once or twice) lift the sensor 60 or 120 LDU above the level "above".
    """
    frame, holes = sensor_frame(dy)
    placed = [PlacedPart(p.file, p.colour, piece_transform(p), 0) for p in chassis + frame]
    out = list(frame)
    boxes = [world_bbox(lib, q) for q in placed]
    used: set[tuple[float, float, float]] = set()
    built = []
    for name, theta, file, facing in sensors:
        face_local = sensor_face_local(lib, file, facing)
        hole_z = SENSOR_PIN_HOLES_Z.get(file, (20.0, 0.0, -20.0))
        cands = _mount_places(holes, used, hole_z, face_local, theta, raised)
        chosen = _first_clear_place(lib, cands[:tries], file, colour, placed, boxes)
        if chosen is None:
            built.append(float("nan"))
            continue
        err, hx, hz, pin_y, origin, r, level, cand, pins, top = chosen
        used.add((hx, hz, top))
        placed += [cand] + pins
        boxes += [world_bbox(lib, q) for q in [cand] + pins]
        face = origin + r @ face_local
        built.append(face_bearing(face))
        stack = " (on pin joiners and long pins)" if level.startswith("raised") else ""
        for q in pins:
            out.append(Piece(q.file, q.colour, as_xyz(q.transform[:3, 3]), PIN_ALONG_Y, "sensors"))
        out.append(Piece(file, colour, as_xyz(origin), r, "sensors", "sensor",
                         {"name": name.replace(" ", ""), "bearing": f"{math.degrees(theta):.2f}"},
                         f"{name}: on a long pin {level} the frame{stack}, turned to face "
                         f"{math.degrees(theta):.1f} deg"))
    return out, built
