"""A world the user got wrong is a one-line error; a bug in the simulator is not hidden as one."""

import pytest

import circuitc.evolve.evaluate
import circuitc.tasks.worlds
from circuitc.errors import CircuitcError
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.tasks.config import load_task
from circuitc.tasks.worlds import check_worlds
from circuitc.tree.parser import parse

TREE = parse("(PROG (> IR0 0.5) (> IR2 IR5) (> 0.3 IR7))")


def test_a_bad_world_is_the_users_error():
    task = load_task("obstacle-avoidance").with_overrides(world__name="no-such-world")
    with pytest.raises(CircuitcError, match="unknown world"):
        check_worlds(task)
    with pytest.raises(CircuitcError, match="unknown world"):
        evaluate_controllers(task, [TREE], trials=1, steps=2)


def test_a_plain_value_error_is_a_bug_and_propagates(monkeypatch):
    def broken(source):
        raise ValueError("an internal check failed")

    for module in (circuitc.tasks.worlds, circuitc.evolve.evaluate):  # each calls its own load_world
        monkeypatch.setattr(module, "load_world", broken)
    task = load_task("obstacle-avoidance")
    for call in (lambda: check_worlds(task), lambda: evaluate_controllers(task, [TREE], trials=1, steps=2)):
        with pytest.raises(ValueError, match="an internal check failed") as err:
            call()
        assert not isinstance(err.value, CircuitcError)
