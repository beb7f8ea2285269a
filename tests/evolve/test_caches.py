"""Evolution's memo tables belong to the run: it starts cold and leaves the process's alone."""

from circuitc.evolve import caches
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.evolve.run import evolve
from circuitc.tasks.config import load_task
from circuitc.tree.parser import parse

TREE = parse("(PROG (> IR0 0.5) (> IR2 IR5) (DELAY (> 0.3 IR7)))")


def _task():
    return load_task("obstacle-avoidance").with_overrides(
        evolution__islands=1, evolution__population=6, evolution__generations=2,
        evaluation__trials=1, evaluation__steps=20)


def test_a_scope_gives_fresh_tables_and_restores_the_old_ones():
    before = caches.active()
    with caches.run_scope() as inner:
        assert caches.active() is inner and inner is not before
        assert not inner.brains and not inner.outputs and not inner.points
        evaluate_controllers(_task(), [TREE], trials=1, steps=5)
        assert TREE in inner.brains and inner.outputs
    assert caches.active() is before


def test_a_run_fills_its_own_tables_not_the_process_ones():
    seen = []
    default = caches.active()
    kept = dict(default.brains)
    result = evolve(_task(), seed=1, on_generation=lambda state: seen.append(caches.active()))
    assert seen and all(c is seen[0] for c in seen) and seen[0] is not default
    assert seen[0].brains and seen[0].points  # the run compiled and bred with its own tables
    assert default.brains == kept
    # and a second run, cold again, finds the same robot
    again = evolve(_task(), seed=1)
    assert again.best.fitness == result.best.fitness and again.best.brain == result.best.brain
