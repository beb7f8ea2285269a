"""``circuitc bench enki``: circuitc's simulator against Enki, robot-steps per second, same world.

A small obstacle avoider runs the obstacle-avoidance task's trials (same starts, same
layout) in both: circuitc's simulator evaluating all trials as one batch through its compiled
whole-trial loop, and Enki (libenki, C++) running the robot's ``circuit.c`` one trial after
another, timed by the Enki program itself around its stepping loop (so neither the program's
build nor its start-up is counted). Needs ``g++`` and ``libenki-dev``; without them the
benchmark gives no rows.
"""

from __future__ import annotations

import functools
import time

from circuitc.bench import BenchRow
from circuitc.body import KHEPERA
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.evolve.evaluate import evaluate_controllers, robot_for
from circuitc.tree import parse
from circuitc.tasks.config import Task, load_task
from circuitc.transfer import enki, scenario
from circuitc.transfer.compare import enki_robot_for, enki_seed, trial_starts
from sim.bodies import RobotSpec

#: a small avoider (turn away from what the front and side sensors see): the benchmark times the
#: simulators, so any brain that moves about the arena will do
BRAIN = "(PROG (OR (> IR2 0.3) (> IR3 0.3)) (OR (> IR0 0.3) (> IR1 0.3)) (> IR5 0.3))"
#: the baseline's name in a row
ENKI_NAME = "Enki (libenki 1.6.99, C++, one robot per world, 10 physics sub-steps)"


@functools.lru_cache(maxsize=None)
def _program() -> tuple[enki.EnkiProgram, Task, RobotSpec]:
    """Build the Enki program of :data:`BRAIN` once a process; return it, the task and the robot."""
    tree = parse(BRAIN)
    task = load_task("obstacle-avoidance")
    compiled = compile_for_firmware(tree)
    robot, cols = robot_for(KHEPERA, compiled.layout)
    prog = enki.build_program(compiled.ir, [enki.Wiring(i, cols[i]) for i in compiled.ir.sensors_read],
                              task.motor_table, top_speed_cm_s=100.0 * robot.max_speed)
    return prog, task, robot


def enki_rate(trials: int, steps: int, rounds: int = 3) -> float:
    """Return Enki's robot-steps/s, best of *rounds*, for one Khepera driven by :data:`BRAIN`'s
    ``circuit.c`` over *trials* obstacle-avoidance trials of *steps* steps (one robot a world, one
    trial after another, timed by the Enki program around its stepping loop). Needs
    :func:`circuitc.transfer.enki.enki_available`."""
    prog, task, robot = _program()
    tseeds, layouts, starts = trial_starts(task, robot, trials, 1)
    text = scenario.trials_scenario(enki_robot_for(KHEPERA, robot), layouts, starts,
                                    [enki_seed(s) for s in tseeds], dt=task.dt, steps=steps)
    rates = []
    for _ in range(rounds):
        got = enki.parse_trials(prog.run(text), trials, steps, False)
        rates.append(got.robot_steps / got.seconds)
    return max(rates)


def run(quick: bool = False) -> list[BenchRow]:
    """Measure robot-steps/s of circuitc's simulator and of Enki on the same trials; return the row."""
    if not enki.enki_available():
        return []

    tree = parse(BRAIN)
    task = load_task("obstacle-avoidance")
    trials, steps = (10, 100) if quick else (100, task.steps)
    evaluate_controllers(task, [tree], KHEPERA, trials=trials, seed=1, steps=5, stats=False)  # compile/warm up
    best = float("inf")
    for _ in range(3):
        start = time.perf_counter()
        evaluate_controllers(task, [tree], KHEPERA, trials=trials, seed=1, steps=steps, stats=False)
        best = min(best, time.perf_counter() - start)
    ours = trials * steps / best
    theirs = enki_rate(trials, steps)
    return [BenchRow("enki", f"obstacle arena, {trials} trials x {steps} steps", ours, "robot-steps/s", theirs,
                     ENKI_NAME, note="circuitc: all trials in one batch, compiled whole-trial loop")]
