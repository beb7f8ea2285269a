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

The bound rows (:func:`bound_rows`) time the compiled whole-trial rollout
(:meth:`Batch.rollout_tables`, one thread) of an obstacle-avoiding table policy
(:func:`avoider_policy`) against a bare compiled loop replaying exactly the ray tests of the
same rollout (:mod:`sim.bound`), at n = 100 and 1000, with CPU time beside wall time and the
machine's load; then the rollout's cost per stage (sensing, motion and contacts, controller,
noise, records), and how its cost per robot-step grows with 4 ... 256 walls and 10 ... 10 000
robots (:func:`scaling_rows`).
"""

from __future__ import annotations

import argparse
import functools
import math
import os
import time
from typing import Callable

import numba
import numpy as np

from sim import kernels, physics
from sim.bodies import khepera
from sim.bound import dump_ray_tests, replay, split, warm_time
from sim.core import _BOX_FRACTIONS, _WHEEL_CHANNELS, BROADPHASE_EVERY, Batch
from sim.policy import TablePolicy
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

# ----------------------------------------------------------------------------- the bound rows

NS_UNIT = "ns/robot-step"
#: the avoider's motor table: index bit 0 = something on the left, bit 1 = on the right
AVOIDER_MOTORS = np.array([[1.0, 1.0], [1.0, -0.6], [-0.6, 1.0], [-1.0, 1.0]])
#: stages of a control step as the rollout runs them, in order (what each breakdown row times)
STAGES = ("sensing", "noise", "controller", "motion and contacts", "records")


def avoider_policy(n: int, threshold: int = 300) -> TablePolicy:
    """Return a table policy for *n* Khepera robots: bit 0 of the index is ``IR0 | IR1 | IR2 >
    threshold`` (left side), bit 1 the same of IR3 ... IR5 (:data:`AVOIDER_MOTORS`)."""
    atoms = 3
    units = 2 * n
    lcol = np.tile(np.array([[0, 1, 2], [3, 4, 5]], np.int64), (n, 1))
    table = np.tile((np.arange(1 << atoms) != 0).astype(np.int64), units)  # any atom: bit set, no state
    return TablePolicy(pair_start=np.arange(0, units + 1, 2, dtype=np.int64), unit=np.arange(units, dtype=np.int64),
                       bit=np.tile(np.arange(2, dtype=np.int64), n), state=np.zeros(units, np.int64),
                       n_atoms=np.full(units, atoms, np.int64), lcol=lcol, lval=np.zeros((units, atoms), np.int64),
                       rcol=np.full((units, atoms), -1, np.int64), rval=np.full((units, atoms), threshold, np.int64),
                       shift=np.full(units, atoms, np.int64), offset=np.arange(units, dtype=np.int64) << atoms,
                       table=table)


def avoider_batch(world, n: int) -> Batch:
    """Return the bound rows' batch: *n* Khepera robots (LUT IR, 5 % noise) in *world*, seeds 0 ... n - 1."""
    return Batch(khepera(), world, range(n), motor_table=AVOIDER_MOTORS)


class _Clock:
    """Wall and CPU time (time.process_time) of the best of several rounds."""

    def __init__(self):
        self.wall = math.inf
        self.cpu = math.inf

    def time(self, fn: Callable[[], object]) -> None:
        w, c = time.perf_counter(), time.process_time()
        fn()
        w, c = time.perf_counter() - w, time.process_time() - c
        if w < self.wall:
            self.wall, self.cpu = w, c


def _one_thread(fn: Callable[[], object]) -> None:
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        fn()
    finally:
        numba.set_num_threads(threads)


def rollout_time(world, n: int, steps: int, rounds: int, warmup: int = 20) -> _Clock:
    """Return the best time of ``Batch.rollout_tables`` over *steps* steps of the avoider on one
    thread (a fresh batch each round, after *warmup* steps, so every round runs the same steps)."""
    clock = _Clock()
    for _ in range(rounds):
        _rollout_round(world, n, steps, warmup, clock)
    return clock


def _rollout_round(world, n: int, steps: int, warmup: int, clock: _Clock) -> None:
    batch = avoider_batch(world, n)
    policy = avoider_policy(n)
    _one_thread(functools.partial(batch.rollout_tables, policy, warmup))
    clock.time(functools.partial(_one_thread, functools.partial(batch.rollout_tables, policy, steps)))


def bound_time(world, n: int, steps: int, rounds: int, warmup: int = 20):
    """Dump the ray tests of the same rollout as :func:`rollout_time` (steps *warmup* ... *warmup*
    + *steps* - 1) and return ``(warm, cold, roll, tests, dump)``: the best wall time of one pass
    of :func:`sim.bound.replay` over them with each chunk's data in cache
    (:func:`sim.bound.warm_time`), the best :class:`_Clock` of one pass streamed from memory
    (*cold*), :func:`rollout_time`'s clock (*roll*), and the number of tests a pass runs. The
    rounds of the bound and of the rollout take turns, so that both meet the same phases of a
    machine whose speed wanders.

    The warm pass is the bound: the rollout keeps its robots' state and surfaces in cache, while
    a single pass over the dump (30 000 robot-steps, about 25 MB) also times the memory system,
    which moved the figure by 1.5x from run to run with the pages the kernel happened to give."""
    batch = avoider_batch(world, n)
    policy = avoider_policy(n)
    batch.rollout_tables(policy, warmup)
    dump = dump_ray_tests(batch, policy, steps)
    parts = split(dump)
    best_d, best_c = np.empty(dump.rays.shape[1]), np.empty(dump.rays.shape[1])
    tests = replay(dump, best_d, best_c)  # compile
    warm, cold, roll = math.inf, _Clock(), _Clock()
    for _ in range(rounds):
        cold.time(lambda: replay(dump, best_d, best_c))
        warm = min(warm, warm_time(parts))
        _rollout_round(world, n, steps, warmup, roll)
    return warm, cold, roll, tests, dump


def stage_times(world, n: int, steps: int, warmup: int = 20) -> dict[str, float]:
    """Return the CPU seconds each stage of :data:`STAGES` took over *steps* control steps of the
    avoider batch, its compiled stages called one by one for all robots (what one thread of
    the rollout runs), less the time of the same calls on no robots (Python's call overhead,
    which the rollout, one compiled call, does not pay)."""
    b = avoider_batch(world, n)
    P = avoider_policy(n)
    _one_thread(lambda: b.rollout_tables(P, warmup))  # (no idle worker threads to count)
    table, nd, na, scale, bounds = b._lut_arguments()
    obs = np.empty((n, b.m), np.int32)
    virtual = np.empty((n, b.mv), np.int32)
    index = np.zeros(n, np.int64)
    assert P.node_kind is not None  # the avoider has gates
    value = np.zeros(len(P.node_kind), np.int64)
    cmd = np.empty((n, 2))
    bump = np.zeros(n, bool)
    touched = np.zeros(n, bool)
    rec = np.empty((len(kernels.RECORD_ROWS), n))
    G = b._grids
    spent = dict.fromkeys(STAGES, 0.0)
    clock = time.process_time  # CPU time: the machine may be shared

    def stages(hi: int, due: bool) -> tuple[float, ...]:
        t0 = clock()
        if due:
            kernels.broadphase(0, hi, b.x, b.y, b._seg, b._seg_lo, b._seg_hi, b._circ, b._n_circ, b._broad_reach,
                               b.nbox, G.grid_of, G.frame, G.shape, G.cell_base, G.seg_start, G.seg_rows,
                               G.circ_start, G.circ_rows, b._cand_seg, b._n_cand_seg, b._cand_circ, b._n_cand_circ)
        kernels.sense_ir(0, hi, b.x, b.y, b.th, b._seg, b._cand_seg, b._n_cand_seg, b._circ, b._cand_circ,
                         b._n_cand_circ, b.radius, b.reach, b._near_margin, b.n_ir, b.ir_mount, b.ir_rays, b.ir_lut,
                         b.ir_weights, b._near, b._resp, table, nd, na, scale, bounds, b._mount_x, b._mount_y,
                         b._mount_r2, b._ray_x, b._ray_y)
        kernels.ir_values(0, hi, b._resp, b.n_ir, b.ir_slot, b.ir_mount, b._values)
        if b._any_light:
            kernels.light_readings(0, hi, b.x, b.y, b.th, b._light_on, b.n_light, b.light_body, b.light_slot,
                                   b.lights, b.n_lights, b._seg, b._seg_lo, b._seg_hi, b._circ, b._n_circ, b._values)
        t1 = clock()
        kernels.readings(0, hi, b._values, b.keys, b.steps, b.channels, b.noise, b.floor, obs, virtual)
        t2 = clock()
        kernels.table_indices(0, hi, obs, P.pair_start, P.unit, P.bit, P.state, P.n_atoms, P.lcol, P.lval, P.rcol,
                              P.rval, P.shift, P.offset, P.table, P.block_start, P.block_nodes, P.block_delays,
                              P.block_root, P.block_bit, P.node_kind, P.node_a, P.node_b, P.node_orf, P.node_inv,
                              P.node_lcol, P.node_lval, P.node_rcol, P.node_rval, P.node_slot, P.delay_src,
                              P.gate_state, value, index)
        kernels.table_commands(0, hi, index, b.table, b.table_len, cmd)
        t3 = clock()
        kernels.move(0, hi, cmd, b.keys, b.steps, _WHEEL_CHANNELS, b.noise, b.max_wheel_speed, b.wheel_gain,
                     b.substeps, b.h, b.lag_end, b.lag_mean, b.wheel_radius, b.wheel_base, b.radius, b.x, b.y, b.th,
                     b.wl, b.wr, b._near, b._seg, b._cand_seg, b._n_cand_seg, b._circ, b._cand_circ, b._n_cand_circ,
                     b.has_box, b.nbox, b._seg_hi, b._n_circ, b.bcx, b.bcy, b.bcos, b.bsin, b.bhx, b.bhy, b._box_off,
                     _BOX_FRACTIONS, physics.CONTACT_ITERATIONS, physics.BUMP_DEPTH, b._motion, bump, touched)
        t4 = clock()
        kernels.records(0, hi, obs, virtual, b.is_ir, b.n_virtual, b.front_idx, b.front_count, b._motion, b.dt,
                        b.max_wheel_speed, b.max_turn, b.th, b.bcx, b.bcy, b.box_start, b.has_box, b.x, b.y, b.grid,
                        b.grid_n, b.visited, b._n_visited, rec)
        t5 = clock()
        return t0, t1, t2, t3, t4, t5

    for _ in range(steps):
        due = b.steps >= b._broadphase_until
        full = stages(n, due)
        if due:
            b._broadphase_until = b.steps + BROADPHASE_EVERY
        # the same calls on no robots, three times: the fastest of each is the call overhead (the
        # loops over robots are empty), so noise in one empty call cannot make a stage negative
        empties = [stages(0, due) for _ in range(3)]
        b.steps += 1
        for k, name in enumerate(STAGES):
            overhead = min(e[k + 1] - e[k] for e in empties)
            spent[name] += (full[k + 1] - full[k]) - overhead
    return spent


def _load() -> str:
    try:
        return f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs"
    except OSError:
        return "load unknown"


def bound_rows(quick: bool = False) -> list[dict]:
    """Return the rows of the rollout against its ray-test bound at n = 100 and 1000 (10 and 30
    when *quick*), and the per-stage breakdown at the largest n; times in ns per robot-step."""
    sizes = (10, 30) if quick else (100, 1000)
    steps, rounds = (5, 1) if quick else (200, 9)
    rows = []
    world = "obstacle-avoidance"
    bound_ns = 0.0
    for n in sizes:
        run_steps = steps if quick else 30_000 // n  # the dump: 30 000 robot-steps, about 25 MB
        bound, cold, roll, tests, dump = bound_time(world, n, run_steps, rounds)
        per = 1e9 / (n * run_steps)
        bound_ns, roll_ns = bound * per, roll.wall * per
        rows.append({"case": f"rollout vs its ray-test bound, n={n}", "value": roll_ns, "unit": NS_UNIT,
                     "baseline": bound_ns, "baseline_name": "compiled loop of the rollout's ray tests",
                     "higher_is_better": False,
                     "note": (f"rollout {roll_ns / bound_ns:.2f}x the bound; rollout CPU {roll.cpu * per:.0f} ns; "
                              f"{tests / dump.robot_steps:.1f} ray tests a robot-step; "
                              f"the bound streamed from memory {cold.wall * per:.0f} ns; "
                              f"one thread; {_load()}")})
    n = sizes[-1]
    stage_steps = 40 if quick else steps
    spent = stage_times(world, n, stage_steps)
    per = 1e9 / (n * stage_steps)
    for name in STAGES:
        rows.append({"case": f"stage: {name}, n={n}", "value": spent[name] * per, "unit": NS_UNIT,
                     "baseline": bound_ns, "baseline_name": "ray-test bound", "higher_is_better": False,
                     "note": "CPU time, stage by stage, less the call overhead"})
    return rows


def scaling_rows(quick: bool = False) -> list[dict]:
    """Return the rollout's ns per robot-step in 4/16/64/256-wall arenas (n = 1000) and in the
    obstacle arena with 10 ... 10 000 robots, each against the series' first row (*quick*: two
    small rows of each)."""
    walls = (4, 16) if quick else (4, 16, 64, 256)
    sizes = (10, 100) if quick else (10, 100, 1000, 10000)
    budget, rounds = (200, 1) if quick else (200_000, 3)  # robot-steps per round
    wide = 10 if quick else 1000
    rows = []
    first = None
    for w in walls:
        steps = max(5, budget // wide)
        ns = rollout_time(polygon_world(w), wide, steps, rounds).wall * 1e9 / (wide * steps)
        first = first or (ns, f"{w}-wall arena")
        rows.append({"case": f"rollout, {w}-wall arena, n={wide}", "value": ns, "unit": NS_UNIT,
                     "baseline": first[0], "baseline_name": first[1], "higher_is_better": False})
    first = None
    for n in sizes:
        steps = max(5, min(2000, budget // n))
        ns = rollout_time("obstacle-avoidance", n, steps, rounds).wall * 1e9 / (n * steps)
        first = first or (ns, f"n={n}")
        rows.append({"case": f"rollout, obstacle arena, n={n}", "value": ns, "unit": NS_UNIT,
                     "baseline": first[0], "baseline_name": first[1], "higher_is_better": False})
    return rows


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
    return rows + bound_rows(quick) + scaling_rows(quick)


def main() -> int:
    """Print the benchmark table (``python -m sim.bench [--quick]``); return 0."""
    parser = argparse.ArgumentParser(prog="python -m sim.bench",
                                     description="Robot-steps per second of the batched simulator against a plain "
                                                 "per-robot Python loop, in the obstacle arena and in 4/16/64-wall "
                                                 "arenas.")
    parser.add_argument("--quick", action="store_true", help="small sizes (a smoke run)")
    quick = parser.parse_args().quick
    for row in run(quick=quick):
        ratio = row["value"] / row["baseline"]
        print(f"{row['case']:44s} {row['value']:>12,.0f} {row['unit']}   {row['baseline_name']} "
              f"{row['baseline']:>8,.0f}   {ratio:7.2f}x  {row.get('note', '')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
