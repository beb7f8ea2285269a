"""The evolve, experiment, coupling, sim and bench commands."""

from __future__ import annotations

import json

import pytest

from circuitc.cli.main import main
from circuitc.individual import load_individual

from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SMALL = ["--pop", "6", "--generations", "2", "--trials", "2", "--steps", "30", "--quiet"]


def _error(capsys, *argv) -> str:
    assert main(list(map(str, argv))) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("circuitc: error: ") and "\n" not in err
    return err


def test_evolve_writes_the_run_folder(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["evolve", "obstacle-avoidance", *SMALL, "--seed", "3", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "best penalty" in text and "brain  (PROG" in text
    for name in ("config.toml", "log.csv", "checkpoint.json", "best.json", "fitness.png"):
        assert (out / name).is_file()
    ind = load_individual(out / "best.json")
    assert ind.task == "obstacle-avoidance" and ind.seed == 3 and ind.body.as_dict() == "khepera"
    assert "population = 6" in (out / "config.toml").read_text()
    # again without --resume: refused; with it: nothing changes
    err = _error(capsys, "evolve", "obstacle-avoidance", *SMALL, "--seed", "3", "--out", out)
    assert "--out" in err and "--resume" in err
    before = (out / "best.json").read_text()
    assert main(["evolve", "obstacle-avoidance", *SMALL, "--seed", "3", "--out", str(out), "--resume"]) == 0
    assert (out / "best.json").read_text() == before


def test_evolve_coevolves_a_body(tmp_path, capsys):
    out = tmp_path / "co"
    assert main(["evolve", "coevolve-obstacle-avoidance", *SMALL, "--islands", "1", "--out", str(out)]) == 0
    assert "body   time constant" in capsys.readouterr().out
    ind = load_individual(out / "best.json")
    assert isinstance(ind.body.as_dict(), dict)


@pytest.mark.parametrize("argv, where", [
    (["evolve", "obstacle-avoidance", "--islands", "3", "--out", "X"], "--islands"),
    (["evolve", "obstacle-avoidance", "--pop", "1", "--out", "X"], "--pop"),
    (["evolve", "obstacle-avoidance", "--generations", "0", "--out", "X"], "--generations"),
    (["evolve", "obstacle-avoidance", "--trials", "-1", "--out", "X"], "--trials"),
    (["evolve", "obstacle-avoidance", "--workers", "0", "--out", "X"], "--workers"),
    (["evolve", "obstacle-avoidance", "--pop", "many", "--out", "X"], "--pop"),
    (["evolve", "obstacle-avoidance", "--workers", "2", "--scheduler", "tcp://x:1", "--out", "X"], "--scheduler"),
    (["evolve", "dance", "--out", "X"], "unknown task 'dance'"),
    (["evolve", "obstacle-avoidance", "--resume", "--out", "NOWHERE"], "no checkpoint"),
    (["evolve", "obstacle-avoidance"], "--out"),
])
def test_evolve_option_errors(tmp_path, capsys, monkeypatch, argv, where):
    monkeypatch.chdir(tmp_path)
    assert where in _error(capsys, *argv)


def test_bad_config_file_names_the_key(tmp_path, capsys):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[evolution]\ntournament = 0\n")
    err = _error(capsys, "evolve", "obstacle-avoidance", "--config", cfg, "--out", tmp_path / "r")
    assert "evolution.tournament" in err and str(cfg) in err


def test_sim_prints_every_trial(tmp_path, capsys):
    tree = tmp_path / "t.txt"
    tree.write_text("(PROG (> IR2 0.3) (> IR3 0.3) (> IR0 0.5))\n")
    plot = tmp_path / "traj.png"
    argv = ["sim", str(tree), "--task", "obstacle-avoidance", "--trials", "3", "--steps", "40", "--seed", "2"]
    assert main(argv + ["--plot", str(plot)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["trial", "penalty", "bumps", "distance/m"]  # no grid: no coverage column
    assert "coverage" not in "\n".join(out)
    assert [line.split()[0] for line in out[1:4]] == ["0", "1", "2"]
    assert "trials without a bump" in out[4]
    assert plot.stat().st_size > 1000
    assert main(argv + ["--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["trials"]) == 3 and data["summary"]["trials"] == 3
    assert set(data["trials"][0]) >= {"penalty", "bumps", "distance", "coverage"}
    # the same trials, the same numbers
    assert main(argv + ["--json"]) == 0
    assert json.loads(capsys.readouterr().out) == data


def test_sim_bodies(tmp_path, capsys):
    argv = ["sim", str(EXAMPLES / "paper-brain.txt"), "--task", "coevolve-obstacle-avoidance", "--trials", "2",
            "--steps", "30"]
    assert "--body" in _error(capsys, *argv)
    assert main(argv + ["--body", "paper"]) == 0
    assert main(argv + ["--body", '{"motor_time_constant": 1, "wheel_base": 12, "wheel_radius": 2, '
                                  '"body_size": 20}']) == 0
    assert main(["sim", str(EXAMPLES / "paper-robot.json"), "--trials", "2", "--steps", "30", "--test"]) == 0
    capsys.readouterr()
    assert "wheel_base" in _error(capsys, *argv, "--body", '{"motor_time_constant": 1, "wheel_base": 22, '
                                                          '"wheel_radius": 2, "body_size": 20}')
    assert "Khepera" in _error(capsys, *argv, "--body", "khepera")
    assert "--task" in _error(capsys, "sim", str(EXAMPLES / "paper-brain.txt"), "--body", "paper")
    assert "--trials" in _error(capsys, *argv, "--body", "paper", "--trials", "0")


def test_experiment_and_coupling(tmp_path, capsys):
    out = tmp_path / "exp"
    argv = ["experiment", "coevolve-obstacle-avoidance", "--runs", "2", *SMALL, "--islands", "1", "--out", str(out)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "2 runs" in text
    # three different figures, each saying what it is
    summary = json.loads((out / "summary.json").read_text())
    assert text.count("its best robot's penalty") == 2 and "final trials" in text
    assert f"last generation: best penalty {summary['final_best']:.6g}," in text
    assert (f"best robot: run {summary['best_run']}, penalty {summary['best_fitness']:.6g} on "
            f"{summary['compared_trials']} trials common to all runs") in text
    for name in ("curves.csv", "curves.png", "best.json", "trajectory.png", "summary.json", "run-00/best.json",
                 "run-01/log.csv"):
        assert (out / name).is_file(), name
    lines = (out / "curves.csv").read_text().splitlines()
    assert lines[0] == "generation,best,best_sd,mean,mean_sd" and len(lines) == 3
    # run again: finished runs are kept, the summary is the same
    curves = (out / "curves.csv").read_text()
    assert main(argv) == 0
    assert (out / "curves.csv").read_text() == curves
    capsys.readouterr()
    # but runs that another task, options or seed made are refused, and nothing is rewritten
    summary_text = (out / "summary.json").read_text()
    other_task = ["experiment", "obstacle-avoidance", *argv[2:]]
    assert "of task coevolve-obstacle-avoidance, not obstacle-avoidance" in _error(capsys, *other_task)
    assert "(evolution.generations: 2 then, 3 now)" in _error(capsys, *argv, "--generations", "3")
    assert "run-00: holds a run of seed 0, not 5" in _error(capsys, *argv, "--seed", "5")
    assert (out / "summary.json").read_text() == summary_text and (out / "curves.csv").read_text() == curves
    # a finished run is read from its checkpoint: a damaged log.csv changes nothing
    (out / "run-00" / "log.csv").write_text("garbage\n")
    assert main(argv) == 0
    assert (out / "curves.csv").read_text() == curves
    capsys.readouterr()
    # damage in what is read is one line, and nothing is written
    timing = (out / "run-01" / "run.json").read_text()
    for damaged in ("[", '{"seconds": "x"}', "[1]"):
        (out / "run-01" / "run.json").write_text(damaged)
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "run-01/run.json: damaged run.json: no number of seconds" in err, err
    (out / "run-01" / "run.json").write_text(timing)
    checkpoint = json.loads((out / "run-00" / "checkpoint.json").read_text())
    checkpoint["log"][0]["best"] = "abc"
    (out / "run-00" / "checkpoint.json").write_text(json.dumps(checkpoint))
    assert main(argv) == 2
    assert "damaged checkpoint: log[0].best must be a number" in capsys.readouterr().err
    assert (out / "curves.csv").read_text() == curves

    assert main(["coupling", str(out / "best.json"), "--trials", "3", "--steps", "30", "--sizes", "evolved,20",
                 "--bases", "evolved", "--radii", "1,evolved", "--out", str(tmp_path / "cp")]) == 0
    md = capsys.readouterr().out
    assert "| body size (cm) | wheel base (cm) |" in md and "*" in md
    table = json.loads((tmp_path / "cp" / "coupling.json").read_text())
    assert sum(r["evolved"] for r in table["rows"]) == 1
    assert all(0 <= r["successes"] <= 3 for r in table["rows"])
    assert (tmp_path / "cp" / "coupling.md").read_text() == md
    assert "--sizes" in _error(capsys, "coupling", str(out / "best.json"), "--sizes", "big")
    assert "paper-brain.txt" in _error(capsys, "coupling", str(EXAMPLES / "paper-brain.txt"))


def test_coupling_needs_an_evolved_body(tmp_path, capsys):
    ind = tmp_path / "k.json"
    ind.write_text(json.dumps({"format": "circuitc.individual/1", "brain": "(PROG (> IR2 0.5))", "body": "khepera",
                               "task": "obstacle-avoidance", "fitness": None, "seed": None}))
    assert "evolved body" in _error(capsys, "coupling", ind, "--trials", "2")


def test_bench_evolve_quick(capsys):
    assert main(["bench", "evolve", "--quick", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert rows[0]["benchmark"] == "evolve" and rows[0]["baseline"] > 0 and rows[0]["value"] > 0


def test_sim_shows_coverage_only_where_the_world_has_a_grid(capsys):
    argv = ["sim", str(EXAMPLES / "evolved-exploration.json"), "--trials", "2", "--steps", "30"]
    assert main(argv) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].split()[-1] == "coverage" and "mean coverage" in out[-1]


def test_coupling_levels_say_what_they_leave_out(capsys):
    paper = str(EXAMPLES / "paper-robot.json")
    quick = ["--trials", "1", "--steps", "3"]
    assert "every body of the grid would have a wheel base wider than the body (e.g. 20 cm on 10 cm)" in _error(
        capsys, "coupling", paper, *quick, "--sizes", "10", "--bases", "20")
    assert main(["coupling", paper, *quick, "--sizes", "10,20", "--bases", "15"]) == 0
    err = capsys.readouterr().err
    assert err == ("circuitc: warning: coupling: 1 of the grid's 2 size and base pairs left out: a wheel base "
                   "wider than the body (e.g. 15 cm on 10 cm)\n")
    assert "--sizes: 'body' is not a number (or 'evolved')" in _error(capsys, "coupling", paper, "--sizes", "body")
    assert "'xyz' is not a number (or 'evolved' or 'body')" in _error(capsys, "coupling", paper, "--bases", "xyz")
    assert "--steps: must be a whole number >= 1, got -1" in _error(capsys, "coupling", paper, "--steps=-1")


def test_experiment_seeds_stay_within_what_seeds_take(tmp_path, capsys):
    out = tmp_path / "exp"
    err = _error(capsys, "experiment", "obstacle-avoidance", "--runs", "2", *SMALL, "--islands", "1",
                 "--seed", str(2 ** 63 - 1), "--out", out)
    assert "--seed: with 2 runs the last run's seed 9223372036854775808 would exceed 2**63 - 1" in err
    assert not out.exists()

