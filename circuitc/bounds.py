"""What a run will need, worked out from its sizes before it starts, and the limits it must keep.

The figures are measured on the benchmark machine (2 CPUs): about 300 MiB for the process and
its compiled simulator, about 5 KiB for every robot of a batch (its state and its world's copy),
about 400 bytes for every recorded robot-step (a trajectory kept for a picture), and the
simulation rates of the two kinds of run: about a million robot-steps a second for evolution's
compiled rollout, about a hundred thousand for a run driven by the reference interpreter (sim,
verify, coupling), plus about 0.4 ms of set-up per robot. A request whose estimate is over the
limits (``--max-memory``, ``--max-hours``) is refused in one line with the estimate, before any
work; a long one is announced on stderr with its estimate.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import dataclass
import math

from circuitc.errors import CircuitcError

GIB = 1024 ** 3
BASE_BYTES = 300 * 1024 ** 2
ROBOT_BYTES = 5 * 1024
RECORD_BYTES = 400
COMPILED_RATE = 1.0e6
INTERPRETED_RATE = 1.0e5
ROBOT_SETUP_SECONDS = 4e-4
#: runs estimated longer than this are announced with their estimate
ANNOUNCE_SECONDS = 60.0
#: the default time limit
DEFAULT_HOURS = 24.0


def physical_memory() -> int | None:
    """Return this machine's memory in bytes, or None where it cannot be read."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def default_memory_limit() -> int:
    """Return the default memory limit: two thirds of this machine's memory, at most 16 GiB."""
    total = physical_memory()
    return int(min(16 * GIB, total * 2 / 3)) if total else 16 * GIB


@dataclass(frozen=True)
class Estimate:
    """A run's estimated peak memory (bytes) and time (seconds), with the sizes it came from."""

    bytes: float
    seconds: float
    sizes: str

    def describe(self) -> str:
        """Return ``about 3.1 GiB and 2.5 h (100000 robots x 400 steps)``."""
        return f"about {_size(self.bytes)} and {_duration(self.seconds)} ({self.sizes})"


def _size(n: float) -> str:
    for unit, scale in (("TiB", 1024 ** 4), ("GiB", GIB), ("MiB", 1024 ** 2)):
        if n >= scale:
            return f"{n / scale:.3g} {unit}"
    return f"{n / 1024:.3g} KiB"


def describe_seconds(s: float) -> str:
    """Return *s* seconds in the largest fitting unit (``2.5 h``)."""
    return _duration(s)


def _duration(s: float) -> str:
    if s >= 86400 * 365:
        return f"{s / (86400 * 365):.3g} years"
    if s >= 2 * 86400:
        return f"{s / 86400:.3g} days"
    if s >= 3600:
        return f"{s / 3600:.3g} h"
    if s >= 60:
        return f"{s / 60:.3g} min"
    return f"{s:.2g} s"


def estimate(robots: int, steps: int, *, batches: int = 1, record: bool = False, compiled: bool = False,
             sizes: str = "") -> Estimate:
    """Estimate a run of *batches* batches of *robots* robots for *steps* steps each.

    *record*: every step of every robot is kept (a trajectory picture). *compiled*: evolution's
    rollout, else the interpreter's. Returns an :class:`Estimate`.
    """
    memory = BASE_BYTES + robots * ROBOT_BYTES + (robots * steps * RECORD_BYTES if record else 0)
    rate = COMPILED_RATE if compiled else INTERPRETED_RATE
    seconds = batches * (robots * ROBOT_SETUP_SECONDS + robots * steps / rate)
    return Estimate(float(memory), float(seconds), sizes or f"{robots} robots x {steps} steps")


def check(est: Estimate, command: str, max_memory_gib: float | None = None, max_hours: float | None = None) -> None:
    """Refuse (CircuitcError) a run over the limits; announce a long one on stderr. Returns None.

    *max_memory_gib* / *max_hours*: the options' values (None: the defaults).
    """
    limit = default_memory_limit() if max_memory_gib is None else max_memory_gib * GIB
    hours = DEFAULT_HOURS if max_hours is None else max_hours
    if est.bytes > limit:
        raise CircuitcError(command, f"this run needs {est.describe()}, over the memory limit of {_size(limit)} "
                                     "(--max-memory GIB raises it); ask for fewer robots, trials or steps")
    if est.seconds > hours * 3600:
        raise CircuitcError(command, f"this run needs {est.describe()}, over the time limit of {_duration(hours * 3600)} "
                                     "(--max-hours H raises it); ask for fewer robots, trials or steps")
    if est.seconds > ANNOUNCE_SECONDS:
        print(f"circuitc: {command}: estimated {est.describe()}", file=sys.stderr, flush=True)


class StepProgress:
    """Progress of a long simulated run as a line on stderr every tenth of its steps, with the time left.

    ``StepProgress(command, total)``: called once after every simulated time step (the
    ``on_step`` of :func:`circuitc.evolve.evaluate.evaluate_controllers`), *total* times in all.
    """

    def __init__(self, command: str, total: int):
        self.command, self.total, self.done = command, max(1, int(total)), 0
        self.every = max(1, self.total // 10)
        self.started = time.monotonic()

    def __call__(self) -> None:
        """Count one step; print a line when it ends a tenth of the run."""
        self.done += 1
        if self.done % self.every and self.done != self.total:
            return
        left = (time.monotonic() - self.started) / self.done * (self.total - self.done)
        print(f"circuitc: {self.command}: step {self.done}/{self.total} ({100 * self.done // self.total}%), about "
              f"{_duration(left)} left", file=sys.stderr, flush=True)


def step_progress(est: Estimate, command: str, total: int) -> StepProgress | None:
    """Return a :class:`StepProgress` of *total* steps for a run whose estimate *est* is long, else None."""
    return StepProgress(command, total) if est.seconds > ANNOUNCE_SECONDS else None


def add_options(p) -> None:
    """Add ``--max-memory`` and ``--max-hours`` to the parser *p*."""
    p.add_argument("--max-memory", type=_positive, metavar="GIB",
                   help="refuse a run estimated to need more memory (default: 2/3 of this machine's, at most 16)")
    p.add_argument("--max-hours", type=_positive, metavar="H",
                   help=f"refuse a run estimated to take longer (default {DEFAULT_HOURS:g})")


def _positive(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number, got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value
