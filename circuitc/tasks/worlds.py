"""Checking a task's worlds before a run writes anything: both load, and a robot fits in each."""

from __future__ import annotations

from circuitc.errors import CircuitcError
from circuitc.tasks.config import Task
from sim import bodies
from sim.errors import SimConfigError
from sim.world import load_world, start_pose


def world_error(task: Task, label: str, err: Exception) -> CircuitcError:
    """The :class:`CircuitcError` for a simulator error *err* in the task's *label* world."""
    where = getattr(err, "where", "")
    what = getattr(err, "what", str(err))
    origin = task.source if task.source.endswith(".toml") else task.name  # the user's file, if any
    place = f"{origin}: {label}" if where in ("", "world", label) else f"{origin}: {label}: {where}"
    return CircuitcError(place, what)


def check_worlds(task: Task, seeds: tuple[int, ...] = (0, 1, 2)) -> None:
    """Load the task's world and test world and place its largest robot in each (trial
    *seeds*); raise :class:`CircuitcError` naming the world and the problem. Returns None."""
    if task.coevolve:
        radius = 0.5 * bodies.BODY_BOUNDS["body_size"][2] / 100.0
    else:
        radius = bodies.khepera().radius
    for label, source in (("world", task.world), ("test world", task.test_world)):
        try:
            spec = load_world(source)
            for seed in seeds:
                start_pose(spec.layout(seed), radius, seed)
        except SimConfigError as err:  # a bad world or file, or no room for the robot; bugs propagate
            raise world_error(task, label, err) from None
