"""Warnings: a run that is valid but probably not what was meant, in one line on stderr.

``circuitc: warning: WHERE: WHAT``; with ``--warnings-as-errors`` each is the usual one-line
error instead (exit status 2), raised before the work it warns about.
"""

from __future__ import annotations

import sys

from circuitc.errors import CircuitcError
from circuitc.tree.ast import SensorKind
from circuitc.tree.validate import distinct_sensors
from sim.errors import SimConfigError
from sim.world import load_world

#: set by ``--warnings-as-errors``
strict = False


def warn(where: str, what: str) -> None:
    """Print the warning ``WHERE: WHAT`` on stderr, or raise it as a CircuitcError in strict mode."""
    if strict:
        raise CircuitcError(where, f"{what} (a warning, an error with --warnings-as-errors)")
    print(f"circuitc: warning: {CircuitcError(where, what).one_line()}", file=sys.stderr, flush=True)


def warn_line(line: str) -> None:
    """Warn with a line that already names its place (``run: circuit: ...``)."""
    where, _, what = line.partition(": ")
    warn(where, what)


def light_without_lights(tree, world, where: str) -> None:
    """Warn when *tree* reads LIGHT sensors but *world* (a world name, file or spec) has no light."""
    reads = [s for s in distinct_sensors(tree) if s.kind is SensorKind.LIGHT]
    if not reads:
        return
    try:
        spec = load_world(world)
    except SimConfigError:
        return  # the run itself reports a world that cannot be loaded
    if not spec.base.lights:
        warn(where, f"the brain reads {len(reads)} LIGHT sensor{'s' if len(reads) > 1 else ''}, but the world "
                    f"{spec.name!r} has no light: {'they' if len(reads) > 1 else 'it'} will read darkness throughout")


def task_light_without_lights(task, where: str = "task") -> None:
    """Warn when *task* lets brains read LIGHT sensors but its world has no light."""
    if SensorKind.LIGHT not in task.rules.terminals.kinds:
        return
    try:
        spec = load_world(task.world)
    except SimConfigError:
        return  # the run itself reports a world that cannot be loaded
    if not spec.base.lights:
        warn(f"{where} {task.name}", f"brains may read LIGHT sensors, but the world {spec.name!r} has no light")


def other_task(individual, task_name: str, option: str = "--task") -> None:
    """Warn when *individual* was evolved for another task than *task_name*."""
    if individual is not None and individual.task and individual.task != task_name:
        warn(option, f"the robot was evolved for {individual.task}, not {task_name}")
