"""The files of a build sheet, the build-sheet command and its errors."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from circuitc.body import PAPER_BODY
from circuitc.lego.ldraw import parse_type1
from circuitc.lego.sheet import OUTPUT_FILES, loose_parts, make_sheet, plan_build, wheel_base_record, write_sheet
from circuitc.cli.main import main
from circuitc.errors import CircuitcError
from circuitc.individual import FORMAT, Individual, load_individual
from circuitc.tree import PAPER_BRAIN, parse
from tests.lego.ldraw_lib import ldraw_library

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TSV = Path(__file__).resolve().parents[1] / "data" / "ldraw-parts.tsv"
LDRAW_FILES = {line.split("\t", 1)[0] for line in TSV.read_text(encoding="utf-8").splitlines()[1:]}
SMALL_BRAIN = "(PROG (> IR 0.97 IR 0.03) (> IR 0.5 0.4))"


def individual(brain=PAPER_BRAIN, body=None):
    return {"format": FORMAT, "brain": brain, "body": body or PAPER_BODY.as_dict(),
            "task": "coevolve-obstacle-avoidance", "fitness": 12.5, "seed": 3, "note": "kept"}


@pytest.fixture(scope="module")
def nxt_sheet():
    ind = Individual(parse(PAPER_BRAIN), PAPER_BODY, task="coevolve-obstacle-avoidance")
    return make_sheet(ind, "nxt", source="paper.json", multiplexer=True)


def test_ldraw_model_has_valid_type1_lines_with_real_parts(nxt_sheet):
    lines = nxt_sheet.files["model.ldr"].splitlines()
    assert lines[0] == "0 FILE model.ldr" and any("CC BY 4.0" in line for line in lines)
    submodels = {line.split(None, 2)[2].lower() for line in lines if line.startswith("0 FILE ")}
    type1 = [line for line in lines if line.startswith("1 ") and line.split()[-1].lower() not in submodels]
    assert len(type1) > 30
    files = set()
    for line in type1:
        colour, pos, matrix, file = parse_type1(line)
        files.add(file)
        a, b, c, d, e, f, g, h, i = matrix
        det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
        assert det == pytest.approx(1.0, abs=1e-3), line      # a rotation, never a mirror
        assert all(abs(v) < 2000 for v in pos)               # within 80 cm, in LDU
    assert files <= LDRAW_FILES
    for needed in ("53788.dat", "53787.dat", "2994.dat", "6578.dat", "39370c01.dat"):
        assert needed in files
    assert "0 STEP" in lines
    assert sum(line.endswith(" 55969.dat") for line in type1) == 8              # every sensor placed
    for line in lines:
        assert line.split()[0] in ("0", "1")


def test_bom_csv_lists_real_parts(nxt_sheet):
    rows = list(csv.DictReader(io.StringIO(nxt_sheet.files["bom.csv"])))
    assert list(rows[0]) == ["part", "ldraw_file", "name", "quantity"]
    by_part = {r["part"]: r for r in rows if r["ldraw_file"]}
    assert by_part["53787"]["quantity"] == "2" and by_part["53788"]["quantity"] == "1"
    loose = [r for r in rows if not r["ldraw_file"]]
    assert by_part["55969"]["quantity"] == "8"
    assert any("cables" in r["name"] for r in loose)
    assert any("NSX2020" in r["name"] and r["quantity"] == "2" for r in loose)
    titles = dict(line.split("\t")[:2] for line in TSV.read_text(encoding="utf-8").splitlines()[1:])
    for r in rows:
        if r["ldraw_file"]:
            assert r["ldraw_file"] in LDRAW_FILES and r["ldraw_file"] == r["part"] + ".dat"
            assert r["name"] == titles[r["ldraw_file"]]          # exactly the LDraw title
        assert int(r["quantity"]) > 0


def test_bom_counts_equal_the_model(nxt_sheet):
    from collections import Counter

    from circuitc.lego.model import parse_model

    placed = Counter(p.file for p in parse_model(nxt_sheet.files["model.ldr"]))
    rows = list(csv.DictReader(io.StringIO(nxt_sheet.files["bom.csv"])))
    assert {r["ldraw_file"]: int(r["quantity"]) for r in rows if r["ldraw_file"]} == dict(placed)
    assert nxt_sheet.plan.check.ok
    assert nxt_sheet.plan.built.wheel_base == pytest.approx(nxt_sheet.plan.check.wheel_base_mm / 10, abs=1e-3)


def test_svg_is_well_formed_and_to_scale(nxt_sheet):
    root = ET.fromstring(nxt_sheet.files["top-view.svg"])
    assert root.get("width").endswith("mm")
    width_mm = float(root.get("width")[:-2])
    assert float(root.get("viewBox").split()[2]) == pytest.approx(width_mm)
    ns = "{http://www.w3.org/2000/svg}"
    assert len([p for p in root.iter(f"{ns}polygon") if "sensor" in p.get("class", "")]) == 8
    assert len(root.findall(f".//{ns}line[@class='sensor-direction']")) == 8


def test_html_is_self_contained(nxt_sheet):
    html = nxt_sheet.files["sheet.html"]
    assert "<svg" in html and 'id="parts"' in html and 'id="deviations"' in html
    for ref in ('src="http', "href=\"http", "<link", "<script src"):
        assert ref not in html


def test_markdown_sheet(nxt_sheet):
    md = nxt_sheet.files["sheet.md"]
    assert md.startswith("# LEGO build sheet") and "| wheel base |" in md and "55969" in md


def test_built_body_json_is_a_loadable_individual(nxt_sheet, tmp_path):
    path = tmp_path / "built.json"
    path.write_text(nxt_sheet.files["built-body.json"])
    ind = load_individual(path)
    assert ind.body == nxt_sheet.plan.built and ind.fitness is None
    assert ind.extra["build"]["kit"] == "nxt" and len(ind.extra["build"]["sensors"]) == 8


def test_cli_writes_every_file(tmp_path, capsys):
    src = tmp_path / "ind.json"
    src.write_text(json.dumps(individual()))
    out = tmp_path / "sheet"
    assert main(["build-sheet", str(src), "--kit", "rcx", "-o", str(out), "--multiplexer", "--no-pictures"]) == 2
    assert main(["build-sheet", str(src), "--kit", "ev3", "-o", str(out), "--multiplexer", "--no-pictures"]) == 0
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".circuitc.")) == sorted(OUTPUT_FILES)
    assert "8 sensors (2 multiplexers)" in capsys.readouterr().out
    kept = load_individual(out / "built-body.json")
    assert kept.extra["note"] == "kept" and kept.task == "coevolve-obstacle-avoidance"
    # again into the same folder: files replaced, nothing else left behind
    # (the pictures, LeoCAD's, are tested in tests/lego/test_chromium.py)
    assert main(["build-sheet", str(src), "--kit", "nxt", "-o", str(out), "--multiplexer", "--no-pictures"]) == 0
    listed = sorted(p.name for p in out.iterdir() if not p.name.startswith(".circuitc."))
    assert listed == sorted(OUTPUT_FILES)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".sheet.")]


@pytest.mark.parametrize("body, kit, extra, message", [
    ({"motor_time_constant": 0.68, "wheel_base": 10.0, "wheel_radius": 3.5, "body_size": 12.0}, "nxt", [],
     "body.wheel_radius: 3.5 cm is outside 1 .. 3 cm"),
    ({"motor_time_constant": 0.68, "wheel_base": 20.0, "wheel_radius": 1.5, "body_size": 12.0}, "nxt", [],
     "wheel base 20 cm exceeds the body size 12 cm"),
    (None, "rcx", ["--multiplexer"], "the brain reads 8 sensors but the LEGO Mindstorms RCX"),
    (None, "nxt", [], "the brain reads 8 sensors but the LEGO Mindstorms NXT brick has only 4 sensor ports"),
    (None, "mindstorms-x", [], "--kit: unknown kit 'mindstorms-x' (known: rcx, nxt, ev3)"),
])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, body, kit, extra, message):
    src = tmp_path / "ind.json"
    data = individual(body=body)
    src.write_text(json.dumps(data))
    out = tmp_path / "sheet"
    assert main(["build-sheet", str(src), "--kit", kit, "-o", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith("circuitc: error: ") and err.count("\n") == 1 and message in err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ind.json"]


def test_error_keeps_an_existing_sheet_untouched(tmp_path):
    src = tmp_path / "ind.json"
    src.write_text(json.dumps(individual(brain=SMALL_BRAIN)))
    out = tmp_path / "sheet"
    assert main(["build-sheet", str(src), "--kit", "rcx", "-o", str(out)]) == 0
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert main(["build-sheet", str(src), "--kit", "lego", "-o", str(out)]) == 2
    assert {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_khepera_and_bare_trees_are_refused(tmp_path, capsys):
    src = tmp_path / "k.json"
    src.write_text(json.dumps({"format": FORMAT, "brain": "(PROG (> IR2 IR5))", "body": "khepera"}))
    assert main(["build-sheet", str(src), "--kit", "nxt", "-o", str(tmp_path / "o")]) == 2
    assert "needs an evolved body plan" in capsys.readouterr().err
    tree = tmp_path / "t.txt"
    tree.write_text(SMALL_BRAIN)
    assert main(["build-sheet", str(tree), "--kit", "nxt", "-o", str(tmp_path / "o")]) == 2
    assert "needs an individual file" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_output_path_that_is_a_file(tmp_path, capsys):
    src = tmp_path / "ind.json"
    src.write_text(json.dumps(individual(brain=SMALL_BRAIN)))
    (tmp_path / "taken").write_text("x")
    assert main(["build-sheet", str(src), "--kit", "nxt", "-o", str(tmp_path / "taken")]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    with pytest.raises(CircuitcError):
        write_sheet(make_sheet(load_individual(src), "nxt"), tmp_path / "taken")


_WRITER = """
import os, sys, time
from circuitc.individual import load_individual
from circuitc.lego.sheet import make_sheet, write_sheet
sheet = make_sheet(load_individual(sys.argv[1]), "nxt", pictures=False)
# stop inside write_sheet, after its temporary folder holds a first file: killed, or still writing
os.fsync = (lambda fd: os.kill(os.getpid(), 9)) if sys.argv[3] == "kill" else (lambda fd: time.sleep(60))
write_sheet(sheet, sys.argv[2])
"""


def _dot_folders(parent: Path) -> set[str]:
    return {p.name for p in parent.iterdir() if p.is_dir() and p.name.startswith(".")}


def test_a_killed_writers_temporary_folder_is_removed_and_a_live_ones_kept(tmp_path):
    import os
    import subprocess
    import sys
    import time

    src = tmp_path / "ind.json"
    src.write_text(json.dumps(individual(brain=SMALL_BRAIN)))
    out = tmp_path / "sheet"
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])}
    live = subprocess.Popen([sys.executable, "-c", _WRITER, str(src), str(out), "sleep"], env=env)
    try:
        deadline = time.monotonic() + 60
        while not _dot_folders(tmp_path) and time.monotonic() < deadline:
            time.sleep(0.1)
        writing = _dot_folders(tmp_path)
        assert len(writing) == 1 and str(live.pid) in writing.copy().pop().split(".")
        killed = subprocess.run([sys.executable, "-c", _WRITER, str(src), str(out), "kill"], env=env)
        assert killed.returncode == -9
        stale = _dot_folders(tmp_path) - writing
        assert len(stale) == 1 and any((tmp_path / stale.copy().pop()).iterdir())  # left by SIGKILL, half written
        assert main(["build-sheet", str(src), "--kit", "nxt", "-o", str(out), "--no-pictures", "--no-resim"]) == 0
        assert _dot_folders(tmp_path) == writing  # the killed writer's folder went, the live one's stays
    finally:
        live.kill()
        live.wait()
    assert sorted(p.name for p in out.iterdir() if not p.name.startswith(".circuitc.")) == sorted(OUTPUT_FILES)


def test_multiplexers_get_their_cables_in_the_parts_list():
    ldraw_library()
    plan = plan_build(load_individual(EXAMPLES / "paper-robot.json"), "nxt", multiplexer=True)
    cables = next(q for name, q, _ in loose_parts(plan) if name == "connector cables")
    assert plan.multiplexers == 2 and cables == 2 + len(plan.sensors) + 2


@pytest.mark.parametrize("kit, body", [("rcx", dict(wheel_base=8.0, wheel_radius=3.0, body_size=10.0)),
                                       ("nxt", dict(wheel_base=8.0, wheel_radius=1.0, body_size=10.0))])
def test_the_wheel_base_is_told_as_measured_in_the_model(kit, body):
    # the draft's stud count (13 studs, 10.4 cm) and the design's aim (8.70 cm) said other bases than the model's
    ldraw_library()
    ind = load_individual(EXAMPLES / "evolved-coevolve-obstacle-avoidance.json")
    plan = plan_build(dataclasses.replace(ind, body=dataclasses.replace(ind.body, **body)), kit)
    measured = plan.check.wheel_base_mm
    assert wheel_base_record(plan) == {"wheel_base_mm": round(measured, 1)}
    for w in plan.warnings:
        if w.startswith("wheel base"):
            assert f"built {measured / 10:.3g} cm (measured in the model)" in w, w
    assert plan.built.wheel_base == pytest.approx(measured / 10, abs=1e-4)
