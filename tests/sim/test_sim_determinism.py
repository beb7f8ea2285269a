"""Determinism: one seed, one run; a robot's run does not depend on its batch; core == reference loop."""

import numpy as np
import pytest

from sim.bodies import khepera, parametric_robot
from sim.core import Batch
from sim.reference import ReferenceRobot
from sim.rollout import RECORD_NAMES, run
from sim.world import load_world
from sim_testkit import gridded_world

LEGO = parametric_robot(0.68, 1.56, 10.53, 10.53, ir_positions=[0.97, 0.52, 0.19, 0.21, 0.6, 0.23, 0.83, 0.71])
LEGO_WIDE = parametric_robot(1.5, 2.5, 22.0, 8.0, ir_positions=[0.0, 0.1, 0.9, 0.25, 0.75])

# (robot, world, seed): mixed bodies, worlds, sensor counts, boxes, coverage grids, lights, random
# layouts and worlds large enough for the broad phase's grid
MIX = [
    (khepera(), "obstacle-avoidance", 11),
    (khepera(ir_model="analytic"), "box-pushing", 12),
    (LEGO, "coevolve-obstacle-avoidance-changed", 13),
    (khepera(), "exploration", 14),
    (LEGO_WIDE, "coevolve-obstacle-avoidance", 15),
    (khepera(light=False), "phototaxis", 16),
    (khepera(), "phototaxis", 17),
    (LEGO, "coevolve-obstacle-avoidance-changed", 18),
    # worlds of many walls: the broad phase's grid, with a moving box and without
    (khepera(), gridded_world(), 19),
    (LEGO_WIDE, gridded_world(box=False), 20),
]


def mixed_policy(raw, widths):
    """Turn away from the side that reads more; each robot reads only its own first sensors."""
    s = raw[:, :8] / 1023.0
    cols = np.arange(s.shape[1])[None, :]
    half = (np.minimum(widths, 8) // 2)[:, None]
    left = (s * (cols < half)).sum(axis=1)
    right = (s * ((cols >= half) & (cols < 2 * half))).sum(axis=1)
    turn = left - right
    return np.stack([np.clip(0.9 - turn, -1, 1), np.clip(0.9 + turn, -1, 1)], axis=1)


def robot_policy(raw_row):
    return mixed_policy(np.asarray(raw_row)[None, :], np.array([len(raw_row)]))[0]


def rollout(items, steps=120):
    robots, worlds, seeds = zip(*items)
    batch = Batch(list(robots), list(worlds), list(seeds))
    widths = np.array([len(r.sensors) for r in robots])
    return run(batch, lambda raw: mixed_policy(raw, widths), steps)


def per_robot(ro, i, m):
    """Everything a rollout says about robot i (its own sensor columns only)."""
    out = {name: ro.records[name][:, i] for name in RECORD_NAMES}
    out.update(poses=ro.poses[:, i], boxes=ro.boxes[:, i], commands=ro.commands[:, i], sensors=ro.sensors[:, i, :m])
    return out


def assert_same(a, b):
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key


def test_one_seed_gives_bit_identical_runs():
    a, b = rollout(MIX), rollout(MIX)
    for i, (robot, _, _) in enumerate(MIX):
        assert_same(per_robot(a, i, len(robot.sensors)), per_robot(b, i, len(robot.sensors)))
    c = rollout([(r, w, s + 100) for r, w, s in MIX])
    assert not np.array_equal(a.poses, c.poses)


def test_batched_equals_alone_and_any_order():
    together = rollout(MIX)
    order = np.random.default_rng(0).permutation(len(MIX))
    shuffled = rollout([MIX[i] for i in order])
    for i, (robot, _, _) in enumerate(MIX):
        m = len(robot.sensors)
        mine = per_robot(together, i, m)
        assert_same(mine, per_robot(rollout([MIX[i]]), 0, m))
        j = int(np.flatnonzero(order == i)[0])
        assert_same(mine, per_robot(shuffled, j, m))
        assert not together.sensors[:, i, m:].any()  # padded columns read 0


@pytest.mark.parametrize("robot, world, seed", MIX,
                         ids=[f"{r.name}-{w if isinstance(w, str) else w['name']}" for r, w, _ in MIX])
def test_core_equals_the_per_robot_reference_loop(robot, world, seed):
    batch = Batch(robot, world, [seed])
    ref = ReferenceRobot(batch.robots[0], batch.layouts[0], seed, start=(batch.x[0], batch.y[0], batch.th[0]))
    for t in range(150):
        raw = batch.observe()
        readings, virtual = ref.observe()
        assert list(raw[0]) == readings and list(batch.virtual_readings()[0]) == virtual
        action = robot_policy(raw[0])
        rec = batch.step(action[None, :])
        mine = ref.step(action)
        for name in RECORD_NAMES:
            assert rec[name][0] == mine[name], (t, name)
        assert (batch.x[0], batch.y[0], batch.th[0]) == (ref.x, ref.y, ref.th), t


def test_core_equals_reference_with_a_motor_table():
    table = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-0.5, -1.0]])
    world = load_world("obstacle-avoidance")
    batch = Batch(khepera(), world, [5], motor_table=table)
    ref = ReferenceRobot(khepera(), batch.layouts[0], 5, motor_table=table, start=tuple(batch.poses()[0]))
    rng = np.random.default_rng(1)
    for _ in range(100):
        a = int(rng.integers(4))
        rec, mine = batch.step(np.array([a])), ref.step(a)
        assert rec["bump"][0] == mine["bump"] and (batch.x[0], batch.y[0]) == (ref.x, ref.y)
