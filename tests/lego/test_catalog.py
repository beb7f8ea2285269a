"""The LEGO catalog against the LDraw parts list (tests/data/ldraw-parts.tsv, CC BY 4.0 LDraw.org)."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from circuitc.lego.catalog import load_catalog

TSV = Path(__file__).resolve().parents[1] / "data" / "ldraw-parts.tsv"


@pytest.fixture(scope="module")
def ldraw():
    with open(TSV, encoding="utf-8", newline="") as handle:
        rows = list(csv.DictReader(handle, delimiter="\t", quoting=csv.QUOTE_NONE))
    return {r["file"]: r for r in rows}


@pytest.fixture(scope="module")
def catalog():
    return load_catalog()


def test_every_part_number_and_title_is_in_ldraw(catalog, ldraw):
    assert len(catalog.parts) > 40
    for file, part in catalog.parts.items():
        assert file in ldraw, f"{file} is not in the LDraw parts list"
        assert part.title == ldraw[file]["title"], f"{file}: catalog title {part.title!r} != LDraw {ldraw[file]['title']!r}"
        assert part.number == file[:-4]


def test_wheel_assemblies_are_in_ldraw(catalog, ldraw):
    for file, title in catalog.assemblies.items():
        assert ldraw[file]["title"] == title
    for w in catalog.wheels:
        if w.assembly:
            # the assembly names the same tyre (by its LDraw title) as the wheel's tyre part
            assert w.tyre.title.split("Tyre")[-1].strip().split()[0] in ldraw[w.assembly]["title"]


def _tyre_diameter_from_title(title: str) -> tuple[float, float]:
    """LDraw tyre nomenclature: 'width/profile x rim' (mm, % of width, mm)."""
    m = re.match(r"Tyre\s+([\d.]+)\s*/\s*([\d.]+)\s*x\s*([\d.]+)", title)
    assert m, title
    width, profile, rim = (float(g) for g in m.groups())
    return rim + 2 * width * profile / 100, width


def test_wheel_sizes_match_lego_names_and_ldraw_titles(catalog, ldraw):
    for w in catalog.wheels:
        diameter, width = _tyre_diameter_from_title(w.tyre.title)
        assert abs(diameter - w.diameter_mm) / w.diameter_mm < 0.03, (w.id, diameter)
        assert abs(width - w.width_mm) <= 1.0, (w.id, width)
        if w.lego_size:
            d, x = (float(v) for v in w.lego_size.split(" x "))
            assert (d, x) == (w.diameter_mm, w.width_mm)
            keywords = ldraw[w.rim.file]["keywords"] + "," + ldraw[w.tyre.file]["keywords"]
            assert w.lego_size in keywords, f"{w.id}: LEGO size {w.lego_size!r} not in the LDraw keywords"
        else:
            assert "ldraw-tyre-names" in w.size_source


def test_wheel_radii_cover_the_body_bounds(catalog):
    radii = [w.radius_cm for w in catalog.wheels]
    assert min(radii) < 1.3 and max(radii) > 2.9


def test_beams_axles_gears_match_their_titles(catalog):
    for holes, part in catalog.beams.items():
        assert re.fullmatch(rf"Technic Beam\s+{holes}", part.title), part.title
    for length, part in catalog.axles.items():
        assert re.fullmatch(rf"Technic Axle\s+{length}", part.title), part.title
    for g in catalog.gears:
        assert re.match(rf"Technic Gear\s+{g.teeth} Tooth", g.part.title), g.part.title
        assert ("Double Bevel" in g.part.title) == (g.family == "double-bevel")


def test_kits(catalog, ldraw):
    rcx, nxt, ev3 = catalog.kit("rcx"), catalog.kit("nxt"), catalog.kit("ev3")
    assert (rcx.brick.input_ports, nxt.brick.input_ports, ev3.brick.input_ports) == (3, 4, 4)
    assert "RCX" in ldraw[rcx.brick.part.file]["title"]
    assert "NXT" in ldraw[nxt.brick.part.file]["title"]
    assert "EV3" in ldraw[ev3.brick.part.file]["title"]
    assert [m.part.file for m in rcx.motors] == ["71427.dat"]
    assert [m.part.file for m in nxt.motors] == ["53787.dat"]
    assert {m.part.file for m in ev3.motors} == {"95658.dat", "99455.dat"}
    assert rcx.ir_sensor.part.lego == "9758" and "Sensor Light" in rcx.ir_sensor.part.title
    assert "Light Sensor" in nxt.ir_sensor.part.title and "Infrared" in ev3.ir_sensor.part.title
    assert rcx.multiplexer is None
    assert nxt.multiplexer.channels == 4 and ev3.multiplexer.channels == 3


def test_motor_figures_and_time_constants(catalog):
    rpm = {m.part.number: m.no_load_rpm for k in catalog.kits.values() for m in k.motors}
    assert rpm == {"71427": 360, "53787": 170, "95658": 170, "99455": 250}
    for kit in catalog.kits.values():
        for m in kit.motors:
            assert m.speed_source in catalog.sources
            assert 0 < m.time_constant() < 0.01   # a LEGO motor alone reaches speed in milliseconds
            assert m.time_constant(1e-4) > m.time_constant()


def test_unknown_kit_is_a_one_line_error(catalog):
    from circuitc.errors import CircuitcError
    with pytest.raises(CircuitcError, match="unknown kit 'wedo'.*rcx, nxt, ev3"):
        catalog.kit("wedo")


def test_attribution_names_ldraw(catalog):
    assert "CC BY 4.0" in catalog.attribution and "LDraw.org" in catalog.attribution
