"""Benchmark: robot-steps per second of the batched core against the plain per-robot loop.

Both run the same model (:mod:`sim.core` and :mod:`sim.reference`) on the Khepera with LUT IR
sensors, 5 % noise and a Braitenberg-style obstacle-avoiding controller that reads its sensors
every step. Cases: the ``obstacle-avoidance`` arena with n = 1, 100 and 1000 robots, and regular
polygon arenas of 4, 16 and 64 walls with n = 1000 (how the cost grows with the wall count).
The per-robot loop's rate does not depend on n; it is measured on a few robots in the same world.
One more case times one robot in the obstacle arena stepped by :class:`sim.single.SingleRobot`
(one compiled call a step, what a Gymnasium user's loop runs) against ``Batch.step`` with n = 1,
both under the same fixed sequence of wheel commands (no controller in the loop).
Times are wall-clock, best of several rounds, measured side by side in one process.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np

from sim.bodies import khepera
from sim.core import Batch
from sim.reference import ReferenceRobot
from sim.single import SingleRobot
from sim.world import load_world

UNIT = "robot-steps/s"
BASELINE = "per-robot loop"
SINGLE_BASELINE = "Batch.step, n=1"


def braitenberg(raw: np.ndarray) -> np.ndarray:
    """Return wheel commands [n, 2] from Khepera readings [n, m]: turn away from the nearer side."""
    s = raw[:, :8] * (1.0 / 1023.0)
    left = 0.5 * s[:, 0] + s[:, 1] + s[:, 2]
    right = 0.5 * s[:, 5] + s[:, 4] + s[:, 3]
    return np.stack([1.0 - 2.0 * right, 1.0 - 2.0 * left], axis=1)


def braitenberg_one(raw) -> tuple[float, float]:
    """Return the same commands as :func:`braitenberg` for one robot's readings, in plain Python."""
    s = [v * (1.0 / 1023.0) for v in raw[:8]]
    left = 0.5 * s[0] + s[1] + s[2]
    right = 0.5 * s[5] + s[4] + s[3]
    return 1.0 - 2.0 * right, 1.0 - 2.0 * left


def polygon_world(walls: int, radius: float = 0.4) -> dict:
    """Return a world config: a regular polygon arena of *walls* sides and circumradius *radius* (m)."""
    c = radius
    pts = [(c + radius * math.cos(2 * math.pi * k / walls + math.pi / walls),
            c + radius * math.sin(2 * math.pi * k / walls + math.pi / walls)) for k in range(walls)]
    segs = [[*pts[k], *pts[(k + 1) % walls]] for k in range(walls)]
    half = radius * math.cos(math.pi / walls) / math.sqrt(2.0)  # a square inside the polygon
    return {"name": f"polygon-{walls}", "walls": segs, "start": {"region": [c - half, c - half, c + half, c + half]}}


def _best(fn: Callable[[], None], rounds: int) -> float:
    best = math.inf
    for _ in range(rounds):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def batch_rate(world, n: int, steps: int, rounds: int, warmup: int = 20) -> float:
    """Return the batched core's robot-steps/s for *n* Khepera robots in *world*."""
    batch = Batch(khepera(), world, range(n))
    for _ in range(warmup):
        batch.step(braitenberg(batch.observe()))

    def go():
        for _ in range(steps):
            batch.step(braitenberg(batch.observe()))

    return n * steps / _best(go, rounds)


def loop_rate(world, robots: int, steps: int, rounds: int, warmup: int = 5) -> float:
    """Return the per-robot loop's robot-steps/s, measured on *robots* Khepera robots in *world*."""
    spec, body = load_world(world), khepera()
    refs = [ReferenceRobot(body, spec.layout(i), i) for i in range(robots)]
    for ref in refs:
        for _ in range(warmup):
            ref.step(braitenberg_one(ref.observe()[0]))

    def go():
        for ref in refs:
            for _ in range(steps):
                ref.step(braitenberg_one(ref.observe()[0]))

    return robots * steps / _best(go, rounds)


def wheel_commands(steps: int) -> np.ndarray:
    """Return a fixed sequence of *steps* wheel commands [steps, 2]: forward with slow turns
    both ways and, now and then, a spin (the open-loop drive of the single-robot case)."""
    t = np.arange(steps)
    left = np.where(t % 50 < 5, -0.8, 0.9 + 0.1 * np.sin(0.05 * t))
    right = np.where(t % 50 < 5, 0.8, 0.9 - 0.1 * np.sin(0.05 * t))
    return np.stack([left, right], axis=1)


def single_rate(world, steps: int, rounds: int, warmup: int = 20) -> float:
    """Return robot-steps/s of one Khepera in *world* stepped by :class:`~sim.single.SingleRobot`."""
    robot = SingleRobot(Batch(khepera(light=False), world, [0]))
    for left, right in wheel_commands(warmup):
        robot.step_wheels(left, right)
    pairs = [(float(a), float(b)) for a, b in wheel_commands(steps)]
    step = robot.step_wheels

    def go():
        for left, right in pairs:
            step(left, right)

    return steps / _best(go, rounds)


def batch_one_rate(world, steps: int, rounds: int, warmup: int = 20) -> float:
    """Return robot-steps/s of the same robot and commands stepped by ``Batch.step`` (n = 1)."""
    batch = Batch(khepera(light=False), world, [0])
    for cmd in wheel_commands(warmup):
        batch.step(cmd[None])
    cmds = [c[None].copy() for c in wheel_commands(steps)]

    def go():
        for cmd in cmds:
            batch.step(cmd)

    return steps / _best(go, rounds)


def run(quick: bool = False) -> list[dict]:
    """Run the benchmark and return its rows: ``{"case", "value", "unit", "baseline", "baseline_name"}``.

    *quick* shrinks every case (n up to 10, a few steps) for a smoke run of a few seconds.
    """
    sizes = (1, 10) if quick else (1, 100, 1000)
    steps, rounds = (5, 1) if quick else (50, 5)
    wide = 10 if quick else 1000
    loop_steps, loop_rounds, loop_robots = (3, 1, 1) if quick else (60, 3, 5)
    rows = []
    base = loop_rate("obstacle-avoidance", loop_robots, loop_steps, loop_rounds)
    for n in sizes:
        value = batch_rate("obstacle-avoidance", n, steps, rounds)
        rows.append({"case": f"obstacle arena, n={n}", "value": value, "unit": UNIT,
                     "baseline": base, "baseline_name": BASELINE})
    single_steps, single_rounds = (20, 1) if quick else (5000, 5)
    rows.append({"case": "obstacle arena, one robot, one call a step",
                 "value": single_rate("obstacle-avoidance", single_steps, single_rounds), "unit": UNIT,
                 "baseline": batch_one_rate("obstacle-avoidance", single_steps // 10 or 1, single_rounds),
                 "baseline_name": SINGLE_BASELINE})
    for walls in (4, 16, 64):
        world = polygon_world(walls)
        base = loop_rate(world, loop_robots, loop_steps, loop_rounds)
        value = batch_rate(world, wide, steps, rounds)
        rows.append({"case": f"{walls}-wall arena, n={wide}", "value": value, "unit": UNIT,
                     "baseline": base, "baseline_name": BASELINE})
    return rows


def main() -> int:
    """Print the benchmark table (``python -m sim.bench [--quick]``); return 0."""
    import sys

    quick = "--quick" in sys.argv[1:]
    for row in run(quick=quick):
        ratio = row["value"] / row["baseline"]
        print(f"{row['case']:44s} {row['value']:>12,.0f} {row['unit']}   {row['baseline_name']} "
              f"{row['baseline']:>8,.0f}   {ratio:7.1f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
