"""The shipped NXT design for the example robots and for random valid bodies: every one passes the checker."""

from __future__ import annotations

import csv
import io
import random
from collections import Counter
from pathlib import Path

import pytest

from circuitc.body import BOUNDS, BodyPlan
from circuitc.individual import Individual, load_individual
from circuitc.lego.check import BEARING_TOL_DEG
from circuitc.lego.model import parse_model
from circuitc.lego.sheet import make_sheet
from circuitc.tree import parse
from tests.lego.ldraw_lib import ldraw_library

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BRAIN = "(PROG (> IR 0.97 IR 0.03) (> IR 0.5 0.4))"


def assert_buildable(sheet):
    report = sheet.plan.check
    assert report is not None and report.ok, report.summary() if report else "no check"
    assert len(report.components) == 1 and report.overlaps == []
    assert len(report.ground_parts) in (3, 4)
    for s in report.sensors:
        assert abs(s.bearing_error) <= BEARING_TOL_DEG and abs(s.facing_error) <= BEARING_TOL_DEG
    placed = Counter(p.file for p in parse_model(sheet.files["model.ldr"]))
    rows = list(csv.DictReader(io.StringIO(sheet.files["bom.csv"])))
    assert {r["ldraw_file"]: int(r["quantity"]) for r in rows if r["ldraw_file"]} == dict(placed)
    assert sheet.plan.built.body_size == pytest.approx(max(report.body_size_mm / 10, BOUNDS["body_size"][0]), abs=2e-3)


@pytest.mark.parametrize("name,multiplexer", [("paper-robot.json", True),
                                              ("evolved-coevolve-obstacle-avoidance.json", False)])
def test_example_robots_on_nxt(name, multiplexer):
    ldraw_library()
    ind = load_individual(EXAMPLES / name)
    assert_buildable(make_sheet(ind, "nxt", source=name, multiplexer=multiplexer))


def test_twenty_random_bodies_on_nxt():
    ldraw_library()
    rng = random.Random(14)
    bodies = []
    while len(bodies) < 20:
        body = BodyPlan(**{k: rng.uniform(*BOUNDS[k]) for k in ("motor_time_constant", "wheel_base",
                                                                  "wheel_radius", "body_size")})
        if body.wheel_base <= body.body_size:            # a valid body
            bodies.append(body)
    for body in bodies:
        ind = Individual(parse(BRAIN), body)
        assert_buildable(make_sheet(ind, "nxt"))
