"""Runs: determinism, elitism, frozen bodies, checkpoints and resume, and every executor."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from circuitc.body import check_body_plan
from circuitc.errors import CircuitcError
from circuitc.evolve import checkpoint as ckpt
from circuitc.evolve.executors import DaskExecutor, ProcessExecutor, SerialExecutor
from circuitc.evolve import seeds
from circuitc.evolve.checkpoint import Genome
from circuitc.evolve.run import evaluate_genomes, evolve, initial_state, read_log
from circuitc.tree.validate import depth
from tests.evolve.conftest import tiny


def _files(folder):
    return (folder / "best.json").read_text(), (folder / "log.csv").read_text()


def test_same_seed_same_run(tmp_path, tiny_task):
    a = evolve(tiny_task, seed=3, out=tmp_path / "a")
    b = evolve(tiny_task, seed=3, out=tmp_path / "b")
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    c = evolve(tiny_task, seed=4, out=tmp_path / "c")
    assert _files(tmp_path / "a")[1] != _files(tmp_path / "c")[1]
    for name in ("config.toml", "log.csv", "checkpoint.json", "best.json", "fitness.png", "run.json"):
        assert (tmp_path / "a" / name).is_file()
    assert a.best.fitness == b.best.fitness and c.best is not None
    rows = read_log(tmp_path / "a" / "log.csv")
    assert [(r["generation"], r["island"]) for r in rows] == [(g, i) for g in range(3) for i in range(2)]


def test_in_memory_run_equals_folder_run(tmp_path, tiny_task):
    a = evolve(tiny_task, seed=1)
    b = evolve(tiny_task, seed=1, out=tmp_path / "r")
    assert a.log == b.log and a.best.to_dict() == b.best.to_dict()


def test_trees_stay_within_limits_and_bodies_frozen(tiny_task):
    states = []
    evolve(tiny_task.with_overrides(evolution__generations=4), seed=2, on_generation=lambda s: states.append(s))
    for pop in states[-1].populations:
        for g in pop:
            assert g.body is None
            assert depth(g.brain) <= 13


def test_coevolved_bodies_stay_in_bounds(tiny_coevolve):
    seen = []
    evolve(tiny_coevolve.with_overrides(evolution__generations=4), seed=2,
           on_generation=lambda s: seen.append([g.body for pop in s.populations for g in pop]))
    bodies = [b for gen in seen for b in gen]
    for b in bodies:
        check_body_plan(b)
    assert len({b.genes() for b in bodies}) > 10


def test_every_brain_keeps_to_the_sensor_budget(tiny_coevolve):
    from circuitc.tree.validate import distinct_sensors

    task = tiny_coevolve.with_overrides(brain__max_sensors=3, evolution__generations=4)
    seen = []
    result = evolve(task, seed=3, on_generation=lambda s: seen.extend(g.brain for pop in s.populations for g in pop))
    assert seen and max(len(distinct_sensors(b)) for b in seen) <= 3
    assert len(distinct_sensors(result.best.brain)) <= 3
    assert max(len(distinct_sensors(g.brain)) for pop in initial_state(task, 3).populations for g in pop) <= 3


def test_final_world_test_chooses_best_json_in_the_test_world():
    task = tiny("coevolve-obstacle-avoidance-paper", evaluation__final_world="test")
    result = evolve(task, seed=4)
    assert result.best.task == task.name
    genome = Genome(result.best.brain, result.best.body)
    in_test, _ = evaluate_genomes(task.for_final_choice(), SerialExecutor(), [genome], seeds.final_base(4), 3)
    in_train, _ = evaluate_genomes(task, SerialExecutor(), [genome], seeds.final_base(4), 3)
    assert result.best.fitness == in_test[0] != in_train[0]


def test_elite_survives(tiny_task):
    task = tiny_task.with_overrides(evolution__generations=2)
    states = []
    evolve(task, seed=5, on_generation=lambda s: states.append((s.hall[-1], [list(p) for p in s.populations])))
    hall, pops = states[0]
    assert any(g == hall.genome for g in pops[hall.island])


def test_migration_happens_on_schedule():
    task = tiny(evolution__generations=5, evolution__migration_interval=2)
    result = evolve(task, seed=0)
    migrated = sorted({r["generation"] for r in result.log if r["migrated"]})
    assert migrated == [1, 3]


class _Stop(Exception):
    pass


def test_resume_equals_uninterrupted(tmp_path):
    task = tiny(evolution__generations=5)
    evolve(task, seed=7, out=tmp_path / "full")

    def stop_after_two(state):
        if state.generation == 2:
            raise _Stop

    with pytest.raises(_Stop):
        evolve(task, seed=7, out=tmp_path / "cut", on_generation=stop_after_two)
    assert ckpt.load(tmp_path / "cut").generation == 2
    assert not (tmp_path / "cut" / "best.json").exists()
    with pytest.raises(CircuitcError, match="already holds a run"):
        evolve(task, seed=7, out=tmp_path / "cut")
    with pytest.raises(CircuitcError, match="seed"):
        evolve(task, seed=8, out=tmp_path / "cut", resume=True)
    with pytest.raises(CircuitcError, match="different config"):
        evolve(tiny(evolution__generations=6), seed=7, out=tmp_path / "cut", resume=True)
    evolve(task, seed=7, out=tmp_path / "cut", resume=True)
    assert _files(tmp_path / "cut") == _files(tmp_path / "full")
    # resuming a finished run changes nothing
    evolve(task, seed=7, out=tmp_path / "cut", resume=True)
    assert _files(tmp_path / "cut") == _files(tmp_path / "full")


def _cli(*args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.Popen([sys.executable, "-m", "circuitc", *map(str, args)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def test_kill_and_resume_from_the_command_line(tmp_path):
    # killed at generation 2 of 10: the eight left take far longer than the 20 ms between looks
    opts = ["obstacle-avoidance", "--pop", "8", "--generations", "10", "--trials", "2", "--steps", "60",
            "--seed", "11", "--quiet"]
    full = _cli("evolve", *opts, "--out", tmp_path / "full")
    assert full.wait(timeout=300) == 0, full.stderr.read()
    cut = _cli("evolve", *opts, "--out", tmp_path / "cut")
    deadline = time.time() + 300
    while time.time() < deadline:
        try:
            if json.loads((tmp_path / "cut" / "checkpoint.json").read_text())["generation"] >= 2:
                break
        except (FileNotFoundError, json.JSONDecodeError, KeyError):
            pass
        time.sleep(0.02)
    cut.send_signal(signal.SIGKILL)
    cut.wait(timeout=60)
    assert not (tmp_path / "cut" / "best.json").exists(), "the run finished before it was killed"
    resumed = _cli("evolve", *opts, "--out", tmp_path / "cut", "--resume")
    assert resumed.wait(timeout=300) == 0, resumed.stderr.read()
    assert _files(tmp_path / "cut") == _files(tmp_path / "full")


def test_serial_processes_and_dask_agree(tmp_path):
    from distributed import Client, LocalCluster

    task = tiny(evolution__generations=3)
    serial = evolve(task, seed=21, out=tmp_path / "serial", executor=SerialExecutor())
    procs = ProcessExecutor(2)
    try:
        evolve(task, seed=21, out=tmp_path / "procs", executor=procs)
    finally:
        procs.close()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        dask = DaskExecutor(client)
        assert dask.workers == 2
        evolve(task, seed=21, out=tmp_path / "dask", executor=dask)
    assert _files(tmp_path / "serial") == _files(tmp_path / "procs") == _files(tmp_path / "dask")
    assert serial.evaluations > 0


@pytest.mark.slow
def test_dask_worker_processes_agree(tmp_path):
    from distributed import LocalCluster

    task = tiny(evolution__generations=3)
    evolve(task, seed=22, out=tmp_path / "serial")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask = DaskExecutor(cluster.scheduler_address)
        try:
            evolve(task, seed=22, out=tmp_path / "dask", executor=dask)
        finally:
            dask.close()
    assert _files(tmp_path / "serial") == _files(tmp_path / "dask")


def test_initial_population_is_seeded_per_individual(tiny_task):
    a = initial_state(tiny_task, 1)
    b = initial_state(tiny_task.with_overrides(evolution__population=12), 1)
    # a bigger population keeps the first members: each comes from its own stream
    assert a.populations[0] == b.populations[0][:8]
    assert a.populations[0] != initial_state(tiny_task, 2).populations[0]
    assert np.all([depth(g.brain) <= 6 for pop in a.populations for g in pop])
