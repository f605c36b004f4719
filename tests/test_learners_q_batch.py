"""The Q-learners' cached batch assembly gives exactly what per-episode squeezing and padding give."""

import dataclasses

import numpy as np
import pytest
import torch

import twin
from learners.actor_critic import TransitionBatch
from learners.base import EnvSpec
from learners.buffers import mac_certs, pad
from learners.mac_dec_q import MacDecQ
from learners.runner import run_episodes
from learners.value_based import EpisodeReplay, QConfig, cert_rows, sample_episodes, stacked_rows, within


@pytest.fixture(scope="module")
def replay():
    env = twin.make("box-pushing", grid=6)
    agent = MacDecQ(EnvSpec.of(env), QConfig())
    replay = EpisodeReplay(0, 0)
    for ep in run_episodes([env], agent.controller, list(range(12)), "explore", 1.0, np.random.default_rng(0)):
        replay.add(ep)
    return replay, EnvSpec.of(env)


def reference(episodes, windows, agent, gamma):
    transitions = [within(mac_certs(ep, agent), w, ep) for ep, w in zip(episodes, windows)]
    points = [np.append(t.start, t.end[-1:]) for t in transitions]
    return TransitionBatch.of(transitions, gamma), pad([ep.obs[agent][p] for ep, p in zip(episodes, points)])


@pytest.mark.parametrize("trace_ticks", [0, 7])
def test_stacked_rows_equal_per_episode_assembly(replay, trace_ticks):
    buffer, spec = replay
    rng = np.random.default_rng(1)
    for _ in range(2):   # the second round reads the rows kept with the episodes
        episodes, windows = sample_episodes(buffer, 16, trace_ticks, rng)
        for agent in range(spec.n_agents):
            batch, history = stacked_rows([cert_rows(ep, w, agent, spec.gamma) for ep, w in zip(episodes, windows)])
            expected_batch, expected_history = reference(episodes, windows, agent, spec.gamma)
            assert torch.equal(history, expected_history) and history.dtype == expected_history.dtype
            for f in dataclasses.fields(TransitionBatch):
                got, want = getattr(batch, f.name), getattr(expected_batch, f.name)
                assert got.dtype == want.dtype and torch.equal(got, want), f.name
