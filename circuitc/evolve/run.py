"""The run loop: islands of brains (and bodies) bred generation after generation.

One generation:

1. **evaluate** every member of every island on the generation's trials (the same trials for
   all: common random numbers). Equal genomes are evaluated once -- with common trials they
   would get the same penalty anyway;
2. **log** each island's best, mean, median and worst penalty, tree sizes and diversity, and
   keep the generation's best individual in the hall of fame;
3. every ``migration_interval`` generations, **migrate** along the n-cube
   (:mod:`circuitc.evolve.islands`);
4. **breed** the next generation of each island: the ``elitism`` best members are copied
   unchanged (elitism is our addition; the paper names none), then each remaining slot is
   filled by one operator -- reproduction (10 %), crossover (85 %) or mutation (5 %) -- on
   tournament winners. Crossover and mutation act on the brain, or, on a co-evolution task,
   on the body with probability ``body_rate``. A brain crossover is the averaging operator
   with probability ``averaging``, else subtree crossover;
5. **checkpoint** the new populations atomically.

At the end the best individual is chosen: the hall of fame holds each generation's best; the
:data:`FINAL_CANDIDATES` distinct ones with the lowest penalties are evaluated again on
``final_trials`` fresh trials (the FINAL stream; in the task's test world where its
``final_world`` is ``"test"``), and the lowest mean penalty wins (ties: the earliest). Its
penalty there is the fitness in ``best.json``. That guards against a lucky evaluation on one
generation's four trials.

Everything random comes from :mod:`circuitc.evolve.seeds`, so the same seed and config give
the same ``log.csv`` and ``best.json`` however the evaluations are spread, and after a
``--resume``.
"""

from __future__ import annotations

import csv
import io
import json
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from tqdm import tqdm

from circuitc import atomic
from circuitc.body import FIXED_BODIES, KHEPERA
from circuitc.errors import CircuitcError
from circuitc.evolve import caches, checkpoint as ckpt, ga, gp, islands, seeds
from circuitc.evolve.checkpoint import Genome, HallEntry, RunState
from circuitc.evolve.executors import SerialExecutor
from circuitc.evolve.plots import fitness_curve
from circuitc.evolve.select import ranking, tournament
from circuitc.individual import Individual, save_individual
from circuitc.tasks.config import Task, task_from_dict
from circuitc.tasks.tomlout import dumps
from circuitc.tasks.worlds import check_worlds
from circuitc.tree.ast import Prog
from circuitc.tree.validate import EVOLVED_BODY_RULES, validate

#: hall-of-fame entries evaluated again to choose best.json
FINAL_CANDIDATES = 10


@dataclass
class RunResult:
    """What a run returns: the chosen best individual, the log rows and the wall time."""

    best: Individual
    log: list[dict]
    seconds: float
    evaluations: int
    folder: Path | None = None
    hall: list[HallEntry] = field(default_factory=list)


# ----------------------------------------------------------------------------- initial state

def initial_state(task: Task, seed: int) -> RunState:
    """Return generation 0: ramped half-and-half brains (and random bodies) on every island."""
    ev = task.evolution
    pops = []
    for i in range(ev.islands):
        rngs = [seeds.generator(seed, seeds.INIT, i, k) for k in range(ev.population)]
        trees = [gp.limit_sensors(t, task.rules.max_sensors) for t in gp.ramped_half_and_half(rngs, task.rules)]
        bodies = [ga.random_body(r) if task.coevolve else None for r in rngs]
        pops.append([Genome(t, b) for t, b in zip(trees, bodies)])
    return RunState(seed=seed, config=dict(task.config), generation=0, populations=pops)


# ----------------------------------------------------------------------------- breeding

def breed_one(task: Task, rng: np.random.Generator, pop: list[Genome], fitness: Sequence[float]) -> Genome:
    """Return one offspring of *pop* drawn with the operator rates of *task*, within the task's
    sensor budget."""
    child = _breed_one(task, rng, pop, fitness)
    brain = gp.limit_sensors(child.brain, task.rules.max_sensors)
    return child if brain is child.brain else Genome(brain, child.body)


def _breed_one(task: Task, rng: np.random.Generator, pop: list[Genome], fitness: Sequence[float]) -> Genome:
    ev = task.evolution
    pick = lambda: pop[tournament(rng, fitness, ev.tournament)]  # noqa: E731
    r = rng.random()
    if r < ev.reproduction:
        return pick()
    crossover = r < ev.reproduction + ev.crossover
    parent = pick()
    on_body = task.coevolve and rng.random() < ev.body_rate
    if crossover:
        other = pick()
        if on_body:
            assert parent.body is not None and other.body is not None   # co-evolved genomes have bodies
            return Genome(parent.brain, ga.crossover(rng, parent.body, other.body))
        if rng.random() < ev.averaging:
            return Genome(gp.averaging(rng, parent.brain, other.brain, task.rules.terminals), parent.body)
        return Genome(gp.crossover(rng, parent.brain, other.brain, task.rules.max_depth), parent.body)
    if on_body:
        assert parent.body is not None   # co-evolved genomes have bodies
        return Genome(parent.brain, ga.mutate(rng, parent.body))
    return Genome(gp.mutate(rng, parent.brain, task.rules), parent.body)


def breed(task: Task, seed: int, generation: int, island: int, pop: list[Genome], fitness: np.ndarray) -> list[Genome]:
    """Return island *island*'s next population; offspring k uses stream BREED(g, i, k)."""
    ev = task.evolution
    order = ranking(fitness)
    out = [pop[int(i)] for i in order[:ev.elitism]]
    values = np.asarray(fitness, dtype=np.float64).tolist()  # plain floats: tournaments compare many
    streams = seeds.generators(seed, seeds.BREED, generation, island, count=ev.population)
    for k in range(ev.elitism, ev.population):
        out.append(breed_one(task, streams[k], pop, values))
    return out


# ----------------------------------------------------------------------------- evaluation

def evaluate_genomes(task: Task, executor, genomes: list[Genome], base: np.random.SeedSequence, trials: int
                     ) -> tuple[np.ndarray, int]:
    """Return the mean penalty of each genome over *trials* trials under *base* and how many
    distinct genomes were evaluated (equal genomes are evaluated once)."""
    unique = list(dict.fromkeys(genomes))
    where = {g: i for i, g in enumerate(unique)}
    penalties = executor.evaluate(task, unique, base.entropy, tuple(base.spawn_key), trials)
    fit = penalties.mean(axis=1)
    return np.asarray([fit[where[g]] for g in genomes], dtype=np.float64), len(unique)


# ----------------------------------------------------------------------------- output files

def log_csv(rows: list[dict]) -> str:
    """Return the log rows as CSV text (floats in repr form, so they read back exactly)."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=ckpt.LOG_FIELDS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})
    return buf.getvalue()


def read_log(path: str | Path) -> list[dict]:
    """Read a run's log.csv back into rows (numbers as numbers)."""
    rows = []
    with open(path, newline="", encoding="utf-8") as handle:
        for r in csv.DictReader(handle):
            rows.append({k: (float(v) if k in ("best", "mean", "median", "worst", "mean_tree_size") else int(v))
                         for k, v in r.items()})
    return rows


def _write_outputs(folder: Path, state: RunState, task: Task) -> None:
    atomic.write_text(folder / "log.csv", log_csv(state.log))
    ckpt.save(state, folder)


# ----------------------------------------------------------------------------- the loop

class _Progress:
    def __init__(self, enabled: bool, total: int, initial: int, label: str):
        self.bar = None
        if enabled:
            self.bar = tqdm(total=total, initial=initial, desc=label, unit="gen", dynamic_ncols=True,
                            file=sys.stderr, leave=True)

    def update(self, best: float, mean: float, rate: float) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(f"best {best:.4g} mean {mean:.4g} {rate:.0f} eval/s")
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def evolve(task: Task, seed: int = 0, out: str | Path | None = None, executor=None, resume: bool = False,
           progress: bool = False, on_generation: Callable[[RunState], None] | None = None) -> RunResult:
    """Run evolution for *task* from *seed*; return the :class:`RunResult`.

    *out*: the run folder (config.toml, log.csv, checkpoint.json, best.json, fitness.png), or
    None to keep everything in memory. *executor*: where evaluations run (default: serial).
    *resume*: continue the checkpoint in *out*. *progress*: show a progress bar.
    *on_generation*: called with the state after each checkpoint (tests use it to interrupt).
    The run owns its memo tables (:mod:`circuitc.evolve.caches`): it starts cold, as a fresh
    process does, whatever ran before it here.
    """
    with caches.run_scope():
        return _evolve(task, seed, out, executor, resume, progress, on_generation)


def _evolve(task: Task, seed: int, out: str | Path | None, executor, resume: bool, progress: bool,
            on_generation: Callable[[RunState], None] | None) -> RunResult:
    executor = executor or SerialExecutor()
    folder = Path(out) if out is not None else None
    if folder is not None:
        check_worlds(task)  # a world that cannot be run is refused before the folder is touched
        state = _open_folder(folder, task, seed, resume)
    else:
        state = initial_state(task, seed)
    ev = task.evolution
    started = time.perf_counter()
    evals_at_start = state.evaluations
    bar = _Progress(progress, ev.generations, state.generation, task.name)
    try:
        while state.generation < ev.generations and not state.done:
            _one_generation(task, executor, state)
            if folder is not None:
                _write_outputs(folder, state, task)
            if on_generation is not None:
                on_generation(state)
            g = state.generation - 1
            rows = [r for r in state.log if r["generation"] == g]
            rate = (state.evaluations - evals_at_start) / max(time.perf_counter() - started, 1e-9)
            bar.update(min(r["best"] for r in rows), float(np.mean([r["mean"] for r in rows])), rate)
    finally:
        bar.close()
    best = choose_best(task, executor, state)
    seconds = time.perf_counter() - started
    if folder is not None:
        state.done = True
        _write_outputs(folder, state, task)
        save_individual(best, folder / "best.json")
        atomic.write_text(folder / "run.json", json.dumps({
            "seconds": seconds, "evaluations": state.evaluations, "generations": ev.generations,
            "executor": getattr(executor, "name", "serial"), "workers": getattr(executor, "workers", 1),
            "resumed": resume}, indent=2) + "\n")
        try:
            fitness_curve(state.log, folder / "fitness.png", title=f"{task.name}, seed {seed}")
        except ImportError:  # matplotlib missing: the curve is optional
            pass
    return RunResult(best=best, log=state.log, seconds=seconds, evaluations=state.evaluations, folder=folder,
                     hall=state.hall)


def _one_generation(task: Task, executor, state: RunState) -> None:
    g = state.generation
    ev = task.evolution
    flat = [m for pop in state.populations for m in pop]
    fit_flat, unique = evaluate_genomes(task, executor, flat, seeds.eval_base(state.seed, g), task.trials)
    state.evaluations += unique
    fits, start = [], 0
    for pop in state.populations:
        fits.append(fit_flat[start:start + len(pop)])
        start += len(pop)
    best_overall = None
    for i, (pop, fit) in enumerate(zip(state.populations, fits)):
        order = ranking(fit)
        b = int(order[0])
        sizes = [gp.size_and_depth(m.brain)[0] for m in pop]
        state.log.append({
            "generation": g, "island": i, "size": len(pop), "best": float(fit[b]), "mean": float(np.mean(fit)),
            "median": float(np.median(fit)), "worst": float(np.max(fit)), "best_tree_size": sizes[b],
            "mean_tree_size": float(np.mean(sizes)), "best_depth": gp.size_and_depth(pop[b].brain)[1],
            "unique": len(set(pop)), "migrated": 0})
        if best_overall is None or fit[b] < best_overall[2]:
            best_overall = (i, pop[b], float(fit[b]))
    assert best_overall is not None   # a run has at least one island
    state.hall.append(HallEntry(g, best_overall[0], best_overall[1], best_overall[2]))
    pops = state.populations
    if ev.islands > 1 and (g + 1) % ev.migration_interval == 0 and g + 1 < ev.generations:
        pops, fits = islands.migrate(pops, fits, ev.migration_rate)
        for r in state.log[-ev.islands:]:
            r["migrated"] = 1
    if g + 1 < ev.generations:
        state.populations = [breed(task, state.seed, g, i, pop, fit) for i, (pop, fit) in enumerate(zip(pops, fits))]
    state.generation = g + 1


def choose_best(task: Task, executor, state: RunState) -> Individual:
    """Return the run's best individual (see the module docstring)."""
    candidates: list[tuple[int, Genome, float]] = []
    seen = set()
    for h in state.hall:
        if h.genome not in seen:
            seen.add(h.genome)
            candidates.append((h.generation, h.genome, h.fitness))
    if not candidates:
        raise RuntimeError("the run has no evaluated generation")
    # the FINAL_CANDIDATES best by their own generation's penalty, in order of generation
    keep = sorted(range(len(candidates)), key=lambda i: (candidates[i][2], i))[:FINAL_CANDIDATES]
    candidates = [candidates[i] for i in sorted(keep)]
    if task.final_trials > 0:
        genomes = [c[1] for c in candidates]
        fit, _ = evaluate_genomes(task.for_final_choice(), executor, genomes, seeds.final_base(state.seed),
                                  task.final_trials)
        k = int(ranking(fit)[0])
        generation, genome, fitness = candidates[k][0], candidates[k][1], float(fit[k])
        trials = task.final_trials
    else:
        k = min(range(len(candidates)), key=lambda i: (candidates[i][2], i))
        generation, genome, fitness = candidates[k]
        trials = task.trials
    body = genome.body if genome.body is not None else KHEPERA
    extra = {"generation": generation, "fitness_trials": trials,
             "motor_table": [[float(a), float(b)] for a, b in task.motor_table]}
    return Individual(brain=genome.brain, body=body, task=task.name, fitness=fitness, seed=state.seed, extra=extra)


def _open_folder(folder: Path, task: Task, seed: int, resume: bool) -> RunState:
    has_run = (folder / ckpt.NAME).exists()
    if resume:
        state = ckpt.load(folder)
        if state.seed != seed:
            raise CircuitcError("--resume", f"the run in {folder} has seed {state.seed}, not {seed}")
        if state.config != task.config:
            key = first_difference(state.config, dict(task.config))
            raise CircuitcError("--resume", f"the run in {folder} was started with a different config ({key}); "
                                            "resume with the same task and options")
        task_from_dict(state.config, where=str(folder / ckpt.NAME))
        _check_resumed(state, task, str(folder / ckpt.NAME))
        if state.done:
            state.done = False  # the best is chosen (again) below; nothing else is redone
        return state
    if has_run:
        raise CircuitcError("--out", f"{folder} already holds a run; add --resume to continue it or choose another folder")
    folder.mkdir(parents=True, exist_ok=True)
    atomic.write_text(folder / "config.toml", f"# circuitc evolve, seed {seed}\n" + dumps(dict(task.config)))
    state = initial_state(task, seed)
    ckpt.save(state, folder)
    return state


def _check_resumed(state: RunState, task: Task, where: str) -> None:
    """Refuse (CircuitcError naming *where*) a checkpoint whose brains the task could not have
    bred (a sensor its robot lacks, another number of outputs, deeper than its limit): what the
    checkpoint's own checks cannot know without the task."""
    rules = EVOLVED_BODY_RULES if task.coevolve else FIXED_BODIES[task.body].sensor_rules
    genomes = [(f"populations[{i}][{j}]", g) for i, pop in enumerate(state.populations) for j, g in enumerate(pop)]
    genomes += [(f"hall[{k}]", h.genome) for k, h in enumerate(state.hall)]
    for key, genome in genomes:
        brain = genome.brain
        outputs = len(brain.outputs) if isinstance(brain, Prog) else 1
        try:
            if outputs != task.rules.outputs:
                raise CircuitcError(f"{key}.brain", f"has {outputs} outputs, the task {task.rules.outputs}")
            validate(brain, rules, where=f"{key}.brain", max_depth=task.rules.max_depth)
        except CircuitcError as err:
            raise CircuitcError(where, f"damaged checkpoint: {err.one_line()}; {ckpt.what_to_do(where)}") from None


def first_difference(a, b, path: str = "") -> str:
    """Return where two JSON-like configs first differ, as ``"key.path: OLD then, NEW now"``
    (*a* the earlier, *b* the current; keys in sorted order)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                return first_difference(a.get(k), b.get(k), f"{path}.{k}" if path else k)
    return f"{path}: {json.dumps(a, default=str)} then, {json.dumps(b, default=str)} now"
