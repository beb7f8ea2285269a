"""Dask runs that lose their cluster fail cleanly: no live worker for --worker-timeout seconds, or
a lost scheduler, is one ClusterLost error and leaves the last checkpoint as it was (a resumed
run then ends as an unbroken one); a lost worker is only a slower run."""

from __future__ import annotations

import json
import time

import distributed
import pytest

from circuitc.evolve.executors import ClusterLost, DaskExecutor, SerialExecutor
from circuitc.evolve.run import evolve
from tests.evolve.conftest import tiny


def _cluster(workers: int):
    return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=False,
                                    dashboard_address=None)


def _files(folder):
    return {name: (folder / name).read_bytes() for name in ("best.json", "log.csv", "checkpoint.json")}


def _kill_workers(cluster, keep: int):
    """Stop every worker of the in-process *cluster* but *keep* of them, and wait until the scheduler knows."""
    cluster.scale(keep)
    deadline = time.monotonic() + 20
    while len(cluster.scheduler_info["workers"]) > keep and time.monotonic() < deadline:
        time.sleep(0.05)


def test_no_live_worker_stops_the_run_and_keeps_the_checkpoint(tmp_path):
    task = tiny(evolution__generations=4)
    with _cluster(1) as cluster, distributed.Client(cluster) as client:
        executor = DaskExecutor(client, worker_timeout=1.0)
        state = {}

        def after(run_state):
            if run_state.generation == 1:
                state["checkpoint"] = (tmp_path / "run" / "checkpoint.json").read_bytes()
                _kill_workers(cluster, 0)

        with pytest.raises(ClusterLost, match=r"no live Dask worker for 1 s"):
            evolve(task, seed=3, out=tmp_path / "run", executor=executor, on_generation=after)
    assert (tmp_path / "run" / "checkpoint.json").read_bytes() == state["checkpoint"]
    assert json.loads(state["checkpoint"])["generation"] == 1
    evolve(task, seed=3, out=tmp_path / "run", executor=SerialExecutor(), resume=True)
    evolve(task, seed=3, out=tmp_path / "whole", executor=SerialExecutor())
    assert _files(tmp_path / "run") == _files(tmp_path / "whole")


def test_lost_scheduler_stops_the_run_and_keeps_the_checkpoint(tmp_path):
    task = tiny(evolution__generations=4)
    cluster = _cluster(1)
    client = distributed.Client(cluster)
    executor = DaskExecutor(client, worker_timeout=30.0)
    saved = {}

    def after(run_state):
        if run_state.generation == 1:
            saved["checkpoint"] = (tmp_path / "run" / "checkpoint.json").read_bytes()
            cluster.close()

    try:
        # the scheduler's own error, not the worker timeout's: a lost scheduler is not waited for
        with pytest.raises(ClusterLost, match="Dask scheduler"):
            evolve(task, seed=4, out=tmp_path / "run", executor=executor, on_generation=after)
    finally:
        client.close(timeout=5)
        cluster.close()
    assert (tmp_path / "run" / "checkpoint.json").read_bytes() == saved["checkpoint"]


def test_a_lost_worker_is_only_a_slower_run(tmp_path):
    task = tiny(evolution__generations=3)
    with _cluster(2) as cluster, distributed.Client(cluster) as client:
        executor = DaskExecutor(client, worker_timeout=1.0)
        evolve(task, seed=5, out=tmp_path / "dask", executor=executor,
               on_generation=lambda s: _kill_workers(cluster, 1) if s.generation == 1 else None)
        assert len(cluster.scheduler_info["workers"]) == 1
    evolve(task, seed=5, out=tmp_path / "serial", executor=SerialExecutor())
    assert _files(tmp_path / "dask") == _files(tmp_path / "serial")
