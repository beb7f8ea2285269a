"""The geared drive variant of the EV3 chassis: the wheel on its own axle, driven through a gear pair.

The direct drive puts each wheel on an axle in its motor's hub. The geared variant (EV3 large
motor) adds, on each side, a 15-hole beam lying along the robot (holes across, along X) between
the motor's side face and the standing tower beam, held by the two long pins that already join the
motor's side holes (z 140 and 180, at the hub's height) to the tower. The beam's holes run on at
the hub's height to the front of the motor:

* an axle in the motor hub passes through the beam's hole at z = 0 and carries the driver gear
  outside the beam;
* the wheel axle turns in the beam's hole ``DISTANCE_LDU`` in front of the hub (two studs, the
  pitch radii's sum of a 12- and a 20-tooth double bevel gear: (12 + 20) / 16 = 2 studs) and
  carries the driven gear beside the driver, then the half bushes and the wheel.

Both axles sit at the hub's height, so the wheel radius must clear the larger gear from the floor
(``min_wheel_radius_ldu``). A gear ratio G (motor turns per wheel turn) divides the wheel's top
speed by G and the robot's inertia reflected onto the motor by G squared:
``tau = (J_motor + J_robot / G^2) * w0 / T_stall``.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from circuitc.lego.chassis import BLACK, LIGHT_BLUISH_GREY, Piece, WheelParts, rot_y, rot_z, wheel_centre_x

#: the side beam's inner face (the motor's side face at its side holes) and its centre (LDU)
SIDE_BEAM_X = 100.0
#: the side beam lies along Z with its holes along X
SIDE_BEAM_TURN = rot_z(90)
#: its centre along Z: 15 holes from z = -80 to 200, taking the tower pins at 140 and 180
SIDE_BEAM_Z = 60.0
#: the gears sit outside the side beam, their centre plane here (LDU)
GEAR_X = 120.0
#: where the wheel's spacers start, outside the gears
GEARED_HUB_FACE_X = 130.0
#: the motor axle: 4 studs from x = 50, through the hub and the side beam to the driver gear
MOTOR_AXLE_STUDS = 4
MOTOR_AXLE_X0 = 50.0
#: the wheel axle starts at the side beam's inner face
WHEEL_AXLE_X0 = 90.0


@dataclass(frozen=True)
class GearVariant:
    """A gear pair of the geared drive: driver on the motor, driven on the wheel axle."""

    driver: str          # LDraw file
    driver_teeth: int
    driven: str
    driven_teeth: int
    outer_radius_ldu: float   # the larger gear's outer radius (its teeth' tips)

    @property
    def ratio(self) -> Fraction:
        """Return motor turns per wheel turn (driven teeth / driver teeth)."""
        return Fraction(self.driven_teeth, self.driver_teeth)

    @property
    def distance_ldu(self) -> float:
        """Return the axles' distance: the pitch radii's sum (teeth / 16 studs each, 20 LDU a stud)."""
        return (self.driver_teeth + self.driven_teeth) * 1.25


#: the variants the chassis holds: the side beam's holes are 20 LDU apart, so the pair's distance
#: must be a whole number of studs; these two clear the floor under any wheel of the NXT/EV3 range
VARIANTS = (GearVariant("32270.dat", 12, "32269.dat", 20, 27.0),    # 5:3 reduction
            GearVariant("32269.dat", 20, "32270.dat", 12, 27.0))    # 3:5 step-up


def min_wheel_radius_ldu(variant: GearVariant) -> float:
    """Return the least tyre radius (LDU) that keeps *variant*'s larger gear off the floor (1 mm clear)."""
    return variant.outer_radius_ldu + 2.5


def geared_wheels(wheel: WheelParts, spacers: int, axles: dict[int, str], variant: GearVariant) -> list[Piece]:
    """Return the pieces of the geared drive on both sides (step ``wheels``), replacing the direct drive's.

    *spacers* half bushes sit between the driven gear and the wheel; each wheel's centre is
    :func:`~circuitc.lego.chassis.wheel_centre_x` of ``GEARED_HUB_FACE_X`` from the middle.
    """
    out: list[Piece] = []
    eye = np.eye(3)
    ahead = -variant.distance_ldu
    inner = GEARED_HUB_FACE_X + 10.0 * spacers
    reach = int((inner + wheel.width - WHEEL_AXLE_X0) // 20)
    n = max((k for k in axles if k <= reach), default=min(axles))
    for side, name in ((1, "left"), (-1, "right")):
        turn = rot_y(90 * side)
        out.append(Piece("32278.dat", LIGHT_BLUISH_GREY, (side * SIDE_BEAM_X, 0, SIDE_BEAM_Z), SIDE_BEAM_TURN, "wheels",
                         comment=f"{name} gear beam on the tower pins, carrying the wheel axle"))
        out.append(Piece(axles[MOTOR_AXLE_STUDS], BLACK, (side * (MOTOR_AXLE_X0 + 10 * MOTOR_AXLE_STUDS), 0, 0), eye,
                         "wheels", comment=f"{name} motor axle, in the hub and through the gear beam"))
        out.append(Piece(variant.driver, BLACK if variant.driver_teeth != 20 else LIGHT_BLUISH_GREY,
                         (side * GEAR_X, 0, 0), turn, "wheels", comment=f"{name} driver gear, {variant.driver_teeth} teeth"))
        out.append(Piece(axles[n], BLACK, (side * (WHEEL_AXLE_X0 + 10 * n), 0, ahead), eye, "wheels",
                         comment=f"{name} wheel axle, {n} studs, turning in the gear beam"))
        out.append(Piece(variant.driven, BLACK if variant.driven_teeth != 20 else LIGHT_BLUISH_GREY,
                         (side * GEAR_X, 0, ahead), turn, "wheels", comment=f"{name} driven gear, {variant.driven_teeth} teeth"))
        for i in range(spacers):
            out.append(Piece("4265a.dat", LIGHT_BLUISH_GREY, (side * (GEARED_HUB_FACE_X + 5 + 10 * i), 0, ahead),
                             turn, "wheels"))
        x0 = wheel_centre_x(wheel, GEARED_HUB_FACE_X, spacers)
        if wheel.tyre:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, (side * x0, 0, ahead), turn, "wheels", comment=f"{name} rim"))
            out.append(Piece(wheel.tyre, BLACK, (side * x0, 0, ahead), turn, "wheels", "tyre", {"side": name}))
        else:
            out.append(Piece(wheel.rim, LIGHT_BLUISH_GREY, (side * x0, 0, ahead), turn, "wheels", "tyre", {"side": name},
                             comment=f"{name} wheel"))
    return out


def drive_options(kit: str, wheel: WheelParts) -> list[GearVariant | None]:
    """Return the drives the chassis of *kit* holds for *wheel*: direct (None) first, then the gear pairs.

    Only the EV3 large motor has side holes at its hub's height; a gear pair is offered when the
    tyre keeps its larger gear off the floor.
    """
    if kit != "ev3":
        return [None]
    return [None] + [v for v in VARIANTS if wheel.radius >= min_wheel_radius_ldu(v)]


def choose_drive(options: list[GearVariant | None], top_rad_s: float, radius_m: float, target_m_s: float,
                 base_fits: dict[GearVariant | None, bool]) -> GearVariant | None:
    """Return the drive whose top speed reaches *target_m_s* with the least to spare.

    *top_rad_s* is the motor's no-load speed, *radius_m* the built tyre's radius; a gear pair
    divides the wheel's speed by its ratio. The firmware scales the motor commands down to the
    evolved top speed, so the least spare keeps the most of the command's resolution and the
    motor's torque. A drive whose chassis cannot hold the evolved wheel base (*base_fits* False)
    is taken only when no other reaches the speed; when none reaches it, the fastest is taken.
    """
    def top(v):
        return top_rad_s * radius_m / (float(v.ratio) if v else 1.0)

    reach = [v for v in options if top(v) >= target_m_s]
    fitting = [v for v in reach if base_fits.get(v, True)]
    if fitting or reach:
        return min(fitting or reach, key=lambda v: top(v))
    return max(options, key=top)


#: the words of the geared drive's build step
GEARED_WHEELS_STEP = ("Lay a 15-hole beam along each motor's side, two of its holes on the motor's side holes (the "
                      "towers' long pins go through both); push an axle into each motor hub through the beam and put "
                      "the driver gear on it; put the wheel axle in the beam's hole two studs ahead, then the driven "
                      "gear, the half bushes and the wheel.")


def geared_steps(steps: tuple[tuple[str, ...], ...]) -> tuple[tuple[str, ...], ...]:
    """Return *steps* with the wheels step's words for the geared drive."""
    return tuple((name, GEARED_WHEELS_STEP if name == "wheels" else words, *view) for name, words, *view in steps)
