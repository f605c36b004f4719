"""The acting and training shortcuts give exactly what the general code gives."""

import gc

import numpy as np
import pytest

from learners.exploration import epsilon_greedy_probs, epsilon_greedy_sample, sample
from learners.runner import _cyclic_gc_paused


class Draws:
    """A generator stand-in that returns chosen uniforms, to put draws exactly on the probability boundaries."""

    def __init__(self, values):
        self.values = np.asarray(values, dtype=np.float64)

    def random(self, size):
        assert size == len(self.values)
        return self.values.copy()


def _cases(seed: int, count: int):
    gen = np.random.default_rng(seed)
    for _ in range(count):
        rows, n = int(gen.integers(0, 4)), int(gen.integers(1, 8))
        q = gen.standard_normal((rows, n)).astype(np.float32)
        if gen.random() < 0.3:
            q = np.round(q)   # ties: the first maximum is greedy in both
        allowed = None
        if gen.random() < 0.7:
            allowed = gen.random((rows, n)) < 0.6
            allowed[:, 0] |= ~allowed.any(1)
        epsilon = float(gen.choice([0.0, 1.0, 0.05, 1.0 - 1e-12, gen.random()]))
        yield q, allowed, epsilon


def test_epsilon_greedy_sample_draws_what_the_probabilities_draw():
    for k, (q, allowed, epsilon) in enumerate(_cases(0, 3000)):
        a, b = np.random.default_rng(k), np.random.default_rng(k)
        expected = sample(epsilon_greedy_probs(q.astype(np.float64), epsilon, allowed), a)
        got = epsilon_greedy_sample(q, epsilon, allowed, b)
        assert got.dtype == expected.dtype and np.array_equal(got, expected)
        assert a.bit_generator.state == b.bit_generator.state   # one draw per row, as before


def test_epsilon_greedy_sample_on_the_boundaries():
    """Uniforms that land exactly on a cumulative probability: the same running sums decide the same way."""
    for q, allowed, epsilon in _cases(1, 1000):
        probs = epsilon_greedy_probs(q.astype(np.float64), epsilon, allowed)
        if not len(probs):
            continue
        cumulative = np.cumsum(probs, axis=-1)
        column = np.random.default_rng(2).integers(probs.shape[1], size=len(probs))
        for draws in (cumulative[np.arange(len(probs)), column] / cumulative[:, -1], np.zeros(len(probs)),
                      np.nextafter(np.ones(len(probs)), 0.0)):
            assert np.array_equal(epsilon_greedy_sample(q, epsilon, allowed, Draws(draws)),
                                  sample(probs, Draws(draws)))


@pytest.mark.parametrize("enabled", [True, False])
def test_cyclic_gc_paused_restores_the_collector(enabled):
    was = gc.isenabled()
    try:
        gc.enable() if enabled else gc.disable()
        with _cyclic_gc_paused():
            assert not gc.isenabled()
        assert gc.isenabled() == enabled
        with pytest.raises(RuntimeError), _cyclic_gc_paused():
            raise RuntimeError
        assert gc.isenabled() == enabled
    finally:
        gc.enable() if was else gc.disable()
