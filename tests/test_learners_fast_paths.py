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


def _played_episodes(count: int):
    import twin
    from learners.base import EnvSpec
    from learners.mac_dec_q import MacDecQ
    from learners.runner import run_episodes
    from learners.value_based import QConfig

    env = twin.make("warehouse-a")
    learner = MacDecQ(EnvSpec.of(env), QConfig())
    return run_episodes([env, twin.make("warehouse-a")], learner.controller, list(range(count)), "explore", 1.0,
                        np.random.default_rng(0))


def _same_episode(a, b) -> bool:
    for name, value in a.__dict__.items():
        if name == "squeezed":
            continue
        other = getattr(b, name)
        pairs = zip(value, other) if name == "obs" else [(value, other)]
        for x, y in pairs:
            if isinstance(x, np.ndarray):
                if not (x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y)):
                    return False
            elif type(x) is not type(y) or x != y:
                return False
    return True


def test_packed_replay_state_reads_back_every_episode_and_old_checkpoints_still_load():
    from learners.buffers import episode_state
    from learners.value_based import EpisodeReplay

    replay = EpisodeReplay(0, 0)
    for episode in _played_episodes(5):
        replay.add(episode)
    packed, old = EpisodeReplay(0, 0), EpisodeReplay(0, 0)
    packed.load_state_dict(replay.state_dict())
    old.load_state_dict([episode_state(e) for e in replay.episodes])
    for loaded in (packed, old):
        assert len(loaded) == len(replay) and loaded.ticks == replay.ticks
        assert all(_same_episode(a, b) for a, b in zip(replay.episodes, loaded.episodes))
    empty = EpisodeReplay(0, 0)
    empty.load_state_dict(EpisodeReplay(0, 0).state_dict())
    assert len(empty) == 0


def test_pad_places_each_row_and_pads_the_rest():
    from learners.buffers import pad

    rows = [np.arange(6, dtype=np.float32).reshape(3, 2), np.zeros((0, 2), np.float32), np.ones((1, 2), np.float32)]
    out = pad(rows, value=-1.0).numpy()
    assert out.shape == (3, 3, 2)
    assert np.array_equal(out[0], rows[0]) and (out[1] == -1).all()
    assert np.array_equal(out[2, 0], [1, 1]) and (out[2, 1:] == -1).all()
    assert pad([np.zeros(0)]).shape == (1, 0)
