"""Random streams: every stream is named by the run seed and what it serves."""

import numpy as np

from circuitc.evolve import seeds


def test_generators_in_one_go_are_the_named_streams():
    many = seeds.generators(7, seeds.BREED, 3, 1, count=6)
    for k, rng in enumerate(many):
        one = seeds.generator(7, seeds.BREED, 3, 1, k)
        assert np.array_equal(rng.integers(0, 1 << 40, 20), one.integers(0, 1 << 40, 20))
        assert rng.random() == one.random()


def test_streams_differ_by_key():
    draws = {tuple(seeds.generator(0, *key).integers(0, 1 << 62, 4)) for key in
             [(seeds.BREED, 0, 0, 0), (seeds.BREED, 0, 0, 1), (seeds.BREED, 0, 1, 0), (seeds.INIT, 0, 0)]}
    assert len(draws) == 4
