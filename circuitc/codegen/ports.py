"""Wiring sensors to a target's physical ports.

Only the sensors the simplified circuit reads are wired. Two kinds of target:

* **fixed sensor arrays** (the Khepera's 8 IR sensors, the Khepera IV's 8 perimeter IR
  sensors): every port has a fixed angle on the robot. Each circuit sensor goes to a distinct
  port, chosen to minimise the total angle between where the sensor sits on the evolved (or
  Khepera) body and where the port's sensor sits; a Khepera tree on the Khepera gets the
  identity. The angle error of every wire is reported.
* **free ports** (LEGO RCX inputs 1-3, NXT S1-S4, EV3 inputs 1-4): the builder mounts each
  sensor where the circuit wants it; sensors take the ports in input-column order.

``--port NAME=PORT[:MODE]`` pins a sensor to a port (and picks a hardware mode, e.g. the NXT
ultrasonic sensor for an IR terminal). A circuit that reads more sensors than the target has
ports is refused with an error naming both counts: firmware never drops a sensor silently.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Sequence, cast

from circuitc.codegen.fixedpoint import LinearScale, LookupScale
from circuitc.errors import CircuitcError


@dataclass(frozen=True)
class Port:
    """A physical sensor input of a target.

    ``name`` is how a user names it (``--port "IR 0.97=S2"``), ``c_name`` how the C glue
    addresses it (a macro or an index), ``modes`` the hardware modes it offers, keyed by the
    terminal kind each can stand for (``"IR"``, ``"LIGHT"``), ``angle`` its fixed mount angle in
    degrees counter-clockwise from the heading (None for a free LEGO port).
    """

    name: str
    c_name: str
    modes: tuple[str, ...]
    angle: float | None = None


@dataclass(frozen=True)
class Mode:
    """A hardware reading mode: which terminal kind it serves and how it scales to raw."""

    name: str
    kind: str  # "IR" or "LIGHT"
    scale: LinearScale | LookupScale
    description: str


@dataclass(frozen=True)
class Wire:
    """One wired sensor: input column ``index`` (``raw[index]``) read from ``port`` in ``mode``.

    ``angle`` is where the circuit's sensor sits (degrees CCW from the heading, None when
    unknown) and ``angle_error`` the angle to the port's fixed sensor (fixed arrays only).
    """

    index: int
    sensor: str
    port: Port
    mode: Mode
    angle: float | None
    angle_error: float | None

    def as_dict(self) -> dict:
        """Return the wire for JSON reports."""
        return {"index": self.index, "sensor": self.sensor, "port": self.port.name, "mode": self.mode.name,
                "angle_deg": _round(self.angle), "angle_error_deg": _round(self.angle_error)}


def _round(x: float | None) -> float | None:
    return None if x is None else round(x, 1)


#: Khepera I/II IR mount angles (deg CCW from the heading) of IR0..IR7 (K-Team numbering: 0 left,
#: 2-3 front, 5 right, 6 rear right, 7 rear left), from the sensor positions of the Webots
#: Khepera proto (projects/robots/k-team/khepera1/protos/Khepera1.proto) -- the same source the
#: simulator uses (sim/bodies.py).
KHEPERA_IR_XZ = ((-0.0245, -0.012), (-0.0185, -0.021), (-0.0075, -0.027), (0.0075, -0.027),
                 (0.0185, -0.021), (0.0245, -0.012), (0.009, 0.026), (-0.009, 0.026))
KHEPERA_IR_ANGLES = tuple(math.degrees(math.atan2(-x, -z)) for x, z in KHEPERA_IR_XZ)


def sensor_angle(name: str) -> float | None:
    """Return the mount angle (deg, in (-180, 180]) of the sensor printed as *name*.

    ``IR 0.97`` (a perimeter position p) sits at 360 p degrees; ``IR3`` is Khepera sensor 3.
    """
    kind = sensor_kind(name)
    rest = name[len(kind):].strip()
    if not rest:
        return None
    if " " in name:
        return _wrap(float(Fraction(rest)) * 360.0)
    k = int(rest)
    return KHEPERA_IR_ANGLES[k] if 0 <= k < len(KHEPERA_IR_ANGLES) else None


def sensor_kind(name: str) -> str:
    """Return the terminal kind (``"IR"`` or ``"LIGHT"``) of a printed sensor name."""
    return "LIGHT" if name.startswith("LIGHT") else "IR"


def _wrap(deg: float) -> float:
    deg = math.fmod(deg, 360.0)
    if deg > 180.0:
        deg -= 360.0
    if deg <= -180.0:
        deg += 360.0
    return deg


def angle_between(a: float, b: float) -> float:
    """Return the unsigned angle between two directions in degrees (0..180)."""
    return abs(_wrap(a - b))


@dataclass(frozen=True)
class PortRequest:
    """One ``--port NAME=PORT[:MODE]`` option, parsed."""

    sensor: str
    port: str
    mode: str | None


def parse_port_option(text: str) -> PortRequest:
    """Parse ``NAME=PORT[:MODE]`` (``"IR 0.97=S2:sonar"``); raise a user error on bad syntax."""
    if "=" not in text:
        raise CircuitcError("--port", f"expected SENSOR=PORT or SENSOR=PORT:MODE (like \"IR 0.97=S2\"), got {text!r}")
    sensor, _, rest = text.rpartition("=")
    port, colon, mode = rest.partition(":")
    sensor, port, mode_name = " ".join(sensor.split()), port.strip(), mode.strip() or None
    if not sensor or not port or (colon and mode_name is None):
        raise CircuitcError("--port", f"expected SENSOR=PORT or SENSOR=PORT:MODE, got {text!r}")
    return PortRequest(sensor, port, mode_name)


def assign(target_name: str, ports: Sequence[Port], modes: dict[str, Mode], sensors: Sequence[str],
           read: Sequence[int], requests: Sequence[PortRequest] = (), default_modes: dict[str, str] | None = None
           ) -> tuple[Wire, ...]:
    """Wire the read input columns of a circuit to *ports*; return the wires by column.

    *sensors* are the names of all input columns, *read* the columns the circuit reads,
    *modes* the target's hardware modes by name and *default_modes* the mode used for each
    terminal kind unless a request names another. Raises :class:`CircuitcError` when the
    sensors outnumber the ports, a kind has no mode on this target, or a request is wrong.
    """
    default_modes = default_modes or {}
    read = list(read)
    names = [sensors[i] for i in read]
    if len(read) > len(ports):
        listed = ", ".join(names)
        raise CircuitcError(f"target {target_name}", f"the circuit reads {len(read)} sensors ({listed}) but the "
                                                     f"{target_name} has only {len(ports)} sensor ports; it cannot be "
                                                     f"wired without dropping a sensor")
    pinned = _pinned(target_name, ports, sensors, read, requests)
    free_cols = [c for c in read if c not in pinned]
    free_ports = [p for p in ports if all(p is not q for q, _ in pinned.values())]
    chosen: dict[int, Port] = {c: p for c, (p, _) in pinned.items()}
    if ports and all(p.angle is not None for p in ports):
        chosen.update(_match_angles(free_cols, [sensor_angle(sensors[c]) for c in free_cols], free_ports))
    else:
        chosen.update(zip(free_cols, free_ports))
    wires = []
    for col in read:
        port = chosen[col]
        mode = _mode_for(target_name, modes, default_modes, sensors[col], port, pinned.get(col, (None, None))[1])
        angle = sensor_angle(sensors[col])
        error = angle_between(angle, port.angle) if (angle is not None and port.angle is not None) else None
        wires.append(Wire(col, sensors[col], port, mode, angle, error))
    return tuple(wires)


def _pinned(target_name: str, ports: Sequence[Port], sensors: Sequence[str], read: list[int],
            requests: Sequence[PortRequest]) -> dict[int, tuple[Port, str | None]]:
    """The port (and mode asked for, if any) of each column a request pins; raises CircuitcError
    for a sensor the circuit does not read, an unknown port, or a sensor or port given twice."""
    names = [sensors[i] for i in read]
    by_name = {p.name.lower(): p for p in ports}
    column_of = {sensors[i]: i for i in read}
    pinned: dict[int, tuple[Port, str | None]] = {}
    for req in requests:
        if req.sensor not in column_of:
            known = ", ".join(names) or "none"
            if req.sensor in sensors:
                raise CircuitcError("--port", f"{req.sensor} is not read by the simplified circuit (it reads {known})")
            raise CircuitcError("--port", f"no sensor {req.sensor!r} in this circuit (it reads {known})")
        port = by_name.get(req.port.lower())
        if port is None:
            raise CircuitcError("--port", f"the {target_name} has no port {req.port!r} "
                                          f"(ports: {', '.join(p.name for p in ports)})")
        col = column_of[req.sensor]
        if col in pinned:
            raise CircuitcError("--port", f"{req.sensor} is given two ports")
        if any(p is port for p, _ in pinned.values()):
            raise CircuitcError("--port", f"port {port.name} is given to two sensors")
        pinned[col] = (port, req.mode)
    return pinned


def _mode_for(target_name: str, modes: dict[str, Mode], default_modes: dict[str, str], sensor: str, port: Port,
              asked: str | None) -> Mode:
    """The hardware mode *port* reads *sensor* in: the one *asked* for, else its kind's default,
    else the port's first mode for that kind; raises CircuitcError when there is none."""
    kind = sensor_kind(sensor)
    name = asked or default_modes.get(kind)
    choices = [m for m in port.modes if modes[m].kind == kind]
    if name is None or name not in port.modes or modes[name].kind != kind:
        if asked is not None:
            raise CircuitcError("--port", f"port {port.name} of the {target_name} has no mode {asked!r} for "
                                          f"{kind} sensors (modes: {', '.join(choices) or 'none'})")
        if not choices:
            raise CircuitcError(f"target {target_name}", f"{sensor}: the {target_name} firmware wires no "
                                                         f"{kind} sensors (its ports read "
                                                         f"{', '.join(sorted({modes[m].kind for m in port.modes}))})")
        name = choices[0]
    return modes[name]


def _match_angles(cols: list[int], angles: list[float | None], ports: list[Port]) -> dict[int, Port]:
    """Assign each column a distinct port minimising the summed angle error (exact, by DP)."""
    if not cols:
        return {}
    k = len(ports)
    inf = float("inf")

    def cost(i: int, j: int) -> float:
        a = angles[i]
        return 0.0 if a is None else angle_between(a, cast(float, ports[j].angle))  # every port has an angle here

    # best[mask] after placing the first popcount(mask) columns; ties keep the lower port
    best: dict[int, tuple[float, tuple[int, ...]]] = {0: (0.0, ())}
    for i in range(len(cols)):
        nxt: dict[int, tuple[float, tuple[int, ...]]] = {}
        for mask, (c, picks) in best.items():
            for j in range(k):
                if mask >> j & 1:
                    continue
                key = mask | 1 << j
                val = (c + cost(i, j), picks + (j,))
                if key not in nxt or val[0] < nxt[key][0] - 1e-9:
                    nxt[key] = val
        best = nxt
    _, picks = min(best.values(), key=lambda v: (round(v[0], 9), v[1]) if v[0] < inf else (inf, v[1]))
    return {cols[i]: ports[j] for i, j in enumerate(picks)}
