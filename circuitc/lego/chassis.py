"""A chassis designed from real connection points, in LDraw coordinates (LDU; -Y up, facing -Z, left +X).

The design (for the studless NXT kit, whose motor, brick and sensor geometry it is measured on):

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
#: the motor turned over about its output axis (X): bulk above the hub, body running back
MOTOR_TURNED = rot_x(180)
#: outer face of a motor's hub and of the side holes it has at y = +20 (motor frame turned over)
HUB_FACE_X = MOTOR_X + 30.0
#: the motor side holes used (turned over): below the axle, toward the back
MOTOR_SIDE_HOLES = ((20.0, 140.0), (20.0, 180.0))
#: the motor rear-face holes (x offsets from the hub centre) at y = 0, z = 210, running forward
MOTOR_REAR_HOLES_X = (0.0, 20.0)
#: the brick's bottom and its centre along Z; the brick side holes used, world (y, z)
BRICK_Y, BRICK_Z = -90.0, 100.0
BRICK_TOWER_HOLES = {140.0: (-140.0, -160.0, -180.0), 180.0: (-180.0,)}
#: standing beams at X = +-TOWER_X (outside the motors' wide bodies), 11 holes from y = 20 up to -180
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


def castor_row(radius: float) -> float:
    """Return the castor hole row (its own y) whose ball comes nearest a floor *radius* below the axle."""
    return min(CASTOR_ROWS, key=lambda row: (abs(-row + CASTOR_BALL_Y - radius), row))


def nxt_chassis(wheel: WheelParts, spacers: int, axles: dict[int, str], motor: str = "53787.dat",
                brick: str = "53788.dat") -> list[Piece]:
    """Return the NXT chassis: motors, rear beam, castor, brick on its towers, wheels on their axles.

    *spacers* half bushes sit between each hub and its wheel; *axles* maps axle lengths (studs)
    to their files. The wheel base is then ``2 * (HUB_FACE_X + 10 * spacers) + wheel.width`` LDU.
    """
    out: list[Piece] = []
    eye = np.eye(3)
    for side, name in ((1, "left"), (-1, "right")):
        out.append(Piece(motor, DARK_BLUISH_GREY, (side * MOTOR_X, 0, 0), MOTOR_TURNED, "motors",
                         "motor", {"side": name}, f"{name} motor"))
    out.append(Piece("41239.dat", LIGHT_BLUISH_GREY, (0, 0, REAR_BEAM_Z), BEAM_ACROSS_HOLES_Z, "motors",
                     comment="rear cross beam holding both motors"))
    for side in (1, -1):
        for dx in MOTOR_REAR_HOLES_X:
            out.append(Piece("4459.dat", BLACK, (side * (MOTOR_X + dx), 0, REAR_BEAM_Z - 10), PIN_ALONG_Z, "motors"))
    row = castor_row(wheel.radius)
    for x in (40.0, -40.0):
        out.append(Piece("6558.dat", BLUE, (x, 0, REAR_BEAM_Z + 20), PIN_ALONG_Z, "castor"))
    out.append(Piece("39370c01.dat", LIGHT_BLUISH_GREY, (0, -row, CASTOR_Z), CASTOR_TURN, "castor", "castor",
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
        x0 = inner - wheel.z_lo
        turn = rot_y(90 * side)
        if wheel.tyre:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, (side * x0, 0, 0), turn, "wheels", comment=f"{name} rim"))
            out.append(Piece(wheel.tyre, BLACK, (side * x0, 0, 0), turn, "wheels", "tyre", {"side": name}))
        else:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, (side * x0, 0, 0), turn, "wheels", "tyre", {"side": name},
                             comment=f"{name} wheel"))
    # brick on its towers
    out.append(Piece(brick, LIGHT_BLUISH_GREY, (0, BRICK_Y, BRICK_Z), eye, "brick", "brick",
                     comment="programmable brick"))
    for side in (1, -1):
        for z, brick_holes in BRICK_TOWER_HOLES.items():
            out.append(Piece("32525.dat", LIGHT_BLUISH_GREY, (side * TOWER_X, -80, z), BEAM_STANDING, "towers",
                             comment="standing beam: motor below, brick above"))
            out.append(Piece("6558.dat", BLUE, (side * 100.0, 20, z), eye, "towers"))
            for y in brick_holes:
                out.append(Piece("6558.dat", BLUE, (side * 100.0, y, z), eye, "towers"))
    return out
