"""--json on evolve, experiment and run: one JSON object on stdout, progress on stderr; errors
as a JSON object on stdout and the one line on stderr; and argparse errors without a doubled
prefix."""

from __future__ import annotations

import json

import pytest

from circuitc.cli.main import main

SMALL = ["--pop", "6", "--generations", "2", "--trials", "2", "--steps", "30", "--quiet"]


def _json_error(capsys, *argv) -> dict:
    assert main([str(a) for a in argv]) == 2
    cap = capsys.readouterr()
    line = cap.err.strip()
    assert line.startswith("circuitc: error: ") and "\n" not in line
    error = json.loads(cap.out)["error"]
    assert error["status"] == 2 and line == f"circuitc: error: {error['message']}"
    return error


def test_evolve_json_summary(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["evolve", "obstacle-avoidance", *SMALL, "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["task"] == "obstacle-avoidance" and summary["out"] == str(out)
    assert summary["brain"].startswith("(PROG") and summary["body"] is None
    best = json.loads((out / "best.json").read_text())
    assert summary["best_penalty"] == best["fitness"]


def test_experiment_json_summary_keeps_progress_on_stderr(tmp_path, capsys):
    out = tmp_path / "exp"
    assert main(["experiment", "obstacle-avoidance", *SMALL, "--runs", "2", "--out", str(out), "--json"]) == 0
    cap = capsys.readouterr()
    summary = json.loads(cap.out)
    assert summary["runs"] == 2 and summary == {**json.loads((out / "summary.json").read_text()), **summary}
    assert "run 1/2" in cap.err and "run 2/2" in cap.err


def test_errors_under_json_are_a_json_object_too(tmp_path, capsys):
    error = _json_error(capsys, "evolve", "obstacle-avoidance", "--pop", "1", "--out", tmp_path / "x", "--json")
    assert error["where"] == "--pop" and "4" in error["what"]
    error = _json_error(capsys, "experiment", "no-such-task", "--out", tmp_path / "y", "--json")
    assert "no-such-task" in error["message"]
    error = _json_error(capsys, "run", "--json")
    assert error["where"] == "run" and "required" in error["what"]


def test_plain_errors_print_no_json(capsys):
    assert main(["evolve", "obstacle-avoidance", "--pop", "1", "--out", "x"]) == 2
    assert capsys.readouterr().out == ""


@pytest.mark.parametrize("argv", [["no-such-command"], []])
def test_top_level_usage_errors_have_one_prefix(capsys, argv):
    assert main(argv) == 2
    line = capsys.readouterr().err.strip()
    assert line.startswith("circuitc: error: ") and "circuitc: error: circuitc:" not in line
    assert line.count("circuitc:") == 1


def test_dask_cluster_without_workers_is_the_one_line_error_with_the_resume_command(tmp_path, capsys):
    import distributed
    out = tmp_path / "run"
    with distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster:
        error = _json_error(capsys, "evolve", "obstacle-avoidance", *SMALL, "--out", out, "--scheduler",
                            cluster.scheduler_address, "--worker-timeout", "0.5", "--json")
    assert error["where"] == "--scheduler" and "no live Dask worker for 0.5 s" in error["what"]
    assert f"resume with: circuitc evolve obstacle-avoidance --out {out}" in error["what"]
    assert error["what"].endswith("--resume")


def test_worker_timeout_must_be_positive(tmp_path, capsys):
    error = _json_error(capsys, "evolve", "obstacle-avoidance", "--out", tmp_path / "x", "--worker-timeout", "0",
                        "--json")
    assert error["where"] == "--worker-timeout"


def test_lost_scheduler_is_the_one_line_error_and_the_checkpoint_is_kept(tmp_path, capsys):
    import threading
    import time

    import distributed
    out = tmp_path / "run"
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)

    def close_after_a_checkpoint():
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            try:
                state = json.loads((out / "checkpoint.json").read_text())
            except (OSError, ValueError):
                state = {}
            if state.get("generation", 0) >= 2:
                cluster.close()
                return
            time.sleep(0.01)

    closer = threading.Thread(target=close_after_a_checkpoint)
    closer.start()
    try:
        status = main(["evolve", "obstacle-avoidance", "--pop", "20", "--generations", "400", "--trials", "2",
                       "--steps", "100", "--quiet", "--out", str(out), "--scheduler", cluster.scheduler_address,
                       "--json"])
    finally:
        closer.join()
        cluster.close()
    cap = capsys.readouterr()
    # the scheduler runs in this test's process, so its own shutdown log lines come first
    lines = [ln for ln in cap.err.splitlines() if " - distributed." not in ln and ln.strip()]
    error = json.loads(cap.out)["error"]
    assert status == 2 and lines == [f"circuitc: error: {error['message']}"]
    assert error["where"] == "--scheduler" and "scheduler" in error["what"] and error["what"].endswith("--resume")
    checkpoint = json.loads((out / "checkpoint.json").read_text())
    assert checkpoint["generation"] >= 2 and not (out / "best.json").exists()
