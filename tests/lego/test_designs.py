"""The shipped designs for the example robots and for random valid bodies of each kit: every one
passes the checker."""

from __future__ import annotations

import csv
import io
import random
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from circuitc.body import BOUNDS, BodyPlan
from circuitc.individual import Individual, load_individual
from circuitc.lego.catalog import load_catalog
from circuitc.lego.check import BEARING_TOL_DEG, check_model
from circuitc.lego.model import parse_model
from circuitc.lego.sheet import make_sheet, plan_build
from circuitc.tree import parse
from tests.lego.ldraw_lib import ldraw_library

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BRAIN = "(PROG (> IR 0.97 IR 0.03) (> IR 0.5 0.4))"


def assert_buildable(sheet, off_bearing=0):
    report = sheet.plan.check
    assert report is not None and report.ok, report.summary() if report else "no check"
    assert len(report.components) == 1 and report.overlaps == []
    assert len(report.ground_parts) in (3, 4)
    assert len(report.sensors) == len(sheet.plan.sensors)
    off = [s for s in report.sensors if abs(s.bearing_error) > BEARING_TOL_DEG]
    assert len(off) <= off_bearing, report.summary()
    for s in off:                                        # each one is a warning with its measured bearing
        assert any(w.startswith(f"sensor {s.name}:") and f"{s.bearing_deg:.1f} deg" in w for w in sheet.plan.warnings)
    for s in report.sensors:
        assert abs(s.facing_error) <= BEARING_TOL_DEG
        radial = (s.x_mm * np.cos(np.radians(s.facing_deg)) + s.y_mm * np.sin(np.radians(s.facing_deg)))
        assert radial > 0.9 * np.hypot(s.x_mm, s.y_mm)   # facing outward
    placed = Counter(p.file for p in parse_model(sheet.files["model.ldr"]))
    rows = list(csv.DictReader(io.StringIO(sheet.files["bom.csv"])))
    assert {r["ldraw_file"]: int(r["quantity"]) for r in rows if r["ldraw_file"]} == dict(placed)
    low, high = BOUNDS["body_size"]
    assert sheet.plan.built.body_size == pytest.approx(min(max(report.body_size_mm / 10, low), high), abs=2e-3)
    assert sheet.plan.built.wheel_base == pytest.approx(report.wheel_base_mm / 10, abs=1e-3)


@pytest.mark.parametrize("kit,name,multiplexer,off", [
    ("nxt", "paper-robot.json", True, 0), ("nxt", "evolved-coevolve-obstacle-avoidance.json", False, 0),
    pytest.param("ev3", "paper-robot.json", True, 0, marks=pytest.mark.slow),    # about a minute
    ("ev3", "evolved-coevolve-obstacle-avoidance.json", False, 0)])
def test_example_robots(kit, name, multiplexer, off):
    ldraw_library()
    ind = load_individual(EXAMPLES / name)
    # the paper's robot has three sensors within 14 degrees (0.19, 0.21, 0.23): two levels of the frame hold
    # two of them, raised mounts (pin joiners and long pins) the third
    sheet = make_sheet(ind, kit, source=name, multiplexer=multiplexer)
    assert_buildable(sheet, off_bearing=off)
    if name == "paper-robot.json":
        assert "62462.dat" in sheet.files["model.ldr"]


def test_a_raised_sensor_without_its_pin_joiner_is_not_connected():
    lib = ldraw_library()
    plan = plan_build(load_individual(EXAMPLES / "paper-robot.json"), "nxt", multiplexer=True)
    lines = plan.model.splitlines()
    joiner = next(k for k, line in enumerate(lines) if line.endswith(" 62462.dat"))
    report = check_model(lib, parse_model("\n".join(lines[:joiner] + lines[joiner + 1:]) + "\n"),
                         load_catalog().sensor_facings())
    assert any(p.startswith("not connected") and "55969.dat" in p for p in report.problems), report.summary()


def random_body(rng: random.Random) -> BodyPlan:
    """A body with every gene drawn uniformly in its bounds, drawn again until it is valid
    (a wheel base no wider than the body)."""
    while True:
        body = BodyPlan(**{k: rng.uniform(*BOUNDS[k]) for k in ("motor_time_constant", "wheel_base",
                                                                  "wheel_radius", "body_size")})
        if body.wheel_base <= body.body_size:
            return body


@pytest.mark.slow
@pytest.mark.parametrize("kit", ["nxt", "ev3", "rcx"])
def test_twenty_random_bodies(kit):
    ldraw_library()
    rng = random.Random(14)
    bodies = [random_body(rng) for _ in range(20)]
    for body in bodies:
        while True:                                      # three sensors at random bearings, 36 deg apart or more
            a, b, c = (round(rng.random() * 0.99, 2) for _ in range(3))
            if all(min(abs(p - q), 1 - abs(p - q)) >= 0.1 for p, q in ((a, b), (b, c), (a, c))):
                break
        ind = Individual(parse(f"(PROG (> IR {a} IR {b}) (> IR {c} 0.4))"), body)
        assert_buildable(make_sheet(ind, kit))
