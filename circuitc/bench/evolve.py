"""``circuitc bench evolve``: the paper-scale run against a DEAP baseline, side by side.

The case is the paper's obstacle-avoidance run: 2 islands x 50 individuals, 50 generations,
4 trials x 400 steps per individual, on the same simulator.

* **circuitc**: :func:`circuitc.evolve.run.evolve` as ``circuitc evolve`` runs it (serial):
  the whole generation's 400 robots in one batched rollout, all brains stepped by one
  population controller; best chosen on the final trials.
* **DEAP baseline**: DEAP's strongly typed GP (``PrimitiveSetTyped`` with PROG, AND, OR, NOT,
  >, the eight IR inputs, ephemeral thresholds; ``genHalfAndHalf``, ``cxOnePoint``,
  ``mutUniform``, ``staticLimit`` 13, bred by ``algorithms.varAnd``), each tree turned into a Python function by
  ``gp.compile`` and evaluated **per individual**, as DEAP's ``toolbox.evaluate`` does: the
  individual's 4 trials step together in one simulator batch and the compiled function is
  called once per robot and step. As in DEAP's algorithms, only offspring without a valid
  fitness are evaluated. The same fitness, motor table, trials and world are used.

The baseline is slow, so it runs two generations (the first, with 100 new individuals, and one
bred generation); its time per evaluation is scaled to the evaluations of 50 generations (the
first generation's plus 49 times the bred one's). The row's note says so. Each side is
measured :data:`REPEAT` times, alternating with the other, after a warm-up; the medians are
reported and the note lists every run.
"""

from __future__ import annotations

import operator
import os
import random
import statistics
import time
from typing import cast

import numba
import numpy as np

from circuitc.bench import BenchRow
from circuitc.body import KHEPERA
from circuitc.evolve import seeds
from circuitc.evolve.evaluate import _layouts_and_starts, robot_for
from circuitc.evolve.executors import make_executor
from circuitc.evolve.run import evolve
from circuitc.tasks import load_task
from circuitc.tasks.fitness import Penalty
from circuitc.tree.interpret import sensor_layout
from circuitc.tree.parser import parse
from sim.core import Batch
from sim.world import load_world

PAPER = dict(islands=2, population=50, generations=50, trials=4, steps=400)
QUICK = dict(islands=2, population=6, generations=2, trials=2, steps=40)
#: measured runs of each side (the medians are reported)
REPEAT = 5


def _task(sizes: dict):
    return load_task("obstacle-avoidance").with_overrides(
        evolution__islands=sizes["islands"], evolution__population=sizes["population"],
        evolution__generations=sizes["generations"], evaluation__trials=sizes["trials"],
        evaluation__steps=sizes["steps"])


def run_circuitc(sizes: dict, workers: int | None = None) -> tuple[float, float]:
    """Return (wall seconds, best penalty) of the circuitc run at *sizes*."""
    task = _task(sizes)
    executor = make_executor(workers)
    # cold, as a fresh `circuitc evolve`: the run fills caches of its own (circuitc.evolve.caches)
    try:
        start = time.perf_counter()
        result = evolve(task, seed=0, executor=executor)
        return time.perf_counter() - start, float(cast(float, result.best.fitness))  # a run's best is evaluated
    finally:
        executor.close()


# ----------------------------------------------------------------------------- DEAP baseline

class Word:
    """DEAP type of the root: the output word."""


def _prog(a: bool, b: bool, c: bool) -> int:
    return int(a) | int(b) << 1 | int(c) << 2


def _passthrough(x: float) -> float:
    return x


def _threshold() -> float:
    return round(random.random(), 2)


def _pset():
    # late: DEAP (the bench extra) loads only for the DEAP baseline
    from deap import gp

    pset = gp.PrimitiveSetTyped("MAIN", [float] * 8, Word, prefix="IR")
    pset.addPrimitive(_prog, [bool, bool, bool], Word, name="PROG")
    pset.addPrimitive(operator.and_, [bool, bool], bool, name="AND")
    pset.addPrimitive(operator.or_, [bool, bool], bool, name="OR")
    pset.addPrimitive(operator.not_, [bool], bool, name="NOT")
    pset.addPrimitive(operator.gt, [float, float], bool, name="GT")
    # DEAP's generators need a primitive of every type they may have to grow; an identity on
    # operands (and two Boolean constants) keeps genFull/genGrow from running out of choices
    pset.addPrimitive(_passthrough, [float], float, name="ID")
    pset.addTerminal(False, bool)
    pset.addTerminal(True, bool)
    pset.addEphemeralConstant("T", _threshold, float)
    return pset


def run_deap(sizes: dict, generations: int) -> tuple[float, list[int], float]:
    """Run the DEAP baseline for *generations*; return (seconds, evaluations per generation,
    best penalty)."""
    # late: DEAP (the bench extra) loads only for the DEAP baseline
    from deap import algorithms, base, creator, gp, tools

    task = _task(sizes)
    pset = _pset()
    if not hasattr(creator, "CircuitcPenalty"):
        creator.create("CircuitcPenalty", base.Fitness, weights=(-1.0,))
        creator.create("CircuitcTree", gp.PrimitiveTree, fitness=creator.CircuitcPenalty)
    tb = base.Toolbox()
    tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=2, max_=6)
    tb.register("individual", tools.initIterate, creator.CircuitcTree, tb.expr)
    tb.register("compile", gp.compile, pset=pset)
    tb.register("select", tools.selTournament, tournsize=task.evolution.tournament)
    tb.register("mate", gp.cxOnePoint)
    tb.register("expr_mut", gp.genGrow, min_=1, max_=4)
    tb.register("mutate", gp.mutUniform, expr=tb.expr_mut, pset=pset)
    limit = gp.staticLimit(key=operator.attrgetter("height"), max_value=task.rules.max_depth)
    tb.decorate("mate", limit)
    tb.decorate("mutate", limit)

    robot, _ = robot_for(KHEPERA, sensor_layout(parse("(PROG (> IR0 0.5))")))
    world = load_world(task.world)
    table = np.asarray(task.motor_table)

    def evaluate(ind, generation: int) -> tuple[float]:
        func = tb.compile(expr=ind)
        tseeds = seeds.trial_seeds(seeds.eval_base(0, generation), task.trials)
        layouts, starts = _layouts_and_starts(world, [robot] * task.trials, tseeds, list(range(task.trials)))
        batch = Batch([robot] * task.trials, layouts, tseeds, motor_table=table, dt=task.dt, start_poses=starts,
                      robust=task.robust)
        penalty = Penalty(task.fitness, task.trials)
        for _ in range(task.steps):
            raw = batch.observe() / 1023.0
            words = np.array([func(*row) for row in raw.tolist()], dtype=np.int64)
            penalty.add(batch.step(words))
        return (float(penalty.value().mean()),)

    random.seed(0)
    ev = task.evolution
    pops = [[tb.individual() for _ in range(ev.population)] for _ in range(ev.islands)]
    start = time.perf_counter()
    best = float("inf")
    counts = []
    for g in range(generations):
        counts.append(0)
        for i, pop in enumerate(pops):
            for ind in pop:
                if not ind.fitness.valid:
                    ind.fitness.values = evaluate(ind, g)
                    best = min(best, ind.fitness.values[0])
                    counts[-1] += 1
            if g + 1 < generations:
                pops[i] = algorithms.varAnd(tb.select(pop, len(pop)), tb, ev.crossover, ev.mutation)
    return time.perf_counter() - start, counts, best


def run(quick: bool = False) -> list[BenchRow]:
    """Measure circuitc and the DEAP baseline at the paper's scale (or tiny with *quick*)."""
    sizes = QUICK if quick else PAPER
    scale = f"{sizes['islands']} islands x {sizes['population']}, {sizes['generations']} generations, " \
            f"{sizes['trials']} trials x {sizes['steps']} steps, obstacle avoidance"
    # warm up both (compiled simulator loops loaded, thread pool started), then measure REPEAT
    # times, the two alternating, and keep the median of each (a shared machine is noisy)
    run_circuitc(QUICK)
    run_deap(QUICK, 1)
    ours_all, deap_all = [], []
    for _ in range(1 if quick else REPEAT):
        ours_all.append(run_circuitc(sizes)[0])
        deap_seconds, counts, _ = run_deap(sizes, 2)
        # per evaluation, times the evaluations of a full run: all new individuals in generation
        # 0, then as many as the measured bred generation needed in each of the others
        deap_all.append(deap_seconds / sum(counts) * (counts[0] + (sizes["generations"] - 1) * counts[-1]))
    ours, scaled = statistics.median(ours_all), statistics.median(deap_all)
    spread = (f"; the {len(ours_all)} runs: circuitc {', '.join(f'{t:.2f}' for t in ours_all)} s, DEAP scaled "
              f"{', '.join(f'{t:.1f}' for t in deap_all)} s")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    threads = numba.get_num_threads()
    rows = [
        BenchRow("evolve", f"{'small' if quick else 'paper-scale'} run ({scale})", ours, "s", baseline=scaled,
                 baseline_name="DEAP typed GP, gp.compile, per-individual evaluation",
                 higher_is_better=False,
                 note=f"DEAP ran 2 of {sizes['generations']} generations ({deap_seconds:.1f} s, {counts[0]} then "
                      f"{counts[-1]} evaluations: DEAP evaluates only offspring without a fitness); its time per "
                      f"evaluation is scaled to the {counts[0] + (sizes['generations'] - 1) * counts[-1]} evaluations "
                      f"of a full run. Both measured after a small warm-up run, then {len(ours_all)} times each, "
                      f"alternating; the medians are shown{spread}. circuitc ran the whole run in one process "
                      f"({threads} numba threads). Load average at the end: {load:.2f}. "
                      "Goal: circuitc under 30 s and at least 20x faster."),
        BenchRow("evolve", "the same run against the 30 s goal", ours, "s", baseline=30.0, baseline_name="goal",
                 higher_is_better=False, note="ratio > 1 means under the goal"),
    ]
    return rows
