"""Reading what commands take: a tree file or an individual file, told apart by content."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from circuitc.body import KHEPERA, Body, FixedBody
from circuitc.codegen.motors import check_table
from circuitc.errors import CircuitcError
from circuitc.individual import Individual, individual_from_dict, parse_json_text
from circuitc.tasks.config import Task, load_task
from circuitc.tree.ast import Prog
from circuitc.tree.parser import parse, read_text_file
from circuitc.tree.validate import EVOLVED_BODY_RULES, TreeSummary, distinct_sensors, validate


@dataclass(frozen=True)
class ControllerInput:
    """A controller read from a file: the tree, its body (if known) and the whole individual."""

    source: str
    tree: Prog
    body: Body | None
    individual: Individual | None
    summary: TreeSummary

    def task(self, name: str | None = None, *, default: str | None = None) -> Task:
        """Return the :class:`~circuitc.tasks.config.Task` to run this controller on: *name*
        (a task name or file), else the individual's own task, else *default*, set up for the
        individual's evolved settings; raises the one-line error when none names a task."""
        where = "--task" if name else None
        if not name and self.individual is not None and self.individual.task:
            name, where = self.individual.task, f"{self.source}: task"
        name = name or default
        if name is None:
            raise CircuitcError("--task", "give the task to run (the file names none)")
        try:
            task = load_task(name)
        except CircuitcError as err:
            if where is None or err.where != "task":  # (an unknown name: say who named it)
                raise
            raise CircuitcError(where, err.what) from None
        if self.individual is not None:
            task = task.for_individual(self.individual.extra, where=self.source)
        return task

    def default_task(self) -> str:
        """The task a controller that names none runs on: obstacle avoidance for its body (the
        Khepera's, or the co-evolution one for an evolved body)."""
        return "obstacle-avoidance" if isinstance(self.body, FixedBody) else "coevolve-obstacle-avoidance"


def load_controller(path: str | Path) -> ControllerInput:
    """Read *path* (``-``: standard input) as an individual JSON file or a tree file.

    A file whose first non-blank character is ``{`` is an individual, and so is a ``.json``
    file, whatever it holds; anything else is a tree.
    A bare tree gets the body its sensors imply: the Khepera for numbered sensors, an
    (unspecified) evolved body for positioned ones. Returns a :class:`ControllerInput`.
    """
    name = "<stdin>" if str(path) == "-" else str(path)
    text = read_text_file(path)
    if text.lstrip().startswith("{") or name.lower().endswith(".json"):
        ind = individual_from_dict(parse_json_text(text, name), where=name)
        summary = validate(ind.brain, ind.body.sensor_rules, where=f"{name}: brain")
        if ind.extra.get("motor_table") is not None:  # the commands the brain evolved with
            check_table(ind.extra["motor_table"], len(ind.brain.outputs), where=f"{name}: motor_table")
        return ControllerInput(name, ind.brain, ind.body, ind, summary)
    tree = parse(text, source=name)
    positioned = any(s.positioned for s in distinct_sensors(tree))
    body = None if positioned else KHEPERA
    rules = EVOLVED_BODY_RULES if positioned else KHEPERA.sensor_rules
    summary = validate(tree, rules, where=name)
    return ControllerInput(name, tree, body, None, summary)
