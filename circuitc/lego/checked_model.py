"""The checked LDraw model of a build: the chassis of :mod:`circuitc.lego.chassis` (NXT, EV3) or
:mod:`circuitc.lego.rcx_chassis` (RCX) for a plan.

:func:`build_checked_model` picks the wheel and the half-bush spacers for the plan's wheel and
wheel base, the direct drive of the kit's motor, mounts the sensors, writes the model in LDraw
STEP order with each part's role and kit colour, runs the checker on it and returns the model
text and the report; the plan's built body is then the measured one (wheel base, wheel radius,
body size from the parts' real geometry).
"""

from __future__ import annotations

import dataclasses
import math

from circuitc.body import BOUNDS, BodyPlan, check_body_plan
from circuitc.errors import CircuitcError
from circuitc.lego.catalog import Catalog, Motor, Wheel
from circuitc.lego.chassis import (
    EV3_LAYOUT,
    HUB_FACE_X,
    NXT_LAYOUT,
    Layout,
    Piece,
    WheelParts,
    mount_sensors,
    nxt_chassis,
    spacers_for,
)
from circuitc.lego.check import BEARING_TOL_DEG, CheckReport, check_model
from circuitc.lego.library import part_geometry
from circuitc.lego.model import parse_model
from circuitc.lego.rcx_chassis import MOTOR_X_CHOICES, mount_rcx_sensors, rcx_chassis, wheel_base_ldu
from circuitc.lego.geared import (
    GEARED_HUB_FACE_X,
    GearVariant,
    choose_drive,
    drive_options,
    geared_steps,
    geared_wheels,
)
from circuitc.lego.snap import EVOLVED_TOP_WHEEL_SPEED, BuildPlan, Deviation, Drive, GearPair

#: the kits with a designed chassis: their layout and the motor it is measured on
LAYOUTS: dict[str, tuple[Layout, str]] = {"nxt": (NXT_LAYOUT, "53787.dat"), "ev3": (EV3_LAYOUT, "95658.dat")}
#: the RCX chassis is designed round the 9V mini-motor
RCX_MOTOR = "71427.dat"

#: the motor's hub reaches 11.6 mm below the axle: smaller wheels drag it (and miss the castor)
MIN_NXT_WHEEL_RADIUS_MM = 15.0
#: a larger tyre's top reaches the sensor frame's front bar
MAX_NXT_WHEEL_RADIUS_MM = 25.0
#: at most this many half bushes between hub and wheel
MAX_SPACERS = 4
#: the RCX's wheels, on the mini-motor's output axle (20 LDU long) with its bottom 33 LDU below the axle:
#: a smaller tyre leaves the motor on the floor, a larger wheel's hub is recessed beyond the axle's reach
RCX_WHEEL_RADIUS_MM = (15.0, 22.0)
#: the order the steps are built in, and what each adds ({brick}: the brick's short name)
STEPS = (("motors", "Join the two motors with the rear cross beam and four friction pins."),
         ("castor", "Pin the ball castor behind the cross beam with two long pins.", "back"),
         ("wheels", "Push an axle into each motor hub, then the half bushes and the wheel."),
         ("brick", "Lay the {brick} on top of the motors."),
         ("towers", "Fasten the {brick} on each side with two standing beams and long pins: one into the motor, "
                    "the rest into the {brick}'s side holes."),
         ("frame", "Pin the sensor frame of flat beams under the {brick}: a beam across under each end, two along "
                   "each side, one across at the front and one at the back."),
         ("sensors", "Put each sensor on its long pin in the frame and turn it to face the bearing the sheet "
                     "gives."))


def wheel_parts(lib: str, wheel: Wheel) -> WheelParts:
    """Return the placed shape of catalog *wheel*, measured from its LDraw parts."""
    rim = wheel.assembly or wheel.rim.file
    lo, hi = part_geometry(lib, rim).bbox
    zlo, zhi, r = float(lo[2]), float(hi[2]), float(hi[1] - lo[1]) / 2
    tyre = None if wheel.assembly else wheel.tyre.file
    if tyre:
        tlo, thi = part_geometry(lib, tyre).bbox
        zlo, zhi, r = min(zlo, float(tlo[2])), max(zhi, float(thi[2])), float(thi[1] - tlo[1]) / 2
    return WheelParts(rim, tyre, zlo, zhi, r)


RCX_STEPS = (("brick", "Start with the RCX, its bottom up.", "bottom"),
             ("motors", "Press the two mini-motors into the RCX's bottom, crosswise, each output axle out to its "
                        "side.", "bottom"),
             ("wheels", "Push a wheel onto each motor's output axle.", "bottom"),
             ("castor", "Press the Technic brick (or two) under the RCX's last stud row and pin the ball castor "
                        "behind it with two long pins.", "bottom"),
             ("frame", "Turn the RCX over and build the sensor frame on its top: a 1 x 16 Technic brick across "
                       "each of the two rear stud rows, a 1 x 14 along each side on their ends, a 1 x 16 across "
                       "the front."),
             ("sensors", "Press a Technic brick 1 x 1 onto the frame stud the sheet gives, each sensor onto it by "
                         "the stud the sheet gives, and turn the pair to face the sensor's bearing."))


def model_text(pieces: list[Piece], title: str, note: str, loose: list[tuple[str, int, str]],
               brick: str = "NXT", steps=STEPS) -> str:
    """Return the LDraw model of *pieces* as a multi-part document, with a header and the loose parts noted.

    The main model (``0 FILE model.ldr``) places one submodel per build step, in STEP order; each
    submodel (``0 FILE NN-step.ldr``) holds that sub-assembly's parts in the robot's own frame, so
    it is placed at the origin. *steps* are (name, words) or (name, words, viewpoint): a step seen
    best from elsewhere than LeoCAD's home view (``back``, ``bottom``) says so in a ``0 // view:``
    line after its ``0 // step:`` line.
    """
    lines = ["0 FILE model.ldr", f"0 {title}", "0 Name: model.ldr", "0 Author: circuitc build-sheet", f"0 // {note}",
             "0 // Parts from the LDraw parts library, licensed CC BY 4.0 by LDraw.org",
             "0 // Units: LDU (1 LDU = 0.4 mm); the robot faces -Z, -Y is up, its left is +X"]
    subs: list[str] = []
    number = 0
    for step, words, *view in steps:
        group = [p for p in pieces if p.step == step]
        if not group:
            continue
        number += 1
        name = f"{number:02d}-{step}.ldr"
        lines += [f"0 // step: {words.format(brick=brick)}", *(f"0 // view: {v}" for v in view),
                  f"1 16 0 0 0 1 0 0 0 1 0 0 0 1 {name}", "0 STEP"]
        subs += ["0 NOFILE", f"0 FILE {name}", f"0 {title}: {step}", f"0 Name: {name}",
                 "0 Author: circuitc build-sheet"]
        for p in group:
            if p.comment:
                subs.append(f"0 // {p.comment}")
            role = p.role_line()
            if role:
                subs.append(role)
            subs.append(p.line())
    for name, n, reason in loose:
        lines.append(f"0 // loose: {n} x {name}: {reason}")
    return "\n".join(lines + subs + ["0 NOFILE"]) + "\n"


def direct_drive(plan: BuildPlan, motor, wheel: Wheel, gears: GearPair | None = None) -> tuple[Drive, str | None]:
    """Return the drive of *wheel* by *motor* for *plan*, directly or through *gears*, and a warning when it
    is too slow.

    A gear pair of ratio G (motor turns per wheel turn) divides the wheel's top speed by G and the robot's
    inertia seen by the motor by G squared.
    """
    r = wheel.diameter_mm / 2000.0
    ratio = float(gears.ratio) if gears else 1.0
    target = plan.evolved.wheel_radius / 100.0 * EVOLVED_TOP_WHEEL_SPEED
    top = motor.no_load_rad_s / ratio
    load = (plan.mass_g / 1000.0 / 2.0) * r * r
    tau = motor.time_constant(load / ratio ** 2)
    scale = min(1.0, target / (top * r))
    warning = None
    how = f"the {gears.driver.teeth}:{gears.driven.teeth} gear pair" if gears else "direct drive"
    if top * r < target:
        warning = (f"top speed: {how} reaches {top * r * 100:.1f} cm/s, under the evolved {target * 100:.1f} "
                   f"cm/s")
    return Drive(motor, gears, top, scale, tau, max(0.0, plan.evolved.motor_time_constant - tau)), warning


def _drive_words(drive: Drive) -> str:
    g = drive.gears
    return f"geared {g.driver.teeth}:{g.driven.teeth} (ratio {float(g.ratio):.3g})" if g else "direct drive"


def _gear_pair(catalog: Catalog, variant: GearVariant | None) -> GearPair | None:
    if variant is None:
        return None
    by_file = {g.part.file: g for g in catalog.gears}
    return GearPair(by_file[variant.driver], by_file[variant.driven])


def _fit_wheel(plan: BuildPlan, catalog: Catalog, rcx: bool, warnings: list[str]) -> Wheel:
    """Return the catalog wheel the chassis can carry nearest *plan*'s: too large or too small a wheel is
    swapped for the nearest that fits, with a warning appended to *warnings*."""
    low_r, high_r = RCX_WHEEL_RADIUS_MM if rcx else (MIN_NXT_WHEEL_RADIUS_MM, MAX_NXT_WHEEL_RADIUS_MM)
    wheel = plan.wheel
    if wheel.diameter_mm / 2 > high_r:
        smaller = max((w for w in catalog.wheels if w.diameter_mm / 2 <= high_r), key=lambda w: w.diameter_mm)
        why = "has its hub beyond the reach of the mini-motor's output axle" if rcx else "reaches the sensor frame"
        warnings.append(f"wheel radius: the {wheel.lego_size or wheel.id} wheel {why}; built with "
                        f"{smaller.lego_size} ({smaller.radius_cm:.2f} cm)")
        wheel = smaller
    if wheel.diameter_mm / 2 < low_r:
        bigger = min((w for w in catalog.wheels if w.diameter_mm / 2 >= low_r), key=lambda w: w.diameter_mm)
        why = "the mini-motor" if rcx else "the NXT motor's hub"
        warnings.append(f"wheel radius: the {wheel.lego_size or wheel.id} wheel leaves {why} on the "
                        f"floor; built with {bigger.lego_size} ({bigger.radius_cm:.2f} cm)")
        wheel = bigger
    return wheel


def _chassis_motor(plan: BuildPlan, rcx: bool, warnings: list[str]) -> tuple[Motor, str]:
    """Return (motor, its part file): the kit motor the chassis is designed round, with a warning appended to
    *warnings* when the plan chose another."""
    motor_file = RCX_MOTOR if rcx else LAYOUTS[plan.kit.key][1]
    motor = next(m for m in plan.kit.motors if m.part.file == motor_file)
    if plan.drive.motor is not motor:
        warnings.append(f"motor: the chassis is designed for the {motor.part.name}; built with it rather than the "
                        f"{plan.drive.motor.part.name}")
    return motor, motor_file


def _choose_variant(plan: BuildPlan, motor: Motor, wheel: Wheel, shape: WheelParts, want: float, rcx: bool,
                    gears: bool) -> tuple[GearVariant | None, dict[GearVariant | None, float]]:
    """Return (the gear variant to build, None for direct drive; each offered variant's hub face x in LDU)."""
    hub_faces: dict[GearVariant | None, float] = {None: HUB_FACE_X}
    options: list[GearVariant | None] = [None] if rcx or not gears else drive_options(plan.kit.key, shape)
    hub_faces.update({v: GEARED_HUB_FACE_X for v in options if v})
    fits = {v: 0 <= spacers_for(shape, hub_faces[v], want) <= MAX_SPACERS for v in options}
    variant = choose_drive(options, motor.no_load_rad_s, wheel.diameter_mm / 2000.0,
                           plan.evolved.wheel_radius / 100.0 * EVOLVED_TOP_WHEEL_SPEED, fits)
    return variant, hub_faces


@dataclasses.dataclass
class _Chassis:
    """The designed chassis before it is checked: its pieces (sensors mounted), the sensors' built bearings,
    how the wheels are spaced, how the sensors are mounted, and the build steps."""

    pieces: list[Piece]
    built_bearings: list[float]
    spacing: str
    mount_note: str
    steps: tuple


def _rcx_design(plan: BuildPlan, lib: str, shape: WheelParts, want: float, motor_file: str,
                wanted: list) -> _Chassis:
    """Design the RCX chassis with its motors placed nearest half the evolved wheel base *want* (LDU), among the
    placements whose wheel base a body plan allows (with some wheels the narrowest is below its floor). How far
    the base built is off the evolved one is told from the checked model (:func:`_settle_warnings`)."""
    floor_cm = BOUNDS["wheel_base"][0]

    def off(x: float) -> tuple[float, float]:
        return abs(wheel_base_ldu(shape, x) / 2 - want), x

    nearest = min(MOTOR_X_CHOICES, key=off)
    motor_x = min((x for x in MOTOR_X_CHOICES if wheel_base_ldu(shape, x) * 0.04 >= floor_cm - 1e-9), key=off)
    spacing = f"motors {motor_x * 0.4:g} mm either side of the middle, wheels straight on their output axles"
    if nearest != motor_x:
        spacing += (f"; the nearer {wheel_base_ldu(shape, nearest) * 0.04:.2f} cm, motors {nearest * 0.4:g} mm "
                    f"out, is below the {floor_cm:g} cm floor of a body plan")
    pieces = rcx_chassis(shape, motor_x, brick=plan.kit.brick.part.file, motor=motor_file)
    mounted, built_bearings = mount_rcx_sensors(lib, pieces, wanted)
    return _Chassis(pieces + mounted, built_bearings, spacing, "on a Technic brick 1 x 1 on the sensor frame",
                    RCX_STEPS)


def _nxt_design(plan: BuildPlan, catalog: Catalog, lib: str, shape: WheelParts, want: float, motor_file: str,
                variant: GearVariant | None, hub_face: float, wanted: list) -> _Chassis:
    """Design the NXT/EV3 chassis with the half-bush spacers nearest half the evolved wheel base *want* (LDU),
    directly driven or through *variant*'s gears (0 to :data:`MAX_SPACERS` a side; how far the base built is off
    the evolved one is told from the checked model, :func:`_settle_warnings`)."""
    spacers = min(max(spacers_for(shape, hub_face, want), 0), MAX_SPACERS)
    spacing = f"{spacers} half bushes between hub and wheel"
    layout = LAYOUTS[plan.kit.key][0]
    axles = {n: p.file for n, p in catalog.axles.items()}
    pieces = nxt_chassis(shape, spacers, axles, motor=motor_file, brick=plan.kit.brick.part.file, layout=layout)
    if variant:
        pieces = [p for p in pieces if p.step != "wheels"] + geared_wheels(shape, spacers, axles, variant)
        spacing += (f", wheel axle {variant.distance_ldu * 0.4:g} mm ahead of the motor's, driven through "
                    f"{variant.driver_teeth}:{variant.driven_teeth} double bevel gears")
    mounted, built_bearings = mount_sensors(lib, pieces, wanted, dy=layout.frame_dy)
    return _Chassis(pieces + mounted, built_bearings, spacing, "on a long pin in the sensor frame",
                    geared_steps(STEPS) if variant else STEPS)


def _accept_off_bearing(report: CheckReport, off_bearing: list[str], warnings: list[str]) -> None:
    """Take the checker's off-bearing sensor problems out of *report* and append them to *warnings*."""
    for p in off_bearing:
        report.problems.remove(p)
        warnings.append(f"{p.split(':')[0]}: no free place on the frame within {BEARING_TOL_DEG:g} deg of its bearing; "
                        f"built {p.split('its face is at ')[1].split(' and')[0]} (measured in the model)")


def _built_body(report: CheckReport, drive: Drive, warnings: list[str]) -> BodyPlan:
    """Return the body plan measured in the checked model, its body size clipped to the body-plan bounds
    (with a warning appended to *warnings*)."""
    low, high = BOUNDS["body_size"]
    body = min(max(report.body_size_mm / 10, low), high)
    if report.body_size_mm / 10 > high:
        warnings.append(f"body size: measured {report.body_size_mm / 10:.1f} cm, more than the {high:g} cm bound of a "
                        f"body plan; built-body.json and the re-simulation use {high:g} cm")
    built = BodyPlan(motor_time_constant=round(drive.hardware_time_constant + drive.firmware_time_constant, 4),
                     wheel_base=round(report.wheel_base_mm / 10, 4), wheel_radius=round(report.wheel_radius_mm / 10, 4),
                     body_size=math.ceil(body * 1000 - 1e-9) / 1000)
    check_body_plan(built, "built body")
    return built


@dataclasses.dataclass
class _Measured:
    """What the deviations are measured against: the built body, drive, motor, wheel and checker report."""

    built: BodyPlan
    drive: Drive
    motor: Motor
    wheel: Wheel
    report: CheckReport
    spacing: str
    mount_note: str


def _off(built: float, evolved: float) -> bool:
    return abs(built - evolved) / evolved > 0.10


def _body_deviation(d: Deviation, m: _Measured) -> Deviation | None:
    """Return deviation *d* of the wheel base, wheel radius or body size as measured, else None."""
    if d.name == "wheel base":
        return Deviation(d.name, d.unit, d.evolved, m.built.wheel_base, f"measured between the tyres' centres in the "
                         f"model ({m.spacing})", _off(m.built.wheel_base, d.evolved))
    if d.name == "wheel radius":
        return Deviation(d.name, d.unit, d.evolved, m.built.wheel_radius, f"measured tyre, wheel {m.wheel.lego_size}",
                         _off(m.built.wheel_radius, d.evolved))
    if d.name == "body size":
        return Deviation(d.name, d.unit, d.evolved, m.built.body_size, "measured: the disc about the turning centre "
                         "(between the tyres) that holds every vertex of the model", _off(m.built.body_size, d.evolved))
    return None


def _motor_deviation(d: Deviation, m: _Measured) -> Deviation | None:
    """Return deviation *d* of a motor time constant or a top speed as built, else None."""
    drive, motor = m.drive, m.motor
    if d.name == "motor time constant (hardware)":
        return Deviation(d.name, d.unit, d.evolved, drive.hardware_time_constant,
                         f"{motor.part.name}, J w0 / T_stall with the robot's inertia, {_drive_words(drive)}",
                         d.flagged)
    if d.name == "motor time constant (with firmware filter)":
        return Deviation(d.name, d.unit, d.evolved, m.built.motor_time_constant,
                         f"the firmware low-passes each motor command with a {drive.firmware_time_constant:.3f} s "
                         f"filter", _off(m.built.motor_time_constant, d.evolved))
    if d.name.startswith("top speed"):
        top = drive.top_wheel_speed * m.built.wheel_radius
        scaled = d.name.endswith("(with firmware scale)")
        value = top * drive.command_scale if scaled else top
        return Deviation(d.name, d.unit, d.evolved, value,
                         (f"the firmware scales motor commands by {drive.command_scale:.3f}" if scaled else
                          f"no-load {motor.no_load_rpm:g} rpm, {_drive_words(drive)}"),
                         scaled and _off(value, d.evolved))
    return None


def _sensor_deviation(d: Deviation, m: _Measured) -> Deviation | None:
    """Return deviation *d* of a sensor bearing as measured in the model, else None."""
    if not (d.name.startswith("sensor ") and d.name.endswith(" bearing")):
        return None
    key = d.name[len("sensor "):-len(" bearing")].replace(" ", "")
    got = next((s for s in m.report.sensors if s.name == key), None)
    if got is None:
        return None
    built_rev = d.evolved + got.bearing_error / 360.0
    return Deviation(d.name, d.unit, d.evolved, built_rev,
                     f"measured: face at ({got.x_mm:.0f}, {got.y_mm:.0f}) mm, facing {got.facing_deg:.1f} deg, "
                     f"{m.mount_note}", abs(got.bearing_error) > BEARING_TOL_DEG)


def _measured_deviations(plan: BuildPlan, m: _Measured) -> list[Deviation]:
    """Return *plan*'s deviations with the built values measured in the model (others unchanged)."""
    devs = []
    for d in plan.deviations:
        devs.append(_body_deviation(d, m) or _motor_deviation(d, m) or _sensor_deviation(d, m) or d)
    return devs


def _settle_warnings(warnings: list[str], devs: list[Deviation], report: CheckReport, slow: str | None) -> list[str]:
    """Return *warnings* with the size warnings restated from the measured *devs* and only the built top-speed
    warning *slow* kept."""
    high = BOUNDS["body_size"][1]
    for d in devs:
        if d.name in ("wheel base", "body size", "wheel radius"):
            warnings = [w for w in warnings if not w.startswith(f"{d.name}: built")]
        if d.name == "wheel base":  # the draft's stud count and the design's aim give way to the measured base
            warnings = [w for w in warnings if not w.startswith("wheel base")]
        if d.name in ("wheel base", "body size", "wheel radius") and d.flagged and not (
                d.name == "body size" and report.body_size_mm / 10 > high):
            warnings = [w for w in warnings if not w.startswith(d.name)]
            warnings.append(f"{d.name}: built {d.built:.3g} cm (measured in the model) vs evolved {d.evolved:.3g} cm "
                            f"({(d.built / d.evolved - 1) * 100:+.0f} %)")
    return [w for w in warnings if not w.startswith("top speed") or w == slow]


def build_checked_model(plan: BuildPlan, catalog: Catalog, lib: str, title: str,
                        loose: list[tuple[str, int, str]], gears: bool = True) -> tuple[BuildPlan, str, CheckReport]:
    """Design, write and check the model for *plan* (RCX, NXT, EV3); return (measured plan, model text, report).

    A geared drive (*gears* True) whose wheels leave a sensor no place within ``BEARING_TOL_DEG`` of
    its bearing is built again with direct drive, with a warning.

    Raises :class:`CircuitcError` when the checker finds a problem in the model.
    """
    warnings = list(plan.warnings)
    rcx = plan.kit.key == "rcx"
    wheel = _fit_wheel(plan, catalog, rcx, warnings)
    shape = wheel_parts(lib, wheel)
    want = plan.evolved.wheel_base * 25.0 / 2    # half the evolved wheel base in LDU
    motor, motor_file = _chassis_motor(plan, rcx, warnings)
    variant, hub_faces = _choose_variant(plan, motor, wheel, shape, want, rcx, gears)
    drive, slow = direct_drive(plan, motor, wheel, _gear_pair(catalog, variant))
    if slow:
        warnings.append(slow)
    wanted = [(m.terminal.name, m.evolved_position * 2 * math.pi, m.part.part.file, m.part.facing_ldraw)
              for m in plan.sensors]
    if rcx:
        chassis = _rcx_design(plan, lib, shape, want, motor_file, wanted)
    else:
        chassis = _nxt_design(plan, catalog, lib, shape, want, motor_file, variant, hub_faces[variant], wanted)
    for (name, _, _, _), b in zip(wanted, chassis.built_bearings):
        if math.isnan(b) and not variant:
            raise CircuitcError("brain", f"sensor {name}: no free place on the sensor frame for it")
    note = (f"{plan.kit.name}; wheel {wheel.lego_size or wheel.id}, {chassis.spacing}, "
            f"{'geared' if variant else 'direct'} drive by {motor.part.name}")
    text = model_text(chassis.pieces, title, note, loose, plan.kit.brick.key.upper(), chassis.steps)
    report = check_model(lib, parse_model(text, "model.ldr"), catalog.sensor_facings())
    off_bearing = [p for p in report.problems if p.startswith("sensor ") and "stated bearing" in p]
    if variant and (off_bearing or any(math.isnan(b) for b in chassis.built_bearings)):
        why = (f"gear ratio: the {variant.driver_teeth}:{variant.driven_teeth} geared drive's wheels leave a sensor no "
               f"place within {BEARING_TOL_DEG:g} deg of its bearing; built with direct drive")
        return build_checked_model(dataclasses.replace(plan, warnings=plan.warnings + (why,)), catalog, lib, title,
                                   loose, gears=False)
    _accept_off_bearing(report, off_bearing, warnings)
    if not report.ok:
        raise CircuitcError("model.ldr", "the built model fails the build check: " + "; ".join(report.problems))
    built = _built_body(report, drive, warnings)
    devs = _measured_deviations(plan, _Measured(built, drive, motor, wheel, report, chassis.spacing,
                                                chassis.mount_note))
    warnings = _settle_warnings(warnings, devs, report, slow)
    measured = dataclasses.replace(plan, built=built, wheel=wheel, drive=drive, deviations=tuple(devs),
                                   warnings=tuple(warnings))
    return measured, text, report
