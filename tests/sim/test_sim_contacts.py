"""Collisions: no body ever enters a wall, obstacle or the box; bumps are counted; the box is pushed."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sim.bodies import khepera, parametric_robot
from sim.core import Batch
from sim.geometry import rect_overlaps
from sim.rollout import run
from sim_testkit import deepest_overlap

FAST_BIG = parametric_robot(0.5, 3.0, 25.0, 8.0, ir_positions=[0.0])  # large wheels, tight base: sharp and fast
FAST_SMALL = parametric_robot(0.5, 3.0, 10.0, 10.0, ir_positions=[0.0, 0.5])


def assert_clear(batch, tol=1e-9):
    for i, lay in enumerate(batch.layouts):
        box = None
        if lay.box is not None:
            box = (batch.bcx[i], batch.bcy[i]) + tuple(lay.box[2:])
            statics = lay.static_segments()
            assert not rect_overlaps(box, statics, lay.circles, lay.rects), "the box entered a wall or obstacle"
        depth = deepest_overlap(lay, batch.x[i], batch.y[i], batch.robots[i].radius, box)
        assert depth <= tol, f"robot {i} is {depth} m inside something"
        x0, y0, x1, y1 = lay.bounds
        assert x0 < batch.x[i] < x1 and y0 < batch.y[i] < y1


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**32 - 1),
       world=st.sampled_from(["obstacle-avoidance", "box-pushing", "coevolve-obstacle-avoidance",
                              "coevolve-obstacle-avoidance-changed"]),
       bias=st.floats(-1.0, 1.0))
def test_random_driving_never_penetrates(seed, world, bias):
    robot = khepera() if world in ("obstacle-avoidance", "box-pushing") else (FAST_BIG if seed % 2 else FAST_SMALL)
    rng = np.random.default_rng(seed)
    b = Batch(robot, world, [seed + i for i in range(12)])
    for _ in range(60):
        # mostly flat out, in random directions: the hardest case for tunnelling
        cmd = np.clip(rng.choice([-1.0, 1.0], size=(b.n, 2)) * rng.uniform(0.6, 1.0, (b.n, 2)) + bias * 0.3, -1, 1)
        b.step(cmd)
        assert_clear(b)


def test_driving_into_a_wall_counts_bumps_and_stops_at_the_wall():
    b = Batch(khepera(), {"arena": [0.5, 0.5]}, [1], start_poses=[[0.25, 0.25, 0.0]])
    ro = run(b, lambda raw: np.array([[1.0, 1.0]]), 80)
    bumps = ro["bump"][:, 0]
    assert bumps.sum() > 20 and not bumps[:10].any()
    first = int(np.argmax(bumps))
    assert np.all(bumps[first:])  # it keeps pressing on the wall
    assert ro.poses[-1, 0, 0] == pytest.approx(0.5 - b.robots[0].radius, abs=1e-9)
    assert ro["max_ir"][-1, 0] == 1.0


def test_sliding_along_a_wall_keeps_the_tangential_motion():
    b = Batch(khepera(), {"arena": [1.0, 1.0]}, [1], start_poses=[[0.95, 0.2, math.radians(30)]], noise=0.0)
    ro = run(b, lambda raw: np.array([[1.0, 1.0]]), 20)
    assert ro.poses[-1, 0, 1] > 0.25  # slid up along the wall at x = 1
    assert_clear(b)


def test_the_box_moves_when_pushed_and_stops_at_a_wall():
    world = {"arena": [0.6, 0.3], "box": {"center": [0.3, 0.15], "size": [0.06, 0.06]}}
    b = Batch(khepera(), world, [1], start_poses=[[0.2, 0.15, 0.0]], noise=0.0)
    ro = run(b, lambda raw: np.array([[0.8, 0.8]]), 200)
    contact = ro["box_contact"][:, 0]
    assert contact.any()
    first = int(np.argmax(contact))
    assert ro["box_dist"][first + 10, 0] > 0.01 and ro["box_push"][first + 5, 0] > 0
    # pushed straight along x until the box meets the wall at x = 0.6
    assert ro.boxes[-1, 0, 0] == pytest.approx(0.6 - 0.03, abs=0.005)
    assert ro.boxes[-1, 0, 1] == pytest.approx(0.15, abs=1e-9)
    assert np.all(np.diff(ro.boxes[:, 0, 0]) >= 0)
    held = ro["bump"][-20:, 0]
    assert held.all()  # the box is held by the wall: pressing on it now counts as a bump
    assert_clear(b)


def test_box_pushed_into_a_corner_never_overlaps():
    world = {"arena": [0.5, 0.5], "box": {"center": [0.35, 0.35], "size": [0.05, 0.08], "angle": 20}}
    b = Batch(khepera(), world, list(range(8)), start_poses=[[0.2, 0.2, math.pi / 4]] * 8)
    for _ in range(200):
        b.step(np.tile([1.0, 0.95], (8, 1)))
        assert_clear(b)
