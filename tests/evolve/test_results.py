"""The evolved robots shipped in examples/ still do what docs/evolution.md says they do."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from circuitc.evolve.coupling import coupling_table
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.evolve.run import evolve
from circuitc.individual import load_individual
from circuitc.tasks import load_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _run(name: str, test: bool = False, trials: int = 100):
    ind = load_individual(EXAMPLES / f"evolved-{name}.json")
    task = load_task(ind.task).for_individual(ind.extra)
    world = task.test_world if test else None
    return ind, task, evaluate_controllers(task, [ind.brain], [ind.body], trials=trials, seed=1, world=world)


def test_obstacle_avoider_rarely_bumps():
    _, _, res = _run("obstacle-avoidance")
    assert res.successes[0] >= 95
    assert res.distance[0].mean() > 0.6


def test_box_pusher_keeps_the_box_moving():
    _, _, res = _run("box-pushing")
    assert (res.box_distance[0] > 1.0).sum() >= 80


def test_explorer_covers_most_squares_safely():
    _, _, res = _run("exploration")
    assert res.coverage[0].mean() >= 0.80
    assert res.successes[0] >= 80


@pytest.mark.slow
def test_coevolved_robot_and_its_coupling():
    ind, task, res = _run("coevolve-obstacle-avoidance", test=True)
    assert res.successes[0] >= 90
    table = coupling_table(task, ind, trials=100, seed=0, layout="grid")
    assert table["evolved_is_best"] and table["evolved_successes"] >= 90
    # the paper's failure modes: larger bodies and larger wheels do worse than the evolved body
    body = ind.body
    larger = [r["successes"] for r in table["rows"]
              if r["body_size"] > body.body_size + 1 or r["wheel_radius"] >= 2 * body.wheel_radius - 1e-9]
    assert larger and max(larger) < table["evolved_successes"]
    large = [r["successes"] for r in table["rows"] if r["body_size"] == 25 and r["wheel_radius"] == 3]
    assert max(large) <= 30  # a 25 cm body on 3 cm wheels: 26, 23, 6 of 100
    assert np.isfinite([r["mean_penalty"] for r in table["rows"]]).all()


def test_the_paper_tasks_coevolved_robot_drives_and_rarely_bumps():
    ind, task, res = _run("coevolve-obstacle-avoidance-paper", test=True)
    assert task.name == "coevolve-obstacle-avoidance-paper" and task.rules.max_sensors is None
    assert res.successes[0] == 100         # docs/evolution.md, README Results
    assert res.distance[0].mean() > 1.0    # 1.54 m a trial: it drives, not stands


@pytest.mark.slow
def test_the_paper_robots_coupling_table():
    ind, task, _ = _run("coevolve-obstacle-avoidance-paper", test=True, trials=1)
    table = coupling_table(task, ind, trials=100, seed=0)
    rows = {r["case"]: r["successes"] for r in table["rows"] if r["case"]}
    assert table["evolved_successes"] == 97 and table["evolved_rank"] == 5   # as documented
    assert rows == {"a": 80, "b": 88, "c": 64, "d": 75, "e": 59}


@pytest.mark.slow
@pytest.mark.parametrize("name, final_trials", [("obstacle-avoidance", 20), ("coevolve-obstacle-avoidance-paper", 100)])
def test_the_shipped_robot_is_what_its_run_evolves(name, final_trials):
    """examples/evolved-obstacle-avoidance.json is run 2 of its experiment, and
    examples/evolved-coevolve-obstacle-avoidance-paper.json run 8 (its best chosen on 100 trials of
    the changed environments): each run's seed evolves and picks the same robot again."""
    ind = load_individual(EXAMPLES / f"evolved-{name}.json")
    result = evolve(load_task(name), seed=ind.seed)
    assert result.best.brain == ind.brain and result.best.body == ind.body
    assert result.best.extra["generation"] == ind.extra["generation"]
    assert result.best.fitness == ind.fitness and ind.extra["fitness_trials"] == final_trials
