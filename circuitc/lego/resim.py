"""Re-simulation: the brain on its evolved body and on the built body, same trials, same seeds.

:class:`ResimResult` holds the two sets of trial outcomes side by side and says when the built
robot does markedly worse; the build sheet shows it. The trials themselves are run by the
task evaluation of ``circuitc.evolve`` in the simulator ``sim``: each trial seed gives the same
start pose and world to both bodies, so the two columns differ only by the body.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from circuitc.body import Body
from circuitc.errors import CircuitcError
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.individual import Individual
from circuitc.tasks.config import load_task

#: trials run on each body by default
DEFAULT_TRIALS = 20

#: the built robot does "markedly worse" when it loses this share of no-bump successes ...
WORSE_SUCCESS_DROP = 0.10
#: ... or its mean penalty grows by this fraction
WORSE_PENALTY_RISE = 0.25


@dataclass(frozen=True)
class ResimResult:
    """Per-trial penalties and bump flags of the evolved and the built body, same seeds."""

    task: str
    seed: int
    evolved_penalties: tuple[float, ...]
    built_penalties: tuple[float, ...]
    evolved_bumped: tuple[bool, ...]
    built_bumped: tuple[bool, ...]

    def __post_init__(self):
        n = len(self.evolved_penalties)
        for name in ("built_penalties", "built_penalties", "evolved_bumped", "built_bumped"):
            if len(getattr(self, name)) != n:
                raise ValueError(f"{name} has {len(getattr(self, name))} trials, expected {n}")
        if n == 0:
            raise ValueError("a re-simulation needs at least one trial")

    @property
    def trials(self) -> int:
        """Return the number of trials run on each body."""
        return len(self.evolved_penalties)

    @property
    def evolved_successes(self) -> int:
        """Return the number of trials the evolved body finished without bumping."""
        return sum(not b for b in self.evolved_bumped)

    @property
    def built_successes(self) -> int:
        """Return the number of trials the built body finished without bumping."""
        return sum(not b for b in self.built_bumped)

    @property
    def evolved_penalty(self) -> str:
        """Return the evolved body's mean penalty, formatted."""
        return f"{_mean(self.evolved_penalties):.4g}"

    @property
    def built_penalty(self) -> str:
        """Return the built body's mean penalty, formatted."""
        return f"{_mean(self.built_penalties):.4g}"

    @property
    def worse(self) -> str | None:
        """Return a warning sentence when the built robot does markedly worse, else None."""
        reasons = []
        drop = (self.evolved_successes - self.built_successes) / self.trials
        if drop >= WORSE_SUCCESS_DROP:
            reasons.append(f"{self.built_successes}/{self.trials} no-bump trials against "
                           f"{self.evolved_successes}/{self.trials}")
        e, b = _mean(self.evolved_penalties), _mean(self.built_penalties)
        if b > e * (1 + WORSE_PENALTY_RISE) and b - e > 1e-12:
            reasons.append(f"mean penalty {b:.4g} against {e:.4g} ({(b / e - 1) * 100 if e else float('inf'):+.0f} %)")
        if not reasons:
            return None
        return "Warning: the built robot does markedly worse than the evolved one: " + "; ".join(reasons) + "."

    @property
    def description(self) -> str:
        """Return one sentence on what was run."""
        return (f"Task {self.task}, test world: trials 0..{self.trials - 1} of seed {self.seed} on each body, "
                f"so both meet the same start poses, layouts and noise. The built robot is simulated as a round "
                f"body of its built size, wheel base and wheel radius, with each sensor at its evolved bearing.")


def _mean(values: Sequence[float]) -> float:
    return sum(values) / len(values)


def run_resim(ind: Individual, built_body: Body, *, task=None, trials: int = DEFAULT_TRIALS,
              seed: int | None = None, where: str = "individual") -> ResimResult:
    """Run *ind*'s brain on its evolved body and on *built_body*; return both sets of trials.

    Takes the individual, the built body, the task (a loaded ``Task``, a name or a TOML path;
    default: the individual's), the number of trials and the seed (default: the individual's,
    else 0).
    Trials run in the task's test world (the changed environments of the coupling test) through
    :func:`circuitc.evolve.evaluate.evaluate_controllers`, both bodies with the same trial seeds.
    Raises :class:`CircuitcError` when no task is known.
    """

    if task is None or isinstance(task, str):
        name = task or ind.task
        if not name:
            raise CircuitcError(f"{where}: task", "names no task; give --task to re-simulate (or --no-resim)")
        task = load_task(name)
    loaded = task.for_individual(ind.extra, where=where)
    seed = (ind.seed or 0) if seed is None else int(seed)
    res = evaluate_controllers(loaded, [ind.brain, ind.brain], [ind.body, built_body], trials=trials, seed=seed,
                               world=loaded.test_world)
    bumped = res.bumps > 0
    return ResimResult(
        task=loaded.name, seed=seed,
        evolved_penalties=tuple(float(v) for v in res.penalty[0]),
        built_penalties=tuple(float(v) for v in res.penalty[1]),
        evolved_bumped=tuple(bool(b) for b in bumped[0]),
        built_bumped=tuple(bool(b) for b in bumped[1]),
    )
