"""The build checker on real LDraw geometry: shipped chassis pass, each planted defect is found."""

from __future__ import annotations

import numpy as np
import pytest

from circuitc.cli.main import main
from circuitc.lego.chassis import EV3_LAYOUT, WheelParts, nxt_chassis
from circuitc.lego.check import BEARING_TOL_DEG, check_model
from circuitc.lego.library import part_geometry
from circuitc.errors import CircuitcError
from circuitc.lego.model import parse_model, read_model
from tests.lego.ldraw_lib import ldraw_library

AXLES = {3: "4519.dat", 4: "3705.dat", 5: "32073.dat", 6: "3706.dat", 7: "44294.dat", 8: "3707.dat",
         10: "3737.dat", 12: "3708.dat"}
WHEELS = [("2994.dat", "6578.dat"), ("55982.dat", "35578.dat"), ("56145c02.dat", None), ("22253c02.dat", None),
          ("86652c01.dat", None)]


@pytest.fixture(scope="module")
def lib():
    return ldraw_library()


def wheel_parts(lib, rim, tyre):
    lo, hi = part_geometry(lib, rim).bbox
    zlo, zhi, r = lo[2], hi[2], (hi[1] - lo[1]) / 2
    if tyre:
        tlo, thi = part_geometry(lib, tyre).bbox
        zlo, zhi, r = min(zlo, tlo[2]), max(zhi, thi[2]), (thi[1] - tlo[1]) / 2
    return WheelParts(rim, tyre, float(zlo), float(zhi), float(r))


def text_of(pieces):
    lines = []
    for p in pieces:
        if p.role_line():
            lines.append(p.role_line())
        lines.append(p.line())
    return "\n".join(lines) + "\n"


def chassis(lib, wheel=WHEELS[0], spacers=1):
    return nxt_chassis(wheel_parts(lib, *wheel), spacers, AXLES)


@pytest.mark.parametrize("wheel", WHEELS, ids=[w[0] for w in WHEELS])
def test_every_nxt_wheel_variant_passes(lib, wheel):
    report = check_model(lib, parse_model(text_of(chassis(lib, wheel))), {})
    assert report.ok, report.summary()
    assert len(report.components) == 1
    assert len(report.ground_parts) == 3
    assert report.overlaps == []


@pytest.mark.parametrize("wheel", WHEELS[:4], ids=[w[0] for w in WHEELS[:4]])
def test_every_ev3_wheel_variant_passes(lib, wheel):
    pieces = nxt_chassis(wheel_parts(lib, *wheel), 2, AXLES, motor="95658.dat", brick="95646.dat", layout=EV3_LAYOUT)
    report = check_model(lib, parse_model(text_of(pieces)), {})
    assert report.ok, report.summary()
    assert len(report.components) == 1 and len(report.ground_parts) == 3 and report.overlaps == []


def moved(pieces, index, dx=0.0, dy=0.0, dz=0.0):
    out = list(pieces)
    p = out[index]
    out[index] = type(p)(p.file, p.colour, (p.pos[0] + dx, p.pos[1] + dy, p.pos[2] + dz), p.matrix, p.step, p.role,
                         p.attrs, p.comment)
    return out


def index_of(pieces, file):
    return next(k for k, p in enumerate(pieces) if p.file == file)


def test_a_part_one_mm_off_its_connection_is_not_connected(lib):
    pieces = chassis(lib)
    k = index_of(pieces, "39370c01.dat")                 # the castor, held by two pins
    report = check_model(lib, parse_model(text_of(moved(pieces, k, dx=2.5))), {})   # 2.5 LDU = 1 mm
    assert not report.ok
    assert any("not connected" in p and "39370c01.dat" in p for p in report.problems), report.problems
    k = index_of(pieces, "32525.dat")                    # a standing beam, moved 1 mm up
    report = check_model(lib, parse_model(text_of(moved(pieces, k, dy=-2.5))), {})
    assert any("not connected" in p and "32525.dat" in p for p in report.problems), report.problems


def test_two_parts_overlapping_are_reported(lib):
    pieces = chassis(lib)
    k = index_of(pieces, "53788.dat")                    # the brick pressed 8 mm down into the motors
    report = check_model(lib, parse_model(text_of(moved(pieces, k, dy=20))), {})
    hits = [(i, j, v) for i, j, v in report.overlaps if "53788.dat" in (report.names[i] + report.names[j])]
    assert hits and max(v for *_, v in hits) > 100, report.summary()


def test_a_castor_below_the_wheel_plane_is_reported(lib):
    pieces = chassis(lib)
    ks = [k for k, p in enumerate(pieces) if p.step == "castor"]
    for k in ks:                                         # castor and its pins 18.5 mm down, still joined
        pieces = moved(pieces, k, dy=46.25)
    pieces = moved(pieces, index_of(pieces, "41239.dat"), dy=0)
    report = check_model(lib, parse_model(text_of(pieces)), {})
    assert any(p.startswith("ground:") and "pitch" in p for p in report.problems), report.problems


def test_a_mirrored_model_is_reported(lib):
    pieces = chassis(lib)
    flip = np.diag([-1.0, 1.0, 1.0])
    mirrored = [type(p)(p.file, p.colour, (-p.pos[0], p.pos[1], p.pos[2]), flip @ p.matrix @ flip, p.step, p.role,
                        p.attrs, p.comment) for p in pieces]
    report = check_model(lib, parse_model(text_of(mirrored)), {})
    assert any(p.startswith("mirrored") for p in report.problems), report.problems


def test_sensor_bearing_is_measured_from_the_part(lib):
    # an NXT light sensor alone, turned to face 30 degrees left of ahead (the robot's left is +X)
    theta = np.radians(30)
    turn = np.array([[np.cos(theta), 0, -np.sin(theta)], [0, 1, 0], [np.sin(theta), 0, np.cos(theta)]])
    face = np.array([np.sin(theta), 0, -np.cos(theta)]) * 200
    m = " ".join(f"{v:g}" for v in turn.reshape(-1))
    text = (f"0 // circuitc role sensor name=IR0.08 bearing=30\n1 15 {face[0]:g} 0 {face[2]:g} {m} 55969.dat\n")
    report = check_model(lib, parse_model(text), {"55969.dat": (0.0, 0.0, -1.0)})
    (s,) = report.sensors
    assert abs(s.facing_error) < 0.01
    assert abs(s.bearing_error) < BEARING_TOL_DEG
    report = check_model(lib, parse_model(text.replace("bearing=30", "bearing=-30")), {"55969.dat": (0.0, 0.0, -1.0)})
    assert any("sensor IR0.08" in p for p in report.problems)


def test_build_check_command(lib, tmp_path, capsys, monkeypatch):
    good = tmp_path / "good.ldr"
    good.write_text(text_of(chassis(lib)))
    assert main(["build-check", str(good), "--ldraw", lib]) == 0
    assert "passes" in capsys.readouterr().out
    bad = tmp_path / "bad.ldr"
    pieces = chassis(lib)
    bad.write_text(text_of(moved(pieces, index_of(pieces, "39370c01.dat"), dx=2.5)))
    assert main(["build-check", str(bad), "--ldraw", lib]) == 1
    assert "not connected" in capsys.readouterr().out
    assert main(["build-check", str(tmp_path / "missing.ldr"), "--ldraw", lib]) == 2
    assert main(["build-check", str(good), "--ldraw", str(tmp_path)]) == 2
    assert "is not an LDraw library" in capsys.readouterr().err
    monkeypatch.setenv("LDRAWDIR", lib)                  # the library from the environment, as LDraw tools do
    assert main(["build-check", str(good)]) == 0
    monkeypatch.setenv("LDRAWDIR", str(tmp_path))
    assert main(["build-check", str(good)]) == 2
    (tmp_path / "broken.ldr").write_text("1 16 0 0 zero 1 0 0 0 1 0 0 0 1 3701.dat\n")
    assert main(["build-check", str(tmp_path / "broken.ldr"), "--ldraw", lib]) == 2
    assert "broken.ldr:1" in capsys.readouterr().err
    # a part the library lacks: the model's line that places it
    unknown = tmp_path / "unknown.ldr"
    unknown.write_text(text_of(chassis(lib)) + "1 16 0 -24 0 1 0 0 0 1 0 0 0 1 nosuchpart.dat\n")
    assert main(["build-check", str(unknown), "--ldraw", lib]) == 2
    line = len(unknown.read_text().splitlines())
    assert capsys.readouterr().err == (f"circuitc: error: {unknown}:{line}: nosuchpart.dat: not in the LDraw "
                                       f"library {lib}\n")


def test_studs_join_a_brick_to_the_one_below_and_one_mm_off_they_do_not(lib):
    # two 2 x 4 bricks (3001): the upper one's bottom face on the lower one's studs, 24 LDU up
    below = "1 4 0 0 0 1 0 0 0 1 0 0 0 1 3701.dat\n"
    on = below + "1 1 0 -24 0 1 0 0 0 1 0 0 0 1 3701.dat\n"
    report = check_model(lib, parse_model(on), {})
    assert report.connections == [(0, 1, "stud")] and report.overlaps == []
    off = below + "1 1 2.5 -24 0 1 0 0 0 1 0 0 0 1 3701.dat\n"      # 1 mm along X: off the stud grid
    report = check_model(lib, parse_model(off), {})
    assert report.connections == [] and any("not connected" in p for p in report.problems)
    sunk = below + "1 1 0 -14 0 1 0 0 0 1 0 0 0 1 3701.dat\n"       # 4 mm into the brick below
    report = check_model(lib, parse_model(sunk), {})
    assert report.overlaps and max(v for *_, v in report.overlaps) > 100


def gear_train(driver="3647.dat", driven="3649.dat", holes_apart=3, off=0.0):
    """A beam with two axles standing in its holes, a gear on each above it (LDraw text)."""
    beam = "1 71 0 0 0 1 0 0 0 1 0 0 0 1 32278.dat"
    z = 20.0 * holes_apart + off
    lines = [beam]
    for zz, gear in ((0.0, driver), (z, driven)):
        lines.append(f"1 72 0 -20 {zz:g} 0 -1 0 1 0 0 0 0 1 3705.dat")        # an axle, 4 studs, standing
        lines.append(f"1 71 0 -30 {zz:g} 1 0 0 0 0 1 0 -1 0 {gear}")       # its gear, axis vertical
    return "\n".join(lines) + "\n"


def test_gears_at_the_pitch_radii_sum_mesh(lib):
    report = check_model(lib, parse_model(gear_train()), {})
    assert [(report.names[i].split()[0], report.names[j].split()[0], r) for i, j, r in report.meshes] == \
        [("3647.dat", "3649.dat", 5.0)]
    assert not any(p.startswith("gears") for p in report.problems)
    assert len(report.components) == 1


def test_gears_off_their_mesh_are_found(lib):
    moved = check_model(lib, parse_model(gear_train(off=2.5)), {})      # the driven axle and gear 1 mm off
    assert any(p.startswith("gears do not mesh:") and "24.0 mm" in p for p in moved.problems), moved.summary()
    wrong = check_model(lib, parse_model(gear_train(driver="4019.dat")), {})   # 16 + 40 teeth need 28 mm, not 24
    assert any(p.startswith("gears do not mesh:") and "28.0 mm" in p for p in wrong.problems), wrong.summary()
    assert wrong.meshes == [] and moved.meshes == []


def _with_matrix(pieces, index, matrix):
    out = list(pieces)
    p = out[index]
    out[index] = type(p)(p.file, p.colour, p.pos, np.asarray(matrix, dtype=float) @ np.asarray(p.matrix, dtype=float),
                         p.step, p.role, p.attrs, p.comment)
    return out


def test_a_scaled_part_is_a_one_line_error_naming_its_line(lib):
    pieces = chassis(lib)
    k = index_of(pieces, "6578.dat")                     # a tyre, 1.1 times its size in the wheel's plane
    text = text_of(_with_matrix(pieces, k, np.diag([1.1, 1.1, 1.0])))
    with pytest.raises(CircuitcError) as err:
        parse_model(text, "m.ldr")
    assert "scaled or sheared" in err.value.what and err.value.where.startswith("m.ldr:")
    assert "6578.dat" in text.splitlines()[int(err.value.where.split(":")[1]) - 1]


def test_a_mirrored_motor_is_a_problem_and_a_mirrored_pin_is_not(lib):
    pieces = chassis(lib)
    mirror = np.diag([-1.0, 1.0, 1.0])
    k = index_of(pieces, "53787.dat")                    # the NXT motor: its mirror image is no real part
    report = check_model(lib, parse_model(text_of(_with_matrix(pieces, k, mirror))), {})
    assert any(p.startswith("mirrored: 53787.dat") for p in report.problems), report.problems
    k = index_of(pieces, "3705.dat")                     # an axle: its mirror image is the axle turned
    report = check_model(lib, parse_model(text_of(_with_matrix(pieces, k, mirror))), {})
    assert not any(p.startswith("mirrored") for p in report.problems), report.problems


def test_a_byte_order_mark_does_not_hide_the_first_line(lib, tmp_path):
    pieces = chassis(lib)
    floating = moved(pieces, index_of(pieces, "39370c01.dat"), dy=-400.0)
    k = index_of(floating, "39370c01.dat")
    text = floating[k].line() + "\n" + text_of(floating[:k] + floating[k + 1:])
    path = tmp_path / "bom.ldr"
    path.write_bytes(b"\xef\xbb\xbf" + text.encode("utf-8"))
    report = check_model(lib, read_model(path), {})
    assert any("not connected" in p and "39370c01.dat (line 1" in p for p in report.problems), report.problems
