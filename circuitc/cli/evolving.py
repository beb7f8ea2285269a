"""The options and helpers the evolving commands share: ``evolve``, ``experiment`` and ``run``.

The task and its command-line overrides, the run-size check and progress lines, the executor
(local workers or a Dask cluster) and the JSON summary.
"""

from __future__ import annotations

import json
import sys
import time

from circuitc import bounds
from circuitc.cli import options
from circuitc.errors import CircuitcError
from circuitc.evolve.executors import make_executor
from circuitc.tasks.config import builtin_tasks, load_task

#: config key -> the option that sets it (to name the option in errors)
OPTION_OF = {
    "evolution.islands": "--islands",
    "evolution.population": "--pop",
    "evolution.generations": "--generations",
    "evaluation.trials": "--trials",
    "evaluation.steps": "--steps",
}


def add_task_options(p, generations_help: str = "generations (default: the task's)") -> None:
    """Add TASK, --config, the evolution overrides, --seed, --workers / --scheduler and the shared flags to *p*."""
    p.add_argument("task", help=f"a built-in task ({', '.join(builtin_tasks())}) or a task TOML file")
    p.add_argument("--config", metavar="F", type=options.nonempty, help="a task TOML whose keys are laid over TASK's")
    p.add_argument("--islands", type=int, metavar="N", help="islands, a power of two (default: the task's, 2)")
    p.add_argument("--pop", type=int, metavar="N", help="individuals per island (default: the task's, 50)")
    p.add_argument("--generations", type=int, metavar="N", help=generations_help)
    p.add_argument("--trials", type=int, metavar="N", help="trials per individual and generation (default: the task's)")
    p.add_argument("--steps", type=int, metavar="N", help="time steps per trial (default: the task's)")
    p.add_argument("--seed", type=options.seed, default=0, metavar="S", help="the run seed (default: 0)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, metavar="N", help="evaluate in N local worker processes")
    group.add_argument("--scheduler", metavar="ADDRESS", help="evaluate on the Dask cluster at ADDRESS (tcp://host:8786)")
    p.add_argument("--worker-timeout", type=float, default=60.0, metavar="S",
                   help="with --scheduler: stop (resumable) after S seconds with no live Dask worker (default: 60)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object (progress goes to stderr)")
    p.add_argument("--force", action="store_true",
                   help="write into --out even when it holds files this command did not make")
    bounds.add_options(p)


def load_task_from_args(args):
    """Return the task named by ``args.task`` / ``args.config`` with the command-line overrides."""
    return _with_overrides(load_task(args.task, args.config), args)


def _with_overrides(task, args):
    overrides = {
        "evolution__islands": args.islands, "evolution__population": args.pop,
        "evolution__generations": args.generations, "evaluation__trials": args.trials,
        "evaluation__steps": getattr(args, "steps", None),
    }
    if all(v is None for v in overrides.values()):
        return task
    try:
        return task.with_overrides(**overrides)
    except CircuitcError as err:
        key = err.where.split(": ")[-1]
        option = OPTION_OF.get(key)
        if option is None:
            raise
        raise CircuitcError(option, err.what) from None


def check_run_size(task, args, command: str, runs: int = 1) -> bounds.Estimate:
    """Refuse an evolution over the memory or time limits (see :mod:`circuitc.bounds`); announce a long one.

    Returns the estimate."""
    ev = task.evolution
    robots = ev.islands * ev.population * task.trials
    sizes = (f"{runs} runs x " if runs > 1 else "") + (f"{ev.generations} generations x {ev.islands} islands x "
                                                        f"{ev.population} x {task.trials} trials x {task.steps} steps")
    est = bounds.estimate(robots, task.steps, batches=runs * (ev.generations + 1), compiled=True, sizes=sizes)
    bounds.check(est, command, args.max_memory, args.max_hours)
    return est


class ProgressLines:
    """Progress of a long evolution as a line on stderr every tenth of it, with the time left.

    For runs whose progress bar is not shown (stderr is not a terminal): called with the state
    after each generation (``evolve(on_generation=...)``).
    """

    def __init__(self, command: str, generations: int):
        self.command, self.generations, self.clock = command, generations, time.monotonic
        self.started, self.first = self.clock(), None
        self.every = max(1, generations // 10)

    def __call__(self, state) -> None:
        """Print a line when *state* ends a tenth of the run."""
        g = state.generation
        if self.first is None:
            self.first = g - 1
        if g % self.every and g != self.generations:
            return
        done = g - self.first
        left = (self.clock() - self.started) / max(done, 1) * (self.generations - g)
        best = min(r["best"] for r in state.log if r["generation"] == g - 1)
        print(f"circuitc: {self.command}: generation {g}/{self.generations}, best penalty {best:.4g}, about "
              f"{bounds.describe_seconds(left)} left", file=sys.stderr, flush=True)


def progress_lines(args, est: bounds.Estimate, command: str, generations: int):
    """Return a :class:`ProgressLines` for a long run without a progress bar, else None."""
    if args.quiet or show_progress(args) or est.seconds <= bounds.ANNOUNCE_SECONDS:
        return None
    return ProgressLines(command, generations)


def executor_from_args(args):
    """The executor of ``--workers`` / ``--scheduler`` (local by default), options checked first."""
    options.positive_int(args.workers, "--workers")
    if not args.worker_timeout > 0:  # also refuses nan
        raise CircuitcError("--worker-timeout", f"must be a number of seconds > 0, got {args.worker_timeout}")
    return make_executor(args.workers, args.scheduler, args.worker_timeout)


def print_json(value) -> None:
    """Print *value* as one JSON object on stdout (the summary under --json)."""
    print(json.dumps(value, indent=2, default=str))


def show_progress(args) -> bool:
    """True when the progress bar is shown: not --quiet, and stderr is a terminal."""
    return not args.quiet and sys.stderr.isatty()
