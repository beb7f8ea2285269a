"""The memo tables of evolution, owned by the run that fills them.

Breeding and evaluation look the same things up again and again: a parent's tree points in many
tournaments, an output shared by many trees, a tree evaluated in several generations. The
tables live in one :class:`RunCaches`; :func:`evolve <circuitc.evolve.run.evolve>` creates
its own for the run (:func:`run_scope`), so every run starts cold, as a fresh process does,
whatever ran before it in the same process. Outside a run (``circuitc sim``, a test) the
process's default tables are used. Each table is cleared when it reaches its size limit.

Only speed depends on them: every entry is a pure function of its key.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Any, Iterator

#: compiled brains kept, by tree
BRAINS_SIZE = 4096
#: compiled outputs (and each output's distinct sensors) kept
OUTPUTS_SIZE = 12288
#: bred trees whose points are kept
POINTS_SIZE = 4096


class RunCaches:
    """The memo tables of one run: compiled brains by tree, compiled outputs by (output, layout,
    input limit), each output's distinct sensors, raw-scale threshold constants, tree points."""

    def __init__(self) -> None:
        self.brains: dict[Any, Any] = {}
        self.outputs: dict[Any, Any] = {}
        self.output_sensors: dict[Any, Any] = {}
        self.raw_const: dict[Any, Any] = {}
        self.points: dict[int, Any] = {}


_active = RunCaches()


def active() -> RunCaches:
    """Return the tables in use now: the running evolution's, else the process's default."""
    return _active


@contextmanager
def run_scope(caches: RunCaches | None = None) -> Iterator[RunCaches]:
    """Use *caches* (default: new, empty ones) inside the ``with`` block; the tables in use
    before come back after it."""
    global _active
    previous = _active
    _active = caches if caches is not None else RunCaches()
    try:
        yield _active
    finally:
        _active = previous
