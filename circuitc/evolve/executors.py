"""Where evaluations run: in this process, in local worker processes, or on a Dask cluster.

An executor evaluates a list of genomes on one generation's trials and returns their
penalties ``[n, trials]``. In this process the genomes are evaluated as they are; to another
process the work travels as plain data -- the task's config dict, each genome as (tree text,
body genes), the trials' seed -- so a worker needs nothing but circuitc and sim. Because a robot's result depends
only on its controller, body, trial and seed (see
:mod:`circuitc.evolve.evaluate`), the split into chunks and the worker that takes each chunk
change nothing in the results: serial, ``--workers N`` and ``--scheduler`` give the same bits.

On a Dask cluster a lost worker costs nothing (the scheduler hands its chunks to the others),
but a cluster with no live worker for *worker_timeout* seconds, or a lost scheduler, raises
:class:`ClusterLost`: the run stops between checkpoints, so its last checkpoint stays as it was
and ``--resume`` carries on from it.
"""

from __future__ import annotations

import concurrent.futures
from concurrent.futures import CancelledError
import hashlib
import json
import logging
import math
import multiprocessing
import signal
import time
from typing import Any, Sequence

import numba
import numpy as np

from circuitc.body import KHEPERA, BodyPlan
from circuitc.errors import CircuitcError
from circuitc.evolve.evaluate import evaluate_controllers
from circuitc.tasks.config import task_from_dict
from circuitc.tree.parser import parse

#: a worker keeps the tasks it has built, by config digest
_TASKS: dict[str, Any] = {}
#: how long (s) a Dask run waits for a live worker by default before it gives up
DEFAULT_WORKER_TIMEOUT = 60.0
#: how often (s) a Dask run looks at the cluster while it waits for results
POLL_SECONDS = 0.5


class ClusterLost(CircuitcError):
    """The Dask cluster can no longer run the evaluations (no worker, or no scheduler)."""


def config_digest(config: dict) -> str:
    """Return a short digest of a task config (to cache built tasks in workers)."""
    return hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()[:16]


def evaluate_chunk(config: dict, digest: str, genomes: Sequence[tuple[str, tuple | None]],
                   entropy: int, spawn_key: tuple, trials: int) -> np.ndarray:
    """Evaluate *genomes* (tree text, body genes or None) on the trials of the seed
    ``SeedSequence(entropy, spawn_key)``; return penalties ``[n, trials]``. Runs anywhere."""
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
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class ProcessExecutor:
    """Evaluate chunks in *workers* local processes (started once, with ``spawn``)."""

    name = "processes"

    def __init__(self, workers: int):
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
    """Evaluate chunks on a Dask ``distributed`` cluster: a scheduler address or a Client.

    *worker_timeout*: seconds without a live worker after which :meth:`evaluate` raises
    :class:`ClusterLost` (as it does at once when the scheduler is lost).
    """

    name = "dask"

    def __init__(self, scheduler, worker_timeout: float = DEFAULT_WORKER_TIMEOUT):
        try:
            # late: Dask (the dask extra) loads only for the dask executor
            from distributed import Client
        except ImportError:
            raise CircuitcError("--scheduler", "Dask is not installed; install circuitc[dask]") from None
        if not (isinstance(worker_timeout, (int, float)) and math.isfinite(worker_timeout) and worker_timeout > 0):
            raise CircuitcError("--worker-timeout", f"must be a number of seconds > 0, got {worker_timeout!r}")
        self.worker_timeout = float(worker_timeout)
        if isinstance(scheduler, Client):
            self.client, self._own = scheduler, False
            self.address = str(scheduler.scheduler.address)  # type: ignore[union-attr]  # a live client has one
        else:
            try:
                self.client, self._own = Client(scheduler, timeout="20s"), True
            except (OSError, TimeoutError, ValueError) as err:
                raise CircuitcError("--scheduler", f"cannot reach the Dask scheduler at {scheduler}: {err}") from None
            self.address = str(scheduler)
        self.workers = max(1, self._live_workers())

    def _live_workers(self) -> int:
        """Return how many workers the scheduler has now; raise ClusterLost if it cannot be asked."""
        if self.client.status not in ("running", "connecting", "newly-created"):
            raise self._lost("lost the connection to the Dask scheduler")
        # late: Dask (the dask extra) loads only for the dask executor
        from distributed.client import ClosedClientError

        try:
            return len(self.client.nthreads())
        except (OSError, TimeoutError, ClosedClientError) as err:
            raise self._lost(f"lost the Dask scheduler ({type(err).__name__})") from None

    def _lost(self, what: str) -> ClusterLost:
        # from here on the client's own reconnect and shutdown logs (tracebacks) only repeat
        # the one line the run stops with
        for name in ["distributed", *logging.root.manager.loggerDict]:
            if name == "distributed" or name.startswith("distributed."):
                logging.getLogger(name).setLevel(logging.CRITICAL)
        return ClusterLost("--scheduler", f"{self.address}: {what}")

    def evaluate(self, task, genomes, entropy, spawn_key, trials) -> np.ndarray:
        """Return the penalties ``[n, trials]`` of *genomes*, computed in chunks on the workers.

        Raises :class:`ClusterLost` when the cluster has had no live worker for
        ``worker_timeout`` seconds or the scheduler is gone.
        """
        # late: Dask (the dask extra) loads only for the dask executor
        from distributed import wait
        from distributed.client import ClosedClientError

        config, digest, plain = dict(task.config), config_digest(task.config), _plain(genomes)
        parts = _chunks(len(genomes), 2 * self.workers)
        self._live_workers()
        try:
            futures = [self.client.submit(evaluate_chunk, config, digest, plain[a:b], entropy, tuple(spawn_key),
                                          trials, pure=False) for a, b in parts]
        except (OSError, TimeoutError, RuntimeError, ClosedClientError) as err:
            raise self._lost(f"cannot submit work ({type(err).__name__})") from None
        alone_since = None
        while True:
            try:
                wait(futures, timeout=POLL_SECONDS)
                break
            except TimeoutError:
                pass
            except (CancelledError, OSError, RuntimeError, ClosedClientError) as err:
                raise self._lost(f"lost the Dask scheduler ({type(err).__name__})") from None
            if self._live_workers() > 0:
                alone_since = None
            elif alone_since is None:
                alone_since = time.monotonic()
            elif time.monotonic() - alone_since >= self.worker_timeout:
                self._cancel(futures)
                raise self._lost(f"no live Dask worker for {self.worker_timeout:g} s")
        return np.concatenate(self._gather(futures), axis=0)

    def _gather(self, futures) -> list:
        # late: Dask (the dask extra) loads only for the dask executor
        from distributed import KilledWorker
        from distributed.client import ClosedClientError

        try:
            return self.client.gather(futures)
        except KilledWorker as err:
            last = getattr(err.last_worker, "address", err.last_worker)
            raise self._lost(f"workers kept dying while they ran a chunk (the last: {last})") from None
        except (CancelledError, OSError, TimeoutError, ClosedClientError) as err:
            raise self._lost(f"lost the Dask scheduler ({type(err).__name__})") from None

    def _cancel(self, futures) -> None:
        try:
            self.client.cancel(futures)
        except Exception:  # the cluster is failing already; nothing more to release
            pass

    def close(self) -> None:
        """Release the workers this executor started (if any)."""
        if self._own:
            try:
                self.client.close(timeout=5)
            except (OSError, TimeoutError):
                pass  # the scheduler is gone: there is nothing left to close


def make_executor(workers: int | None = None, scheduler=None, worker_timeout: float = DEFAULT_WORKER_TIMEOUT):
    """Return the executor for ``--workers N`` / ``--scheduler ADDRESS`` (default: serial);
    *worker_timeout* is the Dask executor's (see :class:`DaskExecutor`)."""
    if workers is not None and scheduler is not None:
        raise CircuitcError("--workers", "give --workers or --scheduler, not both")
    if scheduler is not None:
        return DaskExecutor(scheduler, worker_timeout)
    if workers is not None and workers > 1:
        return ProcessExecutor(workers)
    return SerialExecutor()
