"""The HTML sheet as a browser shows it: headless Chromium renders it; drawing and parts table are there."""

from __future__ import annotations

import re

import pytest

from circuitc.body import PAPER_BODY
from circuitc.lego.sheet import make_sheet, write_sheet
from circuitc.individual import Individual
from circuitc.tree import PAPER_BRAIN, parse
from tests.toolchain import chromium, require_tool


@pytest.fixture(scope="module")
def sheet_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("sheet") / "nxt"
    ind = Individual(parse(PAPER_BRAIN), PAPER_BODY)
    require_tool("leocad")
    require_tool("xvfb-run")
    write_sheet(make_sheet(ind, "nxt", source="paper-robot.json", multiplexer=True, pictures=True), out)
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


def test_chromium_shows_every_build_step_with_its_picture(sheet_dir, tmp_path):
    dom = chromium(tmp_path, "--dump-dom", (sheet_dir / "sheet.html").as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    steps = re.search(r'<ol class="steps">(.*?)</ol>', dom.stdout, re.S)
    assert steps, "build steps missing"
    items = re.findall(r"<li>(.*?)</li>", steps.group(1), re.S)
    model_steps = (sheet_dir / "model.ldr").read_text().splitlines().count("0 STEP")
    assert len(items) == model_steps == 7
    for item in items:
        assert "Parts:" in item and re.search(r'<img class="step"[^>]*src="data:image/png;base64,', item)
    assert len(re.findall(r'<img class="view"', dom.stdout)) == 3


def test_step_pictures_show_the_model_growing(sheet_dir):
    import numpy as np
    from PIL import Image

    drawn = []
    for k in range(1, 8):
        grey = np.asarray(Image.open(sheet_dir / "pictures" / f"step{k:02d}.png").convert("L"), dtype=int)
        drawn.append(int((abs(grey - grey[0, 0]) > 8).sum()))      # pixels of the model
    assert drawn[0] > 1000 and drawn[-1] > drawn[0]              # something drawn, more at the end
    assert len(list((sheet_dir / "pictures").iterdir())) == 7 + 4  # the steps and four views


def test_chromium_screenshot_is_not_blank(sheet_dir, tmp_path):
    png = tmp_path / "sheet.png"
    shot = chromium(tmp_path, f"--screenshot={png}", "--window-size=1000,1400", (sheet_dir / "sheet.html").as_uri())
    assert shot.returncode == 0 and png.exists(), shot.stderr[-2000:]
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000   # a blank page compresses to a few kB
