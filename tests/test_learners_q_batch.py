"""The Q-learners' cached batch rows give exactly what per-episode squeezing and padding give.

The references below are the per-episode assembly the rows replaced
(``TransitionBatch.of``, ``pad`` and a conditional mask and argmax per
episode), kept here to pin the batches down bit for bit.
"""

import dataclasses

import numpy as np
import pytest
import torch

import twin
from learners.actor_critic import TransitionBatch
from learners.actors import conditional_mask
from learners.base import EnvSpec
from learners.buffers import joint_observations, pad, terminated_mac_certs, terminated_mac_jerts
from learners.mac_cen_q import joint_rows, next_point_masks
from learners.macdec_ddrqn import MacDecDDRQN, MacDecDDRQNConfig
from learners.runner import run_episodes
from learners.value_based import EpisodeReplay, cert_rows, sample_episodes, stacked_rows, within


def random_replay(scenario, episodes, **options):
    env = twin.make(scenario, **options)
    spec = EnvSpec.of(env)
    torch.manual_seed(0)
    agent = MacDecDDRQN(spec, MacDecDDRQNConfig())
    replay = EpisodeReplay(0, 0)
    for ep in run_episodes([env], agent.controller, list(range(episodes)), "explore", 1.0, np.random.default_rng(0)):
        replay.add(ep)
    return replay, spec, agent


@pytest.fixture(scope="module")
def box_pushing():
    return random_replay("box-pushing", 12, grid=6)


@pytest.fixture(scope="module")
def warehouse():
    return random_replay("warehouse-a", 3)


def cert_reference(episodes, windows, agent, gamma):
    transitions = [within(terminated_mac_certs(ep, agent), w, ep) for ep, w in zip(episodes, windows)]
    points = [np.append(t.start, t.end[-1:]) for t in transitions]
    return TransitionBatch.of(transitions, gamma), pad([ep.obs[agent][p] for ep, p in zip(episodes, points)])


def jert_reference(episodes, windows, spec, conditional):
    transitions = [within(terminated_mac_jerts(ep), w, ep) for ep, w in zip(episodes, windows)]
    batch = TransitionBatch.of(transitions, spec.gamma, spec.n_actions)
    h = pad([joint_observations(ep)[t.start[0]: t.end[-1] + 1] if len(t) else joint_observations(ep)[:0]
             for ep, t in zip(episodes, transitions)])
    allowed = None
    if conditional:
        allowed = pad([next_point_masks(ep, t, spec.n_actions) for ep, t in zip(episodes, transitions)],
                      value=True, dtype=torch.bool)
    return batch, h, allowed, transitions


def choice_reference(cen_q, episodes, joint_transitions, windows, spec, agent):
    """Agent's part of the conditional argmax of ``cen_q`` at the end of each of its transitions, per episode."""
    rows = []
    for b, (ep, joint, w) in enumerate(zip(episodes, joint_transitions, windows)):
        first = int(joint.start[0]) if len(joint) else 0
        end = within(terminated_mac_certs(ep, agent), w, ep).end
        q = cen_q[b, end - first].numpy()
        q = np.where(conditional_mask(ep.ready[end], ep.macro[end - 1], spec.n_actions), q, -np.inf)
        rows.append(np.unravel_index(q.argmax(-1), spec.n_actions)[agent])
    return pad(rows, dtype=torch.long)


def assert_same(got, want):
    assert got.dtype == want.dtype and torch.equal(got, want)


def assert_same_batch(got, want):
    for f in dataclasses.fields(TransitionBatch):
        assert_same(getattr(got, f.name), getattr(want, f.name))


@pytest.mark.parametrize("trace_ticks", [0, 7])
def test_cert_rows_equal_per_episode_assembly(box_pushing, trace_ticks):
    buffer, spec, _ = box_pushing
    rng = np.random.default_rng(1)
    for _ in range(2):   # the second round reads the rows kept with the episodes
        episodes, windows = sample_episodes(buffer, 16, trace_ticks, rng)
        for agent in range(spec.n_agents):
            stacked = stacked_rows([cert_rows(ep, w, agent, spec.gamma) for ep, w in zip(episodes, windows)])
            batch, history = cert_reference(episodes, windows, agent, spec.gamma)
            assert_same(stacked.history, history)
            assert_same_batch(stacked.batch, batch)
            assert stacked.next_allowed is None


@pytest.mark.parametrize("scenario", ["box_pushing", "warehouse"])
@pytest.mark.parametrize("trace_ticks", [0, 7])
@pytest.mark.parametrize("conditional", [True, False])
def test_jert_rows_equal_per_episode_assembly(request, scenario, trace_ticks, conditional):
    buffer, spec, _ = request.getfixturevalue(scenario)
    rng = np.random.default_rng(2)
    for _ in range(2):
        episodes, windows = sample_episodes(buffer, 8, trace_ticks, rng)
        stacked = joint_rows(episodes, windows, spec, conditional)
        batch, history, allowed, _ = jert_reference(episodes, windows, spec, conditional)
        assert_same(stacked.history, history)
        assert_same_batch(stacked.batch, batch)
        if conditional:
            assert_same(stacked.next_allowed, allowed)
        else:
            assert stacked.next_allowed is None


@pytest.mark.parametrize("trace_ticks", [0, 30])
def test_macdec_ddrqn_target_actions_equal_per_episode_choice(warehouse, trace_ticks):
    """The centralized Q's conditional choice, read once per window, gives each agent's per-episode target action."""
    buffer, spec, learner = warehouse
    episodes, windows = sample_episodes(buffer, 6, trace_ticks, np.random.default_rng(3))
    joint = joint_rows(episodes, windows, spec, True)
    choice = learner.centralized_choice(joint)
    _, history, _, joint_transitions = jert_reference(episodes, windows, spec, False)
    with torch.no_grad():
        cen_q = learner.cen_q(history)
    for agent in range(spec.n_agents):
        agent_rows = stacked_rows([cert_rows(ep, w, agent, spec.gamma) for ep, w in zip(episodes, windows)])
        want = choice_reference(cen_q, episodes, joint_transitions, windows, spec, agent)
        assert_same(learner.agent_part(choice, joint, agent_rows, agent), want)
