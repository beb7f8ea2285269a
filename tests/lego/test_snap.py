"""Snapping evolved body plans to LEGO parts."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings, strategies as st

from circuitc.body import BOUNDS, PAPER_BODY, BodyPlan, check_body_plan
from circuitc.lego.sensors import sensors_to_mount
from circuitc.lego.snap import Box, snap_body
from circuitc.errors import CircuitcError
from circuitc.tree import PAPER_BRAIN, Sensor, parse

PAPER_SENSORS = sensors_to_mount(parse(PAPER_BRAIN))


def few(*positions):
    return [Sensor.at("IR", p) for p in positions]


def test_paper_brain_reads_eight_sensors():
    assert [s.name for s in PAPER_SENSORS] == [f"IR {p}" for p in
                                               ("0.19", "0.21", "0.23", "0.52", "0.60", "0.71", "0.83", "0.97")]


def test_paper_robot_on_nxt_with_multiplexers():
    plan = snap_body(PAPER_BODY, PAPER_SENSORS, "nxt", multiplexer=True)
    assert plan.wheel.lego_size == "30.4 x 14"
    assert plan.wheel_base_studs == 13 and plan.built.wheel_base == pytest.approx(10.4)
    assert plan.built.wheel_radius == pytest.approx(1.52)
    assert plan.multiplexers == 2
    assert sorted(m.port for m in plan.sensors) == ["1.1", "1.2", "1.3", "1.4", "2.1", "2.2", "3", "4"]
    check_body_plan(plan.built)
    # every sensor faces its evolved bearing and is mounted within 5 degrees of it
    for m in plan.sensors:
        assert m.direction == pytest.approx(2 * math.pi * m.evolved_position)
        assert abs(m.position_error) * 360 < 5.0
    # no two sensors on the same level overlap
    for i, a in enumerate(plan.sensors):
        for b in plan.sensors[i + 1:]:
            assert a.level != b.level or not a.outline.overlaps(b.outline)
    names = [d.name for d in plan.deviations]
    for expected in ("wheel radius", "wheel base", "body size", "motor time constant (hardware)"):
        assert expected in names
    assert any("body size" in w for w in plan.warnings)


def test_too_many_sensors_for_the_ports_is_a_one_line_error_naming_the_count():
    with pytest.raises(CircuitcError, match=r"reads 8 sensors but the .*RCX.* brick has only 3 sensor ports"):
        snap_body(PAPER_BODY, PAPER_SENSORS, "rcx", multiplexer=True)
    with pytest.raises(CircuitcError, match=r"reads 8 sensors .* only 4 sensor ports; --multiplexer adds HiTechnic"):
        snap_body(PAPER_BODY, PAPER_SENSORS, "nxt")
    with pytest.raises(CircuitcError, match=r"reads 13 sensors: more than 12"):
        snap_body(PAPER_BODY, few(*[f"0.{k:02d}" for k in range(10, 75, 5)]), "ev3", multiplexer=True)


def test_three_sensors_fit_the_rcx():
    plan = snap_body(PAPER_BODY, few("0.97", "0.03", "0.5"), "rcx")
    assert [m.port for m in plan.sensors] == ["1", "2", "3"] and plan.multiplexers == 0
    assert plan.drive.motor.part.number == "71427"


def test_bad_bodies_and_kits():
    with pytest.raises(CircuitcError, match="wheel_radius: 3.5 cm is outside 1 .. 3 cm"):
        snap_body(BodyPlan(0.68, 10.0, 3.5, 12.0), few("0"), "nxt")
    with pytest.raises(CircuitcError, match="wheel base 20 cm exceeds the body size 12 cm"):
        snap_body(BodyPlan(0.68, 20.0, 1.5, 12.0), few("0"), "nxt")
    with pytest.raises(CircuitcError, match="unknown kit"):
        snap_body(PAPER_BODY, few("0"), "spike")
    with pytest.raises(CircuitcError, match="fixed-body sensor"):
        snap_body(PAPER_BODY, [Sensor.fixed("IR", 2)], "nxt")


def test_wheel_choice_stays_within_bounds():
    plan = snap_body(BodyPlan(1.0, 15.0, 3.0, 20.0), few("0"), "ev3")
    assert plan.wheel.radius_cm <= 3.0
    assert any("leaves the wheel-radius bounds" in w for w in plan.warnings)


def test_box_overlap():
    a = Box(0, 0, 10, 4)
    assert a.overlaps(Box(5, 0, 10, 4)) and not a.overlaps(Box(20, 0, 10, 4))
    assert not a.overlaps(Box(0, 10, 10, 4, math.pi / 2 * 0)) and a.overlaps(Box(0, 3, 10, 4, math.pi / 2))


@settings(max_examples=40)
@given(kit=st.sampled_from(["rcx", "nxt", "ev3"]),
       tau=st.floats(*BOUNDS["motor_time_constant"]), radius=st.floats(*BOUNDS["wheel_radius"]),
       size=st.floats(*BOUNDS["body_size"]), base_frac=st.floats(0.0, 1.0),
       positions=st.lists(st.integers(0, 99), min_size=1, max_size=3, unique=True))
def test_any_body_in_bounds_snaps_to_a_body_in_bounds(kit, tau, radius, size, base_frac, positions):
    low = BOUNDS["wheel_base"][0]
    base = low + base_frac * (size - low)
    plan = snap_body(BodyPlan(tau, base, radius, size), few(*[f"0.{p:02d}" for p in positions]), kit)
    check_body_plan(plan.built)
    assert plan.built.motor_time_constant == pytest.approx(tau, abs=1e-3)
    assert abs(plan.built.wheel_radius - radius) <= 0.65
    assert plan.drive.command_scale <= 1.0
    # the built disc holds every part
    r = plan.built.body_size * 5 + 1e-6
    assert all(math.hypot(x, y) <= r for b in plan.footprint_boxes() for x, y in b.corners())


def test_pruned_sensors_are_not_mounted():
    # (> IR 0.5 IR 0.5) is always false and IR 0.25 > 0.9 implies IR 0.25 > 0.2: only 0.25 and 0.75 remain
    tree = parse("(PROG (OR (> IR 0.5 IR 0.5) (> IR 0.75 0.3)) (AND (> IR 0.25 0.9) (> IR 0.25 0.2)) "
                 "(AND (> IR 0.1 IR 0.6) (NOT (> IR 0.1 IR 0.6))))")
    assert [s.name for s in sensors_to_mount(tree)] == ["IR 0.25", "IR 0.75"]
