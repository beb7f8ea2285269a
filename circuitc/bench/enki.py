"""``circuitc bench enki``: circuitc's simulator against Enki, robot-steps per second, same world.

A small obstacle avoider runs the obstacle-avoidance task's trials (same starts, same
layout) in both: circuitc's simulator evaluating all trials as one batch through its compiled
whole-trial loop, and Enki (libenki, C++) running the robot's ``circuit.c`` one trial after
another, timed by the Enki program itself around its stepping loop (so neither the program's
build nor its start-up is counted). Needs ``g++`` and ``libenki-dev``; without them the
benchmark gives no rows.
"""

from __future__ import annotations

import time

from circuitc.bench import BenchRow
from circuitc.body import KHEPERA
from circuitc.codegen.netlist import compile_for_firmware
from circuitc.evolve.evaluate import evaluate_controllers, robot_for
from circuitc.tree import parse
from circuitc.tasks.config import load_task
from circuitc.transfer import enki, scenario
from circuitc.transfer.compare import enki_robot_for, enki_seed, trial_starts

#: a small avoider (turn away from what the front and side sensors see): the benchmark times the
#: simulators, so any brain that moves about the arena will do
BRAIN = "(PROG (OR (> IR2 0.3) (> IR3 0.3)) (OR (> IR0 0.3) (> IR1 0.3)) (> IR5 0.3))"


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

    compiled = compile_for_firmware(tree)
    robot, cols = robot_for(KHEPERA, compiled.layout)
    tseeds, layouts, starts = trial_starts(task, robot, trials, 1)
    prog = enki.build_program(compiled.ir, [enki.Wiring(i, cols[i]) for i in compiled.ir.sensors_read],
                              task.motor_table, top_speed_cm_s=100.0 * robot.max_speed)
    text = scenario.trials_scenario(enki_robot_for(KHEPERA, robot), layouts, starts,
                                    [enki_seed(s) for s in tseeds], dt=task.dt, steps=steps)
    rates = []
    for _ in range(3):
        got = enki.parse_trials(prog.run(text), trials, steps, False)
        rates.append(got.robot_steps / got.seconds)
    theirs = max(rates)
    return [BenchRow("enki", f"obstacle arena, {trials} trials x {steps} steps", ours, "robot-steps/s", theirs,
                     "Enki (libenki 1.6.99, C++, one robot per world, 10 physics sub-steps)",
                     note="circuitc: all trials in one batch, compiled whole-trial loop")]
