"""``circuitc run``: every stage on a tiny run, the report in a browser, failure and resume."""

from __future__ import annotations

import json
import re

import pytest

from circuitc.cli.main import main
from circuitc.errors import CircuitcError
from circuitc.pipeline import run as pipeline
from tests.toolchain import chromium, require_enki, require_tool

#: the number of stages, as the run log counts them ("[2/N] circuit ...")
N = len(pipeline.STAGES)

TINY = ["--generations", "2", "--pop", "6", "--trials", "1", "--steps", "60", "--verify-trials", "2", "--quiet"]
STAGE_FOLDERS = ("evolve", "circuit", "trajectory", "verify", "transfer", "firmware", "build", "report")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    require_tool("gcc")
    require_tool("dot")
    out = tmp_path_factory.mktemp("run") / "coevolve"
    assert main(["run", "coevolve-obstacle-avoidance", "--out", str(out), *TINY]) == 0
    return out


def test_every_stage_leaves_its_summary_and_files(run_dir):
    for folder in STAGE_FOLDERS:
        assert json.loads((run_dir / folder / "stage.json").read_text())
    assert (run_dir / "evolve" / "best.json").exists() and (run_dir / "evolve" / "fitness.png").exists()
    for name in ("circuit.v", "circuit.blif", "circuit.aag", "tree.svg", "netlist.svg"):
        assert (run_dir / "circuit" / name).stat().st_size > 0
    verify = json.loads((run_dir / "verify" / "stage.json").read_text())
    assert verify["identical"] and len(verify["controllers"]) == 3
    firmware = json.loads((run_dir / "firmware" / "stage.json").read_text())
    assert {t["target"] for t in firmware["targets"]} == {"host", "khepera", "khepera4", "rcx", "nxt", "ev3"}
    for t in firmware["targets"]:
        if t["status"] == "not possible":
            assert "sensor" in t["reason"] and not (run_dir / "firmware" / t["target"]).exists()
        else:
            assert (run_dir / "firmware" / t["target"] / "circuit.c").exists()
    assert (run_dir / "build" / "sheet.html").exists() and (run_dir / "build" / "model.ldr").exists()
    assert (run_dir / "report.html").exists()


def test_the_transfer_stage_ran_the_robot_in_enki(run_dir):
    require_enki()  # (without it the stage says it was skipped: tests/cli/test_faults.py)
    transfer = json.loads((run_dir / "transfer" / "stage.json").read_text())
    assert transfer["trials"] == 2 and set(transfer["enki"]) >= {"bump_free", "mean_distance"}
    assert (run_dir / "transfer" / "trajectories.png").exists()
    assert json.loads((run_dir / "transfer" / "transfer.json").read_text())["enki"] == transfer["enki"]


def test_the_transfer_stage_is_skipped_not_failed_without_enki(monkeypatch):
    from circuitc.pipeline import stages

    monkeypatch.setattr(stages, "enki_available", lambda: False)
    summary = stages.stage_transfer(None)  # type: ignore[arg-type]  (it looks at nothing else)
    assert summary == {"skipped": "libenki-dev or g++ is not installed",
                       "line": "skipped: libenki-dev or g++ is not installed"}


def test_report_in_chromium_shows_every_part(run_dir, tmp_path):
    dom = chromium(tmp_path, "--dump-dom", (run_dir / "report.html").as_uri())
    assert dom.returncode == 0, dom.stderr[-2000:]
    html = dom.stdout
    assert re.search(r'id="fitness-curve"><img src="data:image/png;base64,', html)
    assert re.search(r'id="trajectory"><img src="data:image/png;base64,', html)
    for picture in ("tree-picture", "netlist-picture"):
        assert re.search(rf'id="{picture}"><svg', html), picture
    metrics = re.search(r'<table id="metrics">(.*?)</table>', html, re.S).group(1)
    assert len(re.findall(r"<tr>", metrics)) == 3
    verify = re.search(r'<table id="verify">(.*?)</table>', html, re.S).group(1)
    assert verify.count('class="ok">yes') == 4
    firmware = re.search(r'<table id="firmware">(.*?)</table>', html, re.S).group(1)
    assert len(re.findall(r"<tr>", firmware)) == 7 and "circuit.c" in firmware
    assert re.search(r'id="drawing"><svg', html) and 'href="build/sheet.html"' in html
    assert "proven equivalent" in html
    assert 'id="transfer"' in html
    require_enki()
    transfer = re.search(r'<table id="transfer-table">(.*?)</table>', html, re.S)
    assert transfer is not None and len(re.findall(r"<tr>", transfer.group(1))) == 3


def test_report_screenshot_is_not_blank(run_dir, tmp_path):
    import numpy as np
    from PIL import Image

    png = tmp_path / "report.png"
    shot = chromium(tmp_path, f"--screenshot={png}", "--window-size=1100,3000", "--virtual-time-budget=3000",
                    (run_dir / "report.html").as_uri())
    assert shot.returncode == 0 and png.stat().st_size > 50_000, shot.stderr[-2000:]
    with Image.open(png) as im:
        top = np.asarray(im.convert("RGB"))[:900].reshape(-1, 3).astype(int)
    # the replay player in the first screen drew the robot (its script places the hidden body)
    assert (np.abs(top - (0xB0, 0xC4, 0xDE)).sum(axis=1) < 6).sum() > 100


def test_report_embeds_the_replay_of_the_best_robot(run_dir):
    html = (run_dir / "report.html").read_text()
    assert '<div class="circuitc-replay" id="replay">' in html and 'href="trajectory/replay.html"' in html
    page = (run_dir / "trajectory" / "replay.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "circuitc-replay" in page


def test_a_failed_stage_stops_keeps_earlier_work_and_resume_finishes(tmp_path, monkeypatch, capsys):
    require_tool("gcc")
    out = tmp_path / "run"
    calls = []

    def broken(ctx):
        calls.append("firmware")
        raise CircuitcError("firmware", "disk on fire")

    stages = list(pipeline.STAGES)
    monkeypatch.setattr(pipeline, "STAGES", [(n, f, broken if n == "firmware" else fn) for n, f, fn in stages])
    assert main(["run", "obstacle-avoidance", "--out", str(out), *TINY]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert err.startswith("circuitc: error: run: firmware: disk on fire; earlier stages are kept in")
    assert "--resume" in err
    best = out / "evolve" / "best.json"
    before = best.stat().st_mtime_ns
    assert (out / "verify" / "stage.json").exists() and not (out / "firmware" / "stage.json").exists()

    monkeypatch.setattr(pipeline, "STAGES", stages)
    assert main(["run", "obstacle-avoidance", "--out", str(out), *TINY[:-1], "--resume"]) == 0
    log = capsys.readouterr().err
    assert "evolve: finished earlier, kept" in log and "verify: finished earlier, kept" in log
    assert best.stat().st_mtime_ns == before
    assert (out / "report.html").exists()
    build = json.loads((out / "build" / "stage.json").read_text())
    assert build["built"] is False and "fixed" in build["reason"]


def test_bad_options_are_one_line_errors(tmp_path, capsys):
    assert main(["run", "no-such-task", "--out", str(tmp_path / "x")]) == 2
    assert main(["run", "obstacle-avoidance", "--out", str(tmp_path / "x"), "--verify-trials", "0"]) == 2
    errors = capsys.readouterr().err.strip().splitlines()
    assert len(errors) == 2 and all(e.startswith("circuitc: error: ") for e in errors)
    assert not (tmp_path / "x").exists()


def test_build_stage_adds_multiplexers_when_the_brain_needs_more_ports(tmp_path):
    import shutil
    from pathlib import Path

    from circuitc.pipeline.stages import RunContext, stage_build
    from circuitc.tasks import load_task

    (tmp_path / "evolve").mkdir()
    shutil.copy(Path(__file__).resolve().parents[2] / "examples" / "paper-robot.json", tmp_path / "evolve" / "best.json")
    ctx = RunContext(evolution_task=load_task("coevolve-obstacle-avoidance"), out=tmp_path, kit="nxt", verify_trials=2)
    summary = stage_build(ctx)
    assert summary["built"] and summary["sensors"] == 8 and summary["multiplexers"] == 2
    ctx.kit = "rcx"
    with pytest.raises(CircuitcError, match="3 sensor ports"):
        stage_build(ctx)


def test_run_json_prints_the_stage_summaries(run_dir, capsys):
    assert main(["run", "coevolve-obstacle-avoidance", "--out", str(run_dir), *TINY, "--resume", "--json"]) == 0
    cap = capsys.readouterr()
    summary = json.loads(cap.out)
    assert summary["report"] == str(run_dir / "report.html") and cap.err == ""  # --quiet
    assert summary["stages"]["verify"] == json.loads((run_dir / "verify" / "stage.json").read_text())
def test_resume_reruns_a_stage_whose_files_are_missing_changed_or_unreadable(run_dir, tmp_path, capsys):
    import shutil

    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    recorded = json.loads((out / "circuit" / "stage.json").read_text())[pipeline.FILES_KEY]
    assert "circuit/circuit.v" in recorded and "circuit/stage.json" not in recorded
    verilog = (out / "circuit" / "circuit.v").read_text()
    (out / "circuit" / "circuit.v").unlink()
    assert main(["run", "coevolve-obstacle-avoidance", "--out", str(out), *TINY[:-1], "--resume"]) == 0
    log = capsys.readouterr().err
    assert f"[1/{N}] evolve: finished earlier, kept" in log
    assert f"[2/{N}] circuit: finished earlier, but circuit/circuit.v: missing: running it again" in log
    assert f"[4/{N}] verify ..." in log and "finished earlier, kept" not in log.split(f"[2/{N}]", 1)[1]
    assert (out / "circuit" / "circuit.v").read_text() == verilog

    (out / "verify" / "verify.json").write_text("{ not json")
    (out / "trajectory" / "trajectory.png").write_bytes(b"")
    assert main(["run", "coevolve-obstacle-avoidance", "--out", str(out), *TINY[:-1], "--resume"]) == 0
    log = capsys.readouterr().err
    assert f"[2/{N}] circuit: finished earlier, kept" in log
    assert f"[3/{N}] trajectory: finished earlier, but trajectory/trajectory.png: changed since the stage wrote it" in log
    assert json.loads((out / "verify" / "verify.json").read_text())["identical"]

    # a stage.json whose figures were changed is not trusted (the report reads them): it reruns
    build = json.loads((out / "build" / "stage.json").read_text())
    (out / "build" / "stage.json").write_text(json.dumps({**build, "deviations": "x"}))
    assert main(["run", "coevolve-obstacle-avoidance", "--out", str(out), *TINY[:-1], "--resume"]) == 0
    log = capsys.readouterr().err
    assert f"[7/{N}] build: finished earlier, but stage.json: changed since the stage wrote it: running it again" in log
    assert json.loads((out / "build" / "stage.json").read_text()) == build


def test_a_damaged_stage_record_or_json_file_is_not_trusted(tmp_path):
    (tmp_path / "evolve").mkdir()
    (tmp_path / "evolve" / "best.json").write_text("{ half")
    import hashlib

    def sealed(summary: dict) -> dict:
        return {**summary, pipeline.SUMMARY_KEY: pipeline.summary_digest(summary)}

    digest = hashlib.sha256(b"{ half").hexdigest()
    assert pipeline.damaged_file(tmp_path, sealed({pipeline.FILES_KEY: {"evolve/best.json": digest}})).startswith(
        "evolve/best.json: unreadable")
    assert pipeline.damaged_file(tmp_path, {"line": "no record"}) == "stage.json records no files"
    assert pipeline.damaged_file(tmp_path, sealed({pipeline.FILES_KEY: {}})) is None
    changed = {**sealed({pipeline.FILES_KEY: {}, "line": "x"}), "line": "y"}
    assert pipeline.damaged_file(tmp_path, changed) == "stage.json: changed since the stage wrote it"
    assert pipeline.damaged_file(tmp_path, {pipeline.FILES_KEY: {}}) == "stage.json: changed since the stage wrote it"


def test_report_gives_bearings_in_degrees_like_the_sheet_and_no_float_noise(run_dir):
    html = (run_dir / "report.html").read_text()
    table = re.search(r'<table id="deviations">(.*?)</table>', html, re.S).group(1)
    sheet = (run_dir / "build" / "sheet.md").read_text()
    bearings = [row for row in table.split("<tr>") if "bearing" in row]
    assert bearings and all("&deg;" in row and " %" not in row for row in bearings)
    for row in bearings:  # the same deviation as the sheet's
        name = re.search(r"<td>(sensor [^<]+ bearing)</td>", row).group(1)
        degrees = re.search(r"([+-]\d+\.\d)&deg;", row).group(1)
        assert re.search(rf"\| {re.escape(name)} \|[^\n]*\| {re.escape(degrees)}\u00b0 \|", sheet), (name, degrees)
    assert not re.search(r"\de-1\d", table + sheet)


def test_resume_refuses_another_evolution_and_reruns_what_other_options_change(run_dir, tmp_path, capsys):
    import shutil

    out = tmp_path / "run"
    shutil.copytree(run_dir, out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    refused = [
        (["obstacle-avoidance", *TINY], "(task coevolve-obstacle-avoidance, not obstacle-avoidance)"),
        (["coevolve-obstacle-avoidance", *TINY, "--generations", "3"], "(task.evolution.generations: 2 then, 3 now)"),
        (["coevolve-obstacle-avoidance", *TINY, "--seed", "4"], "(seed: 0 then, 4 now)"),
    ]
    for argv, said in refused:
        assert main(["run", *argv, "--out", str(out), "--resume"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and f"--resume: the run in {out} was evolved with another task or seed" in err
        assert said in err, err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    # another kit: only the build sheet and the report are made again
    assert main(["run", "coevolve-obstacle-avoidance", *TINY[:-1], "--kit", "ev3", "--out", str(out), "--resume"]) == 0
    log = capsys.readouterr().err
    assert f"[6/{N}] firmware: finished earlier, kept" in log
    assert f'[7/{N}] build: finished earlier, but its options changed (kit: "nxt" then, "ev3" now): running it ' \
           "again" in log
    assert "EV3" in (out / "build" / "sheet.md").read_text()
    # other test trials: from the first stage that uses them on
    assert main(["run", "coevolve-obstacle-avoidance", *TINY[:-1], "--kit", "ev3", "--verify-trials", "3",
                 "--out", str(out), "--resume"]) == 0
    log = capsys.readouterr().err
    assert f"[2/{N}] circuit: finished earlier, kept" in log
    assert f"[3/{N}] trajectory: finished earlier, but its options changed (verify_trials: 2 then, 3 now)" in log
    assert json.loads((out / "trajectory" / "stage.json").read_text())["trials"] == 3
    # a stage that recorded no options cannot be told to be this run's: it runs again
    record = json.loads((out / "firmware" / "stage.json").read_text())
    del record[pipeline.OPTIONS_KEY]
    record[pipeline.SUMMARY_KEY] = pipeline.summary_digest(record)
    (out / "firmware" / "stage.json").write_text(json.dumps(record))
    assert main(["run", "coevolve-obstacle-avoidance", *TINY[:-1], "--kit", "ev3", "--verify-trials", "3",
                 "--out", str(out), "--resume"]) == 0
    log = capsys.readouterr().err
    assert f"[5/{N}] transfer: finished earlier, kept" in log
    assert f"[6/{N}] firmware: finished earlier, but stage.json records no options: running it again" in log
