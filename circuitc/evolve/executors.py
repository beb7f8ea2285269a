"""Where evaluations run: in this process, in local worker processes, or on a Dask cluster.

An executor evaluates a list of genomes on one generation's trials and returns their
penalties ``[n, trials]``. In this process the genomes are evaluated as they are; to another
process the work travels as plain data -- the task's config dict, each genome as (tree text,
body genes), the trials' seed -- so a worker needs nothing but circuitc and sim. Because a robot's result depends only on its controller, body, trial and seed (see
:mod:`circuitc.evolve.evaluate`), the split into chunks and the worker that takes each chunk
change nothing in the results: serial, ``--workers N`` and ``--scheduler`` give the same bits.
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any, Sequence

import numpy as np

from circuitc.errors import CircuitcError

#: a worker keeps the tasks it has built, by config digest
_TASKS: dict[str, Any] = {}


def config_digest(config: dict) -> str:
    """Return a short digest of a task config (to cache built tasks in workers)."""
    return hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()[:16]


def evaluate_chunk(config: dict, digest: str, genomes: Sequence[tuple[str, tuple | None]],
                   entropy: int, spawn_key: tuple, trials: int) -> np.ndarray:
    """Evaluate *genomes* (tree text, body genes or None) on the trials of the seed
    ``SeedSequence(entropy, spawn_key)``; return penalties ``[n, trials]``. Runs anywhere."""
    from circuitc.body import KHEPERA, BodyPlan
    from circuitc.evolve.evaluate import evaluate_controllers
    from circuitc.tasks.config import task_from_dict
    from circuitc.tree.parser import parse

    import numba

    numba.set_num_threads(1)  # a chunk per worker: the workers are the parallelism
    task = _TASKS.get(digest)
    if task is None:
        task = task_from_dict(config)
        _TASKS.clear()
        _TASKS[digest] = task
    trees = [parse(text) for text, _ in genomes]
    bodies = [KHEPERA if genes is None else BodyPlan.from_genes(genes) for _, genes in genomes]
    seed = np.random.SeedSequence(entropy, spawn_key=tuple(spawn_key))
    return evaluate_controllers(task, trees, bodies, trials=trials, seed=seed, stats=False).penalty


def _evaluate_here(task, genomes, entropy: int, spawn_key: tuple, trials: int) -> np.ndarray:
    from circuitc.body import KHEPERA
    from circuitc.evolve.evaluate import evaluate_controllers

    seed = np.random.SeedSequence(entropy, spawn_key=tuple(spawn_key))
    bodies = [KHEPERA if g.body is None else g.body for g in genomes]
    return evaluate_controllers(task, [g.brain for g in genomes], bodies, trials=trials, seed=seed,
                                stats=False).penalty


def _plain(genomes) -> list[tuple[str, tuple | None]]:
    return [g.key() for g in genomes]


def _chunks(n: int, parts: int) -> list[tuple[int, int]]:
    parts = max(1, min(parts, n))
    size = math.ceil(n / parts)
    return [(i, min(i + size, n)) for i in range(0, n, size)]


class SerialExecutor:
    """Evaluate everything in this process, as one batch."""

    name = "serial"
    workers = 1

    def evaluate(self, task, genomes, entropy, spawn_key, trials) -> np.ndarray:
        """Return the penalties ``[n, trials]`` of *genomes* (see the module docstring)."""
        return _evaluate_here(task, genomes, entropy, spawn_key, trials)

    def close(self) -> None:
        """Release the workers this executor started (if any)."""
        pass


def _ignore_interrupts() -> None:
    """Let a worker ignore Ctrl-C: the command it serves handles the interrupt and stops it."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessExecutor:
    """Evaluate chunks in *workers* local processes (started once, with ``spawn``)."""

    name = "processes"

    def __init__(self, workers: int):
        import concurrent.futures
        import multiprocessing

        self.workers = workers
        self._pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers,
                                                            mp_context=multiprocessing.get_context("spawn"),
                                                            initializer=_ignore_interrupts)

    def evaluate(self, task, genomes, entropy, spawn_key, trials) -> np.ndarray:
        """Return the penalties ``[n, trials]`` of *genomes*, computed in chunks on the workers."""
        config, digest, plain = dict(task.config), config_digest(task.config), _plain(genomes)
        futures = [self._pool.submit(evaluate_chunk, config, digest, plain[a:b], entropy, spawn_key, trials)
                   for a, b in _chunks(len(genomes), self.workers)]
        return np.concatenate([f.result() for f in futures], axis=0)

    def close(self) -> None:
        """Release the workers this executor started (if any)."""
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Evaluate chunks on a Dask ``distributed`` cluster: a scheduler address or a Client."""

    name = "dask"

    def __init__(self, scheduler):
        try:
            from distributed import Client
        except ImportError:
            raise CircuitcError("--scheduler", "Dask is not installed; install circuitc[dask]") from None
        if isinstance(scheduler, Client):
            self.client, self._own = scheduler, False
        else:
            try:
                self.client, self._own = Client(scheduler, timeout="20s"), True
            except (OSError, TimeoutError, ValueError) as err:
                raise CircuitcError("--scheduler", f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))

    def evaluate(self, task, genomes, entropy, spawn_key, trials) -> np.ndarray:
        """Return the penalties ``[n, trials]`` of *genomes*, computed in chunks on the workers."""
        config, digest, plain = dict(task.config), config_digest(task.config), _plain(genomes)
        parts = _chunks(len(genomes), 2 * self.workers)
        futures = [self.client.submit(evaluate_chunk, config, digest, plain[a:b], entropy, tuple(spawn_key),
                                      trials, pure=False) for a, b in parts]
        return np.concatenate(self.client.gather(futures), axis=0)

    def close(self) -> None:
        """Release the workers this executor started (if any)."""
        if self._own:
            self.client.close()


def make_executor(workers: int | None = None, scheduler=None):
    """Return the executor for ``--workers N`` / ``--scheduler ADDRESS`` (default: serial)."""
    if workers is not None and scheduler is not None:
        raise CircuitcError("--workers", "give --workers or --scheduler, not both")
    if scheduler is not None:
        return DaskExecutor(scheduler)
    if workers is not None and workers > 1:
        return ProcessExecutor(workers)
    return SerialExecutor()
