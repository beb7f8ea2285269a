"""Robot bodies: the Khepera and the parametric round (LEGO-sized) robot.

Units: lengths in metres, angles in radians (counter-clockwise), times in seconds, wheel speeds
in rad/s. The body frame has x pointing straight ahead and y to the robot's left.

The Khepera's geometry, sensor poses, wheel radius, wheel base, top wheel speed and IR range are
all taken from one public source, the Webots model of the K-Team Khepera by Cyberbotics
(``projects/robots/k-team/khepera1/protos/Khepera1.proto`` in github.com/cyberbotics/webots):

* body: bounding cylinder of radius 28.5 mm (57 mm across);
* wheels: radius 7.5 mm, centres at x = +-26 mm, so a 52 mm wheel base;
* top wheel speed: the proto's ``RotationalMotor`` keeps Webots' default ``maxVelocity`` of
  10 rad/s, i.e. 75 mm/s forward;
* IR sensors ``ds0`` ... ``ds7`` (the K-Team manual's numbering: 0 left, 2 and 3 front, 5 right,
  6 rear right, 7 rear left) with the poses below, and a response that reaches 0 at 5 cm
  (its ``lookupTable`` runs from 1023 at 0 m to 0 at 0.05 m);
* ambient light sensors ``ls0`` ... ``ls7`` at the same poses.

The Webots motors have no time constant (they reach the commanded speed at once); the Khepera's
motor time constant here, 0.1 s, is our choice, documented in ``docs/simulator.md``.

The parametric robot (SPEC section 1.2) is a round body of diameter ``body_size`` with two wheels
on a common axle through its centre, and sensors on its perimeter at positions p in [0, 1)
(0 straight ahead, counter-clockwise; 0.25 is the left side) pointing radially outwards.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Iterable, Mapping, Sequence

from sim.errors import SimConfigError

SENSOR_KINDS = ("ir", "light")
IR_MODELS = ("analytic", "lut")

#: the four body parameters of SPEC 1.2, their units and bounds. The paper bounds the wheel base
#: only by the body size; the 8 cm floor is the project's choice: two Mindstorms motors side by
#: side (RCX 9V mini-motors, NXT or EV3 servo motors) put the wheels at least 10 studs (8 cm)
#: apart, so an evolved robot stays buildable from any of the three kits
BODY_BOUNDS: dict[str, tuple[str, float, float]] = {
    "motor_time_constant": ("s", 0.5, 2.5),
    "wheel_radius": ("cm", 1.0, 3.0),
    "body_size": ("cm", 10.0, 25.0),
    "wheel_base": ("cm", 8.0, 25.0),  # and never more than body_size
}

#: default IR range of a parametric (LEGO-sized) robot's sensors, metres (our choice)
LEGO_IR_RANGE = 0.10
#: default top wheel speed of a parametric robot, rad/s (our choice: about 95 rpm, a geared LEGO motor)
LEGO_MAX_WHEEL_SPEED = 10.0
#: default half-angle between a sensor's central ray and its two side rays (our choice)
DEFAULT_APERTURE = math.radians(20.0)

KHEPERA_DIAMETER = 0.057
KHEPERA_WHEEL_RADIUS = 0.0075
KHEPERA_WHEEL_BASE = 0.052
KHEPERA_MAX_WHEEL_SPEED = 10.0
KHEPERA_TIME_CONSTANT = 0.1
KHEPERA_IR_RANGE = 0.05

#: (x forward, y left, direction) of ds0..ds7, converted from the Webots proto's frame (y up,
#: -z forward, +x right; a sensor looks along its local +x, so direction = rotation - 90 deg).
#: The proto's rotations 3.0543, 2.3562, 1.5708, 0.7854, 0.0873 and -1.5708 rad are 175, 135,
#: 90, 45, 5 and -90 degrees rounded to four decimals; the exact angles are used.
KHEPERA_SENSOR_POSES: tuple[tuple[float, float, float], ...] = tuple(
    (-z, -x, math.radians(rot_deg - 90.0))
    for x, z, rot_deg in (
        (-0.0245, -0.012, 175.0),
        (-0.0185, -0.021, 135.0),
        (-0.0075, -0.027, 90.0),
        (0.0075, -0.027, 90.0),
        (0.0185, -0.021, 45.0),
        (0.0245, -0.012, 5.0),
        (0.009, 0.026, -90.0),
        (-0.009, 0.026, -90.0),
    )
)


@dataclass(frozen=True)
class SensorMount:
    """One sensor on a robot body.

    ``kind`` is ``"ir"`` or ``"light"``; ``x``, ``y`` its mount point in the body frame (m);
    ``direction`` the angle its axis makes with the heading (rad, CCW); ``range`` the distance at
    which an IR reading falls to 0 (m; unused by light sensors); ``aperture`` the half-angle
    between the central ray and the two side rays (rad); ``model`` the IR response model,
    ``"analytic"`` or ``"lut"``; ``position`` the perimeter position p when the sensor was placed
    by position (else None).
    """

    kind: str
    x: float
    y: float
    direction: float
    range: float = KHEPERA_IR_RANGE
    aperture: float = DEFAULT_APERTURE
    model: str = "analytic"
    position: float | None = None

    def __post_init__(self):
        if self.kind not in SENSOR_KINDS:
            raise SimConfigError("sensor.kind", f"unknown sensor kind {self.kind!r}; use one of {', '.join(SENSOR_KINDS)}")
        if self.model not in IR_MODELS:
            raise SimConfigError("sensor.model", f"unknown IR model {self.model!r}; use one of {', '.join(IR_MODELS)}")
        for name in ("x", "y", "direction", "range", "aperture"):
            if not math.isfinite(getattr(self, name)):
                raise SimConfigError(f"sensor.{name}", "must be a finite number")
        if not self.range > 0:
            raise SimConfigError("sensor.range", f"must be > 0 m, got {self.range}")
        if not 0 <= self.aperture < math.pi / 2:
            raise SimConfigError("sensor.aperture", f"must be in [0, pi/2) rad, got {self.aperture}")

    @classmethod
    def at_position(cls, kind: str, p: float, body_radius: float, *, range: float = LEGO_IR_RANGE,
                    aperture: float = DEFAULT_APERTURE, model: str = "analytic") -> "SensorMount":
        """Return a sensor on the perimeter of a round body at position *p* in [0, 1), facing outwards."""
        if not (isinstance(p, (int, float)) and math.isfinite(p) and 0.0 <= p < 1.0):
            raise SimConfigError("sensor.position", f"a perimeter position must be in [0, 1), got {p!r}")
        a = 2.0 * math.pi * p
        return cls(kind, body_radius * math.cos(a), body_radius * math.sin(a), a, range, aperture, model, float(p))


@dataclass(frozen=True)
class RobotSpec:
    """A round differential-drive robot: the body, its motors and its sensors.

    ``body_diameter``, ``wheel_radius`` and ``wheel_base`` are in metres, ``motor_time_constant``
    in seconds, ``max_wheel_speed`` in rad/s (a normalized command of 1 asks for it). ``sensors``
    are what the controller reads, in this order; ``virtual_sensors`` are computed for fitness
    only and never shown to the controller.
    """

    name: str
    body_diameter: float
    wheel_radius: float
    wheel_base: float
    motor_time_constant: float
    max_wheel_speed: float
    sensors: tuple[SensorMount, ...] = ()
    virtual_sensors: tuple[SensorMount, ...] = field(default=())

    def __post_init__(self):
        object.__setattr__(self, "sensors", tuple(self.sensors))
        object.__setattr__(self, "virtual_sensors", tuple(self.virtual_sensors))
        for name in ("body_diameter", "wheel_radius", "wheel_base", "motor_time_constant", "max_wheel_speed"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise SimConfigError(f"robot.{name}", f"must be a positive number, got {value!r}")
        if self.wheel_base > self.body_diameter * (1 + 1e-12):
            raise SimConfigError("robot.wheel_base",
                                 f"the wheel base ({self.wheel_base} m) cannot exceed the body diameter ({self.body_diameter} m)")
        for group in ("sensors", "virtual_sensors"):
            for i, s in enumerate(getattr(self, group)):
                if not isinstance(s, SensorMount):
                    raise SimConfigError(f"robot.{group}[{i}]", f"must be a SensorMount, got {type(s).__name__}")
                if math.hypot(s.x, s.y) > self.radius * (1 + 1e-9):
                    raise SimConfigError(f"robot.{group}[{i}]", "the sensor's mount point lies outside the body")
        if len(self.sensors) > 999 or len(self.virtual_sensors) > 999:
            raise SimConfigError("robot.sensors", "at most 999 sensors and 999 virtual sensors")

    @property
    def radius(self) -> float:
        """Return the body radius (m)."""
        return 0.5 * self.body_diameter

    @property
    def max_speed(self) -> float:
        """Return the top forward speed, wheel radius times top wheel speed (m/s)."""
        return self.wheel_radius * self.max_wheel_speed

    @property
    def max_turn_rate(self) -> float:
        """Return the top turning rate, with the wheels at opposite top speeds (rad/s)."""
        return 2.0 * self.wheel_radius * self.max_wheel_speed / self.wheel_base

    def with_virtual_ir(self, count: int, *, ir_range: float | None = None) -> "RobotSpec":
        """Return a copy with *count* virtual IR sensors evenly spaced on the perimeter (p = k/count).

        They use the analytic IR model and the range of the robot's first IR sensor (or *ir_range*).
        """
        if count <= 0:
            return self
        if ir_range is None:
            irs = [s for s in self.sensors if s.kind == "ir"]
            ir_range = irs[0].range if irs else LEGO_IR_RANGE
        virtual = tuple(SensorMount.at_position("ir", k / count, self.radius, range=ir_range) for k in range(count))
        return replace(self, virtual_sensors=virtual)

    def sensor_indices(self, kind: str) -> list[int]:
        """Return the indices (into ``sensors``) of the sensors of *kind*."""
        return [i for i, s in enumerate(self.sensors) if s.kind == kind]


def khepera(*, ir_model: str = "lut", light: bool = True) -> RobotSpec:
    """Return the Khepera: IR0..IR7 (indices 0-7), then LIGHT0..LIGHT7 (indices 8-15) if *light*.

    *ir_model* picks the IR response model (``"lut"`` or ``"analytic"``) for all eight IR sensors.
    """
    ir = tuple(SensorMount("ir", x, y, d, KHEPERA_IR_RANGE, DEFAULT_APERTURE, ir_model) for x, y, d in KHEPERA_SENSOR_POSES)
    lights = tuple(SensorMount("light", x, y, d) for x, y, d in KHEPERA_SENSOR_POSES) if light else ()
    return RobotSpec("khepera", KHEPERA_DIAMETER, KHEPERA_WHEEL_RADIUS, KHEPERA_WHEEL_BASE,
                     KHEPERA_TIME_CONSTANT, KHEPERA_MAX_WHEEL_SPEED, ir + lights)


def check_body(body: Mapping[str, float], where: str = "body") -> dict[str, float]:
    """Check the four SPEC body parameters (cm and s) against :data:`BODY_BOUNDS`; return them as floats.

    Raises SimConfigError naming the key (``body.wheel_radius``) for a missing, non-numeric or
    out-of-range value, or a wheel base larger than the body.
    """
    if not isinstance(body, Mapping):
        raise SimConfigError(where, f"must be a table of {', '.join(BODY_BOUNDS)} or \"khepera\"")
    out = {}
    for key, (unit, lo, hi) in BODY_BOUNDS.items():
        if key not in body:
            raise SimConfigError(f"{where}.{key}", "is missing")
        value = body[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise SimConfigError(f"{where}.{key}", f"must be a number, got {value!r}")
        if not lo <= value <= hi:
            raise SimConfigError(f"{where}.{key}", f"{value} {unit} is outside the bounds {lo} ... {hi} {unit}")
        out[key] = float(value)
    if out["wheel_base"] > out["body_size"]:
        raise SimConfigError(f"{where}.wheel_base", f"{out['wheel_base']} cm exceeds the body size {out['body_size']} cm")
    return out


def parametric_robot(motor_time_constant: float, wheel_radius: float, body_size: float, wheel_base: float, *,
                     ir_positions: Iterable[float] = (), light_positions: Iterable[float] = (),
                     ir_model: str = "analytic", ir_range: float = LEGO_IR_RANGE,
                     max_wheel_speed: float = LEGO_MAX_WHEEL_SPEED, virtual_ir: int = 0,
                     name: str = "parametric") -> RobotSpec:
    """Return a round robot from the SPEC body parameters: time constant in s, lengths in **cm**.

    Sensors go on the perimeter at the given positions p in [0, 1): first the IR sensors in
    *ir_positions* order, then the light sensors. *virtual_ir* adds that many evenly spaced
    virtual IR sensors for fitness. Out-of-range values raise SimConfigError naming the key.
    """
    body = check_body({"motor_time_constant": motor_time_constant, "wheel_radius": wheel_radius,
                       "body_size": body_size, "wheel_base": wheel_base})
    radius = body["body_size"] / 200.0
    sensors = [SensorMount.at_position("ir", p, radius, range=ir_range, model=ir_model) for p in ir_positions]
    sensors += [SensorMount.at_position("light", p, radius, range=ir_range) for p in light_positions]
    spec = RobotSpec(name, body["body_size"] / 100.0, body["wheel_radius"] / 100.0, body["wheel_base"] / 100.0,
                     body["motor_time_constant"], max_wheel_speed, tuple(sensors))
    return spec.with_virtual_ir(virtual_ir, ir_range=ir_range)


def robot_from_body(body, *, ir_positions: Sequence[float] = (), light_positions: Sequence[float] = (),
                    **options) -> RobotSpec:
    """Return the robot for an individual's ``body``: ``"khepera"`` or a dict of the four parameters (cm, s).

    For the Khepera the positions are ignored (its sensors are fixed); *options* go to
    :func:`khepera` or :func:`parametric_robot`.
    """
    if body == "khepera":
        return khepera(**options)
    values = check_body(body)
    return parametric_robot(values["motor_time_constant"], values["wheel_radius"], values["body_size"],
                            values["wheel_base"], ir_positions=ir_positions, light_positions=light_positions, **options)
