"""The geared EV3 drive: built when the evolved speed calls for it, meshing, and its planted defect found."""

from __future__ import annotations

import random

import pytest

from circuitc.body import BodyPlan
from circuitc.individual import Individual
from circuitc.lego.catalog import load_catalog
from circuitc.lego.check import check_model
from circuitc.lego.checked_model import direct_drive
from circuitc.lego.geared import VARIANTS, choose_drive, drive_options
from circuitc.lego.chassis import WheelParts
from circuitc.lego.model import parse_model
from circuitc.lego.sheet import make_sheet
from circuitc.tree import parse
from tests.lego.ldraw_lib import ldraw_library
from tests.lego.test_designs import assert_buildable, random_body

BRAIN = "(PROG (> IR 0.97 IR 0.03) (> IR 0.5 0.4))"
#: a wide, slow body: the 12:20 pair reaches its top speed with less to spare than direct drive
GEARED_BODY = BodyPlan(motor_time_constant=0.71, wheel_base=19.9, wheel_radius=2.3, body_size=24.1)


def test_choose_drive_takes_the_least_spare_that_reaches_the_speed():
    down, up = VARIANTS
    options = [None, down, up]
    # 18 rad/s motor, 2 cm tyre: direct 0.36 m/s, 12:20 0.216 m/s, 20:12 0.6 m/s
    assert choose_drive(options, 18.0, 0.02, 0.2, {}) is down
    assert choose_drive(options, 18.0, 0.02, 0.3, {}) is None
    assert choose_drive(options, 18.0, 0.02, 0.5, {}) is up
    assert choose_drive(options, 18.0, 0.02, 0.9, {}) is up            # none reaches: the fastest
    assert choose_drive(options, 18.0, 0.02, 0.2, {down: False}) is None   # the chassis cannot hold the base


def test_only_the_ev3_with_a_tyre_clearing_the_gears_is_offered_gears():
    big, small = WheelParts("r", None, -10, 10, 40.0), WheelParts("r", None, -10, 10, 25.0)
    assert drive_options("ev3", big) == [None, *VARIANTS]
    assert drive_options("ev3", small) == [None]
    assert drive_options("nxt", big) == [None]


def test_a_reduction_shortens_the_time_constant_by_its_square():
    plan = _geared_sheet().plan
    drive = plan.drive
    g = float(drive.ratio)
    assert g == pytest.approx(5 / 3)
    r = plan.wheel.diameter_mm / 2000.0
    load = (plan.mass_g / 1000.0 / 2.0) * r * r          # the robot's inertia at each wheel
    assert drive.hardware_time_constant == pytest.approx(drive.motor.time_constant(load / g ** 2))
    direct, _ = direct_drive(plan, drive.motor, plan.wheel)
    assert direct.hardware_time_constant == pytest.approx(drive.motor.time_constant(load))
    assert drive.hardware_time_constant < direct.hardware_time_constant


def _geared_sheet():
    ldraw_library()
    sheet = make_sheet(Individual(parse(BRAIN), GEARED_BODY), "ev3")
    gears = sheet.plan.drive.gears
    assert gears is not None and (gears.driver.teeth, gears.driven.teeth) == (12, 20)
    return sheet


def test_a_geared_design_passes_the_build_check():
    sheet = _geared_sheet()
    assert_buildable(sheet)
    report = sheet.plan.check
    assert sorted(r for _, _, r in report.meshes) == pytest.approx([5 / 3, 5 / 3])
    assert "gears mesh:" in report.summary()
    assert sheet.plan.drive.top_wheel_speed == pytest.approx(sheet.plan.drive.motor.no_load_rad_s * 3 / 5)


def test_a_gear_moved_one_millimetre_off_mesh_is_found():
    sheet = _geared_sheet()
    lines = sheet.files["model.ldr"].splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("1 ") and line.endswith(" 32269.dat"))
    f = lines[k].split()
    f[4] = str(float(f[4]) + 2.5)                       # 2.5 LDU = 1 mm along the robot, away from the driver
    lines[k] = " ".join(f)
    report = check_model(ldraw_library(), parse_model("\n".join(lines) + "\n"), load_catalog().sensor_facings())
    assert any(p.startswith("gears do not mesh") and "32269.dat" in p for p in report.problems), report.summary()
    assert len(report.meshes) == 1


@pytest.mark.slow
def test_twenty_random_bodies_that_choose_a_geared_drive():
    ldraw_library()
    rng = random.Random(17)
    geared = tried = 0
    while geared < 20:
        body = random_body(rng)
        tried += 1
        assert tried < 80
        sheet = make_sheet(Individual(parse(BRAIN), body), "ev3")
        if sheet.plan.drive.gears is None:
            continue
        geared += 1
        assert_buildable(sheet)
        assert len(sheet.plan.check.meshes) == 2


def test_a_geared_drive_that_leaves_a_sensor_off_its_bearing_falls_back_to_direct_drive():
    ldraw_library()
    # sensors at 50 and 94 deg: the geared drive's wheel, 16 mm ahead, takes the frame holes they need
    sheet = make_sheet(Individual(parse("(PROG (> IR 0.14 IR 0.26) (> IR 0.44 0.4))"), GEARED_BODY), "ev3")
    assert sheet.plan.drive.gears is None
    assert any(w.startswith("gear ratio: the 12:20 geared drive") for w in sheet.plan.warnings)
    assert_buildable(sheet)
