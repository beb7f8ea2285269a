"""The simulator benchmark's bound: the ray tests dumped from a real rollout and replayed."""

import math

import numpy as np

from sim import bench
from sim.bound import CHUNK, dump_ray_tests, replay, split, warm_time
from sim.reference import _point_segment
from sim.sensors import RAYS_PER_SENSOR


def _casts(batch, x, y) -> tuple[int, int]:
    """The rollout's own count, worked out by the reference loop's distance: its rays times the
    surfaces it casts them at (those within reach, not a closed shape's edge seen from behind),
    and its rays times every surface the broad phase gave."""
    cast = every = 0
    for i in range(batch.n):
        rays = RAYS_PER_SENSOR * int(batch.n_ir[i])
        near = 0
        for k in range(batch._n_cand_seg[i]):
            ax, ay, ux, uy, L, one = batch._seg[i, batch._cand_seg[i, k]]
            behind = one != 0.0 and (x[i] - ax) * uy - (y[i] - ay) * ux < -batch.radius[i] * (1.0 + 1e-6)
            near += _point_segment(x[i], y[i], (ax, ay, ux, uy, L))[0] <= batch.reach[i] and not behind
        for k in range(batch._n_cand_circ[i]):
            cx, cy, cr = batch._circ[i, batch._cand_circ[i, k]]
            near += math.hypot(x[i] - cx, y[i] - cy) - cr <= batch.reach[i]
        cast += rays * near
        every += rays * int(batch._n_cand_seg[i] + batch._n_cand_circ[i])
    return cast, every


def test_replay_runs_every_ray_test_the_rollout_casts():
    n, steps = 6, 12
    dumped, rolled = bench.avoider_batch("obstacle-avoidance", n), bench.avoider_batch("obstacle-avoidance", n)
    pd, pr = bench.avoider_policy(n), bench.avoider_policy(n)
    dump = dump_ray_tests(dumped, pd, steps)
    cast = every = 0
    for _ in range(steps):
        x, y = rolled.x.copy(), rolled.y.copy()  # where it senses; the step's broad phase runs first
        rolled.rollout_tables(pr, 1)
        c, e = _casts(rolled, x, y)
        cast, every = cast + c, every + e
    assert dump.robot_steps == n * steps
    assert replay(dump) == dump.tests == cast > 0
    assert cast < every  # the surfaces out of reach are not cast at, and not replayed
    # the dump followed the rollout's trajectory exactly
    np.testing.assert_array_equal(np.c_[dumped.x, dumped.y, dumped.th], np.c_[rolled.x, rolled.y, rolled.th])


def test_replay_hits_lie_on_the_dumped_surfaces():
    dump = dump_ray_tests(bench.avoider_batch("obstacle-avoidance", 4), bench.avoider_policy(4), 8)
    R = dump.rays.shape[1]
    best_d, best_c = np.empty(R), np.empty(R)
    replay(dump, best_d, best_c)
    hit = np.isfinite(best_d)
    assert hit.any() and (best_d[hit] >= 0).all() and ((best_c[hit] >= 0) & (best_c[hit] <= 1 + 1e-12)).all()
    ox, oy, dx, dy = dump.rays
    owner = np.repeat(np.arange(dump.robot_steps), np.diff(dump.ray_start))
    for r in np.flatnonzero(hit)[:50]:
        px, py, k = ox[r] + best_d[r] * dx[r], oy[r] + best_d[r] * dy[r], owner[r]
        gaps = []
        for ax, ay, ux, uy, L in dump.seg[dump.seg_start[k]:dump.seg_start[k + 1]]:
            t = min(max((px - ax) * ux + (py - ay) * uy, 0.0), L)
            gaps.append(np.hypot(px - ax - t * ux, py - ay - t * uy))
        for cx, cy, cr in dump.circ[dump.circ_start[k]:dump.circ_start[k + 1]]:
            gaps.append(abs(np.hypot(px - cx, py - cy) - cr))
        assert min(gaps) < 1e-9


def test_repeated_passes_and_split_pieces_give_the_same_bits():
    n, steps = 6, CHUNK // 6 + 7  # more than one chunk, the last one short
    dump = dump_ray_tests(bench.avoider_batch("obstacle-avoidance", n), bench.avoider_policy(n), steps)
    R = dump.rays.shape[1]
    once, thrice = (np.empty(R), np.empty(R)), (np.full(R, -1.0), np.full(R, -1.0))
    assert replay(dump, *once) == replay(dump, *thrice, passes=3) == dump.tests
    for a, b in zip(once, thrice):
        np.testing.assert_array_equal(a.view(np.int64), b.view(np.int64))
    # the pieces the warm bound replays hold the same tests, in order, to the same bits
    parts = split(dump, 50)
    assert [p.robot_steps for p in parts] == [50] * (dump.robot_steps // 50) + [dump.robot_steps % 50]
    pieces = [(np.empty(p.rays.shape[1]), np.empty(p.rays.shape[1])) for p in parts]
    assert sum(replay(p, *out) for p, out in zip(parts, pieces)) == dump.tests
    for k in range(2):
        whole = np.concatenate([out[k] for out in pieces])
        np.testing.assert_array_equal(whole.view(np.int64), once[k].view(np.int64))
    assert warm_time(parts) > 0


def test_bound_and_scaling_rows_exist_and_are_positive():
    rows = bench.bound_rows(quick=True) + bench.scaling_rows(quick=True)
    cases = [r["case"] for r in rows]
    assert cases[:2] == ["rollout vs its ray-test bound, n=10", "rollout vs its ray-test bound, n=30"]
    assert [c for c in cases if c.startswith("stage: ")] == [f"stage: {s}, n=30" for s in bench.STAGES]
    assert sum(c.startswith("rollout, ") and "wall arena" in c for c in cases) == 2
    assert sum(c.startswith("rollout, obstacle arena") for c in cases) == 2
    assert all(r["value"] > 0 and r["baseline"] > 0 and r["unit"] == bench.NS_UNIT for r in rows)
