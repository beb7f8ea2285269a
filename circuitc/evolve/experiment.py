"""The paper's experiments: ten independent runs of a task, their fitness curves averaged.

``run_experiment`` runs a task ``runs`` times with seeds S, S+1, ... (each run a full run
folder ``run-NN``), then writes into the experiment folder:

* ``curves.csv``: per generation, the best and the population-mean penalty averaged over
  runs (with their standard deviations over runs) -- the paper's Figs 6a, 7a, 8a and 9a;
* ``curves.png``: the same as a plot;
* ``best.json``: the best robot of all runs. Each run's best is evaluated again on one common
  set of ``final_trials`` trials (the COMPARE stream of seed S, in the world where the task
  compares a run's candidates), so the runs are compared on equal terms; the lowest mean penalty wins;
* ``trajectory.png``: that robot's path in trial 0 of the task's world;
* ``summary.json``: per-run best penalties and wall times (``seconds`` is their sum: the time
  the runs took, whether this call ran them or found them finished; ``wall_seconds`` is this
  call's own time).

A finished run folder is kept as it is; an interrupted one is resumed; so running the same
command again after a kill finishes the experiment. A run folder that another task, seed or
options made is refused, never reported as this experiment's.
"""

from __future__ import annotations

import csv
import io
import json
import time
from pathlib import Path
from typing import Callable

import numpy as np

from circuitc import atomic
from circuitc.body import KHEPERA, BodyPlan
from circuitc.errors import CircuitcError
from circuitc.evolve import checkpoint as ckpt, seeds
from circuitc.evolve.checkpoint import Genome
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.evolve.executors import SerialExecutor
from circuitc.evolve.plots import experiment_curve, per_generation
from circuitc.evolve.run import evaluate_genomes, evolve, first_difference
from circuitc.individual import MAX_SEED, Individual, load_individual, save_individual
from circuitc.tasks.config import Task
from circuitc.tasks.worlds import check_worlds
from sim.plot import plot_trajectory

#: spawn-key purpose of the trials that compare the runs' best robots
COMPARE = 5


def _run_folder(out: Path, r: int) -> Path:
    return out / f"run-{r:02d}"


def _evolved_body(ind: Individual) -> BodyPlan:
    """The body plan of a co-evolved run's best robot."""
    if not isinstance(ind.body, BodyPlan):
        raise CircuitcError("experiment", "a co-evolved run's best robot has no evolved body plan")
    return ind.body


def _fitness(ind: Individual) -> float:
    """The penalty of a run's best robot."""
    if ind.fitness is None:
        raise CircuitcError("experiment", "a run's best robot has no recorded penalty")
    return ind.fitness


def _one_run(task: Task, folder: Path, seed: int, executor, progress: bool
             ) -> tuple[list[dict], Individual, float | None]:
    """Run (or resume, or just read) one run; return its log, best individual and seconds.

    A finished run is read from its checkpoint (whose log is checked, the same rows as its
    log.csv), its best.json and run.json; raises :class:`CircuitcError` naming a damaged one, or
    one that another seed, task or options made (its robots would be reported as this task's).
    """
    state = ckpt.load(folder) if (folder / ckpt.NAME).exists() else None
    if state is not None:
        _check_same_run(state, task, seed, folder)
    if state is not None and state.done and (folder / "best.json").exists():
        return state.log, load_individual(folder / "best.json"), _seconds(folder / "run.json")
    resume = state is not None
    result = evolve(task, seed=seed, out=folder, executor=executor, resume=resume, progress=progress)
    return result.log, result.best, result.seconds


def _check_same_run(state, task: Task, seed: int, folder: Path) -> None:
    """Refuse a run folder left by another seed or config (CircuitcError naming the folder)."""
    again = "give another --out, or delete the folder to run it again"
    if state.seed != seed:
        raise CircuitcError(str(folder), f"holds a run of seed {state.seed}, not {seed} (another --seed); {again}")
    earlier = state.config.get("name") if isinstance(state.config, dict) else None
    if earlier != task.name:
        raise CircuitcError(str(folder), f"holds a run of task {earlier}, not {task.name}; {again}")
    if state.config != task.config:
        key = first_difference(state.config, dict(task.config))
        raise CircuitcError(str(folder), f"holds a run with another task or options ({key}); {again}")


def _seconds(timing: Path) -> float | None:
    """The seconds a finished run took, from its run.json (None where there is none)."""
    if not timing.exists():
        return None
    try:
        seconds = json.loads(timing.read_text(encoding="utf-8"))["seconds"]
    except (OSError, UnicodeDecodeError, ValueError, TypeError, KeyError, IndexError):
        seconds = None
    if not isinstance(seconds, (int, float)) or isinstance(seconds, bool) or not seconds >= 0:
        raise CircuitcError(str(timing), "damaged run.json: no number of seconds in it; delete it (only the "
                                         "experiment's timing is lost) or the whole run folder, and run again")
    return float(seconds)


def run_experiment(task: Task, runs: int, out: str | Path, seed: int = 0, executor=None, progress: bool = False,
                   log: Callable[[str], None] | None = None) -> dict:
    """Run the experiment (see the module docstring); return the summary dict."""
    if seed + runs - 1 > MAX_SEED:  # run r has seed S + r
        raise CircuitcError("--seed", f"with {runs} runs the last run's seed {seed + runs - 1} would exceed "
                                      f"2**63 - 1; give --seed {MAX_SEED - runs + 1} or less")
    executor = executor or SerialExecutor()
    out = Path(out)
    check_worlds(task)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    logs, bests, seconds = [], [], []
    for r in range(runs):
        folder = _run_folder(out, r)
        run_log, best, secs = _one_run(task, folder, seed + r, executor, progress)
        logs.append(run_log)
        bests.append(best)
        seconds.append(secs)
        if log is not None:
            took = f"{secs:.1f} s" if secs is not None else "kept"
            log(f"run {r + 1}/{runs} (seed {seed + r}): its best robot's penalty {_fitness(best):.6g} over its "
                f"{best.extra.get('fitness_trials', task.trials)} final trials ({took})")
    gens, best_curve, mean_curve = aggregate(logs)
    write_curves(out / "curves.csv", gens, best_curve, mean_curve)
    experiment_curve(gens, best_curve[:, 0], mean_curve[:, 0], out / "curves.png",
                     title=f"{task.name}", runs=runs)
    # compare the runs' bests on one common set of trials
    genomes = [Genome(b.brain, _evolved_body(b) if task.coevolve else None) for b in bests]
    trials = max(task.final_trials, task.trials)
    fit, _ = evaluate_genomes(task.for_final_choice(), executor, genomes, seeds.sequence(seed, COMPARE), trials)
    k = int(np.argmin(fit))
    winner = bests[k].with_(fitness=float(fit[k]), seed=seed + k,
                            extra={**bests[k].extra, "experiment_run": k, "fitness_trials": trials})
    save_individual(winner, out / "best.json")
    plot_best(task, winner, out / "trajectory.png")
    summary = {
        "task": task.name, "runs": runs, "seed": seed,
        "generations": task.evolution.generations, "islands": task.evolution.islands,
        "population": task.evolution.population, "trials": task.trials, "steps": task.steps,
        "seconds": sum(x for x in seconds if x is not None), "run_seconds": seconds,
        "wall_seconds": time.perf_counter() - started,
        "run_best": [float(_fitness(b)) for b in bests], "compared_fitness": [float(f) for f in fit],
        "best_run": k, "best_fitness": float(fit[k]), "compared_trials": trials,
        "final_best": float(best_curve[-1, 0]), "final_mean": float(mean_curve[-1, 0]),
        "executor": getattr(executor, "name", "serial"),
    }
    atomic.write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def aggregate(logs: list[list[dict]]) -> tuple[list[int], np.ndarray, np.ndarray]:
    """Average per-generation best and mean over runs; return (generations, best[G, 2], mean[G, 2])
    with columns (mean over runs, standard deviation over runs)."""
    per_run = [per_generation(lg) for lg in logs]
    G = min(len(p[0]) for p in per_run)
    gens = per_run[0][0][:G]
    best = np.array([p[1][:G] for p in per_run])
    mean = np.array([p[2][:G] for p in per_run])
    return gens, np.stack([best.mean(0), best.std(0)], 1), np.stack([mean.mean(0), mean.std(0)], 1)


def write_curves(path: Path, gens, best: np.ndarray, mean: np.ndarray) -> None:
    """Write curves.csv: generation, best, best_sd, mean, mean_sd."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["generation", "best", "best_sd", "mean", "mean_sd"])
    for g, b, m in zip(gens, best, mean):
        w.writerow([g, repr(float(b[0])), repr(float(b[1])), repr(float(m[0])), repr(float(m[1]))])
    atomic.write_text(path, buf.getvalue())


def plot_best(task: Task, ind, path: Path, trial: int = 0, seed: int = 0) -> Path:
    """Draw *ind*'s trajectory in trial *trial* of the task's world (the paper's Figs 6b-9b)."""
    body = ind.body if ind.body is not None else KHEPERA
    task = task.for_individual(ind.extra)
    res = evaluate_controllers(task, [ind.brain], [body], trials=trial + 1, seed=seed, rollout=True)
    return plot_trajectory(res.rollout, path, robot=trial,
                           title=f"{task.name}: penalty {res.penalty[0, trial]:.4g}, bumps {int(res.bumps[0, trial])}")
