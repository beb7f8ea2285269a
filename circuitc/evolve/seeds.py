"""Every random stream of a run, derived from the run seed and what it serves.

One seed drives a run. Each stream is a :class:`numpy.random.SeedSequence` whose spawn key names
its purpose and coordinates, so a stream never depends on the executor, the number of workers,
the order of evaluation, or whether the run was resumed::

    purpose    spawn key                               serves
    -------    -------------------------------------   -----------------------------------------
    INIT       (0, island, individual)                 the initial tree and body of one individual
    BREED      (1, generation, island, individual)     selection and variation of one offspring
    EVAL       (2, generation, trial)                  trial `trial` of generation `generation`
    FINAL      (3, trial)                              the trials that choose best.json

A trial's sequence is handed to the simulator as the robot seed: it fixes the start pose, the
random obstacle layout (where the world has one) and the sensor and motor noise. Every
individual of a generation (on every island) meets the same trials -- common random numbers,
so that selection compares individuals on equal terms -- and each generation meets new ones.
"""

from __future__ import annotations

import numpy as np

INIT, BREED, EVAL, FINAL = 0, 1, 2, 3


def sequence(seed: int, *key: int) -> np.random.SeedSequence:
    """Return the SeedSequence of the run *seed* at spawn key *key*."""
    return np.random.SeedSequence(int(seed), spawn_key=tuple(int(k) for k in key))


def generator(seed: int, *key: int) -> np.random.Generator:
    """Return a PCG64 Generator on the stream of *seed* at spawn key *key*."""
    return np.random.Generator(np.random.PCG64(sequence(seed, *key)))


def generators(seed: int, *key: int, count: int) -> list[np.random.Generator]:
    """Return the Generators of the streams at spawn keys ``key + (k,)``, k = 0 ... count - 1:
    the same streams as :func:`generator` ``(seed, *key, k)``, made in one go."""
    return [np.random.Generator(np.random.PCG64(s)) for s in sequence(seed, *key).spawn(count)]


def trial_seeds(base: np.random.SeedSequence | int, trials: int) -> list[np.random.SeedSequence]:
    """Return the robot seeds of trials 0..trials-1 under *base* (its spawn key extended by j)."""
    ss = base if isinstance(base, np.random.SeedSequence) else np.random.SeedSequence(int(base))
    return [np.random.SeedSequence(ss.entropy, spawn_key=tuple(ss.spawn_key) + (j,)) for j in range(trials)]


def eval_base(seed: int, generation: int) -> np.random.SeedSequence:
    """Return the base sequence of generation *generation*'s trials."""
    return sequence(seed, EVAL, generation)


def final_base(seed: int) -> np.random.SeedSequence:
    """Return the base sequence of the trials that choose the run's best individual."""
    return sequence(seed, FINAL)
