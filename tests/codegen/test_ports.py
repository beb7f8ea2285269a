"""Wiring sensors to ports: counts, fixed arrays by angle, pins, clear errors."""

from __future__ import annotations

import itertools

import pytest

from circuitc.codegen.ports import KHEPERA_IR_ANGLES, angle_between, assign, parse_port_option, sensor_angle
from circuitc.codegen.targets import TARGETS
from circuitc.errors import CircuitcError


def wire(target, sensors, read=None, requests=()):
    t = TARGETS[target]
    read = range(len(sensors)) if read is None else read
    return assign(t.name, t.ports, t.modes, sensors, read, [parse_port_option(r) for r in requests], t.default_modes)


PAPER = ["IR 0.19", "IR 0.21", "IR 0.23", "IR 0.52", "IR 0.60", "IR 0.71", "IR 0.83", "IR 0.97"]


def test_too_many_sensors_is_one_clear_error():
    with pytest.raises(CircuitcError) as e:
        wire("rcx", PAPER)
    msg = e.value.one_line()
    assert "reads 8 sensors" in msg and "only 3 sensor ports" in msg and "\n" not in msg
    for name, ports in (("nxt", 4), ("ev3", 4)):
        with pytest.raises(CircuitcError, match=f"only {ports} sensor ports"):
            wire(name, PAPER)


def test_only_read_sensors_are_wired():
    sensors = [f"IR{k}" for k in range(8)]
    wires = wire("rcx", sensors, read=[1, 4, 6])
    assert [(w.index, w.port.name) for w in wires] == [(1, "1"), (4, "2"), (6, "3")]


def test_khepera_fixed_tree_maps_to_itself():
    sensors = [f"IR{k}" for k in range(8)]
    wires = wire("khepera", sensors)
    assert [w.port.name for w in wires] == sensors and all(w.angle_error == 0 for w in wires)


def test_fixed_array_assignment_is_optimal_and_one_to_one():
    t = TARGETS["khepera4"]
    sensors = ["IR 0.05", "IR 0.1", "IR 0.15", "IR 0.6"]
    wires = wire("khepera4", sensors)
    assert len({w.port.name for w in wires}) == 4
    total = sum(w.angle_error for w in wires)
    best = min(sum(angle_between(sensor_angle(s), p.angle) for s, p in zip(sensors, perm))
               for perm in itertools.permutations(t.ports, 4))
    assert total == pytest.approx(best)


def test_pins_and_modes():
    wires = wire("nxt", ["IR 0.1", "IR 0.5"], requests=["IR 0.5=S1:sonar"])
    assert [(w.sensor, w.port.name, w.mode.name) for w in wires] == [("IR 0.1", "S2", "light-active"),
                                                                     ("IR 0.5", "S1", "sonar")]
    with pytest.raises(CircuitcError, match="no port 'S9'"):
        wire("nxt", ["IR 0.1"], requests=["IR 0.1=S9"])
    with pytest.raises(CircuitcError, match="no mode 'sonar'"):
        wire("nxt", ["LIGHT 0.1"], requests=["LIGHT 0.1=S1:sonar"])
    with pytest.raises(CircuitcError, match="not read"):
        wire("nxt", ["IR 0.1", "IR 0.5"], read=[0], requests=["IR 0.5=S1"])
    with pytest.raises(CircuitcError, match="given to two sensors"):
        wire("nxt", ["IR 0.1", "IR 0.5"], requests=["IR 0.1=S1", "IR 0.5=s1"])
    for text in ("IR3", "IR 0.9=S1:", "=S1", "IR 0.9="):
        with pytest.raises(CircuitcError, match="SENSOR=PORT"):
            parse_port_option(text)
    assert parse_port_option("IR 0.9 = S1 : sonar").mode == "sonar"


def test_light_sensors_only_where_wired():
    assert wire("ev3", ["LIGHT 0.2"])[0].mode.name == "ambient"
    assert wire("rcx", ["LIGHT 0.2"])[0].mode.name == "passive"
    with pytest.raises(CircuitcError, match="wires no LIGHT sensors"):
        wire("khepera", ["LIGHT0"])


def test_angles():
    assert sensor_angle("IR 0.25") == 90 and sensor_angle("IR 0.75") == -90
    assert sensor_angle("IR2") == pytest.approx(KHEPERA_IR_ANGLES[2]) and 10 < KHEPERA_IR_ANGLES[2] < 20
