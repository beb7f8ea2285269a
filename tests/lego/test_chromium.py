"""The HTML sheet as a browser shows it: headless Chromium renders it; drawing and parts table are there."""

from __future__ import annotations

import re

import pytest

from circuitc.body import PAPER_BODY
from circuitc.lego.sheet import make_sheet, write_sheet
from circuitc.individual import Individual
from circuitc.tree import PAPER_BRAIN, parse
from tests.toolchain import chromium


@pytest.fixture(scope="module")
def sheet_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sheet") / "nxt"
    ind = Individual(parse(PAPER_BRAIN), PAPER_BODY)
    write_sheet(make_sheet(ind, "nxt", source="paper-robot.json", multiplexer=True), out)
    return out


def test_chromium_renders_the_drawing_and_the_parts_table(sheet_dir, tmp_path):
    dom = chromium(tmp_path, "--dump-dom", (sheet_dir / "sheet.html").as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    html = dom.stdout
    assert re.search(r'<svg[^>]*id="robot-top-view"', html)
    assert html.count('class="sensor sensor-level') == 8
    assert len(re.findall(r'class="wheel"', html)) == 2
    parts = re.search(r'<table id="parts">(.*?)</table>', html, re.S)
    assert parts, "parts table missing"
    rows = re.findall(r"<tr>(.*?)</tr>", parts.group(1), re.S)
    assert len(rows) >= 15 and any("55969.dat" in r for r in rows) and any("NSX2020" in r for r in rows)


def test_chromium_screenshot_is_not_blank(sheet_dir, tmp_path):
    png = tmp_path / "sheet.png"
    shot = chromium(tmp_path, f"--screenshot={png}", "--window-size=1000,1400", (sheet_dir / "sheet.html").as_uri())
    assert shot.returncode == 0 and png.exists(), shot.stderr[-2000:]
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000   # a blank page compresses to a few kB
