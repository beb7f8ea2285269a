"""The RCX chassis: every wheel and wheel-base variant passes the checker, planted stud defects are found,
and the co-evolved robot builds from the RCX kit (random valid bodies: tests/lego/test_designs.py)."""

from __future__ import annotations

import dataclasses
import io
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from circuitc.body import BOUNDS
from circuitc.individual import load_individual
from circuitc.lego.catalog import load_catalog
from circuitc.lego.check import check_model
from circuitc.lego.checked_model import RCX_WHEEL_RADIUS_MM, wheel_parts
from circuitc.lego.library import part_geometry
from circuitc.lego.model import parse_model
from circuitc.lego.rcx_chassis import MOTOR_X_CHOICES, rcx_chassis, wheel_base_ldu
from circuitc.lego.sheet import make_sheet, plan_build
from tests.lego.ldraw_lib import ldraw_library
from tests.lego.test_check import index_of, moved, text_of
from tests.lego.test_designs import assert_buildable
from tests.toolchain import require_tool

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
RCX_WHEELS = [w for w in load_catalog().wheels
              if RCX_WHEEL_RADIUS_MM[0] <= w.diameter_mm / 2 <= RCX_WHEEL_RADIUS_MM[1]]


@pytest.fixture(scope="module")
def lib():
    return ldraw_library()


def chassis(lib, wheel=None, motor_x=MOTOR_X_CHOICES[1]):
    return rcx_chassis(wheel_parts(lib, wheel or RCX_WHEELS[0]), motor_x)


def test_the_rcx_takes_three_wheels():
    assert [w.id for w in RCX_WHEELS] == ["30.4x14", "37x14", "43.2x22"]


@pytest.mark.parametrize("wheel", RCX_WHEELS, ids=[w.id for w in RCX_WHEELS])
@pytest.mark.parametrize("motor_x", MOTOR_X_CHOICES)
def test_every_rcx_variant_passes(lib, wheel, motor_x):
    shape = wheel_parts(lib, wheel)
    report = check_model(lib, parse_model(text_of(rcx_chassis(shape, motor_x))), {})
    assert report.ok, report.summary()
    assert len(report.components) == 1 and len(report.ground_parts) == 3 and report.overlaps == []
    assert abs(report.tilt_deg) <= 1.5
    assert report.wheel_base_mm == pytest.approx(wheel_base_ldu(shape, motor_x) * 0.4, abs=0.05)
    kinds = {kind for _, _, kind in report.connections}
    assert {"stud", "axle in axlehole", "pin in pinhole"} <= kinds


def test_each_wheel_sits_on_its_motors_output_axle(lib):
    pieces = chassis(lib)
    report = check_model(lib, parse_model(text_of(pieces)), {})
    files = [p.file for p in pieces]
    drives = [(files[i], files[j]) for i, j, kind in report.connections if kind == "axle in axlehole"]
    assert sorted(drives) == [("71427.dat", "2994.dat")] * 2


def test_a_motor_one_mm_off_its_studs_is_not_connected(lib):
    pieces = chassis(lib)
    k = index_of(pieces, "71427.dat")
    report = check_model(lib, parse_model(text_of(moved(pieces, k, dz=2.5))), {})   # 1 mm along the stud rows
    assert any(p.startswith("not connected") and "71427.dat" in p for p in report.problems), report.summary()


def test_a_frame_brick_lifted_one_mm_is_not_connected(lib):
    pieces = chassis(lib)
    k = max(i for i, p in enumerate(pieces) if p.file == "3703.dat")            # the front bar, on the side bricks
    report = check_model(lib, parse_model(text_of(moved(pieces, k, dy=-2.5))), {})
    assert any(p.startswith("not connected") and "3703.dat" in p for p in report.problems), report.summary()


def test_a_castor_brick_left_out_leaves_the_castor_off_the_floor(lib):
    shape = wheel_parts(lib, RCX_WHEELS[1])       # the 37 x 14 wheel needs two bricks under the castor
    pieces = rcx_chassis(shape, MOTOR_X_CHOICES[1])
    bricks = [k for k, p in enumerate(pieces) if p.file == "3702.dat"]
    assert len(bricks) == 2
    lifted = [p for k, p in enumerate(pieces) if k != bricks[1]]
    for k, p in enumerate(lifted):
        if p.step == "castor" and p.file != "3702.dat":
            lifted = moved(lifted, k, dy=-24.0)
    report = check_model(lib, parse_model(text_of(lifted)), {})
    assert any(p.startswith("ground: castor") and "pitch" in p for p in report.problems), report.summary()


def test_the_light_sensor_faces_its_led_end(lib):
    # the LED and the phototransistor sit at x = 35.5 of the sensor's circuit board (70839.dat)
    facing = np.array(load_catalog().kits["rcx"].ir_sensor.facing_ldraw, dtype=float)
    lo, hi = part_geometry(lib, "72634.dat").bbox
    assert facing @ np.array([35.5, 0.0, 0.0]) > 0 and hi[0] == pytest.approx(40.0)


@pytest.fixture(scope="module")
def coevolved_rcx():
    ldraw_library()
    ind = load_individual(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json")
    return make_sheet(ind, "rcx", source="evolved-coevolve-obstacle-avoidance.json")


def test_the_coevolved_robot_builds_from_the_rcx_kit(coevolved_rcx):
    assert_buildable(coevolved_rcx)
    assert not any("not a checked build" in w for w in coevolved_rcx.plan.warnings)
    assert "6541.dat" in coevolved_rcx.files["model.ldr"]


def test_the_sheet_gives_the_sensors_as_measured_in_the_model(coevolved_rcx):
    md = coevolved_rcx.files["sheet.md"]
    rows = [line.split("|")[1:-1] for line in md.splitlines() if line.startswith("| IR ")]
    measured = {s.name: s for s in coevolved_rcx.plan.check.sensors}
    assert len(rows) == len(measured) == 3
    for row in rows:
        got = measured[row[0].strip().replace(" ", "")]
        assert row[4].strip() == f"{got.bearing_deg / 360:.3f}" and row[5].strip() == f"{got.facing_deg:.1f}"
        assert row[6].strip() == f"({got.x_mm:.0f}, {got.y_mm:.0f})"
    assert "each wheel on its motor's own output axle" in md


def flattened(model: str) -> str:
    """Return the MPD *model* as one plain file: the submodels' lines where the main model places them."""
    sections, name = {}, None
    for line in model.splitlines():
        if line.startswith("0 FILE "):
            name = line.split(None, 2)[2]
            sections[name] = []
        elif line != "0 NOFILE":
            sections[name].append(line)
    out = []
    for line in sections["model.ldr"]:
        ref = line.split()[-1] if line.startswith("1 ") else None
        out += sections[ref] if ref in sections else [line]
    return "\n".join(out) + "\n"


def test_model_ldr_is_a_multi_part_document_in_step_order(coevolved_rcx):
    model = coevolved_rcx.files["model.ldr"]
    files = [line.split(None, 2)[2] for line in model.splitlines() if line.startswith("0 FILE ")]
    assert files[0] == "model.ldr" and files[1:] == ["01-brick.ldr", "02-motors.ldr", "03-wheels.ldr",
                                                     "04-castor.ldr", "05-frame.ldr", "06-sensors.ldr"]
    main = model.split("0 NOFILE")[0].splitlines()
    placed = [line.split()[-1] for line in main if line.startswith("1 ")]
    assert placed == files[1:] and main.count("0 STEP") == len(placed)
    # the checker flattens the submodels: the same parts, in the same places, as the plain file
    mpd, flat = parse_model(model), parse_model(flattened(model))
    assert [p.file for p in mpd] == [p.file for p in flat] and len(mpd) == coevolved_rcx.plan.check.parts
    assert all(np.allclose(a.transform, b.transform) for a, b in zip(mpd, flat))
    assert sorted({p.step for p in mpd}) == list(range(len(placed)))


def test_leocad_draws_the_multi_part_document_as_the_plain_model(coevolved_rcx, lib, tmp_path):
    require_tool("leocad")
    require_tool("xvfb-run")

    (tmp_path / "model.ldr").write_text(coevolved_rcx.files["model.ldr"])
    (tmp_path / "flat.ldr").write_text(flattened(coevolved_rcx.files["model.ldr"]))
    for name in ("model", "flat"):
        subprocess.run(["xvfb-run", "-a", "leocad", "-l", lib, "-i", f"{name}.png", "-w", "320", "-h", "240",
                        "--viewpoint", "top", f"{name}.ldr"], cwd=tmp_path, check=True, capture_output=True,
                       timeout=180)
    a, b = (np.asarray(Image.open(tmp_path / f"{n}.png").convert("RGB"), dtype=int) for n in ("model", "flat"))
    drawn = np.any(a != a[0, 0], axis=2).sum()
    assert drawn > 0.05 * a.shape[0] * a.shape[1]                # the robot is drawn, not an empty scene
    differ = np.any(np.abs(a - b) > 16, axis=2).sum()
    assert differ < 0.01 * drawn                                 # and as the plain file draws it (edge pixels aside)


@pytest.mark.parametrize("radius_cm", [1.0, 1.6, 2.2, 3.0])
def test_a_body_at_the_wheel_base_floor_builds_within_the_body_bounds(radius_cm):
    # the narrowest motor placement, with the small wheels, is 7.8 cm: below the 8 cm floor of a body plan
    ldraw_library()
    ind = load_individual(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json")
    body = dataclasses.replace(ind.body, wheel_base=8.0, wheel_radius=radius_cm, body_size=10.0)
    sheet = make_sheet(dataclasses.replace(ind, body=body), "rcx")
    assert_buildable(sheet)
    built = sheet.plan.check.wheel_base_mm / 10
    assert BOUNDS["wheel_base"][0] <= built <= 9.5


def _changed(before: bytes, after: bytes) -> int:
    a, b = (np.asarray(Image.open(io.BytesIO(x)).convert("RGB"), dtype=int) for x in (before, after))
    return int(np.any(np.abs(a - b) > 16, axis=2).sum())


def test_each_step_picture_is_drawn_from_where_its_parts_show(lib):
    # from LeoCAD's home view the NXT castor hid behind the motors (92 pixels changed) and the RCX's
    # bottom-up steps were drawn top up
    require_tool("leocad")
    require_tool("xvfb-run")
    from circuitc.lego.sheet import _steps
    from circuitc.lego.render import render_model

    ind = load_individual(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json")
    for kit, views in (("rcx", ["bottom"] * 4 + ["home"] * 2), ("nxt", ["home", "back"] + ["home"] * 5)):
        model = plan_build(ind, kit).model
        assert [s["view"] for s in _steps(model)] == views
        pictures = render_model(model, lib, views)
        area = 640 * 480
        for k in range(2, len(views) + 1):                # every step visibly adds its parts
            assert _changed(pictures[f"step{k - 1:02d}.png"], pictures[f"step{k:02d}.png"]) > 0.005 * area, (kit, k)
