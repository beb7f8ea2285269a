"""The population controller agrees with the reference interpreter, robot by robot."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from circuitc.evolve import gp
from circuitc.tree.rules import TreeRules
from circuitc.evolve.brains import PopulationController, compile_brain
from circuitc.tree.interpret import BatchInterpreter, sensor_layout
from circuitc.tree.parser import parse
from tests.strategies import trees


def _agree(tree_list, steps: int, seed: int, max_inputs: int, robots_per_tree: int = 3) -> PopulationController:
    rng = np.random.default_rng(seed)
    brains = [compile_brain(t, max_inputs=max_inputs) for t in tree_list]
    widths = [len(sensor_layout(t)) for t in tree_list]
    M = max(widths)
    brain_of = np.repeat(np.arange(len(tree_list)), robots_per_tree)
    pc = PopulationController(brains, brain_of)
    interps = [BatchInterpreter(t) for t in tree_list]
    states = [None] * len(tree_list)
    for _ in range(steps):
        raw = rng.integers(0, 1024, size=(len(brain_of), M))
        raw[rng.random(raw.shape) < 0.2] = 531  # sit on thresholds often
        words = pc.step(raw)
        for b, interp in enumerate(interps):
            rows = np.flatnonzero(brain_of == b)
            expect, states[b] = interp.step(raw[np.ix_(rows, range(widths[b]))], states[b], raw=True)
            assert (words[rows] == expect).all()
    return pc


@settings(max_examples=60)
@given(st.lists(trees(sequential=True, max_outputs=3), min_size=1, max_size=6), st.integers(0, 1000),
       st.sampled_from([0, 3, 12]))
def test_population_controller_matches_interpreter(tree_list, seed, max_inputs):
    _agree(tree_list, 6, seed, max_inputs)


@pytest.mark.parametrize("max_inputs", [0, 6, 12])
def test_evolved_like_population(max_inputs):
    rules = TreeRules()
    rng = np.random.default_rng(7)
    pop = gp.ramped_half_and_half([np.random.default_rng(i) for i in range(40)], rules)
    for _ in range(400):
        a, b = pop[int(rng.integers(40))], pop[int(rng.integers(40))]
        pop[int(rng.integers(40))] = gp.crossover(rng, a, b) if rng.random() < 0.7 else gp.mutate(rng, a, rules)
    pc = _agree(pop, 20, 1, max_inputs)
    if max_inputs == 0:
        assert pc.netlist_outputs > 300  # all but outputs with no inputs at all


def test_thresholds_are_exact_on_the_raw_scale():
    tree = parse("(PROG (> IR0 0.52) (> 0.52 IR0))")  # raw > 531, raw < 532
    pc = PopulationController([compile_brain(tree)], [0, 0, 0])
    raw = np.zeros((3, 8), int)
    raw[:, 0] = [531, 532, 530]
    assert list(pc.step(raw)) == [2, 1, 2]


def test_delays_reset():
    tree = parse("(PROG (DELAY (> IR0 0.5)))")
    for max_inputs in (0, 12):
        pc = PopulationController([compile_brain(tree, max_inputs=max_inputs)], [0])
        high = np.full((1, 8), 1000)
        assert pc.step(high)[0] == 0 and pc.step(high)[0] == 1
        pc.reset()
        assert pc.step(high)[0] == 0
