"""The evaluation API: batched, order- and batch-independent, and faithful to the fitness."""

from __future__ import annotations

import numpy as np
import pytest

from circuitc.body import KHEPERA, PAPER_BODY, BodyPlan
from circuitc.errors import CircuitcError
from circuitc.evolve import gp
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.tasks import load_task
from circuitc.tree import PAPER_BRAIN
from circuitc.tree.interpret import BatchInterpreter
from circuitc.tree.parser import parse
from tests.evolve.conftest import tiny

FIELDS = ("penalty", "bumps", "bump_steps", "distance", "coverage", "box_distance", "mean_speed", "commands",
          "box_steps")


def _trees(rules, n, seed=0):
    return gp.ramped_half_and_half([np.random.default_rng([seed, i]) for i in range(n)], rules)


def _same(a, b, rows_a=slice(None), rows_b=slice(None)):
    for f in FIELDS:
        assert np.array_equal(getattr(a, f)[rows_a], getattr(b, f)[rows_b]), f


def test_results_do_not_depend_on_the_batch():
    task = tiny(evaluation__steps=60)
    trees = _trees(task.rules, 12)
    full = evaluate_controllers(task, trees, trials=3, seed=5)
    part = evaluate_controllers(task, trees[4:7], trials=3, seed=5)
    _same(full, part, slice(4, 7))
    perm = [9, 2, 11, 0]
    shuffled = evaluate_controllers(task, [trees[i] for i in perm], trials=3, seed=5)
    _same(full, shuffled, perm)
    # fewer trials: the first trials are the same ones
    two = evaluate_controllers(task, trees[:3], trials=2, seed=5)
    _same(full, two, (slice(0, 3), slice(0, 2)))


def test_seed_changes_the_trials():
    task = tiny(evaluation__steps=60)
    trees = _trees(task.rules, 4)
    a = evaluate_controllers(task, trees, trials=2, seed=1)
    b = evaluate_controllers(task, trees, trials=2, seed=2)
    assert not np.array_equal(a.penalty, b.penalty)


def test_compiled_population_equals_reference_interpreter():
    task = tiny(evaluation__steps=80)
    trees = _trees(task.rules, 6, seed=3)
    fast = evaluate_controllers(task, trees, trials=2, seed=9)
    ref = evaluate_controllers(task, [BatchInterpreter(t) for t in trees], trials=2, seed=9)
    _same(fast, ref)
    mixed = evaluate_controllers(task, [trees[0], BatchInterpreter(trees[1])], trials=2, seed=9)
    _same(fast, mixed, slice(0, 2))


def test_obstacle_avoidance_penalty_matches_the_formula():
    from sim.core import Batch
    from sim.rollout import run

    from circuitc.evolve.evaluate import _layouts_and_starts, robot_for
    from circuitc.evolve.seeds import trial_seeds
    from sim.world import load_world

    task = tiny(evaluation__steps=100)
    tree = parse("(PROG (> IR2 0.3) (> IR3 0.3) (> IR0 0.9))")
    res = evaluate_controllers(task, [tree], trials=1, seed=4)
    robot, _ = robot_for(KHEPERA, BatchInterpreter(tree).layout)
    seeds = trial_seeds(np.random.SeedSequence(4), 1)
    layouts, starts = _layouts_and_starts(load_world(task.world), [robot], seeds, [0])
    batch = Batch([robot], layouts, seeds, motor_table=np.asarray(task.motor_table), dt=task.dt, start_poses=starts,
                  robust=task.robust)
    interp = BatchInterpreter(tree)
    state = None

    def policy(raw):
        nonlocal state
        words, state = interp.step(raw, state, raw=True)
        return words

    out = run(batch, policy, task.steps)
    f = task.fitness
    expect = (f.alpha * out["max_ir"] + f.beta * (1 - out["v"]) + f.gamma * out["w"]).sum() + f.bump * out["bump"].sum()
    assert res.penalty[0, 0] == pytest.approx(expect, rel=1e-12)
    assert res.bump_steps[0, 0] == out["bump"].sum()
    assert res.commands[0, 0].sum() == task.steps


def test_every_task_evaluates():
    for name in ("obstacle-avoidance", "box-pushing", "exploration", "phototaxis"):
        task = tiny(name, evaluation__steps=40)
        res = evaluate_controllers(task, _trees(task.rules, 3), trials=2, seed=0)
        assert res.penalty.shape == (3, 2) and np.all(np.isfinite(res.penalty))
        if name == "exploration":
            assert np.all(res.coverage > 0) and np.all(res.penalty <= task.fitness.alpha + 2 * task.fitness.beta
                                                                   + task.fitness.bump)
        if name == "box-pushing":
            assert np.all(res.coverage == 0)
    co = tiny("coevolve-obstacle-avoidance", evaluation__steps=40)
    trees = _trees(co.rules, 3)
    bodies = [PAPER_BODY, BodyPlan(1.0, 20.0, 2.5, 24.0), BodyPlan(2.0, 8.0, 1.0, 10.0)]
    res = evaluate_controllers(co, trees, bodies, trials=2, seed=0)
    assert np.all(np.isfinite(res.penalty))
    paper = evaluate_controllers(co, [parse(PAPER_BRAIN)], PAPER_BODY, trials=2, seed=0, record_poses=True)
    assert paper.poses.shape == (1, 2, 41, 3)


def test_virtual_ir_counts_for_the_coevolved_task():
    co = tiny("coevolve-obstacle-avoidance", evaluation__steps=60)
    # a brain with a single sensor still gets the fitness of eight virtual ones
    blind = parse("(PROG (> IR 0.5 2))")
    res = evaluate_controllers(co, [blind], PAPER_BODY, trials=3, seed=1)
    virtual = res.penalty.copy()
    real = evaluate_controllers(co.with_overrides(fitness__response="ir"), [blind], PAPER_BODY, trials=3, seed=1)
    assert not np.array_equal(virtual, real.penalty)


def test_mistakes_are_reported():
    task = tiny()
    with pytest.raises(CircuitcError, match="evolved body"):
        evaluate_controllers(task, [parse("(PROG (> IR 0.5 0.2))")], trials=1)
    with pytest.raises(CircuitcError, match="Khepera"):
        evaluate_controllers(task, [parse("(PROG (> IR2 0.2))")], PAPER_BODY, trials=1)
    with pytest.raises(CircuitcError, match="give a body"):
        evaluate_controllers(load_task("coevolve-obstacle-avoidance"), [parse(PAPER_BRAIN)], trials=1)
    four = parse("(PROG (> IR2 0.2) (> IR2 0.2) (> IR2 0.2) (> IR2 0.2))")
    with pytest.raises(CircuitcError, match="motor table"):
        evaluate_controllers(task, [four], trials=1)


@pytest.mark.parametrize("name", ["obstacle-avoidance", "box-pushing", "exploration", "coevolve-obstacle-avoidance"])
def test_compiled_rollout_equals_stepping(name, monkeypatch):
    """Evolution's penalties (``stats=False``: whole trials in one compiled call) are those of
    the step-by-step loop (``stats=True``), to the last bit, delays and all."""
    from sim.core import Batch

    import circuitc.evolve.evaluate as evaluate_module

    # three blocks of robots, interleaved in the batch, whatever this machine's thread count
    monkeypatch.setattr(evaluate_module.numba, "get_num_threads", lambda: 3)
    rollouts = []
    original = Batch.rollout_sums
    monkeypatch.setattr(Batch, "rollout_sums", lambda self, policy, steps, *args: rollouts.append(len(policy.block_root))
                        or original(self, policy, steps, *args))
    task = load_task(name)
    trees = _trees(task.rules, 24, seed=3)
    delays = "(PROG (DELAY (> IR1 0.3)) (NOT (DELAY (DELAY (> IR2 IR5)))) (> IR0 0.5))"
    bodies = None
    if task.coevolve:
        delays = "(PROG (DELAY (> IR 0.1 0.3)) (NOT (DELAY (DELAY (> IR 0.5 IR 0.9)))) (> IR 0.0 0.5))"
        from circuitc.evolve.ga import random_body
        bodies = [random_body(np.random.default_rng([3, i])) for i in range(len(trees))]
    trees[0] = parse(delays)
    # one output over more atoms than a table takes: the gate-block path of the rollout
    sensors = ["IR 0.{:02d}".format(7 * k) for k in range(8)] if task.coevolve else [f"IR{k}" for k in range(8)]
    wide = " ".join(f"(> {sensors[k % 8]} 0.{10 + 5 * k})" for k in range(14))
    trees[1] = parse(f"(PROG (OR (AND {wide}) (DELAY (> {sensors[0]} {sensors[3]}))) (> {sensors[1]} 0.5) "
                     f"(NOT (> {sensors[2]} 0.2)))")
    fast = evaluate_controllers(task, trees, bodies, trials=2, seed=4, steps=120, stats=False)
    slow = evaluate_controllers(task, trees, bodies, trials=2, seed=4, steps=120, stats=True)
    assert len(rollouts) == 1 and rollouts[0] >= 2  # one rollout, the wide tree's output in gate blocks
    assert np.array_equal(fast.penalty, slow.penalty)


def test_a_brain_reading_no_sensor_runs_on_an_evolved_body():
    """Evolution can breed a tree of constants only; it drives an evolved body like any other."""
    from circuitc.tree import parse

    task = load_task("coevolve-obstacle-avoidance")
    blind = parse("(PROG (> 0.3 0.2) (> 0.1 0.2) (NOT (> 0.1 0.2)))")
    seeing = parse("(PROG (> IR 0.01 0.32) (> IR 0.01 IR 0.5) (NOT (> IR 0.01 IR 0.5)))")
    alone = evaluate_controllers(task, [blind], PAPER_BODY, trials=2, seed=1, steps=30)
    both = evaluate_controllers(task, [blind, seeing], PAPER_BODY, trials=2, seed=1, steps=30)
    assert (alone.penalty[0] == both.penalty[0]).all()
