"""Batch.rollout_tables: whole trials of table policies in one compiled call, the same to the
last bit as stepping the batch one control step at a time, whatever the number of threads."""

import numba
import numpy as np
import pytest
from hypothesis import given, strategies as st

import sim.core
from sim import kernels
from sim.core import Batch, rollout_tiles
from sim.policy import TablePolicy
from tests.sim.test_sim_determinism import MIX

MOTORS = np.array([[1, 1], [-1, 1], [1, -1], [-1, -1], [1, 1], [-0.5, 0.5], [0.5, -0.5], [0.5, 0.5]], float)


def random_policy(batch: Batch, seed: int, outputs: int = 3, atoms: int = 4, delays: int = 1) -> TablePolicy:
    """A random table policy: each robot has *outputs* pairs, each its own unit over *atoms*
    comparisons of its own readings (or constants) and *delays* state bits."""
    rng = np.random.default_rng(seed)
    n = batch.n
    width = [len(r.sensors) for r in batch.robots]
    units = n * outputs
    lcol = np.full((units, atoms), -1, np.int64)
    rcol = np.full((units, atoms), -1, np.int64)
    lval = rng.integers(0, 1024, (units, atoms))
    rval = rng.integers(0, 1024, (units, atoms))
    for u in range(units):
        w = width[u // outputs]
        lcol[u] = rng.integers(0, w, atoms)
        rcol[u] = np.where(rng.random(atoms) < 0.3, rng.integers(0, w, atoms), -1)
    size = 1 << (atoms + delays)
    table = np.concatenate([(rng.integers(0, 2, size) | rng.integers(0, 1 << delays, size) << 1) for _ in range(units)])
    return TablePolicy(pair_start=np.arange(0, units + 1, outputs, dtype=np.int64),
                       unit=np.arange(units, dtype=np.int64), bit=np.tile(np.arange(outputs), n).astype(np.int64),
                       state=np.zeros(units, np.int64), n_atoms=np.full(units, atoms, np.int64), lcol=lcol,
                       lval=lval, rcol=rcol, rval=rval, shift=np.full(units, atoms, np.int64),
                       offset=np.arange(units, dtype=np.int64) * size, table=table.astype(np.int64))


def batch(robots=None) -> Batch:
    robots, worlds, seeds = zip(*(robots or MIX))
    return Batch(list(robots), list(worlds), list(seeds), motor_table=MOTORS)


def step_by_step(b: Batch, policy: TablePolicy, steps: int) -> dict:
    out: dict[str, list] = {}
    index = np.zeros(b.n, np.int64)
    P = policy
    for _ in range(steps):
        raw = b.observe()
        kernels.table_indices(0, b.n, raw, P.pair_start, P.unit, P.bit, P.state, P.n_atoms, P.lcol, P.lval, P.rcol,
                              P.rval, P.shift, P.offset, P.table, P.block_start, P.block_nodes, P.block_delays,
                              P.block_root, P.block_bit, P.node_kind, P.node_a, P.node_b, P.node_orf, P.node_inv,
                              P.node_lcol, P.node_lval, P.node_rcol, P.node_rval, P.node_slot, P.delay_src,
                              P.gate_state, np.zeros(len(P.node_kind), np.int64), index)
        rec = b.step(index.copy())
        for k, v in rec.items():
            out.setdefault(k, []).append(np.array(v, copy=True))
    return {k: np.stack(v) for k, v in out.items()}


def final_state(b: Batch) -> np.ndarray:
    return np.concatenate([b.x, b.y, b.th, b.wl, b.wr, b.bcx, b.bcy, b.visited.ravel()])


@pytest.mark.parametrize("seed, tile", [(0, None), (1, None), (3, 1), (3, 3)])
def test_rollout_equals_stepping(monkeypatch, seed, tile):
    if tile is not None:  # many tiles: each takes up the broad phase's schedule on its own
        monkeypatch.setattr(sim.core, "ROLLOUT_TILE", tile)
        assert len(rollout_tiles(len(MIX), numba.get_num_threads())) - 1 >= len(MIX) // tile
    a, b = batch(), batch()
    pa, pb = random_policy(a, seed), random_policy(b, seed)
    a.step(np.zeros(a.n, np.int64))  # start mid-run: the broad phase schedule carries over
    b.step(np.zeros(b.n, np.int64))
    got = a.rollout_tables(pa, 150)
    want = step_by_step(b, pb, 150)
    for k, v in got.items():
        np.testing.assert_array_equal(v, want[k], err_msg=k)
    np.testing.assert_array_equal(final_state(a), final_state(b))
    np.testing.assert_array_equal(pa.state, pb.state)
    assert a.steps == b.steps == 151
    # and it goes on stepping from where the rollout left off
    np.testing.assert_array_equal(a.observe(), b.observe())


def test_rollout_does_not_depend_on_threads():
    runs = []
    before = numba.get_num_threads()
    try:
        for threads in (1, numba.config.NUMBA_NUM_THREADS):
            numba.set_num_threads(threads)
            b = batch(MIX * 3)
            runs.append(b.rollout_tables(random_policy(b, 5), 80))
    finally:
        numba.set_num_threads(before)
    for k in runs[0]:
        np.testing.assert_array_equal(runs[0][k], runs[1][k], err_msg=k)


@given(st.integers(1, 20_000), st.integers(1, 64), st.sampled_from([None, 1, 2, 3, 100]))
def test_rollout_tiles_share_the_robots_out_evenly(n, threads, tile):
    bounds = rollout_tiles(n, threads, tile)
    sizes = np.diff(bounds)
    assert bounds[0] == 0 and bounds[-1] == n
    assert sizes.min() >= 1 and sizes.max() <= (tile or sim.core.ROLLOUT_TILE)
    assert sizes.max() - sizes.min() <= 1
    # every thread in use gets as many tiles as the others, unless each robot is a tile
    assert len(sizes) % min(threads, n) == 0 or len(sizes) == n


def test_index_outside_the_motor_table_is_an_error():
    b = Batch(MIX[0][0], MIX[0][1], [MIX[0][2]], motor_table=MOTORS[:3])
    policy = random_policy(b, 2)
    policy.table[:] = 1  # every pair outputs 1: index 7 of a three-command table
    with pytest.raises(ValueError, match="out of range"):
        b.rollout_tables(policy, 10)


def test_rollout_checks_its_policy():
    b = batch()
    with pytest.raises(ValueError, match="TablePolicy"):
        b.rollout_tables(random_policy(batch(MIX[:2]), 0), 5)


@pytest.mark.parametrize("terms", [(), (("max_ir", 0.7, False),),
                                   (("front", 1.5, True), ("v", 0.25, True), ("wheel_diff", 2.0, False))])
def test_rollout_sums_add_up_the_records_of_every_step(terms):
    """rollout_sums keeps running sums of what rollout_tables records, to the last bit: the
    weighted term added left to right, v, the bumps; the last step's coverage and index."""
    a, b = batch(MIX * 2), batch(MIX * 2)
    pa, pb = random_policy(a, 7), random_policy(b, 7)
    rng = np.random.default_rng(1)
    start = {"term": rng.random(a.n), "v": rng.random(a.n), "bump": rng.integers(0, 5, a.n).astype(float)}
    got = a.rollout_sums(pa, 120, terms, start)
    recs = b.rollout_tables(pb, 120)
    want = {k: v.copy() for k, v in start.items()}
    for s in range(120):
        if terms:
            t = None
            for name, weight, complement in terms:
                x = 1.0 - recs[name][s] if complement else recs[name][s]
                t = weight * x if t is None else t + weight * x
            want["term"] = want["term"] + t
        want["v"] = want["v"] + recs["v"][s]
        want["bump"] = want["bump"] + recs["bump"][s].astype(float)
    for k in want:
        np.testing.assert_array_equal(got[k], want[k], err_msg=k)
    np.testing.assert_array_equal(got["coverage"], recs["coverage"][-1])
    np.testing.assert_array_equal(got["index"], recs["index"][-1])
    np.testing.assert_array_equal(final_state(a), final_state(b))


def test_rollout_sums_check_their_terms():
    b = batch()
    with pytest.raises(ValueError, match="no record row 'speed'"):
        b.rollout_sums(random_policy(b, 0), 5, [("speed", 1.0, False)])
    with pytest.raises(ValueError, match="at most three"):
        b.rollout_sums(random_policy(b, 0), 5, [("v", 1.0, False)] * 4)
    with pytest.raises(ValueError, match="at least one step"):
        b.rollout_sums(random_policy(b, 0), 0)
