"""The scenario the Enki program reads: the robot, the worlds of the trials and their starts.

Lengths go to Enki in cm (circuitc's are in m), angles in rad. The format is plain
whitespace-separated text, one item after another (``templates/enki/transfer.cpp.j2`` reads it
in the same order).

The Khepera is Enki's own: the constructor of ``Enki::Khepera`` (``enki/robots/khepera/Khepera.cpp``
in github.com/enki-community/enki): wheels 5.2 cm apart, 5 % motor noise, a cylinder of radius
2.6 cm, height 5 cm, mass 80, eight IR sensors 1.8 cm above the ground with range 10 cm and
response ``m (c - x0^2) / (x^2 - 2 x0 x + c)``, m = 1200, x0 = -0.9, c = 7, Gaussian noise of
sd 20. An evolved (parametric) body is an ``Enki::DifferentialWheeled`` of its own radius and
wheel base, with a sensor at each of its evolved bearings; its sensors are the Khepera's scaled
to the body's IR range (circuitc's LEGO range is twice the Khepera's, so every distance
parameter doubles: range and x0 by k, c by k^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sim.bodies import KHEPERA_IR_RANGE, RobotSpec
from sim.world import Layout

#: Enki's Khepera (Khepera.cpp): (x, y, orientation) of IR0..IR7 in cm and rad
ENKI_KHEPERA_SENSORS = ((1.0, 1.5, math.pi / 2), (1.3, 1.3, math.pi / 4), (1.6, 0.6, 0.0), (1.6, -0.6, 0.0),
                        (1.3, -1.3, -math.pi / 4), (1.0, -1.5, -math.pi / 2), (-1.5, -1.0, -math.pi),
                        (-1.5, 1.0, -math.pi))
ENKI_KHEPERA_WHEEL_BASE = 5.2
ENKI_KHEPERA_MAX_SPEED = 100.0
ENKI_MOTOR_NOISE = 0.05
ENKI_KHEPERA_RADIUS = 2.6
ENKI_KHEPERA_HEIGHT = 5.0
ENKI_KHEPERA_MASS = 80.0
#: the IR sensor of Enki's Khepera: height, range (cm), m, x0, c, noise sd
ENKI_IR = {"height": 1.8, "range": 10.0, "m": 1200.0, "x0": -0.9, "c": 7.0, "noise": 20.0}
#: the box's mass (Enki's units, the Khepera weighing 80): our choice, a light box a Khepera can push
BOX_MASS = 20.0
#: thickness of a wall that is not one of the arena's four (cm)
WALL_THICKNESS = 0.5


@dataclass(frozen=True)
class EnkiRobot:
    """A robot as the Enki program builds it (cm, rad): its body and its IR sensors."""

    wheel_base: float
    max_speed: float
    motor_noise: float
    radius: float
    height: float
    mass: float
    ir_noise: float
    sensors: tuple[tuple[float, ...], ...]  # (x, y, height, orientation, range, m, x0, c)

    def text(self) -> str:
        """Return the robot's part of a scenario."""
        head = (f"robot {self.wheel_base!r} {self.max_speed!r} {self.motor_noise!r} {self.radius!r} "
                f"{self.height!r} {self.mass!r} {self.ir_noise!r} {len(self.sensors)}")
        return "\n".join([head] + ["ir " + " ".join(repr(float(v)) for v in s) for s in self.sensors])


def ir_response(x_cm: float, *, m: float = ENKI_IR["m"], x0: float = ENKI_IR["x0"], c: float = ENKI_IR["c"],
                range_cm: float = ENKI_IR["range"]) -> float:
    """Return one ray's response of Enki's IR model at distance *x_cm* (``IRSensor::responseFunction``)."""
    if x_cm < x0:
        return m
    if x_cm > range_cm:
        return 0.0
    return m * (c - x0 * x0) / (x_cm * x_cm - 2 * x0 * x_cm + c)


def enki_khepera(ir_noise: float = ENKI_IR["noise"]) -> EnkiRobot:
    """Return Enki's Khepera (see the module docstring); *ir_noise* replaces the sensors' noise sd."""
    s = ENKI_IR
    sensors = tuple((x, y, s["height"], a, s["range"], s["m"], s["x0"], s["c"]) for x, y, a in ENKI_KHEPERA_SENSORS)
    return EnkiRobot(ENKI_KHEPERA_WHEEL_BASE, ENKI_KHEPERA_MAX_SPEED, ENKI_MOTOR_NOISE, ENKI_KHEPERA_RADIUS,
                     ENKI_KHEPERA_HEIGHT, ENKI_KHEPERA_MASS, ir_noise, sensors)


def enki_parametric(robot: RobotSpec, ir_noise: float = ENKI_IR["noise"]) -> EnkiRobot:
    """Return circuitc's parametric *robot* as an Enki DifferentialWheeled: its radius, wheel base and
    IR sensors at their mounts and bearings, each the Khepera's Enki sensor scaled to its range."""
    s = ENKI_IR
    sensors = []
    for sensor in robot.sensors:
        if sensor.kind != "ir":
            continue
        k = sensor.range / KHEPERA_IR_RANGE
        sensors.append((100.0 * sensor.x, 100.0 * sensor.y, s["height"], sensor.direction, s["range"] * k, s["m"],
                        s["x0"] * k, s["c"] * k * k))
    return EnkiRobot(100.0 * robot.wheel_base, ENKI_KHEPERA_MAX_SPEED, ENKI_MOTOR_NOISE, 100.0 * robot.radius,
                     ENKI_KHEPERA_HEIGHT, ENKI_KHEPERA_MASS, ir_noise, tuple(sensors))


def _arena(layout: Layout) -> tuple[float, float] | None:
    """Return (w, h) in m when the layout's first four walls are the boundary of (0, 0)-(w, h)."""
    x0, y0, x1, y1 = layout.bounds
    if abs(x0) > 1e-12 or abs(y0) > 1e-12:
        return None
    edges = {(0.0, 0.0, x1, 0.0), (x1, 0.0, x1, y1), (x1, y1, 0.0, y1), (0.0, y1, 0.0, 0.0)}
    walls = {tuple(float(v) for v in w) for w in layout.walls[:4]}
    rev = {(c, d, a, b) for a, b, c, d in walls}
    return (x1, y1) if edges <= (walls | rev) else None


def world_text(layout: Layout) -> str:
    """Return one trial's world: the arena (Enki's square walls), circles, static rectangles (the
    obstacles, and any other wall as a thin rectangle), the box and the exploration grid (cm)."""
    arena = _arena(layout)
    walls = list(layout.walls[4:] if arena else layout.walls)
    rects = [(100 * cx, 100 * cy, 100 * w, 100 * h, a) for cx, cy, w, h, a in layout.rects]
    for x1, y1, x2, y2 in walls:
        length = math.hypot(x2 - x1, y2 - y1)
        rects.append((50 * (x1 + x2), 50 * (y1 + y2), 100 * length, WALL_THICKNESS, math.atan2(y2 - y1, x2 - x1)))
    w, h = (100 * arena[0], 100 * arena[1]) if arena else (0.0, 0.0)
    parts = [f"world {w!r} {h!r} {len(layout.circles)}"]
    parts += [" ".join(repr(100.0 * v) for v in c) for c in layout.circles]
    parts.append(str(len(rects)))
    parts += [" ".join(repr(float(v)) for v in r) for r in rects]
    if layout.box is not None:
        cx, cy, bw, bh, a = layout.box
        parts.append(f"1 {100 * cx!r} {100 * cy!r} {100 * bw!r} {100 * bh!r} {float(a)!r} {BOX_MASS!r}")
    else:
        parts.append(f"0 0 0 0 0 0 {BOX_MASS!r}")
    g = layout.grid
    if g is not None:
        parts.append(f"1 {100 * g.x!r} {100 * g.y!r} {100 * g.width / g.nx!r} {100 * g.height / g.ny!r} {g.nx} {g.ny}")
    else:
        parts.append("0 0 0 1 1 0 0")
    return "\n".join(parts)


def header(mode: str, *, dt: float, steps: int, stale: bool = False, poses: bool = False,
           oversampling: int = 10) -> str:
    """Return a scenario's first lines (*mode* ``trials`` or ``probe``)."""
    return (f"enki-transfer/1 {mode}\ndt {dt!r}\noversampling {oversampling}\nsteps {steps}\n"
            f"stale {int(stale)}\nposes {int(poses)}")


def trials_scenario(robot: EnkiRobot, layouts, starts, seeds, *, dt: float, steps: int, stale: bool = False,
                    poses: bool = False) -> str:
    """Return a ``trials`` scenario: trial j in ``layouts[j]`` from ``starts[j]`` (m, rad), with Enki's
    random generator seeded by ``seeds[j]`` (ints below 2**32)."""
    out = [header("trials", dt=dt, steps=steps, stale=stale, poses=poses), robot.text(), str(len(layouts))]
    for lay, (x, y, th), seed in zip(layouts, starts, seeds):
        out.append(f"trial {int(seed)} {100 * x!r} {100 * y!r} {float(th)!r}")
        out.append(world_text(lay))
    return "\n".join(out) + "\n"


def probe_scenario(robot: EnkiRobot, layout: Layout, poses_cm, *, dt: float = 0.1, stale: bool = False) -> str:
    """Return a ``probe`` scenario: the readings of every sensor with the robot at each of *poses_cm*
    (x, y in cm, heading in rad) in turn, one step each."""
    out = [header("probe", dt=dt, steps=0, stale=stale), robot.text(), world_text(layout), str(len(poses_cm))]
    out += [f"at {float(x)!r} {float(y)!r} {float(th)!r}" for x, y, th in poses_cm]
    return "\n".join(out) + "\n"
