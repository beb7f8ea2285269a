"""Penalty: the task's fitness summed step by step, over many steps at once, or inside the
compiled rollout -- the same sums to the last bit."""

import dataclasses

import numpy as np
import pytest

from circuitc.body import KHEPERA
from circuitc.evolve import gp
from circuitc.evolve.brains import PopulationController, compile_brain
from circuitc.evolve.evaluate import robot_for
from circuitc.evolve.ga import random_body
from circuitc.tasks import load_task
from circuitc.tasks.fitness import Penalty
from sim.core import Batch
from sim.world import load_world


def prepare_batch_for_tests(task, seed: int, n: int = 8):
    """A batch of *n* random brains (on random bodies for a co-evolution task) in the task's
    world, and their table policy."""
    trees = gp.ramped_half_and_half([np.random.default_rng([seed, i]) for i in range(n)], task.rules)
    brains = [compile_brain(t) for t in trees]
    bodies = [random_body(np.random.default_rng([seed, i])) if task.coevolve else KHEPERA for i in range(n)]
    robots = [robot_for(body, brain.layout) for body, brain in zip(bodies, brains)]
    world = load_world(task.world)
    batch = Batch([r for r, _ in robots], [world.layout(seed * 100 + i) for i in range(n)],
                  [seed * 100 + i for i in range(n)], motor_table=np.asarray(task.motor_table), dt=task.dt)
    return batch, PopulationController(brains, list(range(n)), [c for _, c in robots]).table_policy()


@pytest.mark.parametrize("name", ["obstacle-avoidance", "box-pushing", "exploration", "coevolve-obstacle-avoidance"])
def test_step_by_step_many_steps_and_rollout_sums_agree(name):
    task = load_task(name)
    batches = [prepare_batch_for_tests(task, seed=2) for _ in range(3)]
    one, many, summed = (Penalty(task.fitness, b[0].n) for b in batches)
    recs = batches[0][0].rollout_tables(batches[0][1], 150)
    for s in range(150):
        one.add({k: v[s] for k, v in recs.items()})
    many.add_steps(batches[1][0].rollout_tables(batches[1][1], 150))
    batch, policy = batches[2]
    summed.set_sums(batch.rollout_sums(policy, 150, summed.terms() or (), summed.start_sums()), 150)
    for p in (many, summed):
        np.testing.assert_array_equal(p.value(), one.value())
        np.testing.assert_array_equal(p.speed, one.speed)
        np.testing.assert_array_equal(p.contact, one.contact)
        assert p.steps == one.steps == 150


def test_phototaxis_needs_every_steps_light():
    task = load_task("phototaxis")
    p = Penalty(task.fitness, 2)
    assert p.needs_light and p.terms()[0][0] == "light"
    with pytest.raises(ValueError, match="light"):
        p.set_sums({}, 3)


def test_bump_trial_is_charged_once_to_each_trial_with_contact():
    task = load_task("obstacle-avoidance")
    spec = dataclasses.replace(task.fitness, bump_trial=200.0)
    batch, policy = prepare_batch_for_tests(task, seed=3, n=16)
    recs = batch.rollout_tables(policy, 200)
    plain, charged = Penalty(task.fitness, batch.n), Penalty(spec, batch.n)
    plain.add_steps(recs)
    charged.add_steps(recs)
    touched = recs["bump"].any(axis=0)
    assert 0 < touched.sum() < batch.n  # both kinds of trial are in the sample
    np.testing.assert_array_equal(charged.value(), plain.value() + 200.0 * touched)


def test_bump_trial_alone_still_counts_contact_steps():
    task = load_task("obstacle-avoidance")
    spec = dataclasses.replace(task.fitness, bump=0.0, bump_trial=7.0)
    assert spec.counts_contact and not dataclasses.replace(spec, bump_trial=0.0).counts_contact
    p = Penalty(spec, 2)
    p.add({"max_ir": np.zeros(2), "v": np.ones(2), "w": np.zeros(2), "bump": np.array([False, True]),
           "coverage": np.zeros(2)})
    np.testing.assert_array_equal(p.value(), [0.0, 7.0])
