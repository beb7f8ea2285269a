"""The bench command: rows with ratios against baselines, as a table and as JSON."""

from __future__ import annotations

import json

from circuitc.bench import BenchRow
from circuitc.cli.main import main


def test_ratio_reads_as_times_better():
    assert BenchRow("x", "c", 200.0, "op/s", baseline=100.0).ratio == 2.0
    assert BenchRow("x", "c", 1.0, "s", baseline=4.0, higher_is_better=False).ratio == 4.0
    assert BenchRow("x", "c", 1.0, "bytes").ratio is None


def test_bench_sim_quick_json(capsys):
    assert main(["bench", "sim", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rows"] and all(r["benchmark"] == "sim" and r["value"] > 0 and r["ratio"] > 0 for r in out["rows"])
    assert {r["unit"] for r in out["rows"]} == {"robot-steps/s", "ns/robot-step"}
    cases = {r["case"] for r in out["rows"]}
    assert {"rollout vs its ray-test bound, n=10", "stage: sensing, n=30", "stage: records, n=30",
            "rollout, 16-wall arena, n=10", "rollout, obstacle arena, n=100"} <= cases


def test_unknown_benchmark_is_a_one_line_error(capsys):
    assert main(["bench", "nope"]) == 2
    assert "unknown benchmark 'nope'" in capsys.readouterr().err


def _without_deap(monkeypatch):
    import importlib.util

    from circuitc import bench

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "deap" else real(name, *a))
    monkeypatch.setattr(bench, "BENCHMARKS", {"sim": bench.BENCHMARKS["sim"], "evolve": bench.BENCHMARKS["evolve"]})


def test_without_deap_every_other_benchmark_runs_and_one_line_says_how_to_add_it(capsys, monkeypatch):
    _without_deap(monkeypatch)
    assert main(["bench", "--quick"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert any(line.startswith("sim ") for line in lines) and not any(line.startswith("evolve ") for line in lines)
    assert lines[-1] == ("evolve: skipped: its baseline needs deap, which is not installed: pip install "
                         "'circuitc[bench]' (in a checkout: .venv/bin/pip install '.[bench]')")
    assert main(["bench", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["skipped"][0]["benchmark"] == "evolve" and {r["benchmark"] for r in out["rows"]} == {"sim"}


def test_the_evolve_benchmark_without_deap_is_a_one_line_error(capsys, monkeypatch):
    _without_deap(monkeypatch)
    assert main(["bench", "evolve", "--quick"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "circuitc: error: bench evolve: its baseline needs deap" in err


def test_bench_sim_quick_has_the_row_against_enki(capsys):
    from circuitc.bench.sim import ENKI_CASE
    from circuitc.transfer import enki
    from tests.toolchain import require_tool

    require_tool("g++")
    if not enki.enki_available():
        require_tool(enki.ENKI_PACKAGE)  # skips (fails in CI) naming the package
    assert main(["bench", "sim", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    cases = [r["case"] for r in out["rows"]]
    row = out["rows"][cases.index(ENKI_CASE)]
    assert cases[cases.index(ENKI_CASE) - 1] == "obstacle arena, one robot, one call a step"
    assert row["value"] > 0 and row["baseline"] > 0 and row["ratio"] > 0 and row["baseline_name"].startswith("Enki")
    assert row["unit"] == "robot-steps/s" and out["skipped"] == []


def test_without_enki_the_quick_sim_bench_leaves_out_one_row_and_names_the_package(capsys, monkeypatch, tmp_path):
    from circuitc.bench.sim import ENKI_CASE
    from circuitc.transfer import enki

    monkeypatch.setattr(enki, "ENKI_HEADER", tmp_path / "absent.h")
    assert main(["bench", "sim", "--quick"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert not any(ENKI_CASE in line for line in lines[:-1])
    assert any("one robot, one call a step" in line for line in lines)
    assert lines[-1] == (f"sim: row {ENKI_CASE!r} skipped: Enki is not installed: install the Debian package "
                         "libenki-dev (apt-get install libenki-dev)")
    assert main(["bench", "sim", "--quick", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert ENKI_CASE not in {r["case"] for r in out["rows"]} and len(out["rows"]) > 10
    assert out["skipped"] == [{"benchmark": "sim", "case": ENKI_CASE, "reason": enki.enki_missing()}]
