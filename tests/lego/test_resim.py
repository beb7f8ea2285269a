"""The re-simulation comparison shown on the sheet."""

from __future__ import annotations

import pytest

from circuitc.body import PAPER_BODY
from circuitc.lego.resim import ResimResult
from circuitc.lego.sheet import make_sheet
from circuitc.individual import Individual
from circuitc.tree import parse

BRAIN = "(PROG (> IR 0.97 IR 0.03) (> IR 0.5 0.4))"


def result(built_bumps, built_penalty=10.0):
    n = 10
    return ResimResult("coevolve-obstacle-avoidance", 3, (10.0,) * n, (built_penalty,) * n,
                       (False,) * n, tuple(i < built_bumps for i in range(n)))


def test_similar_results_give_no_warning():
    r = result(0, 11.0)
    assert r.worse is None and r.built_successes == r.evolved_successes == 10


def test_markedly_worse_results_warn():
    assert "2/10 no-bump trials against 10/10" in result(8).worse
    assert "mean penalty 20 against 10 (+100 %)" in result(0, 20.0).worse


def test_mismatched_trials_are_refused():
    with pytest.raises(ValueError):
        ResimResult("t", 0, (1.0,), (1.0, 2.0), (False, False), (False, False))


def test_sheet_shows_the_comparison_and_the_warning():
    ind = Individual(parse(BRAIN), PAPER_BODY)
    sheet = make_sheet(ind, "rcx", resim=result(8, 25.0))
    html, md = sheet.files["sheet.html"], sheet.files["sheet.md"]
    assert 'id="resim-table"' in html and 'class="worse"' in html
    assert "| no-bump successes | 10 / 10 | 2 / 10 |" in md and "markedly worse" in md
    plain = make_sheet(ind, "rcx").files["sheet.html"]
    assert 'id="resim-missing"' in plain


def test_resim_runs_both_bodies_on_the_same_trials():
    from circuitc.lego.resim import run_resim
    from circuitc.lego.snap import snap_body
    from circuitc.lego.sensors import sensors_to_mount
    from circuitc.lego.catalog import load_catalog
    from circuitc.evolve.evaluate import evaluate_controllers
    from circuitc.tasks.config import load_task

    ind = Individual(parse(BRAIN), PAPER_BODY, task="coevolve-obstacle-avoidance", seed=5)
    plan = snap_body(PAPER_BODY, sensors_to_mount(ind.brain), load_catalog().kit("ev3"))
    r = run_resim(ind, plan.built, trials=3)
    assert r.trials == 3 and r.seed == 5
    task = load_task("coevolve-obstacle-avoidance")
    alone = evaluate_controllers(task, [ind.brain], [PAPER_BODY], trials=3, seed=5, world=task.test_world)
    assert r.evolved_penalties == tuple(float(v) for v in alone.penalty[0])
    assert r.built_penalties != r.evolved_penalties  # a different body behaves differently


def test_resim_without_a_task_is_a_clear_error():
    from circuitc.lego.resim import run_resim
    from circuitc.errors import CircuitcError

    with pytest.raises(CircuitcError, match="names no task"):
        run_resim(Individual(parse(BRAIN), PAPER_BODY), PAPER_BODY, trials=1, where="x.json")
