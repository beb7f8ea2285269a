"""Snapping an evolved body plan to LEGO parts of one kit.

The robot is laid out in the body frame (millimetres; x ahead, y to the left, z up, origin on the
floor under the middle of the wheel axle, which is the robot's turning centre):

* **wheels** -- the catalog wheel whose radius is nearest the evolved one (among wheels that keep
  the radius within the body bounds), centred at y = +-wheel_base/2;
* **wheel base** -- a whole number of studs (8 mm): a wheel slides along its axle in half-stud
  steps (half bushes), so its centre can sit on a 4 mm grid either side, i.e. the base on an
  8 mm grid; at least as wide as two motors side by side need;
* **chassis** -- a ladder frame: two Technic beams on edge (holes across the robot) inboard of the
  wheels, joined by cross axles; the beam length (odd, so a hole sits on the axle line) is the
  shortest that carries the brick and motors, lengthened while that brings the robot's
  footprint closer to the evolved body size; a ball castor under each end;
* **drive** -- each wheel is driven by one kit motor, directly or through one pair of Technic
  gears on parallel axles (the motor axle straight above the wheel axle, held by a short beam
  standing on the side beam) (spur with spur, double bevel with double bevel, (z1 + z2)/16 a whole
  number of studs); the motor and ratio chosen make the top speed reach at least the evolved
  top speed with as little to spare as possible, and the firmware scales its commands down by
  the rest;
* **sensors** -- each sensor the brain reads sits on top of the brick with its face where the
  ray at its evolved bearing leaves the robot's footprint rectangle (snapped to a hole, an 8 mm
  grid along that edge), its body reaching inward, turned by hand to face the evolved bearing;
  sensors whose outlines would overlap are stacked one level up.

The built body's ``body_size`` is the diameter of the smallest circle about the turning centre
that holds the whole footprint (wheels, chassis, brick, motors, sensors): that is the
collision disc a simulator should use for the built robot.

The motor time constant: a LEGO motor reaches speed in milliseconds (``tau = J w0 / T_stall``
with the robot's mass reflected through the gearing), far below the 0.5 s lower bound of the
body plan. The sheet therefore asks the firmware to low-pass each motor command with a
first-order filter whose time constant makes up the difference; the built body records the
resulting time constant and says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

from circuitc.body import BOUNDS, BodyPlan, check_body_plan
from circuitc.lego.catalog import STUD_MM, Catalog, Gear, Kit, Motor, SensorPart, Wheel, load_catalog
from circuitc.lego.check import CheckReport
from circuitc.errors import CircuitcError
from circuitc.tree.ast import Sensor, SensorKind
from sim.bodies import LEGO_MAX_WHEEL_SPEED

#: top wheel speed the evolved body was simulated with (rad/s)
EVOLVED_TOP_WHEEL_SPEED = LEGO_MAX_WHEEL_SPEED
#: clearance between a wheel and the chassis beam: one half bush (mm)
WHEEL_GAP_MM = 4.0
#: thickness of a Technic beam (mm)
BEAM_MM = 8.0
#: mass of beams, axles, pins, gears, castors and cables, roughly (g)
STRUCTURE_MASS_G = 120.0
#: height of one sensor stacking level (mm): a brick plus a plate
SENSOR_LEVEL_MM = 12.8
#: a relative deviation past which a parameter is flagged
FLAG_RELATIVE = 0.10
#: a sensor bearing deviation past which it is flagged (revolutions; 0.02 = 7.2 degrees)
FLAG_POSITION = 0.02


@dataclass(frozen=True)
class Deviation:
    """One parameter, evolved against built: value, unit and a note on how it was built."""

    name: str
    unit: str
    evolved: float
    built: float
    note: str = ""
    flagged: bool = False

    @property
    def difference(self) -> float:
        """Return built minus evolved."""
        return self.built - self.evolved

    @property
    def relative(self) -> float | None:
        """Return the difference relative to the evolved value (None when that is 0)."""
        return None if self.evolved == 0 else self.difference / self.evolved


@dataclass(frozen=True)
class GearPair:
    """A gear pair from the motor axle (driver) to the wheel axle (driven)."""

    driver: Gear
    driven: Gear

    @property
    def ratio(self) -> Fraction:
        """Return motor turns per wheel turn (driven teeth / driver teeth)."""
        return Fraction(self.driven.teeth, self.driver.teeth)

    @property
    def distance_studs(self) -> int:
        """Return the distance between the two axles in studs."""
        return (self.driver.teeth + self.driven.teeth) // 16


@dataclass(frozen=True)
class Drive:
    """The drive train of each wheel: motor, optional gear pair, speeds and time constants."""

    motor: Motor
    gears: GearPair | None
    top_wheel_speed: float          # rad/s at the wheel, motor at no load and full power
    command_scale: float            # firmware factor on motor commands (<= 1)
    hardware_time_constant: float   # s, motor with the robot's inertia
    firmware_time_constant: float   # s, the command filter the firmware adds

    @property
    def ratio(self) -> Fraction:
        """Return motor turns per wheel turn (1 for direct drive)."""
        return self.gears.ratio if self.gears else Fraction(1)


@dataclass(frozen=True)
class Box:
    """An oriented rectangle in the top view (mm): centre, length along *angle*, width across."""

    x: float
    y: float
    length: float
    width: float
    angle: float = 0.0

    def corners(self) -> list[tuple[float, float]]:
        """Return the four corners, counter-clockwise."""
        c, s = math.cos(self.angle), math.sin(self.angle)
        hl, hw = self.length / 2, self.width / 2
        return [(self.x + c * dx - s * dy, self.y + s * dx + c * dy)
                for dx, dy in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]

    def overlaps(self, other: "Box") -> bool:
        """Return True if this rectangle and *other* overlap (separating axis test)."""
        for box in (self, other):
            for axis_angle in (box.angle, box.angle + math.pi / 2):
                ax, ay = math.cos(axis_angle), math.sin(axis_angle)
                p = [x * ax + y * ay for x, y in self.corners()]
                q = [x * ax + y * ay for x, y in other.corners()]
                if max(p) <= min(q) + 1e-9 or max(q) <= min(p) + 1e-9:
                    return False
        return True


@dataclass(frozen=True)
class MountedSensor:
    """A sensor the brain reads, as built: part, mount point, facing, level and port."""

    terminal: Sensor
    part: SensorPart
    evolved_position: float     # revolutions CCW from the heading
    mount_x: float              # mm
    mount_y: float              # mm
    direction: float            # rad, the way it faces (the evolved bearing)
    level: int                  # 0 = on the brick; each level SENSOR_LEVEL_MM higher
    port: str                   # "1" or "2.3" (brick port 2, multiplexer channel 3)

    @property
    def built_position(self) -> float:
        """Return the bearing of the mount point in revolutions [0, 1)."""
        return (math.atan2(self.mount_y, self.mount_x) / (2 * math.pi)) % 1.0

    @property
    def position_error(self) -> float:
        """Return built minus evolved bearing, wrapped to [-0.5, 0.5) revolutions."""
        return (self.built_position - self.evolved_position + 0.5) % 1.0 - 0.5

    @property
    def outline(self) -> Box:
        """Return the sensor's outline in the top view: its face at the mount point, its body
        reaching inward (over the brick)."""
        depth, width = self.part.outline_mm[0], self.part.outline_mm[1]
        return Box(self.mount_x - depth / 2 * math.cos(self.direction),
                   self.mount_y - depth / 2 * math.sin(self.direction), depth, width, self.direction)


@dataclass(frozen=True)
class BuildPlan:
    """Everything the sheet, the BOM, the LDraw model and the drawing need about one build."""

    kit: Kit
    evolved: BodyPlan
    built: BodyPlan
    wheel: Wheel
    wheel_base_studs: int
    chassis_holes: int          # length of each side beam in holes
    chassis_width_mm: float     # outer faces of the two side beams
    cross_axle_studs: int
    wheel_axle_studs: int
    drive: Drive
    sensors: tuple[MountedSensor, ...]
    multiplexers: int
    mass_g: float
    deviations: tuple[Deviation, ...]
    warnings: tuple[str, ...] = field(default=())
    model: str = ""             # the checked LDraw model, where the kit has a checked design
    check: CheckReport | None = None   # its check
    library: str = ""           # the LDraw library it was checked against

    # ---- geometry shared by the drawing and the LDraw model ----
    @property
    def side_beam_y(self) -> float:
        """Return |y| of the side beams' centre planes (mm)."""
        return self.chassis_width_mm / 2 - BEAM_MM / 2

    @property
    def chassis_length_mm(self) -> float:
        """Return the length of the side beams (mm)."""
        return self.chassis_holes * STUD_MM

    def wheel_boxes(self) -> list[Box]:
        """Return the two wheels' outlines (left, right)."""
        b = self.wheel_base_studs * STUD_MM / 2
        return [Box(0.0, s * b, self.wheel.diameter_mm, self.wheel.width_mm) for s in (1, -1)]

    def motor_boxes(self) -> list[Box]:
        """Return the two motors' outlines (left, right): inboard of the side beams, centred
        over the wheel axle (a gear pair stacks the motor axle above the wheel axle)."""
        length, width = self.drive.motor.outline_mm[0], self.drive.motor.outline_mm[1]
        y = self.side_beam_y - BEAM_MM / 2 - width / 2
        return [Box(0.0, s * y, length, width) for s in (1, -1)]

    def motor_axle_height_mm(self) -> float:
        """Return the height of the motor's output axle above the floor (mm)."""
        lift = self.drive.gears.distance_studs * STUD_MM if self.drive.gears else 0.0
        return self.wheel.diameter_mm / 2 + lift

    def chassis_boxes(self) -> list[Box]:
        """Return the two side beams' outlines (left, right)."""
        return [Box(0.0, s * self.side_beam_y, self.chassis_length_mm, BEAM_MM) for s in (1, -1)]

    def brick_box(self) -> Box:
        """Return the programmable brick's outline (centred over the axle)."""
        length, width = self.kit.brick.outline_mm[0], self.kit.brick.outline_mm[1]
        return Box(0.0, 0.0, length, width)

    def castor_boxes(self) -> list[Box]:
        """Return the two ball castors' outlines (front, back)."""
        x = self.chassis_length_mm / 2 - 1.5 * STUD_MM
        return [Box(s * x, 0.0, 3 * STUD_MM, 5 * STUD_MM) for s in (1, -1)]

    def footprint_boxes(self) -> list[Box]:
        """Return every outline that makes up the robot's footprint, sensors included."""
        return (self.wheel_boxes() + self.chassis_boxes() + self.motor_boxes() + [self.brick_box()]
                + self.castor_boxes() + [s.outline for s in self.sensors])

    @property
    def uses_multiplexer(self) -> bool:
        """True when some sensors go through a multiplexer."""
        return self.multiplexers > 0


def _dev(name, unit, evolved, built, note="", flag_at=FLAG_RELATIVE) -> Deviation:
    rel = abs(built - evolved) / abs(evolved) if evolved else 0.0
    return Deviation(name, unit, float(evolved), float(built), note, rel > flag_at)


def choose_wheel(catalog: Catalog, radius_cm: float) -> tuple[Wheel, str | None]:
    """Return the wheel nearest *radius_cm* among those within the radius bounds, and a note.

    The note (or None) says when a wheel outside the bounds would have been nearer.
    """
    low, high = BOUNDS["wheel_radius"]
    inside = [w for w in catalog.wheels if low <= w.radius_cm <= high]
    best = min(inside, key=lambda w: (abs(w.radius_cm - radius_cm), w.diameter_mm))
    overall = min(catalog.wheels, key=lambda w: (abs(w.radius_cm - radius_cm), w.diameter_mm))
    note = None
    if overall is not best:
        note = (f"wheel {overall.lego_size or overall.id} (radius {overall.radius_cm:.2f} cm) is nearer but leaves the "
                f"wheel-radius bounds {low:g} .. {high:g} cm")
    return best, note


def gear_pairs(catalog: Catalog) -> list[GearPair | None]:
    """Return every usable single-stage gear pair (plus None for direct drive), fewest teeth first."""
    pairs: list[GearPair | None] = [None]
    for a in catalog.gears:
        for b in catalog.gears:
            if a.family != b.family or (a.teeth + b.teeth) % 16 or a.teeth == b.teeth:
                continue
            pairs.append(GearPair(a, b))
    return pairs


def robot_mass_g(kit: Kit, motor: Motor, n_sensors: int, multiplexers: int) -> float:
    """Return a rough mass of the robot (g): brick, two motors, sensors, structure."""
    sensor_g = 30.0 * n_sensors
    mux_g = 150.0 * multiplexers   # a multiplexer with its own battery box
    return kit.brick.mass_g + 2 * motor.mass_g + sensor_g + mux_g + STRUCTURE_MASS_G


def choose_drive(catalog: Catalog, kit: Kit, wheel: Wheel, target_speed_m_s: float, target_tau: float,
                 mass_g: float) -> Drive:
    """Return the motor and gearing whose top speed best covers *target_speed_m_s*.

    A drive that reaches the target is preferred to one that does not, then the one with the
    least speed to spare (the firmware scales the rest away), then direct drive, then fewer teeth.
    """
    r = wheel.diameter_mm / 2000.0
    best = None
    for motor in kit.motors:
        for pair in gear_pairs(catalog):
            ratio = float(pair.ratio) if pair else 1.0
            top = motor.no_load_rad_s / ratio * r
            reaches = top >= target_speed_m_s
            spare = abs(math.log(top / target_speed_m_s))
            teeth = (pair.driver.teeth + pair.driven.teeth) if pair else 0
            key = (not reaches, spare, pair is not None, teeth, -motor.stall_torque_ncm)
            if best is None or key < best[0]:
                best = (key, motor, pair)
    assert best is not None, "a kit has at least one motor, and direct drive is always tried"
    _, motor, pair = best
    ratio = float(pair.ratio) if pair else 1.0
    wheel_speed = motor.no_load_rad_s / ratio
    load = (mass_g / 1000.0 / 2.0) * r * r / (ratio * ratio)
    tau_hw = motor.time_constant(load)
    scale = min(1.0, target_speed_m_s / (wheel_speed * r))
    return Drive(motor, pair, wheel_speed, scale, tau_hw, max(0.0, target_tau - tau_hw))


def _mount_point(theta: float, half_x: float, half_y: float) -> tuple[float, float]:
    """Return where the ray at *theta* leaves the rectangle |x| <= half_x, |y| <= half_y,
    snapped to the 8 mm hole grid along that edge."""
    c, s = math.cos(theta), math.sin(theta)
    tx = half_x / abs(c) if abs(c) > 1e-12 else math.inf
    ty = half_y / abs(s) if abs(s) > 1e-12 else math.inf
    if tx <= ty:
        x = math.copysign(half_x, c)
        y = max(-half_y, min(half_y, round(s * tx / STUD_MM) * STUD_MM))
    else:
        y = math.copysign(half_y, s)
        x = max(-half_x, min(half_x, round(c * ty / STUD_MM) * STUD_MM))
    return x, y


def _ports(n: int, kit: Kit, multiplexer: bool) -> tuple[list[str], int]:
    """Return a port label for each of *n* sensors and the number of multiplexers used."""
    ports = kit.brick.input_ports
    if n <= ports:
        return [str(i + 1) for i in range(n)], 0
    mux = kit.multiplexer
    if not multiplexer or mux is None:
        hint = (f"; --multiplexer adds {mux.name}, {mux.channels} sensors a port" if mux is not None and not multiplexer
                else "; no sensor multiplexer for this kit is in the catalog")
        raise CircuitcError("--kit", f"the brain reads {n} sensors but the {kit.name} brick has only {ports} sensor "
                                     f"ports{hint}")
    for m in range(1, ports + 1):
        if (ports - m) + m * mux.channels >= n:
            break
    else:
        raise CircuitcError("--kit", f"the brain reads {n} sensors: more than {ports * mux.channels} even with a "
                                     f"{mux.name} on every port of the {kit.name} brick")
    labels = []
    for port in range(1, m + 1):
        labels += [f"{port}.{ch}" for ch in range(1, mux.channels + 1)]
    labels += [str(p) for p in range(m + 1, ports + 1)]
    # fill direct ports first so as few multiplexer channels as possible are used
    direct = [lab for lab in labels if "." not in lab]
    via = [lab for lab in labels if "." in lab]
    return (direct + via)[:n], m


def draft_need_mm(kit: Kit, drive: Drive, wheel: Wheel) -> float:
    """Return the side-beam length (mm) that carries the brick, the motors and the castors."""
    return max(kit.brick.outline_mm[0], drive.motor.outline_mm[0] + 2 * STUD_MM, wheel.diameter_mm + 6 * STUD_MM)


def _layout(plan: BodyPlan, kit: Kit, catalog: Catalog, wheel: Wheel, drive: Drive, sensors, ports, n_mux: int,
            mass: float, n: int, lengths: list[int]):
    """Lay the robot out with an *n*-stud wheel base; return (draft plan, usable beam lengths, disc mm).

    Of the beams long enough, the one whose robot comes nearest the evolved body size is kept.
    """
    base_mm = n * STUD_MM
    chassis_width = base_mm - wheel.width_mm - 2 * WHEEL_GAP_MM
    cross_axle, _ = catalog.axle_at_least(math.ceil(chassis_width / STUD_MM - 1e-9))
    wheel_axle, _ = catalog.axle_at_least(math.ceil((WHEEL_GAP_MM + BEAM_MM + wheel.width_mm) / STUD_MM) + 1)
    need_mm = draft_need_mm(kit, drive, wheel)
    fits = [h for h in lengths if h * STUD_MM >= need_mm - 1e-9] or [max(lengths)]

    def build(holes: int):
        half_x = max(holes * STUD_MM / 2, kit.brick.outline_mm[0] / 2)
        half_y = max(base_mm / 2 + wheel.width_mm / 2, kit.brick.outline_mm[1] / 2)
        mounted: list[MountedSensor] = []
        for term, port in zip(sensors, ports):
            part = kit.ir_sensor if term.kind is SensorKind.IR else kit.light_sensor
            p = float(term.position)
            theta = 2 * math.pi * p
            mx, my = _mount_point(theta, half_x, half_y)
            level = 0
            candidate = MountedSensor(term, part, p, mx, my, theta, level, port)
            while any(m.level == level and m.outline.overlaps(candidate.outline) for m in mounted):
                level += 1
                candidate = MountedSensor(term, part, p, mx, my, theta, level, port)
            mounted.append(candidate)
        draft = BuildPlan(kit, plan, plan, wheel, n, holes, chassis_width, cross_axle, wheel_axle, drive,
                          tuple(mounted), n_mux, mass, (), ())
        radius = max(math.hypot(x, y) for box in draft.footprint_boxes() for x, y in box.corners())
        return draft, 2 * radius

    target_d = plan.body_size * 10
    draft, d_mm = min((build(h) for h in fits), key=lambda c: (abs(c[1] - target_d), c[0].chassis_holes))
    return draft, fits, d_mm


def _wheel_base_studs(plan: BodyPlan, wheel: Wheel, drive: Drive, warnings: list[str]) -> tuple[int, int]:
    """Return (the wheel base in studs nearest the evolved one, the least that holds both motors).

    Appends a warning to *warnings* when the motors force a wider base than evolved.
    """
    motor_w = drive.motor.outline_mm[1]
    # inner clearance between beams must hold both motors: B/2 - w/2 - gap - beam >= motor_w
    min_base_mm = 2 * (motor_w + BEAM_MM + WHEEL_GAP_MM) + wheel.width_mm
    n_min = max(math.ceil(min_base_mm / STUD_MM - 1e-9), math.ceil(BOUNDS["wheel_base"][0] * 10 / STUD_MM - 1e-9))
    n = max(n_min, round(plan.wheel_base * 10 / STUD_MM))
    if n > n_min and n * STUD_MM > plan.body_size * 10 + 1e-9:
        n = max(n_min, math.floor(plan.body_size * 10 / STUD_MM))
    if n * STUD_MM > plan.wheel_base * 10 + STUD_MM / 2 + 1e-9 and n == n_min:
        warnings.append(f"wheel base widened to {n} studs ({n * 0.8:.1f} cm): two {drive.motor.part.name}s side by side "
                        f"need that much room between the wheels")
    return n, n_min


def _fit_body_size(plan: BodyPlan, kit: Kit, catalog: Catalog, wheel: Wheel, drive: Drive, sensors, ports,
                   n_mux: int, mass: float, n: int, n_min: int, warnings: list[str]):
    """Lay the robot out on wheel bases from *n* studs down to *n_min* until it fits the body-size bound.

    Returns (the draft plan, its disc in cm). Appends a warning when no beam is long enough;
    raises :class:`CircuitcError` when even the narrowest base does not fit the bound.
    """
    lengths = sorted(h for h in catalog.beams if h % 2 == 1)
    high_d = BOUNDS["body_size"][1]
    layout = None
    for studs in range(n, n_min - 1, -1):
        layout = _layout(plan, kit, catalog, wheel, drive, sensors, ports, n_mux, mass, studs, lengths)
        if layout[2] / 10 <= high_d:
            break
    assert layout is not None, "n >= n_min, so at least one layout is tried"
    draft, fits, d_mm = layout
    if fits[0] * STUD_MM < draft_need_mm(kit, drive, wheel) - 1e-9:
        warnings.append(f"the chassis needs {draft_need_mm(kit, drive, wheel) / STUD_MM:.0f} holes; the longest beam "
                        f"has {fits[0]}")
    built_d_cm = d_mm / 10
    if built_d_cm > high_d:
        raise CircuitcError("body", f"the built robot needs a {built_d_cm:.1f} cm disc, more than the {high_d:g} cm "
                                    f"bound on the body size")
    return draft, built_d_cm


def _deviations(plan: BodyPlan, wheel: Wheel, drive: Drive, mounted, n: int, built_d_cm: float,
                target_speed: float) -> list[Deviation]:
    """Return the evolved-against-built rows: motor, wheel, wheel base (*n* studs), body size, speed, sensors."""
    base_mm = n * STUD_MM
    built_tau = drive.hardware_time_constant + drive.firmware_time_constant
    devs = [
        _dev("motor time constant (hardware)", "s", plan.motor_time_constant, drive.hardware_time_constant,
             f"{drive.motor.part.name}, J w0 / T_stall with the robot's inertia; LEGO motors are far faster than "
             f"the 0.5 s lower bound"),
        _dev("motor time constant (with firmware filter)", "s", plan.motor_time_constant, built_tau,
             f"the firmware low-passes each motor command with a {drive.firmware_time_constant:.3f} s filter"),
        _dev("wheel radius", "cm", plan.wheel_radius, wheel.radius_cm,
             f"wheel {wheel.lego_size or wheel.id} mm ({wheel.rim.number} + {wheel.tyre.number})"),
        _dev("wheel base", "cm", plan.wheel_base, base_mm / 10, f"{n} studs between wheel centres"),
        _dev("body size", "cm", plan.body_size, built_d_cm,
             "diameter of the circle about the turning centre that holds the whole robot"),
        _dev("top speed (hardware)", "cm/s", target_speed * 100, drive.top_wheel_speed * wheel.radius_cm,
             f"no-load {drive.motor.no_load_rpm:g} rpm / gear ratio {drive.ratio}"),
        _dev("top speed (with firmware scale)", "cm/s", target_speed * 100,
             drive.top_wheel_speed * wheel.radius_cm * drive.command_scale,
             f"the firmware scales motor commands by {drive.command_scale:.3f}"),
    ]
    for m in mounted:
        devs.append(Deviation(f"sensor {m.terminal.name} bearing", "rev", m.evolved_position,
                              m.evolved_position + m.position_error,
                              f"mount at ({m.mount_x:.0f}, {m.mount_y:.0f}) mm, faces {math.degrees(m.direction):.1f} deg"
                              + (f", stacked level {m.level}" if m.level else ""),
                              abs(m.position_error) > FLAG_POSITION))
    return devs


def _flagged_warnings(devs: list[Deviation]) -> list[str]:
    """Return a warning for each flagged row the robot shows (the firmware rows, not the bare hardware)."""
    warnings = []
    for d in devs:
        if d.flagged and "(hardware)" not in d.name:   # the firmware rows say what the robot does
            if d.unit == "rev":
                amount = f"{d.difference * 360:+.1f} deg"
            else:
                rel = d.relative
                assert rel is not None, "a row is flagged only against a non-zero evolved value"
                amount = f"{rel * 100:+.0f} %"
            warnings.append(f"{d.name}: built {d.built:.3g} {d.unit} vs evolved {d.evolved:.3g} {d.unit} ({amount})")
    return warnings


def snap_body(plan: BodyPlan, sensors: list[Sensor], kit: Kit | str, *, multiplexer: bool = False,
              catalog: Catalog | None = None) -> BuildPlan:
    """Snap the evolved body *plan* carrying *sensors* (positioned terminals) to parts of *kit*.

    Takes the evolved body, the sensors the brain reads, a kit (or its name) and whether a
    sensor multiplexer may be used. Returns the :class:`BuildPlan`. Raises
    :class:`CircuitcError` for a body outside its bounds, an unknown kit, sensors that are not
    positioned, or more sensors than the brick (with multiplexers, if allowed) can take.
    """
    catalog = catalog or load_catalog()
    check_body_plan(plan, "body")
    if isinstance(kit, str):
        kit = catalog.kit(kit)
    for s in sensors:
        if not s.positioned:
            raise CircuitcError("brain", f"{s.name} is a fixed-body sensor; a build sheet places positioned sensors "
                                         f"(IR <p>, LIGHT <p>)")
    ports, n_mux = _ports(len(sensors), kit, multiplexer)
    warnings: list[str] = []

    wheel, wheel_note = choose_wheel(catalog, plan.wheel_radius)
    if wheel_note:
        warnings.append(wheel_note)

    # motor and gearing first: the motors' width bounds the wheel base from below
    target_speed = plan.wheel_radius / 100.0 * EVOLVED_TOP_WHEEL_SPEED
    mass = robot_mass_g(kit, kit.motors[0], len(sensors), n_mux)
    drive = choose_drive(catalog, kit, wheel, target_speed, plan.motor_time_constant, mass)
    mass = robot_mass_g(kit, drive.motor, len(sensors), n_mux)
    drive = choose_drive(catalog, kit, wheel, target_speed, plan.motor_time_constant, mass)

    n, n_min = _wheel_base_studs(plan, wheel, drive, warnings)
    draft, built_d_cm = _fit_body_size(plan, kit, catalog, wheel, drive, sensors, ports, n_mux, mass, n, n_min, warnings)
    if draft.wheel_base_studs < n:
        warnings.append(f"wheel base narrowed to {draft.wheel_base_studs} studs so that the built robot fits the "
                        f"{BOUNDS['body_size'][1]:g} cm bound on the body size")
    n = draft.wheel_base_studs
    base_mm = n * STUD_MM
    chassis_width, cross_axle, wheel_axle = draft.chassis_width_mm, draft.cross_axle_studs, draft.wheel_axle_studs
    built_d_cm = max(built_d_cm, BOUNDS["body_size"][0])
    built_tau = drive.hardware_time_constant + drive.firmware_time_constant
    built = BodyPlan(motor_time_constant=round(built_tau, 4), wheel_base=round(base_mm / 10, 4),
                     wheel_radius=round(wheel.radius_cm, 4), body_size=math.ceil(built_d_cm * 1000 - 1e-9) / 1000)
    check_body_plan(built, "built body")

    devs = _deviations(plan, wheel, drive, draft.sensors, n, built_d_cm, target_speed)
    warnings += _flagged_warnings(devs)
    return BuildPlan(kit, plan, built, wheel, n, draft.chassis_holes, chassis_width, cross_axle, wheel_axle, drive,
                     draft.sensors, n_mux, mass, tuple(devs), tuple(warnings))
